//! `pipelines/grasp_sim_two_hosts.yaml` run as it runs on two machines: two launchers, one per
//! host (`--host robot --listen`, `--host workstation --connect`), here on one machine with their
//! routers linked by a unix socket, or by QUIC with mutual TLS and the graph's access control.
//! Grasps cross between them; either host's end ends the other; a launcher that falls silent is
//! reported gone and back.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(240);

/// The committed two-host pipeline on a bus prefix of its own, and the robot's rendezvous.
fn isolated(dir: &Path, prefix: &str) -> (PathBuf, String) {
    let committed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/grasp_sim_two_hosts.yaml"))
            .expect("read pipelines/grasp_sim_two_hosts.yaml");
    let text = committed.replace("  prefix: grasp-sim-2h\n", &format!("  prefix: {prefix}\n"));
    assert_ne!(text, committed, "the pipeline's bus section changed: update this test");
    let path = dir.join("pipeline.yaml");
    std::fs::write(&path, text).expect("write pipeline");
    (path, format!("unixsock-stream/{}", dir.join("robot.sock").display()))
}

fn scratch(name: &str) -> (PathBuf, String) {
    let prefix = format!("gf-test-{name}-{}", std::process::id());
    let dir = std::env::temp_dir().join(&prefix);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    (dir, prefix)
}

/// `graspflow run PIPELINE --host HOST ARGS...`, its output piped.
fn launcher(pipeline: &Path, dir: &Path, host: &str, args: &[&str]) -> Child {
    Command::new(GRASPFLOW)
        .arg("run")
        .arg(pipeline)
        .args(["--host", host])
        .args(args)
        .arg("--run-dir")
        .arg(dir.join("runs"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("graspflow run")
}

fn text(output: &std::process::Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status();
    assert!(status.is_ok_and(|s| s.success()), "kill -{name}");
}

/// Waits until `path` (a launcher's run folder's log) holds `needle`.
fn wait_for_log(runs: &Path, file: &str, needle: &str) {
    let until = Instant::now() + DEADLINE;
    loop {
        let found =
            std::fs::read_dir(runs).into_iter().flatten().flatten().any(|run| {
                std::fs::read_to_string(run.path().join(file)).is_ok_and(|log| log.contains(needle))
            });
        if found {
            return;
        }
        assert!(Instant::now() < until, "no {file} under {} said {needle:?}", runs.display());
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn grasps_cross_two_hosts_and_the_trials_end_both() {
    let (dir, prefix) = scratch("2h");
    let (pipeline, rendezvous) = isolated(&dir, &prefix);
    let robot = launcher(&pipeline, &dir, "robot", &["--listen", &rendezvous]);
    let workstation = launcher(
        &pipeline,
        &dir,
        "workstation",
        &["--connect", &rendezvous, "--set", "trials.count=3", "--set", "trials.placement=grid", "--json"],
    );
    let workstation = common::finish(workstation, "the workstation's launcher", DEADLINE);
    let robot = common::finish(robot, "the robot's launcher", DEADLINE);
    let (ws_text, robot_text) = (text(&workstation), text(&robot));
    assert!(workstation.status.success(), "workstation: {ws_text}");
    assert!(robot.status.success(), "robot: {robot_text}");
    let stdout = String::from_utf8_lossy(&workstation.stdout);
    let report: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap_or_default())
        .expect("the last line is the JSON report");
    assert_eq!(report["trials"], 3, "{report}");
    assert!(report["successes"].as_u64().is_some_and(|n| n >= 2), "at most one of 3 may fail: {report}");
    assert_eq!(report["hosts"][0]["host"], "robot", "{report}");
    assert!(robot_text.contains("host workstation ended: node trials finished"), "{robot_text}");
    assert!(robot_text.contains("host workstation: clock offset"), "{robot_text}");
    assert!(ws_text.contains("host robot: clock offset"), "{ws_text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_silent_host_is_reported_gone_and_back_and_an_interrupt_ends_both() {
    let (dir, prefix) = scratch("2h-gone");
    let (pipeline, rendezvous) = isolated(&dir, &prefix);
    let robot = launcher(&pipeline, &dir, "robot", &["--listen", &rendezvous]);
    let workstation =
        launcher(&pipeline, &dir, "workstation", &["--connect", &rendezvous, "--set", "trials.count=1000"]);
    wait_for_log(&dir.join("runs"), "trials.log", "success");
    signal(&workstation, "STOP");
    std::thread::sleep(Duration::from_secs(4));
    signal(&workstation, "CONT");
    std::thread::sleep(Duration::from_secs(2));
    signal(&workstation, "INT");
    let workstation = common::finish(workstation, "the workstation's launcher", DEADLINE);
    let robot = common::finish(robot, "the robot's launcher", DEADLINE);
    let robot_text = text(&robot);
    assert!(workstation.status.success(), "workstation: {}", text(&workstation));
    assert!(robot.status.success(), "robot: {robot_text}");
    assert!(robot_text.contains("went away: nothing heard for"), "{robot_text}");
    assert!(robot_text.contains("heard again after"), "{robot_text}");
    assert!(robot_text.contains("host workstation ended: stopped by a signal"), "{robot_text}");
    assert!(robot_text.contains("went away 1 times"), "{robot_text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_host_run_refuses_nodes_that_name_no_host() {
    let (dir, prefix) = scratch("2h-unassigned");
    let pipeline = common::isolated_grasp_sim(&dir, &prefix);
    let run = launcher(&pipeline, &dir, "robot", &["--for", "5"]);
    let output = common::finish(run, "graspflow run --host robot", DEADLINE);
    let text = text(&output);
    assert!(!output.status.success(), "{text}");
    assert!(text.contains("under --host robot every node must name its host, and pepper, camera"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mutual_tls_refuses_zenohs_tls_link_and_plain_endpoints_by_name() {
    let (dir, prefix) = scratch("2h-tls-link");
    let (pipeline, _) = isolated(&dir, &prefix);
    let certs = make_certs(&dir);
    let certs = certs.to_str().expect("a UTF-8 path");
    for (endpoint, reason) in
        [("tls/127.0.0.1:7", "eclipse-zenoh/zenoh#2557"), ("tcp/127.0.0.1:7", "it is not encrypted")]
    {
        let run = launcher(&pipeline, &dir, "robot", &["--certs", certs, "--listen", endpoint]);
        let output = common::finish(run, "graspflow run --certs", DEADLINE);
        let text = text(&output);
        assert!(!output.status.success(), "{text}");
        assert!(
            text.contains(&format!("endpoint {endpoint}: with bus.zenoh.tls")) && text.contains(reason),
            "{text}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `graspflow certs init` for the two hosts and an operator, under `dir`.
fn make_certs(dir: &Path) -> PathBuf {
    let certs = dir.join("certs");
    let made = Command::new(GRASPFLOW)
        .args(["certs", "init", "--hosts", "robot,workstation", "--operator", "operator", "--out"])
        .arg(&certs)
        .output()
        .expect("certs init");
    assert!(made.status.success(), "{}", text(&made));
    certs
}

/// A UDP port free a moment ago (QUIC runs over UDP).
fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind(("127.0.0.1", 0)).and_then(|s| s.local_addr()).expect("a free port").port()
}

/// `graspflow topic pub` from outside the graph, as `identity` (or with no certificate).
fn intrude(
    endpoint: &str,
    prefix: &str,
    certs: &Path,
    identity: Option<&str>,
    topic: &str,
    ty: &str,
    json: &str,
) -> bool {
    let mut command = Command::new(GRASPFLOW);
    command.args([
        "topic",
        "pub",
        topic,
        ty,
        json,
        "--times",
        "3",
        "--rate",
        "10",
        "--connect",
        endpoint,
        "--prefix",
        prefix,
    ]);
    if let Some(identity) = identity {
        command.arg("--certs").arg(certs).args(["--identity", identity]);
    }
    let child = command.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("graspflow topic pub");
    common::finish(child, "graspflow topic pub", Duration::from_secs(60)).status.success()
}

#[test]
fn mutual_tls_carries_the_grasps_and_denies_what_the_graph_does_not_grant() {
    let (dir, prefix) = scratch("2h-tls");
    let (pipeline, _) = isolated(&dir, &prefix);
    let certs = make_certs(&dir);
    let endpoint = format!("quic/127.0.0.1:{}", free_udp_port());
    let certs_dir = certs.to_str().expect("a UTF-8 path");
    let robot = launcher(&pipeline, &dir, "robot", &["--certs", certs_dir, "--listen", &endpoint]);
    let workstation = launcher(
        &pipeline,
        &dir,
        "workstation",
        &["--certs", certs_dir, "--connect", &endpoint, "--set", "trials.count=8", "--json"],
    );
    wait_for_log(&dir.join("runs"), "trials.log", "success");

    let no_certificate =
        intrude(&endpoint, &prefix, &certs, None, "/estop", "std_msgs/msg/Bool", r#"{"data": true}"#);
    assert!(!no_certificate, "a client without a certificate reached the robot's router");
    // Allowed to connect, not to publish these: the operator publishes no trajectory, and only the
    // operator may release (or set) the e-stop. The workstation does publish trajectories: its
    // bogus one reaches the executor, which rejects it by name.
    let trajectory = |name: &str| format!(r#"{{"joint_names": ["{name}"]}}"#);
    let (to_trajectory, ty) = ("/trajectory", "trajectory_msgs/msg/JointTrajectory");
    let operator =
        intrude(&endpoint, &prefix, &certs, Some("operator"), to_trajectory, ty, &trajectory("DENIED"));
    let release = intrude(
        &endpoint,
        &prefix,
        &certs,
        Some("workstation"),
        "/estop",
        "std_msgs/msg/Bool",
        r#"{"data": false}"#,
    );
    let allowed =
        intrude(&endpoint, &prefix, &certs, Some("workstation"), to_trajectory, ty, &trajectory("ALLOWED"));
    assert!(
        operator && release && allowed,
        "a client with a certificate could not connect while the trials ran"
    );

    let workstation = common::finish(workstation, "the workstation's launcher", DEADLINE);
    let robot = common::finish(robot, "the robot's launcher", DEADLINE);
    let robot_text = text(&robot);
    assert!(workstation.status.success(), "workstation: {}", text(&workstation));
    assert!(robot.status.success(), "robot: {robot_text}");
    let stdout = String::from_utf8_lossy(&workstation.stdout);
    let report: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap_or_default())
        .expect("the last line is the JSON report");
    assert!(report["successes"].as_u64().is_some_and(|n| n >= 6), "at most two of 8 may fail: {report}");
    let executor = std::fs::read_dir(dir.join("runs"))
        .expect("runs")
        .flatten()
        .find_map(|run| std::fs::read_to_string(run.path().join("executor.log")).ok())
        .expect("executor.log");
    assert!(
        executor.contains("ALLOWED"),
        "the granted identity's trajectory reached the executor: {executor}"
    );
    assert!(!executor.contains("DENIED"), "the operator's trajectory reached the executor: {executor}");
    let _ = std::fs::remove_dir_all(&dir);
}
