//! SoftBank's qiBullet as the independent world (needs `bash libraries/qibullet/setup.sh
//! --accept-softbank-licence`, which `.ci/run` runs): the world program's own self-test drives
//! grasps through both its sockets and Bullet judges them (lifted 20 mm and held 1 s, no arm link
//! on the table); the whole grasp graph (`pipelines/grasp_qibullet.yaml`, the committed
//! `models/pepper-qibullet`) lifts cubes in it; a qiBullet world that cannot start is an error
//! naming the set-up command.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;

const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn venv_python() -> PathBuf {
    let venv = std::env::var_os("GRASPFLOW_QIBULLET_VENV").map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(std::env::var_os("HOME").expect("HOME")).join(".cache/graspflow/qibullet-venv")
    });
    venv.join("bin/python")
}

/// qiBullet's set-up is there, or (outside CI) the test says so and is skipped.
fn set_up() -> Option<PathBuf> {
    let python = venv_python();
    if python.is_file() {
        return Some(python);
    }
    assert!(std::env::var_os("CI").is_none(), "no qiBullet venv at {}: .ci/run sets it up", python.display());
    eprintln!("skipped: no qiBullet (bash libraries/qibullet/setup.sh --accept-softbank-licence)");
    None
}

/// The self-test's four fixed cubes (`selftest.py`'s FIXED), each graded by Bullet. Three must be
/// held. The one near the body's midline, (0.225, -0.05) m, must only be a clean attempt (held,
/// dropped or missed; never a collision or a knocked cube): there the recipe itself, aimed
/// exactly, holds 14 and 15 of 20 (`libraries/qibullet/FINDINGS.md`, "Cubes near the midline"),
/// so asking it to hold would make this test fail about one run in four.
#[test]
fn bullet_lifts_and_holds_the_cube_in_grasps_driven_through_the_sidecar_protocol() {
    let Some(python) = set_up() else { return };
    let script = format!("{ROOT}/libraries/qibullet/selftest.py");
    let child = Command::new(python).arg(script).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn();
    let out =
        common::finish(child.expect("the self-test starts"), "qiBullet self-test", Duration::from_secs(300));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let all = format!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    // The last line is only printed once every protocol check passed and every trial ran.
    assert!(stdout.lines().last().is_some_and(|line| line.ends_with(" failed")), "{all}");
    let verdicts: Vec<serde_json::Value> =
        stdout.lines().filter_map(|line| serde_json::from_str(line).ok()).collect();
    assert_eq!(verdicts.len(), 4, "{all}");
    for verdict in &verdicts {
        assert!(verdict["min_table_clearance_mm"].as_f64().is_some_and(|mm| mm > 0.0), "{verdict}");
        let near_midline = verdict["cube_y_m"].as_f64().is_some_and(|y| y.abs() < 0.10);
        if near_midline {
            let failure = verdict["failure"].as_str();
            assert!(matches!(failure, None | Some("dropped") | Some("missed")), "{verdict}");
        } else {
            assert_eq!(verdict["success"], true, "{verdict}");
            assert!(verdict["lift_mm"].as_f64().is_some_and(|mm| mm >= 20.0), "{verdict}");
        }
    }
}

#[test]
fn a_world_without_qibullet_is_an_error_naming_the_set_up() {
    let pipeline = format!("{ROOT}/pipelines/grasp_qibullet.yaml");
    let child = Command::new(GRASPFLOW)
        .args(["run", &pipeline, "--set", "world.python=/nonexistent/bin/python", "--set", "trials.count=1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let out = common::finish(child.expect("graspflow run"), "graspflow run", Duration::from_secs(120));
    let all = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(!out.status.success(), "{all}");
    assert!(all.contains("world") && all.contains("setup.sh --accept-softbank-licence"), "{all}");
}

/// `pipelines/grasp_qibullet.yaml` on a bus and sockets of its own, with the model by absolute path.
fn isolated_qibullet(dir: &std::path::Path, prefix: &str) -> PathBuf {
    let committed =
        std::fs::read_to_string(format!("{ROOT}/pipelines/grasp_qibullet.yaml")).expect("read pipeline");
    let moved = committed
        .replace("/tmp/graspflow-qibullet/", &format!("{}/", dir.display()))
        .replace("model: models/pepper-qibullet", &format!("model: {ROOT}/models/pepper-qibullet"));
    common::isolate(&moved, dir, prefix, "grasp-qibullet")
}

#[test]
fn the_grasp_graph_lifts_cubes_in_qibullet_without_touching_the_table() {
    let Some(_) = set_up() else { return };
    let prefix = format!("gf-test-qibullet-{}", std::process::id());
    let dir = std::env::temp_dir().join(&prefix);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    // The sidecar's sockets live here: NAOqi's sidecar accepts only a folder closed to others.
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).expect("chmod 700");
    let pipeline = isolated_qibullet(&dir, &prefix);
    let settings = [
        format!("world.sidecar={}/sidecar.sock", dir.display()),
        format!("world.world_socket={}/world.sock", dir.display()),
        "trials.count=3".to_string(),
        "trials.seed=7".to_string(),
    ];
    let child = Command::new(GRASPFLOW)
        .arg("run")
        .arg(&pipeline)
        .args(settings.iter().flat_map(|setting| ["--set", setting.as_str()]))
        .arg("--json")
        .arg("--run-dir")
        .arg(dir.join("runs"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn();
    let out =
        common::finish(child.expect("graspflow run"), "the qiBullet grasp graph", Duration::from_secs(400));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap_or_default())
        .expect("the last line is the JSON report");
    assert_eq!(report["trials"], 3, "{report}");
    // Bullet's hold is not certain on every cube (FINDINGS.md: about 19 in 20): one lift in three
    // shows the graph grasps; any arm-table contact fails the test.
    assert!(report["successes"].as_u64().is_some_and(|n| n >= 1), "{report}");
    assert!(report["failures_by_reason"].get("collision").is_none(), "{report}");
    assert!(report["min_table_clearance_mm"].as_f64().is_some_and(|mm| mm > 0.0), "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}
