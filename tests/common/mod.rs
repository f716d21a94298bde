//! Helpers shared by the end-to-end tests (each test file includes this module).
// Each test binary uses a part of this module.
#![allow(dead_code)]

pub mod hosts;
pub mod watched;

use std::path::{Path, PathBuf};
use std::process::{Child, Output};
use std::time::{Duration, Instant};

/// Waits for `child` up to `deadline` from now, killing it (and failing) if it overruns.
pub fn finish(mut child: Child, what: &str, deadline: Duration) -> Output {
    let until = Instant::now() + deadline;
    while child.try_wait().expect("wait").is_none() {
        if Instant::now() >= until {
            let _ = child.kill();
            panic!("{what} did not end within {deadline:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().expect("output")
}

/// `text` (a pipeline file) on a bus of its own: `prefix` in place of `bus_prefix` and a unix-socket
/// rendezvous in `dir`, written to `dir/pipeline.yaml`, so tests do not share a bus.
pub fn isolate(text: &str, dir: &Path, prefix: &str, bus_prefix: &str) -> PathBuf {
    let rendezvous = format!("unixsock-stream/{}", dir.join("zenoh.sock").display());
    let isolated =
        text.replace(&format!("  prefix: {bus_prefix}\n"), &format!("  prefix: {prefix}\n")).replace(
            "    multicast_scouting: false\n",
            &format!("    multicast_scouting: false\n    listen: [\"{rendezvous}\"]\n"),
        );
    assert_ne!(isolated, text, "the pipeline's bus section changed: update this test");
    let path = dir.join("pipeline.yaml");
    std::fs::write(&path, isolated).expect("write pipeline");
    path
}

/// The committed `pipelines/grasp_sim.yaml`, [`isolate`]d.
pub fn isolated_grasp_sim(dir: &Path, prefix: &str) -> PathBuf {
    let committed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/grasp_sim.yaml"))
        .expect("read pipelines/grasp_sim.yaml");
    isolate(&committed, dir, prefix, "grasp-sim")
}

/// Every built-in program, as `graspflow nodes` lists them.
pub fn catalog() -> Vec<graspflow_sdk::ProgramInfo> {
    vec![
        graspflow_pepper_sim::PROGRAM,
        graspflow_qibullet::PROGRAM,
        graspflow_camera::PROGRAM,
        graspflow_marker_detector::PROGRAM,
        graspflow_gaze::PROGRAM,
        graspflow_arm_selector::PROGRAM,
        graspflow_trajectory_generator::PROGRAM,
        graspflow_executor::PROGRAM,
        graspflow_naoqi_joint_states::PROGRAM,
        graspflow_trials::PROGRAM,
        graspflow_recorder::PROGRAM,
        graspflow_robot_state_publisher::PROGRAM,
        graspflow_grasp_markers::PROGRAM,
        graspflow_foxglove_bridge::PROGRAM,
        graspflow_echo::PROGRAM,
        graspflow_counter::PROGRAM,
        graspflow_sink::PROGRAM,
    ]
}

/// The shipped pipeline files (`pipelines/*.yaml`), sorted.
pub fn shipped_pipelines() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipelines");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("pipelines/")
        .map(|entry| entry.expect("entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    files
}
