//! `graspflow run grasp_sim --view` seen by a real Foxglove client: Foxglove's own protocol
//! library (`@foxglove/ws-protocol`) connects, lists the channels, subscribes to the image,
//! `/tf`, `/tf_static`, the detection and its annotation, and decodes them with Foxglove's
//! ROS 2 message parser and CDR reader (`tests/foxglove/client.mjs`). The transforms must chain
//! from each hand and the camera to the torso, and each annotation must sit on its detection.

mod common;

use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const CLIENT_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/foxglove");

/// The client's npm packages, installed from its lock file if they are not yet.
fn ensure_client() {
    let node = Command::new("node").arg("--version").output();
    assert!(
        node.is_ok_and(|o| o.status.success()),
        "Node.js (`node`) is needed: .ci/run and the README install it"
    );
    if !Path::new(CLIENT_DIR).join("node_modules/@foxglove/ws-protocol").exists() {
        let status =
            Command::new("npm").args(["ci", "--no-audit", "--no-fund", "--prefix", CLIENT_DIR]).status();
        assert!(status.is_ok_and(|s| s.success()), "npm ci in tests/foxglove failed");
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free port")
}

fn wait_for_server(port: u16, run: &mut Child) {
    let until = Instant::now() + Duration::from_secs(120);
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(run.try_wait().expect("wait").is_none(), "the run ended before its viewer listened");
        assert!(Instant::now() < until, "no Foxglove server on port {port} within 120 s");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Follows `/tf` parents from `frame` up to the torso.
fn chains_to_torso(parents: &serde_json::Value, frame: &str) -> bool {
    let mut frame = frame.to_string();
    for _ in 0..12 {
        if frame == "torso" {
            return true;
        }
        match parents[&frame].as_str() {
            Some(parent) => frame = parent.to_string(),
            None => return false,
        }
    }
    false
}

#[test]
fn a_foxglove_client_sees_the_camera_the_transforms_and_the_detection_live() {
    ensure_client();
    let prefix = format!("gf-test-view-{}", std::process::id());
    let dir = std::env::temp_dir().join(&prefix);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let pipeline = common::isolated_grasp_sim(&dir, &prefix);
    let port = free_port();
    let address = format!("127.0.0.1:{port}");
    let runs = dir.join("runs");
    let mut run = Command::new(GRASPFLOW)
        .args(["run", pipeline.to_str().expect("utf-8"), "--view", &address, "--set", "trials.count=50"])
        .args(["--run-dir", runs.to_str().expect("utf-8")])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn graspflow run");
    wait_for_server(port, &mut run);
    let client = Command::new("node")
        .args([&format!("{CLIENT_DIR}/client.mjs"), "check", &format!("ws://{address}"), "10"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn node");
    let seen = common::finish(client, "the Foxglove client", Duration::from_secs(60));
    let _ = nix::sys::signal::kill(nix::unistd::Pid::from_raw(run.id() as i32), nix::sys::signal::SIGINT);
    let ended = common::finish(run, "graspflow run", Duration::from_secs(60));
    let stdout = String::from_utf8_lossy(&seen.stdout);
    assert!(seen.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&seen.stderr));
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).expect("the client's JSON");
    assert_eq!(summary["errors"], serde_json::json!([]), "{summary}");
    check_channels(&summary);
    check_scene(&summary);
    assert!(ended.status.success(), "the run ends cleanly on Ctrl-C with a viewer attached");
    let _ = std::fs::remove_dir_all(&dir);
}

fn check_channels(summary: &serde_json::Value) {
    let channels = summary["channels"].as_array().expect("channels");
    let topic = |name: &str| {
        channels.iter().find(|c| c["topic"] == name).unwrap_or_else(|| panic!("{name} advertised: {summary}"))
    };
    for (name, schema) in [
        ("/camera/image", "sensor_msgs/msg/Image"),
        ("/tf", "tf2_msgs/msg/TFMessage"),
        ("/robot_description", "std_msgs/msg/String"),
        ("/camera/camera_info", "sensor_msgs/msg/CameraInfo"),
        ("/camera/annotations", "foxglove_msgs/msg/ImageAnnotations"),
        ("/trajectory/hand_path", "visualization_msgs/msg/Marker"),
        ("/sim/markers", "visualization_msgs/msg/Marker"),
    ] {
        let channel = topic(name);
        assert_eq!(
            (channel["schemaName"].as_str(), channel["encoding"].as_str()),
            (Some(schema), Some("cdr"))
        );
        assert_eq!(channel["schemaEncoding"], "ros2msg");
    }
    assert_eq!(channels.len(), 23, "every topic of the graph: {summary}");
}

fn check_scene(summary: &serde_json::Value) {
    let image = &summary["image"];
    assert_eq!((image["width"].as_u64(), image["height"].as_u64()), (Some(320), Some(240)), "{summary}");
    assert_eq!(image["frame_id"], "CameraBottom_optical_frame");
    let parents = &summary["tf_edges"];
    for tip in ["l_gripper", "r_gripper", "CameraBottom_optical_frame", "base_footprint"] {
        assert!(chains_to_torso(parents, tip), "{tip} chains to the torso: {parents}");
    }
    let pairs = summary["pairs"].as_array().expect("pairs");
    assert!(pairs.len() >= 10, "annotations paired with detections by stamp: {summary}");
    for pair in pairs {
        let (d, a) = (&pair["detection"], &pair["annotation"]);
        for axis in 0..2 {
            let offset = a[axis].as_f64().expect("x") - d[axis].as_f64().expect("y");
            assert!((offset - 0.5).abs() < 1e-9, "the annotation sits on its detection: {pair}");
        }
    }
    let xs: Vec<f64> = pairs.iter().filter_map(|p| p["detection"][0].as_f64()).collect();
    let spread = xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        spread > 5.0,
        "the mark moves in the image as the head servos, and the annotation with it: {xs:?}"
    );
}

/// Every topic the layout shows, whatever panel names it.
fn layout_topics(value: &serde_json::Value, found: &mut Vec<String>) {
    match value {
        serde_json::Value::Object(fields) => {
            for (key, field) in fields {
                if key.starts_with('/') {
                    found.push(key.clone());
                }
                layout_topics(field, found);
            }
        }
        serde_json::Value::Array(items) => items.iter().for_each(|item| layout_topics(item, found)),
        serde_json::Value::String(text) if text.starts_with('/') => {
            found.push(text.split('.').next().unwrap_or_default().to_string());
        }
        _ => {}
    }
}

#[test]
fn the_shipped_layout_shows_topics_the_grasp_graph_publishes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let layout: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("foxglove/grasp.json")).expect("read layout"),
    )
    .expect("the layout is JSON");
    let mut topics = Vec::new();
    layout_topics(&layout["configById"], &mut topics);
    assert!(topics.len() >= 10, "{topics:?}");
    let pipeline = std::fs::read_to_string(root.join("pipelines/grasp_sim.yaml")).expect("read pipeline");
    for topic in topics {
        assert!(
            pipeline.contains(&format!("{{topic: {topic}}}")),
            "the layout shows {topic}, which grasp_sim.yaml does not publish"
        );
    }
    let panels = layout["configById"].as_object().expect("panels");
    for kind in ["Image!", "3D!", "Plot!", "StateTransitions!"] {
        assert!(panels.keys().any(|id| id.starts_with(kind)), "a {kind} panel");
    }
}
