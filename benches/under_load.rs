//! The main job beside busy loops: the committed grasp_sim.yaml on a quiet machine, then beside
//! `--loops` processes that spin (started by this bench at the ordinary priority and ended by it),
//! once with the pipeline's `sched:` (the robot-side nodes under SCHED_FIFO) and once with every
//! `sched:` line taken out. See benches/README.md, "Under load".
//!
//! `cargo bench --bench under_load [-- --trials N --loops N]`

use anyhow::{bail, Result};
use std::process::{Child, Command};

mod common;
#[path = "common/grasp_run.rs"]
mod grasp_run;
use common::arg;
use grasp_run::run_report;

/// Spinning processes, ended when dropped.
struct BusyLoops(Vec<Child>);

impl BusyLoops {
    fn start(count: usize) -> Result<Self> {
        let spawn = || Command::new("sh").args(["-c", "while :; do :; done"]).spawn();
        let children = (0..count).map(|_| spawn()).collect::<std::io::Result<Vec<_>>>()?;
        Ok(Self(children))
    }
}

impl Drop for BusyLoops {
    fn drop(&mut self) {
        for child in &mut self.0 {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// The committed pipeline, or it without its `sched:` lines, as a file of this bench's.
fn pipeline_file(with_sched: bool) -> Result<String> {
    let committed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/grasp_sim.yaml"))?;
    let kept: Vec<&str> =
        committed.lines().filter(|line| with_sched || !line.trim_start().starts_with("sched:")).collect();
    if !committed.lines().any(|line| line.trim_start().starts_with("sched:")) {
        bail!("pipelines/grasp_sim.yaml has no `sched:` line for this bench to compare without");
    }
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/target/bench-runs");
    std::fs::create_dir_all(dir)?;
    let file = format!("{dir}/grasp_sim_sched_{with_sched}.yaml");
    std::fs::write(&file, kept.join("\n") + "\n")?;
    Ok(file)
}

/// One run of `trials` grasps; its report.
fn run(trials: usize, with_sched: bool) -> Result<serde_json::Value> {
    run_report(&pipeline_file(with_sched)?, trials)
}

fn row(name: &str, report: &serde_json::Value) {
    let ms = |key: &str| report[key].as_f64().unwrap_or(f64::NAN);
    let aborted = report["failures_by_reason"]["aborted"].as_u64().unwrap_or(0);
    println!(
        "| {name:<34} | {:>4}/{:<4} | {aborted:>7} | {:>7.3} | {:>7.3} | {:>7.3} | {:>7.3} | {:>6.0} | {:>6.0} |",
        report["successes"],
        report["trials"],
        ms("latency_p50_ms"),
        ms("latency_p99_ms"),
        ms("motion_latency_p50_ms"),
        ms("motion_latency_p99_ms"),
        ms("request_to_motion_p50_ms"),
        ms("request_to_motion_p99_ms"),
    );
}

fn main() -> Result<()> {
    let (trials, loops) = (arg("--trials", 100), arg("--loops", 6));
    let quiet = run(trials, true)?;
    let (loaded, loaded_without) = {
        let _spinning = BusyLoops::start(loops)?;
        (run(trials, true)?, run(trials, false)?)
    };
    println!("| run                                | grasped   | aborted | f→traj p50 | p99 | f→motion p50 | p99 | request→motion p50 | p99 |");
    println!("|------------------------------------|----------:|--------:|--------:|--------:|--------:|--------:|-------:|-------:|");
    row("quiet, shipped sched", &quiet);
    row(&format!("{loops} busy loops, shipped sched"), &loaded);
    row(&format!("{loops} busy loops, no sched"), &loaded_without);
    let ratio = |run: &serde_json::Value| {
        run["latency_p99_ms"].as_f64().unwrap_or(f64::NAN)
            / quiet["latency_p99_ms"].as_f64().unwrap_or(f64::NAN)
    };
    println!(
        "(ms; frame-to-trajectory p99 against the quiet run: {:.2}x with the shipped sched, {:.2}x without)",
        ratio(&loaded),
        ratio(&loaded_without)
    );
    Ok(())
}
