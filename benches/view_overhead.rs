//! What watching costs: the grasping graph run without a viewer, with the Foxglove bridge and no
//! client, and with one and three clients (Foxglove's own client library, subscribed to every
//! topic), in one run of this binary. See benches/README.md for how it measures.
//!
//!     cargo bench --bench view_overhead -- --trials 10

mod common;

use anyhow::{bail, Context as _, Result};
use common::arg;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
/// Linux's USER_HZ, the unit of /proc's CPU times, on every mainstream build.
const CLOCK_TICKS_PER_SEC: f64 = 100.0;

/// One configuration's figures.
struct Row {
    label: String,
    report: serde_json::Value,
    cores: f64,
    bridge_cpu_secs: Option<f64>,
    clients: Vec<serde_json::Value>,
}

fn free_port() -> Result<u16> {
    Ok(TcpListener::bind("127.0.0.1:0")?.local_addr()?.port())
}

/// CPU seconds of the process running `node foxglove_bridge` under `run_dir`, if it runs.
fn bridge_cpu_secs(run_dir: &Path) -> Option<f64> {
    let marker = run_dir.to_str()?;
    for entry in std::fs::read_dir("/proc").ok()?.flatten() {
        let cmdline = std::fs::read(entry.path().join("cmdline")).unwrap_or_default();
        let cmdline = String::from_utf8_lossy(&cmdline).replace('\0', " ");
        if cmdline.contains(" node foxglove_bridge ") && cmdline.contains(marker) {
            let stat = std::fs::read_to_string(entry.path().join("stat")).ok()?;
            let fields: Vec<&str> = stat.rsplit(')').next()?.split_whitespace().collect();
            let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
            return Some(ticks / CLOCK_TICKS_PER_SEC);
        }
    }
    None
}

/// CPU seconds of this process's waited-for descendants (the launcher and every node it ran).
fn children_cpu_secs() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or_default().split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(13) + ticks(14)) / CLOCK_TICKS_PER_SEC
}

fn spawn_client(port: u16) -> Result<Child> {
    Command::new("node")
        .args([&format!("{ROOT}/tests/foxglove/client.mjs"), "drain", &format!("ws://127.0.0.1:{port}")])
        .stdout(Stdio::piped())
        .spawn()
        .context("node (run `npm ci --prefix tests/foxglove` first)")
}

fn wait_for_port(port: u16, run: &mut Child) -> Result<()> {
    let until = Instant::now() + Duration::from_secs(60);
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        if run.try_wait()?.is_some() || Instant::now() > until {
            bail!("no viewer on port {port}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(())
}

fn run_one(label: &str, trials: usize, view: Option<usize>) -> Result<Row> {
    let run_dir = PathBuf::from(ROOT).join(format!("target/bench-runs/view-{}", label.replace(' ', "-")));
    let mut command = Command::new(env!("CARGO_BIN_EXE_graspflow"));
    command.args(["run", "pipelines/grasp_sim.yaml", "--json", "--set", &format!("trials.count={trials}")]);
    command.arg("--run-dir").arg(&run_dir).current_dir(ROOT).stdout(Stdio::piped()).stderr(Stdio::null());
    let port = free_port()?;
    if view.is_some() {
        command.args(["--view", &format!("127.0.0.1:{port}")]);
    }
    let (cpu_before, started) = (children_cpu_secs(), Instant::now());
    let mut run = command.spawn().context("graspflow run")?;
    let mut clients = Vec::new();
    if let Some(count) = view {
        wait_for_port(port, &mut run)?;
        clients = (0..count).map(|_| spawn_client(port)).collect::<Result<_>>()?;
    }
    let mut bridge_cpu = None;
    while run.try_wait()?.is_none() {
        bridge_cpu = bridge_cpu_secs(&run_dir).or(bridge_cpu);
        std::thread::sleep(Duration::from_millis(200));
    }
    let output = run.wait_with_output()?;
    let (cpu, wall) = (children_cpu_secs() - cpu_before, started.elapsed().as_secs_f64());
    let stdout = String::from_utf8_lossy(&output.stdout);
    let report =
        serde_json::from_str(stdout.lines().last().unwrap_or_default()).context("the run's report")?;
    let clients = clients.into_iter().map(finish_client).collect::<Result<_>>()?;
    Ok(Row {
        label: label.into(),
        report,
        cores: cpu / wall,
        bridge_cpu_secs: bridge_cpu.map(|s| s / wall),
        clients,
    })
}

fn finish_client(client: Child) -> Result<serde_json::Value> {
    let _ = nix::sys::signal::kill(nix::unistd::Pid::from_raw(client.id() as i32), nix::sys::signal::SIGTERM);
    let output = client.wait_with_output()?;
    Ok(serde_json::from_str(String::from_utf8_lossy(&output.stdout).trim())?)
}

fn print(rows: &[Row]) {
    println!("| graph                     | grasps | frame to trajectory p50 / p99 ms | graph CPU (cores) | bridge CPU (cores) | frames per client | frame to client p50 / p99 ms |");
    println!("|---------------------------|-------:|---------------------------------:|------------------:|-------------------:|------------------:|-----------------------------:|");
    for row in rows {
        let get = |key: &str| row.report[key].as_f64().unwrap_or(f64::NAN);
        let frames: Vec<String> =
            row.clients.iter().map(|c| c["counts"]["/camera/image"].to_string()).collect();
        let latency = |key: &str| {
            let values: Vec<f64> =
                row.clients.iter().filter_map(|c| c["frame_latency_ms"][key].as_f64()).collect();
            values.iter().cloned().fold(f64::NAN, f64::max)
        };
        println!(
            "| {:<25} | {:>3}/{:<2} | {:>15.3} / {:<14.3} | {:>17.2} | {:>18} | {:>17} | {:>12} |",
            row.label,
            row.report["successes"],
            row.report["trials"],
            get("latency_p50_ms"),
            get("latency_p99_ms"),
            row.cores,
            row.bridge_cpu_secs.map_or("-".into(), |c| format!("{c:.2}")),
            if frames.is_empty() { "-".into() } else { frames.join(", ") },
            if row.clients.is_empty() {
                "-".into()
            } else {
                format!("{:.1} / {:.1}", latency("p50"), latency("p99"))
            },
        );
    }
}

fn main() -> Result<()> {
    let trials: usize = arg("--trials", 10);
    let configs = [
        ("no viewer", None),
        ("bridge, no client", Some(0)),
        ("bridge, 1 client", Some(1)),
        ("bridge, 3 clients", Some(3)),
    ];
    let rows =
        configs.iter().map(|(label, view)| run_one(label, trials, *view)).collect::<Result<Vec<_>>>()?;
    print(&rows);
    println!("({trials} grasp trials per row; frame latencies are the worst client's)");
    Ok(())
}
