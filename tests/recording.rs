//! Recording and replay with real processes: a sim run recorded with `run --record`, replayed in
//! lockstep twice into the vision and learning nodes, each replay identical to the recording and
//! to the other; the file read by independent readers (Python `mcap` and `rosbags`); a recorder
//! killed with SIGKILL leaves a file that still reads, and `mcap recover` completes it.

use graspflow_recording::Recording;
mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const DEADLINE: Duration = Duration::from_secs(300);

fn scratch(name: &str) -> (String, PathBuf) {
    let prefix = format!("gf-test-{name}-{}", std::process::id());
    let dir = std::env::temp_dir().join(&prefix);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    (prefix, dir)
}

fn graspflow(args: &[&str], what: &str) -> Output {
    let child = Command::new(GRASPFLOW).args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn();
    common::finish(child.expect("spawn graspflow"), what, DEADLINE)
}

fn last_json(output: &Output) -> serde_json::Value {
    let stdout = String::from_utf8_lossy(&output.stdout);
    let last = stdout.lines().last().unwrap_or_default();
    serde_json::from_str(last).unwrap_or_else(|_| panic!("no JSON last line in:\n{stdout}"))
}

fn replay(recording: &Path, pipeline: &Path, runs: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["replay", path(recording), "--pipeline", path(pipeline), "--run-dir", path(runs)];
    args.extend(["--keep", "detector,selector,generator", "--lockstep", "--check", "--json"]);
    args.extend(extra);
    let output = graspflow(&args, "graspflow replay");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "replay failed:\n{stdout}\n{}", String::from_utf8_lossy(&output.stderr));
    last_json(&output)
}

fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn ensure_python_readers() {
    let have = |module: &str| Command::new("python3").args(["-c", &format!("import {module}")]).status();
    if !(have("mcap").is_ok_and(|s| s.success()) && have("rosbags").is_ok_and(|s| s.success())) {
        let status =
            Command::new("python3").args(["-m", "pip", "install", "--quiet", "mcap", "rosbags"]).status();
        assert!(status.is_ok_and(|s| s.success()), "pip install mcap rosbags failed");
    }
}

/// The recording's arm, judged by `tests/python/arm_over_table.py`: forward kinematics by
/// `yourdfpy` from the committed URDF over the recorded `/joint_states`, against the recorded
/// table marker. Returns its JSON verdict and whether it found every arm point above the table.
fn arm_over_table(recording: &Path) -> (serde_json::Value, bool) {
    ensure_python_readers();
    let have = Command::new("python3").args(["-c", "import yourdfpy"]).status();
    if !have.is_ok_and(|s| s.success()) {
        let status = Command::new("python3").args(["-m", "pip", "install", "--quiet", "yourdfpy"]).status();
        assert!(status.is_ok_and(|s| s.success()), "pip install yourdfpy failed");
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/arm_over_table.py");
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/models/pepper/pepper.urdf");
    let out = Command::new("python3").arg(script).arg(recording).arg(urdf).output().expect("python3");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let verdict = serde_json::from_str(stdout.trim())
        .unwrap_or_else(|_| panic!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr)));
    (verdict, out.status.success())
}

#[test]
fn the_committed_recording_keeps_every_arm_point_above_the_table() {
    let demo = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/recordings/grasp_sim_demo.mcap"));
    let (verdict, above) = arm_over_table(demo);
    assert!(above, "{verdict}");
    assert!(verdict["joint_states"].as_u64().unwrap_or(0) > 100, "{verdict}");
    assert!(verdict["lowest_over_table_m"].as_f64().is_some_and(|m| m > 0.0), "{verdict}");
}

#[test]
fn a_recorded_sim_run_replays_in_lockstep_identically_and_reads_elsewhere() {
    let (prefix, dir) = scratch("record-replay");
    let committed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/pipelines/grasp_sim.yaml"))
        .expect("read pipelines/grasp_sim.yaml");
    let pipeline = common::isolate(&committed, &dir, &prefix, "grasp-sim");
    let (runs, recording) = (dir.join("runs"), dir.join("run.mcap"));
    let args = ["run", path(&pipeline), "--set", "trials.count=1", "--set", "trials.placement=grid"];
    let run = graspflow(
        &[&args[..], &["--run-dir", path(&runs), "--record", path(&recording)]].concat(),
        "graspflow run",
    );
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stdout));

    let file = Recording::open(&recording).expect("the recording opens");
    assert!(file.complete && file.damage.is_empty(), "{:?}", file.damage);
    let metadata = &file.metadata["graspflow"];
    assert!(
        metadata.contains_key("git_revision") && metadata.contains_key("model.generator"),
        "{metadata:?}"
    );

    the_recording_holds_the_hop_trace(&recording, &dir);

    let first = replay(&recording, &pipeline, &runs, &["--output", path(&dir.join("replay1.mcap"))]);
    assert_eq!(first["differences"], 0, "{first}");
    assert_eq!(first["timeouts"], 0, "{first}");
    assert!(first["compared"].as_u64().unwrap_or(0) > 20, "outputs were compared: {first}");
    let second = replay(&recording, &pipeline, &runs, &["--against", path(&dir.join("replay1.mcap"))]);
    assert_eq!(second["differences"], 0, "the second replay equals the first: {second}");
    assert_eq!(second["compared"], first["outputs"], "{second}");

    let (verdict, above) = arm_over_table(&recording);
    assert!(above, "a recorded arm point inside the table: {verdict}");

    ensure_python_readers();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/read_mcap.py");
    let read = Command::new("python3").arg(script).arg(&recording).output().expect("python3");
    let stdout = String::from_utf8_lossy(&read.stdout);
    assert!(read.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&read.stderr));
    let counts: serde_json::Value = serde_json::from_str(stdout.trim()).expect("json");
    let decoded: u64 = counts["topics"]
        .as_object()
        .expect("topics")
        .values()
        .map(|t| t["decoded"].as_u64().unwrap_or(0))
        .sum();
    assert_eq!(decoded as usize, file.messages.len(), "every message decodes elsewhere too: {counts}");
    the_scene_decodes_with_ros2s_own_definitions(&counts);
}

/// `graspflow trace` reads the run's stages back from the file and draws them; a file without
/// the trace is an error that names it and the topic.
fn the_recording_holds_the_hop_trace(recording: &Path, dir: &Path) {
    let png = dir.join("waterfall.png");
    let traced = graspflow(&["trace", path(recording), "-o", path(&png), "--json"], "graspflow trace");
    let stdout = String::from_utf8_lossy(&traced.stdout);
    assert!(traced.status.success(), "{stdout}{}", String::from_utf8_lossy(&traced.stderr));
    assert!(stdout.contains("frames traced to /trajectory: 1 "), "{stdout}");
    let stages: serde_json::Value =
        serde_json::from_str(stdout.lines().find(|l| l.starts_with('{')).unwrap_or_default()).expect("json");
    for stage in ["camera to detector", "in detector", "in generator", "total: pepper to /trajectory"] {
        assert_eq!(stages[stage]["samples"], 1, "{stage}: {stages}");
    }
    assert!(std::fs::metadata(&png).is_ok_and(|m| m.len() > 1000), "no waterfall drawn");
    let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/recordings/grasp_sim_demo.mcap");
    let untraced = graspflow(&["trace", demo], "graspflow trace");
    let stderr = String::from_utf8_lossy(&untraced.stderr);
    assert!(
        !untraced.status.success()
            && stderr.contains("grasp_sim_demo.mcap")
            && stderr.contains("/graspflow/trace"),
        "{stderr}"
    );
}

/// What a viewer needs, decoded by rosbags with ROS 2 Humble's definitions (not the file's).
fn the_scene_decodes_with_ros2s_own_definitions(counts: &serde_json::Value) {
    for topic in [
        "/tf",
        "/tf_static",
        "/robot_description",
        "/camera/camera_info",
        "/trajectory/hand_path",
        "/sim/markers",
    ] {
        let entry = &counts["topics"][topic];
        assert!(entry["decoded"].as_u64().unwrap_or(0) > 0, "{topic} recorded and decoded: {counts}");
        assert_eq!(entry["by_ros2_definition"], true, "{topic}: {counts}");
    }
    let parents = &counts["tf_parents"];
    for tip in ["l_gripper", "r_gripper", "CameraBottom_optical_frame"] {
        let mut frame = tip.to_string();
        for _ in 0..12 {
            if frame == "torso" {
                break;
            }
            frame =
                parents[&frame].as_str().unwrap_or_else(|| panic!("{frame} has no parent: {parents}")).into();
        }
        assert_eq!(frame, "torso", "{tip} chains to the torso");
    }
    assert_eq!(counts["robot_description_root"], "robot");
}

const COUNTER_PIPELINE: &str = "name: record-kill
bus:
  prefix: record-kill
  zenoh:
    multicast_scouting: false
nodes:
  - id: counter
    program: counter
    params: {rate_hz: 200}
    outputs:
      count: {topic: /count}
  - id: sink
    program: sink
    inputs:
      in: {topic: /count}
";

#[test]
fn a_recorder_killed_mid_run_leaves_a_readable_file_that_recover_completes() {
    let (prefix, dir) = scratch("record-kill");
    let pipeline = common::isolate(COUNTER_PIPELINE, &dir, &prefix, "record-kill");
    let runs = dir.join("runs");
    let mut run = Command::new(GRASPFLOW)
        .args(["run", path(&pipeline), "--for", "60", "--run-dir", path(&runs)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("graspflow run");
    let file = dir.join("killed.mcap");
    let mut recorder = Command::new(GRASPFLOW)
        .args(["record", "--pipeline", path(&pipeline), "-o", path(&file)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("graspflow record");
    // Wait for at least two flushed chunks' worth of messages in the file, then SIGKILL.
    let deadline = Instant::now() + Duration::from_secs(60);
    let read = loop {
        std::thread::sleep(Duration::from_millis(500));
        let read = std::fs::read(&file).ok().and_then(|bytes| Recording::from_bytes(&file, &bytes).ok());
        if read.as_ref().is_some_and(|r| r.messages.len() >= 300) || Instant::now() > deadline {
            break read;
        }
    };
    recorder.kill().expect("SIGKILL the recorder");
    let _ = recorder.wait();
    let _ = nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(run.id() as i32),
        nix::sys::signal::Signal::SIGTERM,
    );
    let _ = run.wait();
    assert!(read.is_some_and(|r| r.messages.len() >= 300), "the recorder wrote chunks while running");

    let killed = Recording::open(&file).expect("a killed recording still opens");
    assert!(!killed.complete, "no footer was written");
    assert!(killed.damage.iter().any(|d| d.contains("not closed")), "{:?}", killed.damage);
    assert!(killed.messages.len() >= 300, "{} messages survived", killed.messages.len());
    let info = graspflow(&["mcap", "info", path(&file)], "graspflow mcap info");
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(info.status.success() && text.contains("NOT closed properly"), "{text}");

    let recovered = dir.join("recovered.mcap");
    let output = graspflow(&["mcap", "recover", path(&file), path(&recovered)], "graspflow mcap recover");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let whole = Recording::open(&recovered).expect("the recovered file opens");
    assert!(whole.complete && whole.damage.is_empty(), "{:?}", whole.damage);
    assert_eq!(whole.messages, killed.messages);
}

#[test]
fn bad_recordings_are_clear_errors() {
    let (_, dir) = scratch("record-bad");
    let empty = dir.join("empty.mcap");
    std::fs::write(&empty, b"").expect("write");
    let output = graspflow(&["mcap", "info", path(&empty)], "graspflow mcap info");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success() && stderr.contains("empty.mcap") && stderr.contains("empty file"),
        "{stderr}"
    );
    let yaml = dir.join("pipeline.mcap");
    std::fs::write(&yaml, COUNTER_PIPELINE).expect("write");
    let output = graspflow(
        &["replay", path(&yaml), "--pipeline", "pipelines/grasp_sim.yaml", "--keep", "detector"],
        "replay",
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success() && stderr.contains("not an MCAP file"), "{stderr}");
}

#[test]
fn replay_without_keep_or_replace_proposes_the_nodes_the_recording_feeds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let recording = root.join("recordings/grasp_sim_demo.mcap");
    let pipeline = root.join("pipelines/grasp_sim.yaml");
    let output = graspflow(&["replay", path(&recording), "--pipeline", path(&pipeline)], "graspflow replay");
    assert!(!output.status.success(), "without --keep or --replace the replay does not start");
    let said = String::from_utf8_lossy(&output.stderr);
    assert!(said.contains("--keep detector,selector,generator,markers --lockstep --check"), "{said}");
    assert!(
        said.contains("on their own clock too") && said.contains("gaze, executor, robot_state"),
        "{said}"
    );
}

/// `replay --shadow`: the kept selector and generator beside a copy running the un-augmented
/// model, in lockstep on the committed demo recording; the report pairs their outputs by frame.
/// `graspflow replay` of the demo recording with the kept selector and generator beside a shadow
/// with `shadow`, and `extra` arguments.
fn shadow_replay(shadow: &str, extra: &[&str]) -> Output {
    let recording = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/grasp_sim_demo.mcap");
    let mut args = vec!["replay", path(&recording), "--pipeline", "pipelines/grasp_sim.yaml"];
    args.extend(["--keep", "selector,generator", "--shadow", shadow]);
    args.extend(extra);
    graspflow(&args, "graspflow replay --shadow")
}

#[test]
fn a_shadow_replay_compares_another_model_on_the_recorded_inputs() {
    let (_, dir) = scratch("shadow");
    let out = dir.join("shadow.mcap");
    let other_model = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/pepper-sim/original");
    let shadow = format!("generator.model={}", path(&other_model));
    let extra = ["--lockstep", "--check", "--run-dir", path(&dir), "-o", path(&out), "--json"];
    let output = shadow_replay(&shadow, &extra);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&output.stderr));
    assert!(stdout.contains("shadow (generator.model="), "{stdout}");
    let summary = last_json(&output);
    assert_eq!(summary["differences"], 0, "the kept nodes still match the recording: {summary}");
    let trajectories = &summary["shadow"]["/trajectory"];
    let kept = trajectories["kept"].as_u64().expect("kept count");
    assert!(kept > 0 && trajectories["paired"] == kept, "every trajectory has its shadow: {summary}");
    assert!(
        trajectories["final_hand_mm_max"].as_f64().expect("mm") > 0.0,
        "another model differs: {summary}"
    );
    assert_eq!(summary["shadow"]["/arm_choice"]["arm_disagreements"], 0, "the selectors agree: {summary}");
    let written = Recording::open(&out).expect("the outputs file");
    let topics: Vec<&str> = written.channels.values().map(|c| c.topic.as_str()).collect();
    assert!(topics.contains(&"/kept/trajectory") && topics.contains(&"/shadow/trajectory"), "{topics:?}");
}

#[test]
fn a_shadow_of_a_node_not_kept_or_of_an_undeclared_parameter_is_refused_by_name() {
    for (shadow, said) in [
        ("detector.min_pixels=3", "node \"detector\" is not kept"),
        ("generator.modle=x", "declares no parameter \"modle\""),
        ("generator", "expected NODE.PARAM=VALUE"),
    ] {
        let output = shadow_replay(shadow, &[]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success() && stderr.contains(said), "{shadow}: {stderr}");
    }
}
