//! Node processes started from the `graspflow` binary: every message type crosses both
//! backends between two processes, SIGTERM ends a node cleanly, and bad wiring is reported.

use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(30);

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("graspflow-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn write_spec(name: &str, spec: serde_json::Value) -> PathBuf {
    let path = scratch(name).join("spec.json");
    std::fs::write(&path, spec.to_string()).expect("write spec");
    path
}

fn echo_spec(id: &str, params: serde_json::Value) -> serde_json::Value {
    serde_json::json!({
        "id": id,
        "params": params,
        "inputs": {"x": {"topic": "/t/in", "type": "std_msgs/msg/Header"}},
        "outputs": {"x": {"topic": "/t/out", "type": "std_msgs/msg/Header"}},
        "bus": {"prefix": format!("gf-test-{}-{id}", std::process::id()), "zenoh": {"multicast_scouting": false}}
    })
}

#[test]
fn every_message_type_crosses_both_backends_between_processes() {
    let output =
        Command::new(GRASPFLOW).args(["doctor", "--rounds", "5", "--json"]).output().expect("run doctor");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "doctor failed: {stderr}");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let reports: Vec<serde_json::Value> = serde_json::from_str(stdout.trim()).expect("JSON report");
    for backend in ["zenoh", "iceoryx2"] {
        for info in &graspflow_schemas::ALL_TYPES {
            assert!(
                reports.iter().any(|r| r["backend"] == backend && r["msg_type"] == info.name),
                "{} over {backend} missing from {stdout}",
                info.name
            );
        }
    }
    assert!(
        stderr.contains("doctor-echo-iceoryx2  INFO stopped"),
        "node log lines carry the node id: {stderr}"
    );
}

#[test]
fn sigterm_stops_a_node_cleanly() {
    let spec = write_spec("sigterm", echo_spec("sigterm-echo", serde_json::json!({})));
    let mut child = Command::new(GRASPFLOW)
        .args(["node", "echo", "--spec"])
        .arg(&spec)
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn echo");
    let mut lines = BufReader::new(child.stderr.take().expect("stderr")).lines();
    let started =
        lines.by_ref().map_while(Result::ok).any(|line| line.contains("sigterm-echo  INFO started"));
    assert!(started, "the node never said it started");
    kill(Pid::from_raw(child.id() as i32), Signal::SIGTERM).expect("SIGTERM");
    let deadline = Instant::now() + DEADLINE;
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        assert!(Instant::now() < deadline, "the node did not exit after SIGTERM");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(status.success(), "exit status after SIGTERM: {status}");
}

fn node_error(args: &[&str]) -> String {
    let output = Command::new(GRASPFLOW).args(args).output().expect("run node");
    assert!(!output.status.success(), "expected a failure from {args:?}");
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn bad_wiring_is_reported_with_the_file_and_node() {
    let missing = node_error(&["node", "echo", "--spec", "/nonexistent/spec.json"]);
    assert!(missing.contains("/nonexistent/spec.json"), "{missing}");

    let typo = write_spec("typo", echo_spec("typo-echo", serde_json::json!({"cuont": 3})));
    let err = node_error(&["node", "echo", "--spec", typo.to_str().expect("utf-8")]);
    assert!(err.contains("typo-echo") && err.contains("cuont") && err.contains("count"), "{err}");

    let mut unknown_key = echo_spec("key-echo", serde_json::json!({}));
    unknown_key["inputs"]["x"]["tpoic"] = "/t".into();
    let path = write_spec("key", unknown_key);
    let err = node_error(&["node", "echo", "--spec", path.to_str().expect("utf-8")]);
    assert!(err.contains("tpoic") && err.contains("spec.json"), "{err}");

    let err = node_error(&["node", "teleport", "--spec", "x.json"]);
    assert!(err.contains("teleport") && err.contains("echo"), "{err}");
}
