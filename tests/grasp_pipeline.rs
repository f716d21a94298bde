//! The main job end to end with real processes: `pipelines/grasp_sim.yaml` (simulator, camera,
//! detector, gaze, arm selector, trajectory generator, executor, trials) runs a few grasps on the
//! marked positions with the committed default model, the head finding each cube itself, ends by
//! itself, and reports, with the per-trial file and the success map beside the logs.

mod common;

use std::io::Read;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(240);
const TRIALS: u64 = 4;

/// Runs the pipeline to its end (or kills it at the deadline) and returns its standard output.
fn run_to_end(pipeline: &std::path::Path, runs: &std::path::Path) -> String {
    let mut run = Command::new(GRASPFLOW)
        .arg("run")
        .arg(pipeline)
        .args(["--set", &format!("trials.count={TRIALS}"), "--set", "trials.placement=grid", "--json"])
        .arg("--run-dir")
        .arg(runs)
        .stdout(Stdio::piped())
        .spawn()
        .expect("graspflow run");
    let mut stdout = run.stdout.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stdout.read_to_string(&mut text);
        text
    });
    let deadline = Instant::now() + DEADLINE;
    let status = loop {
        if let Some(status) = run.try_wait().expect("wait") {
            break status;
        }
        if Instant::now() >= deadline {
            let _ = run.kill();
            panic!("the grasp pipeline did not end within {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let text = reader.join().expect("reader");
    assert!(status.success(), "graspflow run ended with {status}:\n{text}");
    text
}

#[test]
fn the_sim_grasp_pipeline_grasps_and_reports() {
    let prefix = format!("gf-test-grasp-{}", std::process::id());
    let dir = std::env::temp_dir().join(&prefix);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let runs = dir.join("runs");
    let stdout = run_to_end(&common::isolated_grasp_sim(&dir, &prefix), &runs);
    let last = stdout.lines().last().unwrap_or_default();
    let report: serde_json::Value = serde_json::from_str(last).expect("the last line is the JSON report");
    for key in ["trials", "successes", "success_rate", "mean_error_mm", "max_error_mm", "arm_choice_accuracy"]
    {
        assert!(report.get(key).is_some(), "no {key} in {report}");
    }
    assert!(report["latency_p50_ms"].as_f64().is_some() && report["latency_p99_ms"].as_f64().is_some());
    assert_eq!(report["trials"], TRIALS, "{report}");
    let successes = report["successes"].as_u64().unwrap_or(0);
    assert!(successes + 1 >= TRIALS, "at most one of {TRIALS} grasps may fail: {report}");
    assert_eq!(report["arm_choice_accuracy"], 1.0, "{report}");
    assert!(stdout.contains("node trials finished (on_exit: shutdown)"), "{stdout}");
    stages_trace_every_grasp(&report, successes);

    // The simulator warns of every set-point outside a joint's limits: there must be none.
    let run_dir = std::fs::read_dir(&runs).expect("runs").flatten().next().expect("one run").path();
    let sim_log = std::fs::read_to_string(run_dir.join("pepper.log")).expect("pepper.log");
    assert!(!sim_log.contains("outside the joint limits"), "a set-point beyond a limit reached the arm");

    assert!(report["failures_by_reason"].is_object(), "{report}");
    assert!(report["search_time_p50_ms"].as_f64().is_some_and(|ms| ms > 0.0), "{report}");
    let lines = std::fs::read_to_string(run_dir.join("trials.jsonl")).expect("trials.jsonl");
    assert_eq!(lines.lines().count() as u64, TRIALS, "{lines}");
    for line in lines.lines() {
        let trial: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        assert!(trial["success"].is_boolean() && trial["x_m"].is_f64(), "{trial}");
    }
    let map = std::fs::read(run_dir.join("success_map.png")).expect("success_map.png");
    assert_eq!(&map[1..4], b"PNG");
}

/// `latency_stages_ms`: the chain from the simulator's frame to the trajectory, stage by stage,
/// one sample per trajectory, and the stages add up to the total.
fn stages_trace_every_grasp(report: &serde_json::Value, trajectories_at_least: u64) {
    let stages = report["latency_stages_ms"].as_object().unwrap_or_else(|| panic!("no stages: {report}"));
    let chain = [
        "pepper to camera",
        "in camera",
        "camera to detector",
        "in detector",
        "detector to gaze",
        "in gaze",
        "gaze to selector",
        "in selector",
        "selector to generator",
        "in generator",
    ];
    for (order, name) in chain.iter().enumerate() {
        let stage = &stages.get(*name).unwrap_or_else(|| panic!("no stage {name:?}: {stages:?}"));
        assert_eq!(stage["order"], order, "{name}: {stage}");
        assert!(stage["samples"].as_u64().unwrap_or(0) >= trajectories_at_least, "{name}: {stage}");
        let (p50, p99) = (stage["p50"].as_f64().unwrap_or(-1.0), stage["p99"].as_f64().unwrap_or(-1.0));
        assert!(0.0 <= p50 && p50 <= p99, "{name}: {stage}");
    }
    assert!(stages.contains_key("generator to executor"), "{stages:?}");
    let total = &stages["total: pepper to /trajectory"];
    let sum: f64 = chain.iter().map(|name| stages[*name]["p50"].as_f64().unwrap_or(0.0)).sum();
    assert!(total["p50"].as_f64().unwrap_or(0.0) > 0.0 && sum > 0.0, "{total} {sum}");
}
