//! `graspflow ps`: the pipelines running on this machine, with their nodes (as `dora list` and
//! `ros2 node list`), from the launchers' registry.

use anyhow::Result;
use graspflow_launch::registry::now_unix_nanos;
use graspflow_launch::RunningPipeline;

/// List the running pipelines: their prefix, rendezvous, and each node's process, restarts and uptime.
#[derive(clap::Args, Debug)]
pub struct PsArgs {
    /// One JSON array of the registry's entries.
    #[arg(long)]
    json: bool,
}

impl PsArgs {
    pub fn run(self) -> Result<()> {
        let running = graspflow_launch::registry::running();
        if self.json {
            println!("{}", serde_json::to_string(&running)?);
        } else if running.is_empty() {
            println!("no pipeline is running (registry: {})", graspflow_launch::registry_dir().display());
        }
        if !self.json {
            running.iter().for_each(print_pipeline);
        }
        Ok(())
    }
}

fn print_pipeline(p: &RunningPipeline) {
    let now = now_unix_nanos();
    let host = p.host.as_deref().map(|h| format!(" host {h}")).unwrap_or_default();
    println!(
        "{} (prefix {}{host}) pid {} up {} at {}  {}",
        p.name,
        p.prefix,
        p.pid,
        uptime(now, p.started_unix_nanos),
        p.endpoints.join(" "),
        p.file.display()
    );
    println!("  {:<16} {:<22} {:>8} {:>8} {:>9}  state", "node", "program", "pid", "restarts", "uptime");
    for node in &p.nodes {
        println!(
            "  {:<16} {:<22} {:>8} {:>8} {:>9}  {}",
            node.id,
            node.program,
            node.pid.map_or("-".to_string(), |pid| pid.to_string()),
            node.restarts(),
            node.started_unix_nanos.map_or("-".to_string(), |t| uptime(now, t)),
            node.state
        );
    }
}

/// `1h02m`, `3m05s` or `12s`.
fn uptime(now_nanos: u64, since_nanos: u64) -> String {
    let secs = now_nanos.saturating_sub(since_nanos) / 1_000_000_000;
    match (secs / 3600, secs % 3600 / 60, secs % 60) {
        (0, 0, s) => format!("{s}s"),
        (0, m, s) => format!("{m}m{s:02}s"),
        (h, m, _) => format!("{h}h{m:02}m"),
    }
}
