//! One `graspflow run --json` of a pipeline file for some grasp trials, and its report. Included
//! by `#[path]` from `grasp_latency` and `under_load`.

use anyhow::{bail, Context, Result};
use std::process::Command;

/// Runs `file` for `trials` grasps (run folders under `target/bench-runs`); the report.
pub fn run_report(file: &str, trials: usize) -> Result<serde_json::Value> {
    let output = Command::new(env!("CARGO_BIN_EXE_graspflow"))
        .args(["run", file, "--json", "--set"])
        .arg(format!("trials.count={trials}"))
        .args(["--run-dir", "target/bench-runs"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .context("graspflow run")?;
    if !output.status.success() {
        bail!("graspflow run failed: {}", String::from_utf8_lossy(&output.stderr));
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    Ok(serde_json::from_str(stdout.lines().last().unwrap_or_default())?)
}
