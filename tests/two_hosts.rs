//! `pipelines/grasp_sim_two_hosts.yaml` run as it runs on two machines: two launchers, one per
//! host (`--host robot --listen`, `--host workstation --connect`), here on one machine with their
//! routers linked by a unix socket, or by QUIC with mutual TLS and the graph's access control.
//! Grasps cross between them; either host's end ends the other; a launcher that falls silent is
//! reported gone and back.

mod common;

use common::hosts::{
    free_udp_port, isolated, launcher, make_certs, run_log, scratch, text, wait_for_log, wait_until,
    Intrusion, Launcher,
};
use std::process::Command;
use std::time::Duration;

fn signal(launcher: &Launcher, name: &str) {
    let status = Command::new("kill").args([&format!("-{name}"), &launcher.id().to_string()]).status();
    assert!(status.is_ok_and(|s| s.success()), "kill -{name}");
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
    let workstation = workstation.finish("the workstation's launcher");
    let robot = robot.finish("the robot's launcher");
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
    let workstation = workstation.finish("the workstation's launcher");
    let robot = robot.finish("the robot's launcher");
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
    let output = run.finish("graspflow run --host robot");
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
        let output = run.finish("graspflow run --certs");
        let text = text(&output);
        assert!(!output.status.success(), "{text}");
        assert!(
            text.contains(&format!("endpoint {endpoint}: with bus.zenoh.tls")) && text.contains(reason),
            "{text}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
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
        &["--certs", certs_dir, "--connect", &endpoint, "--set", "trials.count=10", "--json"],
    );
    let runs = dir.join("runs");
    wait_for_log(&runs, "trials.log", "success");

    let as_identity = |identity| Intrusion { endpoint: &endpoint, prefix: &prefix, certs: &certs, identity };
    let (operator, workstation_identity) = (as_identity(Some("operator")), as_identity(Some("workstation")));
    let no_certificate = as_identity(None).publish(None, "/estop", "std_msgs/msg/Bool", r#"{"data": true}"#);
    assert!(!no_certificate, "a client without a certificate reached the robot's router");
    // The workstation's nodes publish grasp requests, the operator's do not: the gaze node logs the
    // one that arrives by its trial number.
    let request = |trial: u32| format!(r#"{{"trial": {trial}}}"#);
    let (to_request, ty) = ("/grasp_request", "graspflow_msgs/msg/GraspRequest");
    assert!(operator.publish(None, to_request, ty, &request(111_111)), "the operator could not connect");
    assert!(
        workstation_identity.publish(None, to_request, ty, &request(987_654)),
        "the workstation could not connect"
    );
    // Only the operator engages and releases the e-stop.
    let executor_says = |needle: &str| run_log(&runs, "executor.log").is_some_and(|log| log.contains(needle));
    let estop = |identity: &Intrusion, engaged: bool| {
        let published =
            identity.publish(None, "/estop", "std_msgs/msg/Bool", &format!(r#"{{"data": {engaged}}}"#));
        assert!(published, "{:?} could not connect", identity.identity);
        std::thread::sleep(Duration::from_secs(1));
    };
    estop(&workstation_identity, true);
    assert!(!executor_says("emergency stop engaged"), "the workstation engaged the e-stop");
    estop(&operator, true);
    wait_until("the operator's e-stop", || executor_says("emergency stop engaged"));
    estop(&workstation_identity, false);
    assert!(!executor_says("emergency stop released"), "the workstation released the e-stop");
    estop(&operator, false);
    wait_until("the operator's release", || executor_says("emergency stop released"));

    let workstation = workstation.finish("the workstation's launcher");
    let robot = robot.finish("the robot's launcher");
    let robot_text = text(&robot);
    assert!(workstation.status.success(), "workstation: {}", text(&workstation));
    assert!(robot.status.success(), "robot: {robot_text}");
    let counted =
        robot_text.lines().find(|l| l.contains("access control refused") && l.contains("message(s): "));
    assert!(
        counted.is_some_and(|l| l.contains("ingress") && l.contains("put")),
        "no refused put counted: {robot_text}"
    );
    let stdout = String::from_utf8_lossy(&workstation.stdout);
    let report: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap_or_default())
        .expect("the last line is the JSON report");
    // Each trial that comes while the e-stop holds is refused at once, so how many are depends on
    // how long the test's clients take to publish; besides those, only the trial the injected
    // grasp request crossed may fail, and the grasps before and after the e-stop succeed.
    let failures = report["failures"].as_array().expect("failures");
    let other =
        failures.iter().filter(|f| !f.as_str().unwrap_or_default().contains("emergency stop")).count();
    assert!(other <= 1, "failures not caused by the e-stop: {report}");
    assert!(
        report["successes"].as_u64().is_some_and(|n| n >= 4),
        "grasps before and after the e-stop: {report}"
    );
    let gaze = run_log(&runs, "gaze.log").expect("gaze.log");
    assert!(gaze.contains("trial=987654"), "the workstation's grasp request did not arrive: {gaze}");
    assert!(!gaze.contains("trial=111111"), "the operator's grasp request arrived: {gaze}");
    let _ = std::fs::remove_dir_all(&dir);
}
