//! `pipelines/grasp_sim_two_hosts.yaml` across three network namespaces, as on three machines:
//! `robot` and `workstation` run the two launchers over QUIC with mutual TLS and the graph's access
//! control, `intruder` tries what the rules must refuse, and the link between the two hosts is cut
//! for 3 s mid-run. The namespaces and their veth pairs (10.231.0.0/16, a subnet of the test's own)
//! are removed when the test ends, also when it fails. Without the rights for namespaces (not root,
//! no `ip`) the test prints why and is skipped, except under CI, where it fails.

mod common;

use common::hosts::{isolated, make_certs, run_command, run_log, scratch, text, wait_until, Intrusion};
use std::fs::File;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

const ROBOT_TO_WORKSTATION: &str = "10.231.1.1";
const WORKSTATION: &str = "10.231.1.2";
const ROBOT_TO_INTRUDER: &str = "10.231.2.1";
const INTRUDER: &str = "10.231.2.2";
const PORT: u16 = 7447;
const TRIALS: u64 = 8;
/// The trial number of the intruder's grasp request, which the gaze node logs when it arrives.
const INTRUDER_TRIAL: u32 = 987_654;
const DEADLINE: Duration = Duration::from_secs(420);

/// `ip ARGS`, its failure as text.
fn ip(args: &[&str]) -> Result<(), String> {
    let output = Command::new("ip").args(args).output().map_err(|err| format!("ip: {err}"))?;
    match output.status.success() {
        true => Ok(()),
        false => Err(format!("ip {}: {}", args.join(" "), String::from_utf8_lossy(&output.stderr).trim())),
    }
}

/// Three namespaces: the robot linked to the workstation and, on another veth pair, to the intruder.
struct Namespaces {
    robot: String,
    workstation: String,
    intruder: String,
    /// The robot's end of its link to the workstation (set down to partition the hosts).
    robot_link: String,
}

impl Namespaces {
    fn create() -> Result<Namespaces, String> {
        let tag = std::process::id() % 100_000;
        let namespaces = Namespaces {
            robot: format!("gf-robot-{tag}"),
            workstation: format!("gf-ws-{tag}"),
            intruder: format!("gf-intruder-{tag}"),
            robot_link: format!("gf{tag}rw"),
        };
        for ns in namespaces.all() {
            ip(&["netns", "add", ns])?;
            ip(&["-n", ns, "link", "set", "lo", "up"])?;
        }
        let (robot, ws, intruder) = (&namespaces.robot, &namespaces.workstation, &namespaces.intruder);
        namespaces.link(
            robot,
            &namespaces.robot_link,
            ROBOT_TO_WORKSTATION,
            ws,
            &format!("gf{tag}wr"),
            WORKSTATION,
        )?;
        namespaces.link(
            robot,
            &format!("gf{tag}ri"),
            ROBOT_TO_INTRUDER,
            intruder,
            &format!("gf{tag}ir"),
            INTRUDER,
        )?;
        Ok(namespaces)
    }

    fn all(&self) -> [&str; 3] {
        [&self.robot, &self.workstation, &self.intruder]
    }

    /// A veth pair from `a` (`a_name`, address `a_ip`) to `b`, on a /24.
    fn link(
        &self,
        a: &str,
        a_name: &str,
        a_ip: &str,
        b: &str,
        b_name: &str,
        b_ip: &str,
    ) -> Result<(), String> {
        ip(&["link", "add", a_name, "netns", a, "type", "veth", "peer", "name", b_name, "netns", b])?;
        for (ns, name, address) in [(a, a_name, a_ip), (b, b_name, b_ip)] {
            ip(&["-n", ns, "addr", "add", &format!("{address}/24"), "dev", name])?;
            ip(&["-n", ns, "link", "set", name, "up"])?;
        }
        Ok(())
    }

    /// The processes still running in `ns`.
    fn pids(ns: &str) -> Vec<String> {
        let output = Command::new("ip").args(["netns", "pids", ns]).output();
        output
            .map(|o| String::from_utf8_lossy(&o.stdout).split_whitespace().map(str::to_string).collect())
            .unwrap_or_default()
    }
}

impl Drop for Namespaces {
    fn drop(&mut self) {
        for ns in self.all() {
            for pid in Namespaces::pids(ns) {
                let _ = Command::new("kill").args(["-KILL", &pid]).status();
            }
            let _ = ip(&["netns", "del", ns]);
        }
    }
}

/// The namespaces, or `None` (after saying why) where the machine cannot make them.
fn namespaces_or_skip() -> Option<Namespaces> {
    match Namespaces::create() {
        Ok(namespaces) => Some(namespaces),
        Err(reason) if std::env::var_os("CI").is_none() => {
            eprintln!("SKIPPED across_network_namespaces: cannot create network namespaces ({reason})");
            None
        }
        Err(reason) => panic!("CI runs as root and must run this test: {reason}"),
    }
}

/// A launcher in `ns`, its stdout piped and its stderr (zenoh's refusals, at trace level) in a file.
fn launcher(ns: &str, pipeline: &Path, dir: &Path, host: &str, args: &[&str]) -> Child {
    let log = File::create(dir.join(format!("{host}.stderr"))).expect("a launcher log");
    run_command(Some(ns), pipeline, dir, host, args)
        .env("RUST_LOG", "info,zenoh=error,zenoh::net::routing::interceptor::access_control=trace")
        .stdout(Stdio::piped())
        .stderr(log)
        .spawn()
        .expect("ip netns exec graspflow run")
}

/// How many trials `trials.log` has an outcome for.
fn outcomes(runs: &Path) -> usize {
    run_log(runs, "trials.log").map_or(0, |log| log.lines().filter(|l| l.contains(" trial=")).count())
}

#[test]
fn across_network_namespaces_grasps_refuse_the_intruder_and_survive_a_partition() {
    let Some(namespaces) = namespaces_or_skip() else { return };
    let (dir, prefix) = scratch("netns");
    let (pipeline, _) = isolated(&dir, &prefix);
    let certs = make_certs(&dir);
    let certs_dir = certs.to_str().expect("a UTF-8 path");
    let listen = format!("quic/0.0.0.0:{PORT}");
    let robot = launcher(
        &namespaces.robot,
        &pipeline,
        &dir,
        "robot",
        &["--certs", certs_dir, "--listen", &listen, "--json"],
    );
    let connect = format!("quic/{ROBOT_TO_WORKSTATION}:{PORT}");
    let count = format!("trials.count={TRIALS}");
    let workstation_args = ["--certs", certs_dir, "--connect", &connect, "--set", &count, "--json"];
    let workstation = launcher(&namespaces.workstation, &pipeline, &dir, "workstation", &workstation_args);
    let runs = dir.join("runs");
    wait_until("the first trial's outcome", || outcomes(&runs) >= 1);

    let tried = intrude(&namespaces.intruder, &prefix, &certs);
    wait_until("a trial after the intruder's", || outcomes(&runs) >= 3);
    let before_partition = outcomes(&runs);
    ip(&["-n", &namespaces.robot, "link", "set", &namespaces.robot_link, "down"]).expect("cut the link");
    std::thread::sleep(Duration::from_secs(3));
    ip(&["-n", &namespaces.robot, "link", "set", &namespaces.robot_link, "up"]).expect("restore the link");

    let workstation = common::finish(workstation, "the workstation's launcher", DEADLINE);
    let robot = common::finish(robot, "the robot's launcher", DEADLINE);
    let robot_log = std::fs::read_to_string(dir.join("robot.stderr")).unwrap_or_default();
    judge(&workstation, &robot, &robot_log, &runs, before_partition);
    judge_intrusion(&tried, &robot, &robot_log, &runs, &prefix);
    for ns in namespaces.all() {
        assert_eq!(Namespaces::pids(ns), Vec::<String>::new(), "processes left in {ns}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// What the intruder managed: connecting without a certificate; with the workstation's
/// certificate, publishing the arm's set-points (which never leave the robot's shared memory), an
/// e-stop (which only the operator may publish) and a grasp request (which the workstation's nodes
/// do publish). Each says whether the client connected and published, not what was delivered.
struct Tried {
    without_certificate: bool,
    joint_commands: bool,
    estop: bool,
    grasp_request: bool,
}

fn intrude(ns: &str, prefix: &str, certs: &Path) -> Tried {
    let endpoint = format!("quic/{ROBOT_TO_INTRUDER}:{PORT}");
    let as_identity = |identity| Intrusion { endpoint: &endpoint, prefix, certs, identity };
    let set_point = r#"{"name": ["LShoulderPitch"], "position": [2.345]}"#;
    let (commands, state) = ("/joint_commands", "sensor_msgs/msg/JointState");
    let (request, ty) = ("/grasp_request", "graspflow_msgs/msg/GraspRequest");
    let workstation = as_identity(Some("workstation"));
    Tried {
        without_certificate: as_identity(None).publish(Some(ns), commands, state, set_point),
        joint_commands: workstation.publish(Some(ns), commands, state, set_point),
        estop: workstation.publish(Some(ns), "/estop", "std_msgs/msg/Bool", r#"{"data": true}"#),
        grasp_request: workstation.publish(
            Some(ns),
            request,
            ty,
            &format!(r#"{{"trial": {INTRUDER_TRIAL}}}"#),
        ),
    }
}

/// The trials grasped across the link, the partition was reported and the trials after it grasped.
fn judge(workstation: &Output, robot: &Output, robot_log: &str, runs: &Path, before_partition: usize) {
    assert!(workstation.status.success(), "workstation: {}", text(workstation));
    assert!(robot.status.success(), "robot: {}{robot_log}", text(robot));
    let stdout = String::from_utf8_lossy(&workstation.stdout);
    let report: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap_or_default())
        .expect("the last line is the JSON report");
    println!(
        "across namespaces: {} of {TRIALS} grasped, latency p50 {} / p99 {} ms; the link was cut after {before_partition} outcomes",
        report["successes"], report["latency_p50_ms"], report["latency_p99_ms"]
    );
    assert!(
        robot_log.contains("went away: nothing heard for"),
        "the robot did not report the partition: {robot_log}"
    );
    assert!(
        robot_log.contains("heard again after"),
        "the robot did not hear the workstation again: {robot_log}"
    );
    let trials = run_log(runs, "trials.jsonl").expect("trials.jsonl");
    let outcomes: Vec<serde_json::Value> =
        trials.lines().filter_map(|l| serde_json::from_str(l).ok()).collect();
    assert_eq!(outcomes.len() as u64, TRIALS, "{trials}");
    // The trial that was in flight when the link went down, and the one the intruder's trajectory
    // took the executor's turn from, may fail; the last two trials, after the link came back, grasp.
    assert!(report["successes"].as_u64().is_some_and(|n| n + 3 >= TRIALS), "{report}");
    for outcome in &outcomes[outcomes.len() - 2..] {
        assert_eq!(outcome["success"], true, "a trial after the partition failed: {outcome}");
    }
}

/// No certificate, no connection. With the workstation's certificate: the grasp request is
/// delivered (the gaze node logs it); the set-point never reaches the arm (the simulator would log
/// one past the joint's limit); the e-stop is refused by the robot's router, which counts and logs
/// the refused puts, and the executor never stops.
fn judge_intrusion(tried: &Tried, robot: &Output, robot_log: &str, runs: &Path, prefix: &str) {
    let pepper = run_log(runs, "pepper.log").expect("pepper.log");
    let gaze = run_log(runs, "gaze.log").expect("gaze.log");
    let executor = run_log(runs, "executor.log").expect("executor.log");
    let stopped = executor.contains("emergency stop engaged");
    let denied = [
        !tried.without_certificate,
        tried.joint_commands && !pepper.contains("2.345"),
        tried.estop && !stopped,
    ];
    println!("intruder: {} of {} attempts denied", denied.iter().filter(|d| **d).count(), denied.len());
    assert!(!tried.without_certificate, "a client without a certificate connected from the intruder's host");
    assert!(
        tried.joint_commands && tried.estop && tried.grasp_request,
        "the intruder's certificate did not connect"
    );
    let granted = format!("trial={INTRUDER_TRIAL}");
    assert!(gaze.contains(&granted), "the granted grasp request did not arrive: {gaze}");
    assert!(!pepper.contains("2.345"), "the intruder's set-point reached the arm: {pepper}");
    assert!(!stopped, "the intruder's e-stop reached the executor: {executor}");
    let refusal = format!("is unauthorized to Put (ingress) on {prefix}/estop");
    let logged = robot_log.lines().any(|l| l.contains(&refusal) && l.contains("CertCommonName(workstation)"));
    assert!(logged, "the robot's router did not log the refusal ({refusal})");
    let stdout = String::from_utf8_lossy(&robot.stdout);
    let report: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap_or_default())
        .expect("the robot's last line is its JSON report");
    let denials = &report["access_denials"];
    println!("the robot's router counted these refusals: {denials}");
    assert!(
        denials["ingress"]["put"].as_u64().is_some_and(|n| n >= 1),
        "the refused puts were not counted: {report}"
    );
    assert!(
        robot_log.contains("access control refused"),
        "the robot's launcher did not warn of the refusals"
    );
}
