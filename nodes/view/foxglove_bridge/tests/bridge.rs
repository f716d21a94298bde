//! The bridge against a raw WebSocket client speaking the Foxglove protocol: what it advertises,
//! that a latched topic reaches a client that subscribes after it was published, and that a
//! client that stops reading loses its own oldest messages while the newest still arrive.

use graspflow_foxglove_bridge::bridge::BridgeConfig;
use graspflow_foxglove_bridge::{parse_address, Bridge};
use graspflow_schemas::sensor_msgs::Image;
use graspflow_schemas::std_msgs::StringMsg;
use graspflow_schemas::{type_info, Message};
use std::collections::BTreeMap;
use std::net::TcpStream;
use std::time::Duration;
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message as WsMessage, WebSocket};

fn start(backlog: usize) -> Bridge {
    let topics = [
        ("/robot_description".to_string(), type_info(StringMsg::TYPE_NAME).expect("known")),
        ("/camera/image".to_string(), type_info(Image::TYPE_NAME).expect("known")),
    ];
    let config = BridgeConfig {
        name: "test".into(),
        host: "127.0.0.1".into(),
        port: 0,
        backlog,
        latched: ["/robot_description".to_string()].into(),
    };
    Bridge::start(&topics, &config).expect("the server starts")
}

fn connect(port: u16) -> WebSocket<TcpStream> {
    let stream = TcpStream::connect(("127.0.0.1", port)).expect("connect");
    stream.set_read_timeout(Some(Duration::from_secs(3))).expect("timeout");
    let mut request = format!("ws://127.0.0.1:{port}").into_client_request().expect("request");
    request.headers_mut().insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().expect("header"));
    tungstenite::client(request, stream).expect("handshake").0
}

/// Reads until the advertisement; returns channel ids by topic, with their schema encodings.
fn advertised(socket: &mut WebSocket<TcpStream>) -> BTreeMap<String, (u64, String, String)> {
    loop {
        let WsMessage::Text(text) = socket.read().expect("a message") else { continue };
        let json: serde_json::Value = serde_json::from_str(&text).expect("json");
        if json["op"] == "advertise" {
            let channels = json["channels"].as_array().expect("channels");
            return channels
                .iter()
                .map(|c| {
                    let id = c["id"].as_u64().expect("id");
                    let encodings = (
                        c["encoding"].as_str().unwrap_or("").to_string(),
                        c["schemaEncoding"].as_str().unwrap_or("").to_string(),
                    );
                    (c["topic"].as_str().expect("topic").to_string(), (id, encodings.0, encodings.1))
                })
                .collect();
        }
    }
}

fn subscribe(socket: &mut WebSocket<TcpStream>, channels: &[(u64, u64)]) {
    let subscriptions: Vec<serde_json::Value> =
        channels.iter().map(|(sub, channel)| serde_json::json!({"id": sub, "channelId": channel})).collect();
    let request = serde_json::json!({"op": "subscribe", "subscriptions": subscriptions});
    socket.send(WsMessage::Text(request.to_string().into())).expect("subscribe");
}

/// The next message data frame: (subscription id, payload); `None` once nothing comes.
fn next_data(socket: &mut WebSocket<TcpStream>) -> Option<(u32, Vec<u8>)> {
    loop {
        match socket.read() {
            Ok(WsMessage::Binary(bytes)) if bytes.first() == Some(&1) => {
                let subscription = u32::from_le_bytes(bytes[1..5].try_into().expect("4 bytes"));
                return Some((subscription, bytes[13..].to_vec()));
            }
            Ok(_) => continue,
            Err(_) => return None,
        }
    }
}

#[test]
fn a_late_subscriber_gets_the_latched_description_and_only_that() {
    let bridge = start(16);
    let description = StringMsg { data: "<robot name=\"pepper\"/>".into() }.encode().expect("encode");
    bridge.relay(0, &description);
    bridge.relay(1, b"a frame nobody was subscribed to");
    let mut socket = connect(bridge.port());
    let channels = advertised(&mut socket);
    assert_eq!(channels["/robot_description"].1, "cdr");
    assert_eq!(channels["/camera/image"].2, "ros2msg");
    subscribe(&mut socket, &[(7, channels["/robot_description"].0), (8, channels["/camera/image"].0)]);
    assert_eq!(next_data(&mut socket), Some((7, description)), "the latched message, at once");
    bridge.relay(1, b"frame 1");
    assert_eq!(next_data(&mut socket), Some((8, b"frame 1".to_vec())), "not the frame from before");
    bridge.stop();
}

#[test]
fn a_client_that_stops_reading_loses_its_oldest_frames_not_the_newest() {
    let bridge = start(4);
    let mut socket = connect(bridge.port());
    let channels = advertised(&mut socket);
    subscribe(&mut socket, &[(1, channels["/camera/image"].0)]);
    std::thread::sleep(Duration::from_millis(300));
    const FRAMES: u32 = 200;
    let mut frame = vec![0u8; 230_400];
    for index in 0..FRAMES {
        frame[..4].copy_from_slice(&index.to_le_bytes());
        bridge.relay(1, &frame);
    }
    let mut received = Vec::new();
    while let Some((_, payload)) = next_data(&mut socket) {
        received.push(u32::from_le_bytes(payload[..4].try_into().expect("4 bytes")));
    }
    assert!(received.len() < FRAMES as usize, "frames were dropped for this client: {}", received.len());
    assert_eq!(received.last(), Some(&(FRAMES - 1)), "the newest frame arrives: {received:?}");
    assert!(received.windows(2).all(|w| w[0] < w[1]), "in order: {received:?}");
    bridge.stop();
}

#[test]
fn addresses_are_host_and_port_or_a_clear_error() {
    assert_eq!(parse_address("127.0.0.1:8765").expect("ok"), ("127.0.0.1".into(), 8765));
    assert_eq!(parse_address("[::1]:0").expect("ok"), ("::1".into(), 0));
    let err = parse_address("localhost").expect_err("no port");
    assert_eq!(err.to_string(), "parameter address: \"localhost\" is not HOST:PORT (no port)");
    assert!(parse_address("host:99999").is_err());
    assert!(parse_address(":80").is_err());
}
