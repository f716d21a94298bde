//! A router under access control counts what it refuses (zenoh's own counters, read through its
//! admin space), and goes on counting after the refused session has left.

use graspflow_schemas::std_msgs::Bool;
use graspflow_transport::*;
use serde_json::json;
use std::time::{Duration, Instant};

const DEADLINE: Duration = Duration::from_secs(20);

fn free_endpoint() -> String {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind an ephemeral port");
    format!("tcp/127.0.0.1:{}", listener.local_addr().expect("local address").port())
}

const WRITER: &str = "a1a1a1a1a1a1a1a1";
const READER: &str = "c3c3c3c3c3c3c3c3";
const INTRUDER: &str = "b2b2b2b2b2b2b2b2";

/// A router that lets [`WRITER`] publish on `prefix/granted` and [`READER`] read everything, and
/// tells everyone of the reader (a publisher sends only where a subscriber is).
fn guarded_router(endpoint: &str, prefix: &str) -> ZenohRouter {
    let all = format!("{prefix}/**");
    let rule = |id: &str, messages: &[&str], flow: &str, key: &str| json!({"id": id, "messages": messages, "flows": [flow], "permission": "allow", "key_exprs": [key]});
    let rules = json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": [
            rule("write", &["put"], "ingress", &format!("{prefix}/granted")),
            rule("read", &["declare_subscriber"], "ingress", &all),
            rule("hear", &["put"], "egress", &all),
            rule("learn", &["declare_subscriber"], "egress", &all),
        ],
        "subjects": [{"id": "writer", "zids": [WRITER]}, {"id": "reader", "zids": [READER]},
                     {"id": "everyone", "link_protocols": ["tcp"]}],
        "policies": [{"rules": ["write"], "subjects": ["writer"]}, {"rules": ["read", "hear"], "subjects": ["reader"]},
                     {"rules": ["learn"], "subjects": ["everyone"]}],
    });
    let config = ZenohConfig {
        mode: ZenohMode::Router,
        listen: vec![endpoint.to_string()],
        multicast_scouting: false,
        access_control: Some(rules),
        ..ZenohConfig::default()
    };
    ZenohRouter::start(&config).expect("start the guarded router")
}

fn client(endpoint: &str, prefix: &str, session_id: &str) -> Bus {
    let mut config = BusConfig { prefix: prefix.to_string(), ..BusConfig::default() };
    config.zenoh = ZenohConfig {
        mode: ZenohMode::Client,
        connect: vec![endpoint.to_string()],
        multicast_scouting: false,
        session_id: Some(session_id.to_string()),
        ..ZenohConfig::default()
    };
    Bus::new("denials-test", config)
}

fn publish_a_few(bus: &Bus, topic: &str) {
    let publisher =
        bus.publisher::<Bool>(&TopicConfig::new(topic, Backend::Zenoh)).expect("declare a publisher");
    for k in 0..5 {
        publisher.publish(&Bool { data: k % 2 == 0 }).expect("publish");
    }
}

fn wait_for_denials(router: &ZenohRouter, at_least: u64) -> AccessDenials {
    let start = Instant::now();
    loop {
        let denials = router.access_denials().expect("read the router's counts");
        if denials.total() >= at_least || start.elapsed() > DEADLINE {
            return denials;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn refused_puts_are_counted_by_the_router_and_granted_ones_are_not() {
    let (endpoint, prefix) = (free_endpoint(), format!("gf-denials-{}", std::process::id()));
    let router = guarded_router(&endpoint, &prefix);
    assert_eq!(router.access_denials().expect("read the router's counts").total(), 0, "nothing refused yet");
    let reader = client(&endpoint, &prefix, READER);
    let granted =
        reader.subscriber::<Bool>(&TopicConfig::new("/granted", Backend::Zenoh), QueuePolicy::Queue(16));
    let refused = reader
        .subscriber::<Bool>(&TopicConfig::new("/joint_commands", Backend::Zenoh), QueuePolicy::Queue(16));
    let (mut granted, mut refused) =
        (granted.expect("subscribe /granted"), refused.expect("subscribe /joint_commands"));
    std::thread::sleep(Duration::from_millis(500));

    let writer = client(&endpoint, &prefix, WRITER);
    publish_a_few(&writer, "/granted");
    granted.recv_timeout(DEADLINE).expect("receive").expect("the granted puts reach the reader");
    let counted = router.access_denials().expect("read the router's counts");
    assert_eq!(counted.ingress.get("put"), None, "the granted puts were refused: {counted:?}");

    let intruder = client(&endpoint, &prefix, INTRUDER);
    publish_a_few(&intruder, "/joint_commands");
    drop(intruder);
    let denials = wait_for_denials(&router, 5);
    assert!(denials.ingress.get("put").copied().unwrap_or(0) >= 5, "refused puts not counted: {denials:?}");
    assert!(denials.describe().contains("ingress"), "{}", denials.describe());
    assert!(refused.try_recv().expect("receive").is_none(), "a refused put reached the reader");
}
