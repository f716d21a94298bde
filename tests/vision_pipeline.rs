//! The committed `pipelines/sim_detect.yaml` with real processes: simulator, camera and detector;
//! a tap on `/marker` sees the mark found where the simulator's camera sees it.

use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::Placement;
use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(60);

/// The committed file on a bus of its own: a unique prefix and a unix-socket rendezvous.
fn isolated_copy(dir: &std::path::Path, prefix: &str, rendezvous: &str) -> std::path::PathBuf {
    let committed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/sim_detect.yaml"))
            .expect("read pipelines/sim_detect.yaml");
    let text = committed.replace("  prefix: sim-detect\n", &format!("  prefix: {prefix}\n")).replace(
        "    multicast_scouting: false\n",
        &format!("    multicast_scouting: false\n    listen: [\"{rendezvous}\"]\n"),
    );
    assert_ne!(text, committed, "the pipeline's bus section changed: update this test");
    let path = dir.join("sim_detect.yaml");
    std::fs::write(&path, text).expect("write pipeline");
    path
}

#[test]
fn detections_of_the_simulated_mark_can_be_tapped() {
    let prefix = format!("gf-test-vision-{}", std::process::id());
    let dir = std::env::temp_dir().join(&prefix);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let rendezvous = format!("unixsock-stream/{}", dir.join("zenoh.sock").display());
    let pipeline = isolated_copy(&dir, &prefix, &rendezvous);
    let mut run = Command::new(GRASPFLOW)
        .arg("run")
        .arg(&pipeline)
        .args(["--for", "60", "--run-dir"])
        .arg(dir.join("runs"))
        .stdout(Stdio::null())
        .spawn()
        .expect("graspflow run");
    let deadline = Instant::now() + DEADLINE;
    let detections = loop {
        assert!(Instant::now() < deadline, "no detections tapped within {DEADLINE:?}");
        let tap = Command::new(GRASPFLOW)
            .args(["topic", "echo", "/marker", "--json", "--count", "40", "--for", "10"])
            .args(["--prefix", &prefix, "--connect", &rendezvous])
            .output()
            .expect("graspflow topic echo");
        let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&tap.stdout)
            .lines()
            .filter_map(|l| serde_json::from_str(l).ok())
            .collect();
        if lines.len() >= 40 {
            break lines;
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    kill(Pid::from_raw(run.id() as i32), Signal::SIGINT).expect("SIGINT");
    let status = run.wait().expect("wait");
    assert!(status.success(), "graspflow run ended with {status}");

    // The head has settled at the pipeline's pose by the last detections.
    let renderer = Renderer::new(Pepper::load_default().expect("URDF"), Intrinsics::default());
    let cube = Placement::at(0.25, 0.075);
    let truth =
        renderer.render(0.0, 0.2, Some(cube), &Lighting::default(), 0).mark_centroid_px.expect("in view");
    let last = &detections[detections.len() - 1];
    let message = last.get("message").unwrap_or(last);
    assert_eq!(message["found"], true, "{message}");
    let (cx, cy) = (message["cx"].as_f64().expect("cx"), message["cy"].as_f64().expect("cy"));
    assert!((cx - truth.x).abs() < 1.0 && (cy - truth.y).abs() < 1.0, "detected ({cx}, {cy}), true {truth}");
}
