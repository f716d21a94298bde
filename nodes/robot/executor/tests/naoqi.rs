//! The NAOqi backend against a fake NAOqi: the Python sidecar (real libqi, `pip install qi`)
//! turns a validated plan into `ALMotion.angleInterpolation`, a stop into
//! `killTasksUsingResources`, reads angles back, and hands over the bottom camera's frames and
//! calibration; malformed requests, and plans or set-points past the joints' limits or speeds, are
//! refused by name; its socket is its user's alone.

mod common;

use common::{limits, measured, trajectory, START};
use graspflow_executor::{validate, Plan, ValidationConfig};
use graspflow_naoqi::{NaoqiSidecar, SidecarError};
use graspflow_schemas::builtin_interfaces::Time;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const DEADLINE: Duration = Duration::from_secs(20);
const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../libraries/naoqi/naoqi");

struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a port")
}

fn has_qi() -> bool {
    Command::new("python3").args(["-c", "import qi"]).status().is_ok_and(|s| s.success())
}

/// libqi's Python bindings, installed from PyPI on first use (as `.ci/run` does), so the README's
/// test command needs no set-up step of its own.
fn ensure_qi() {
    if !has_qi() {
        let _ = Command::new("python3").args(["-m", "pip", "install", "--quiet", "qi"]).status();
    }
    assert!(has_qi(), "these tests need python3 with libqi: python3 -m pip install qi");
}

fn python(args: &[&str]) -> Killed {
    ensure_qi();
    Killed(Command::new("python3").args(args).stdout(Stdio::null()).spawn().expect("python3"))
}

/// A fake NAOqi and a sidecar connected to it; the sidecar's socket and the call record.
fn bridge(dir: &std::path::Path) -> (Vec<Killed>, String, std::path::PathBuf) {
    let record = dir.join("calls.jsonl");
    let naoqi = format!("tcp://127.0.0.1:{}", free_port());
    let fake = python(&[
        &format!("{DIR}/fake_naoqi.py"),
        "--listen",
        &naoqi,
        "--record",
        record.to_str().unwrap_or(""),
    ]);
    let listen = dir.join("sidecar").join("sidecar.sock").display().to_string();
    std::thread::sleep(Duration::from_millis(300));
    let sidecar = python(&[&format!("{DIR}/graspflow_naoqi.py"), "--naoqi", &naoqi, "--listen", &listen]);
    (vec![sidecar, fake], listen, record)
}

fn connect(address: &str) -> NaoqiSidecar {
    let deadline = Instant::now() + DEADLINE;
    loop {
        match NaoqiSidecar::connect(address) {
            Ok(client) => return client,
            Err(err) if Instant::now() > deadline => panic!("no sidecar within {DEADLINE:?}: {err}"),
            Err(_) => std::thread::sleep(Duration::from_millis(100)),
        }
    }
}

fn calls(record: &std::path::Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(record).unwrap_or_default();
    text.lines().filter_map(|line| serde_json::from_str(line).ok()).collect()
}

fn plan() -> Plan {
    validate(&trajectory(Time::now()), &limits(), &measured(&START), &ValidationConfig::default())
        .expect("valid")
}

#[test]
fn a_plan_reaches_almotion_and_a_stop_kills_it() {
    let dir = std::env::temp_dir().join(format!("gf-test-naoqi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let (_processes, address, record) = bridge(&dir);
    let mut robot = connect(&address);
    let plan = plan();
    robot.execute(&plan.joint_names, &plan.times_secs, &plan.positions).expect("execute");
    robot.stop(&plan.joint_names).expect("stop");
    let finals = robot.angles(&plan.joint_names).expect("angles");
    assert_eq!(finals, plan.goal().to_vec(), "the fake's joints end at the goal");

    let calls = calls(&record);
    let interpolation = calls.iter().find(|c| c["call"] == "angleInterpolation").expect("called");
    assert_eq!(interpolation["names"], serde_json::json!(plan.joint_names));
    assert_eq!(interpolation["absolute"], true);
    let times = interpolation["times"][0].as_array().expect("times");
    assert_eq!(times.len(), 20, "the point at t = 0 (the current state) is left out");
    assert_eq!(times[19].as_f64(), Some(2.0));
    let pitch = interpolation["angles"][0].as_array().expect("angles");
    assert_eq!(pitch[19].as_f64(), Some(plan.goal()[0]));
    assert!(calls
        .iter()
        .any(|c| c["call"] == "killTasksUsingResources" && c["names"][0] == "LShoulderPitch"));

    let mut broken = plan.clone();
    broken.positions[3].pop();
    match robot.execute(&broken.joint_names, &broken.times_secs, &broken.positions) {
        Err(SidecarError::Refused { op: "execute", message, .. }) => {
            assert!(message.contains("size"), "{message}")
        }
        other => panic!("a malformed plan was not refused: {other:?}"),
    }
}

#[test]
fn head_set_points_reach_set_angles_with_their_speed_fraction() {
    let dir = std::env::temp_dir().join(format!("gf-test-naoqi-head-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let (_processes, address, record) = bridge(&dir);
    let mut robot = connect(&address);
    robot.set_angles(&["HeadYaw", "HeadPitch"], &[0.2, 0.3], 0.3).expect("set_angles");
    let head = ["HeadYaw".to_string(), "HeadPitch".to_string()];
    assert_eq!(robot.angles(&head).expect("angles"), [0.2, 0.3]);
    let calls = calls(&record);
    let call = calls.iter().find(|c| c["call"] == "setAngles").expect("called");
    assert_eq!(call["names"], serde_json::json!(head));
    assert_eq!(call["fraction"].as_f64(), Some(0.3));
    match robot.set_angles(&["HeadYaw"], &[0.1], 1.5) {
        Err(SidecarError::Refused { op: "set_angles", message, .. }) => {
            assert!(message.contains("fraction"), "{message}")
        }
        other => panic!("a fraction above 1 was not refused: {other:?}"),
    }
}

/// What a camera node with `source: naoqi` reads: `ALVideoDevice`'s bottom camera frame (the
/// fake's gradient) and the camera's calibration.
#[test]
fn the_bottom_camera_comes_through_the_sidecar_with_its_calibration() {
    let dir = std::env::temp_dir().join(format!("gf-test-naoqi-camera-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let (_processes, address, _) = bridge(&dir);
    let mut robot = connect(&address);
    let frame = robot.image().expect("a frame");
    assert_eq!((frame.width, frame.height, frame.rgb.len()), (320, 240, 320 * 240 * 3));
    let (x, y) = (10usize, 5usize);
    assert_eq!(frame.rgb[(y * 320 + x) * 3], 15, "the fake's gradient, row-major RGB");
    let calibration = robot.camera_info().expect("a calibration");
    assert_eq!(calibration, graspflow_robot::camera::Calibration::PEPPER_BOTTOM);
}

#[test]
fn no_sidecar_is_a_connect_error_naming_the_address() {
    let address = std::env::temp_dir().join(format!("gf-test-no-sidecar-{}.sock", std::process::id()));
    let address = address.display().to_string();
    let err = NaoqiSidecar::connect(&address).expect_err("nothing listens");
    assert!(matches!(err, SidecarError::Connect { .. }));
    assert!(err.to_string().contains(&address), "{err}");
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("gf-test-naoqi-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn refused(result: Result<(), SidecarError>, what: &str) -> String {
    match result {
        Err(SidecarError::Refused { message, .. }) => message,
        other => panic!("{what} was not refused: {other:?}"),
    }
}

#[test]
fn the_sidecar_refuses_plans_and_set_points_past_the_limits_by_joint() {
    let dir = scratch("limits");
    let (_processes, address, record) = bridge(&dir);
    let mut robot = connect(&address);
    let mut outside = plan();
    let elbow_roll = outside.joint_names.iter().position(|n| n == "LElbowRoll").expect("LElbowRoll");
    outside.positions[10][elbow_roll] = 0.5;
    let message = refused(
        robot.execute(&outside.joint_names, &outside.times_secs, &outside.positions),
        "an elbow past its limit",
    );
    assert!(message.contains("joint LElbowRoll: 0.5000 rad is outside its limits"), "{message}");
    let mut fast = plan();
    fast.times_secs.iter_mut().for_each(|t| *t /= 100.0);
    let message = refused(
        robot.execute(&fast.joint_names, &fast.times_secs, &fast.positions),
        "a plan 100 times too fast",
    );
    assert!(message.contains("rad/s is faster than its"), "{message}");
    let message = refused(robot.set_angles(&["HeadPitch"], &[1.2], 0.3), "a head past its limit");
    assert!(message.contains("joint HeadPitch: 1.2000 rad is outside its limits"), "{message}");
    assert!(
        calls(&record).iter().all(|c| c["call"] != "angleInterpolation" && c["call"] != "setAngles"),
        "a refused request reached ALMotion"
    );
}

#[test]
fn the_sidecars_socket_is_its_users_alone() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("socket");
    let (_processes, address, _) = bridge(&dir);
    connect(&address);
    let mode = |path: &std::path::Path| std::fs::metadata(path).expect("stat").permissions().mode() & 0o777;
    let socket = std::path::Path::new(&address);
    assert_eq!(mode(socket), 0o600, "the socket");
    assert_eq!(mode(socket.parent().expect("its folder")), 0o700, "its folder");

    let open = dir.join("open");
    std::fs::create_dir_all(&open).expect("a folder");
    std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    let listen = open.join("sidecar.sock");
    let output = Command::new("python3")
        .args([&format!("{DIR}/graspflow_naoqi.py"), "--naoqi", "tcp://127.0.0.1:9", "--listen"])
        .arg(&listen)
        .output()
        .expect("python3");
    let text = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success() && !listen.exists(), "{text}");
    assert!(text.contains("must belong to this user and be closed to others"), "{text}");
}
