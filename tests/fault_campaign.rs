//! A graph that survives its nodes: the main job (`pipelines/grasp_sim.yaml`, whose nodes restart
//! on failure) with each of camera, detector, selector, generator and executor SIGKILLed once, in
//! the middle of a trial, while the trial needs it: the camera and detector as the head starts to
//! look for the mark, the selector and generator as it turns to it or holds on it, the executor as
//! it moves the arm. The
//! run finishes; each victim is started again (the time from the kill to its new start is
//! printed, not judged); the trials that fail say why; the report counts one restart per victim;
//! no process and no shared-memory service is left.

mod common;

use common::hosts::{run_log, scratch, GRASPFLOW};
use common::watched::{pid_in, Watched};
use std::collections::BTreeMap;
use std::process::Command;
use std::time::{Duration, Instant};

const VICTIMS: [&str; 5] = ["camera", "detector", "selector", "generator", "executor"];

/// When each victim dies: the log line of its trial's phase that needs it (file, text).
fn moment(victim: &str) -> (&'static str, &'static str) {
    match victim {
        "camera" | "detector" => ("gaze.log", "grasp requested"),
        "selector" | "generator" => ("gaze.log", "state=servoing"),
        _ => ("executor.log", "state=executing"),
    }
}
const TRIALS: u64 = 12;
const DEADLINE: Duration = Duration::from_secs(600);

fn alive(pid: i32) -> bool {
    std::path::Path::new(&format!("/proc/{pid}")).exists()
        && !std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| stat.contains(") Z "))
}

/// How often a node's log (`file` of the run) says `text`.
fn count(runs: &std::path::Path, file: &str, text: &str) -> usize {
    run_log(runs, file).map_or(0, |log| log.matches(text).count())
}

/// Waits until `file` says `text` more often than `seen` times.
fn wait_for_another(runs: &std::path::Path, (file, text): (&str, &str), seen: usize) {
    let until = Instant::now() + DEADLINE;
    while count(runs, file, text) <= seen {
        assert!(Instant::now() < until, "{file} did not say {text:?} again within {DEADLINE:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The pid of each node's first start.
fn first_pids(launcher: &Watched) -> BTreeMap<String, i32> {
    let mut pids = BTreeMap::new();
    while !VICTIMS.iter().all(|v| pids.contains_key(*v)) {
        let line = launcher.next_line("started node=").expect("the nodes' starts");
        let node = line.split("node=").nth(1).and_then(|rest| rest.split_whitespace().next());
        if let (Some(node), Some(pid)) = (node, pid_in(&line)) {
            pids.insert(node.to_string(), pid);
        }
    }
    pids
}

#[test]
fn each_killed_node_is_restarted_and_the_run_finishes() {
    let (dir, prefix) = scratch("faults");
    let pipeline = common::isolated_grasp_sim(&dir, &prefix);
    let runs = dir.join("runs");
    let mut command = Command::new(GRASPFLOW);
    command.arg("run").arg(&pipeline).arg("--run-dir").arg(&runs).arg("--json");
    command.args(["--set", &format!("trials.count={TRIALS}"), "--set", "trials.trial_timeout_secs=12"]);
    let mut launcher = Watched::spawn(command, DEADLINE);
    let pids = first_pids(&launcher);
    let mut every_pid: Vec<i32> = pids.values().copied().collect();
    for victim in VICTIMS {
        // After a grasp, so that each kill hits a trial of its own.
        wait_for_another(&runs, ("trials.log", "trial="), count(&runs, "trials.log", "trial="));
        let (file, text) = moment(victim);
        wait_for_another(&runs, (file, text), count(&runs, file, text));
        let killed = Command::new("kill").args(["-KILL", &pids[victim].to_string()]).status();
        assert!(killed.is_ok_and(|s| s.success()), "SIGKILL {victim}");
        let at = Instant::now();
        let line = launcher.next_line(&format!("started node={victim} ")).expect("the victim's restart");
        println!("{victim}: started again {:.0} ms after its SIGKILL", at.elapsed().as_secs_f64() * 1e3);
        every_pid.extend(pid_in(&line));
    }
    let (status, rest) = launcher.wait();
    assert!(status.success(), "the run failed: {}", rest.join("\n"));
    let report: serde_json::Value = rest
        .iter()
        .rev()
        .filter(|line| line.starts_with('{'))
        .find_map(|line| serde_json::from_str(line).ok())
        .expect("the JSON report line");
    judge(&report);
    for pid in every_pid {
        assert!(!alive(pid), "node process {pid} outlived the run");
    }
    let zenoh = graspflow_transport::ZenohConfig { multicast_scouting: false, ..Default::default() };
    let bus = graspflow_transport::BusConfig { prefix, zenoh, ..Default::default() };
    let left = graspflow_transport::Bus::new("gf-test-probe", bus).list_topics(Duration::ZERO).expect("list");
    assert!(
        left.iter().all(|t| t.backend != graspflow_transport::Backend::Iceoryx2),
        "left behind: {left:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every trial ran; those that failed say why; each victim restarted once and no other node did.
fn judge(report: &serde_json::Value) {
    println!(
        "fault campaign: {} of {TRIALS} grasped, failures by reason {}",
        report["successes"], report["failures_by_reason"]
    );
    assert_eq!(report["trials"], TRIALS, "{report}");
    let successes = report["successes"].as_u64().expect("successes");
    // At most the trial in flight at each kill fails.
    assert!(successes + VICTIMS.len() as u64 >= TRIALS, "{report}");
    let failures = report["failures"].as_array().expect("failures");
    assert_eq!(failures.len() as u64, TRIALS - successes, "{report}");
    for failure in failures {
        let text = failure.as_str().unwrap_or_default();
        assert!(text.split(": ").count() >= 3, "a failure without its reason: {text}");
    }
    let restarts = report["restarts"].as_object().expect("restarts in the report");
    for victim in VICTIMS {
        assert_eq!(restarts.get(victim), Some(&serde_json::json!(1)), "{victim}: {report}");
    }
    assert_eq!(restarts.len(), VICTIMS.len(), "only the victims restarted: {report}");
}
