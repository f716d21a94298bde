//! The `trials` node program (ports and parameters in the crate docs).

use crate::{
    arm_name, draw_success_map, plan_trials, Conditions, Outcome, PlacementMode, Tally, TrialSetup, ABORTED,
    NOT_FOUND, REJECTED, TIMEOUT, WRONG_ARM,
};
use graspflow_robot::{default_urdf, Arm, Pepper};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::geometry_msgs::Point;
use graspflow_schemas::graspflow_msgs::{
    ExecutionStatus, GazeStatus, GraspRequest, GraspResult, MarkerDetection, SimScene, TrajectoryTiming,
    EXECUTION_ABORTED, EXECUTION_EXECUTING, EXECUTION_REJECTED, GAZE_NOT_FOUND, GAZE_READY,
};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{
    receive, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger,
};
use graspflow_transport::{Publisher, Subscriber};
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "trials",
    summary:
        "run N grasp trials on the simulator (scene, grasp request), collect outcomes and latency, report",
    params: &[
        ParamInfo::new("count", ParamKind::Count, "number of trials (20)"),
        ParamInfo::new("seed", ParamKind::Count, "seed of placements (0)"),
        ParamInfo::new("placement", ParamKind::String, "random | grid | extrapolate (random)"),
        ParamInfo::new("start_noise_rad", ParamKind::Range(0.0, 0.5), "arm start perturbation (0.2)"),
        ParamInfo::new("table_height_offset_m", ParamKind::Range(-0.05, 0.05), "table higher by (0)"),
        ParamInfo::new("trial_timeout_secs", ParamKind::PositiveNumber, "a trial without outcome fails (25)"),
        ParamInfo::new("pause_secs", ParamKind::Number, "after the scene and between trials (0.3)"),
        ParamInfo::new("startup_timeout_secs", ParamKind::PositiveNumber, "wait for the graph (60)"),
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "grasp_result", msg_type: Some(GraspResult::TYPE_NAME) },
        PortInfo { name: "status", msg_type: Some(ExecutionStatus::TYPE_NAME) },
        PortInfo { name: "timing", msg_type: Some(TrajectoryTiming::TYPE_NAME) },
        PortInfo { name: "gaze", msg_type: Some(GazeStatus::TYPE_NAME) },
        PortInfo { name: "detection", msg_type: Some(MarkerDetection::TYPE_NAME) },
        PortInfo { name: "joint_commands", msg_type: Some(JointState::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "scene", msg_type: Some(SimScene::TYPE_NAME) },
        PortInfo { name: "grasp_request", msg_type: Some(GraspRequest::TYPE_NAME) },
    ]),
    trigger: Trigger::Clock,
};

const WAIT: Duration = Duration::from_millis(5);

struct Wiring {
    scene: Publisher<SimScene>,
    request: Publisher<GraspRequest>,
    result: Subscriber<GraspResult>,
    status: Option<Subscriber<ExecutionStatus>>,
    timing: Option<Subscriber<TrajectoryTiming>>,
    gaze: Option<Subscriber<GazeStatus>>,
    detection: Option<Subscriber<MarkerDetection>>,
    joint_commands: Option<Subscriber<JointState>>,
}

/// A mark this far inside the image is in view (the margin the demonstrations kept).
const IN_VIEW_MARGIN_PX: f64 = 15.0;

#[derive(Debug)]
struct Settings {
    count: u32,
    seed: u64,
    placement: PlacementMode,
    start_noise_rad: f64,
    table_height_offset_m: f64,
    trial_timeout: Duration,
    pause: Duration,
    startup_timeout: Duration,
}

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let settings = settings(ctx)?;
    let setups = setups(ctx, &settings)?;
    let mut wiring = open(ctx)?;
    let mut tally = Tally::default();
    let Some(first_frame_secs) = wait_for_graph(ctx, &mut wiring, settings.startup_timeout) else {
        return Ok(());
    };
    let mut tool_point = String::from("naoqi_hand");
    for setup in &setups {
        if ctx.should_stop() {
            break;
        }
        let outcome = run_trial(ctx, &mut wiring, &mut tally, setup, &settings, &mut tool_point)?;
        log_outcome(&outcome);
        tally.add(outcome);
        std::thread::sleep(settings.pause);
    }
    let report = tally.report(Conditions {
        placement: settings.placement.name().to_string(),
        start_noise_rad: settings.start_noise_rad,
        table_height_offset_m: settings.table_height_offset_m,
        seed: settings.seed,
        tool_point,
        launch_to_first_frame_secs: first_frame_secs,
    });
    tracing::info!(
        trials = report.trials,
        successes = report.successes,
        mean_error_mm = report.mean_error_mm,
        latency_p99_ms = report.latency_p99_ms,
        "experiment done"
    );
    write_run_files(ctx, &tally, &settings);
    ctx.write_report(&serde_json::to_value(&report).unwrap_or_default())
}

/// Waits until the graph is up: the gaze's first status (it reports once joint states flow) and,
/// where wired, the first detection (a frame went through the camera chain), so no request is
/// lost to a graph still starting. The other nodes said they were ready before this one started
/// (`start: after-ready`). `None` when stopped or timed out (logged); else when the first frame was
/// processed, seconds after the launch (NaN without a detection input or a launcher).
fn wait_for_graph(ctx: &Context, wiring: &mut Wiring, timeout: Duration) -> Option<f64> {
    let Some(gaze) = wiring.gaze.as_mut() else {
        std::thread::sleep(Duration::from_secs(2));
        return Some(f64::NAN);
    };
    let deadline = Instant::now() + timeout;
    let (mut gaze_heard, mut first_frame) = (false, wiring.detection.is_none().then_some(f64::NAN));
    while !ctx.should_stop() && Instant::now() < deadline {
        gaze_heard |= receive(gaze, WAIT).is_some();
        if first_frame.is_none()
            && wiring.detection.as_mut().and_then(|d| receive(d, Duration::ZERO)).is_some()
        {
            first_frame = Some(secs_since_launch(ctx));
        }
        if let (true, Some(first_frame)) = (gaze_heard, first_frame) {
            tracing::info!(
                launch_to_first_frame_secs = first_frame,
                "the gaze reports and frames flow; starting the trials"
            );
            return Some(first_frame);
        }
    }
    if !ctx.should_stop() {
        tracing::error!(
            "no gaze status or no detection within {timeout:?}: is the camera-to-gaze chain running?"
        );
    }
    None
}

fn secs_since_launch(ctx: &Context) -> f64 {
    let Some(launched) = ctx.spec().launched_unix_nanos else { return f64::NAN };
    (Time::now().as_nanos().saturating_sub(launched)) as f64 * 1e-9
}

/// What one trial has heard so far.
#[derive(Default)]
struct Heard {
    search_secs: Option<f64>,
    /// From the request to the first joint command after it.
    request_to_motion_ms: Option<f64>,
    timing: Option<TrajectoryTiming>,
    /// The executor's word on what it corrected, when it started the motion.
    corrected: bool,
}

fn run_trial(
    ctx: &Context,
    wiring: &mut Wiring,
    tally: &mut Tally,
    setup: &TrialSetup,
    settings: &Settings,
    tool_point: &mut String,
) -> Result<Outcome, NodeError> {
    wiring.scene.publish(&scene(setup, settings.start_noise_rad))?;
    std::thread::sleep(settings.pause);
    drain(wiring);
    let in_view = mark_in_view(wiring);
    let request = GraspRequest { header: Header::new(Time::now(), "torso"), trial: setup.trial };
    let requested_nanos = request.header.stamp.as_nanos();
    wiring.request.publish(&request)?;
    let deadline = Instant::now() + settings.trial_timeout;
    let mut heard = Heard::default();
    let base = Outcome { mark_in_view_at_request: in_view, ..base_outcome(setup) };
    while !ctx.should_stop() && Instant::now() < deadline {
        take_timing(wiring, tally, &mut heard);
        take_first_motion(wiring, requested_nanos, &mut heard);
        if let Some(outcome) = gaze_outcome(wiring, setup.trial, &mut heard, &base) {
            return Ok(outcome);
        }
        if let Some(status) = failed_execution(wiring, requested_nanos, &mut heard) {
            let failure = if status.state == EXECUTION_REJECTED { REJECTED } else { ABORTED };
            let arm = Some(Arm::from_code(status.arm));
            return Ok(finish(&base, &heard, arm, failure, status.reason));
        }
        if let Some(result) = receive(&mut wiring.result, WAIT).filter(|r| r.trial == setup.trial) {
            tool_point.clone_from(&result.tool_point);
            take_timing(wiring, tally, &mut heard);
            take_first_motion(wiring, requested_nanos, &mut heard);
            return Ok(judged(&base, &heard, &result));
        }
    }
    let reason = format!("no outcome within {:?}", settings.trial_timeout);
    Ok(finish(&base, &heard, None, TIMEOUT, reason))
}

fn base_outcome(setup: &TrialSetup) -> Outcome {
    Outcome {
        trial: setup.trial,
        x_m: setup.placement.x_m,
        y_m: setup.placement.y_m,
        table_height_offset_m: setup.placement.table_offset_m,
        expected_arm: setup.expected_arm.map(arm_name),
        ..Default::default()
    }
}

/// A failure with `arm` (if any moved); one with the arm a person would not use is `wrong_arm`.
fn finish(base: &Outcome, heard: &Heard, arm: Option<Arm>, failure: &str, reason: String) -> Outcome {
    let arm = arm.map(arm_name);
    let wrong = arm.is_some() && base.expected_arm.is_some() && arm != base.expected_arm;
    let (failure, reason) = if wrong {
        (WRONG_ARM, format!("{failure} with the {} arm: {reason}", arm.unwrap_or("?")))
    } else {
        (failure, reason)
    };
    Outcome { success: false, failure: Some(failure.to_string()), reason, arm, ..with_heard(base, heard) }
}

fn with_heard(base: &Outcome, heard: &Heard) -> Outcome {
    let timing = heard.timing.as_ref();
    Outcome {
        search_secs: heard.search_secs,
        request_to_motion_ms: heard.request_to_motion_ms,
        frame_to_trajectory_ms: timing.map(|t| t.frame_to_trajectory_secs * 1e3),
        clamped_values: timing.map_or(0, |t| t.clamped_values),
        projected_points: timing.map_or(0, |t| t.projected_points),
        corrected: heard.corrected,
        ..base.clone()
    }
}

/// The simulator's verdict as the trial's outcome.
fn judged(base: &Outcome, heard: &Heard, result: &GraspResult) -> Outcome {
    let finite = |v: f64| Some(v).filter(|v| v.is_finite());
    let measured = Outcome {
        hand_error_mm: finite(result.hand_error_mm),
        lateral_error_mm: finite(result.lateral_error_mm),
        vertical_error_mm: finite(result.vertical_error_mm),
        table_clearance_mm: finite(result.table_clearance_mm),
        ..with_heard(base, heard)
    };
    let arm = Arm::from_code(result.arm);
    if result.success {
        return Outcome { success: true, arm: Some(arm_name(arm)), ..measured };
    }
    let failure = if result.failure.is_empty() { TIMEOUT } else { result.failure.as_str() };
    finish(&measured, heard, Some(arm), failure, result.reason.clone())
}

/// The gaze's word on this trial: its ready view's search time, or `not_found`.
fn gaze_outcome(wiring: &mut Wiring, trial: u32, heard: &mut Heard, base: &Outcome) -> Option<Outcome> {
    let gaze = wiring.gaze.as_mut()?;
    while let Some(status) = receive(gaze, Duration::ZERO) {
        if status.trial != trial {
            continue;
        }
        if status.state == GAZE_READY {
            heard.search_secs = Some(status.elapsed_secs);
        } else if status.state == GAZE_NOT_FOUND {
            return Some(finish(base, heard, None, NOT_FOUND, status.reason));
        }
    }
    None
}

/// A rejected or aborted execution of a trajectory from a frame taken after the request; on the
/// way, whether the executor corrected the trajectory it started.
fn failed_execution(wiring: &mut Wiring, requested_nanos: u64, heard: &mut Heard) -> Option<ExecutionStatus> {
    let status = wiring.status.as_mut()?;
    while let Some(status) = receive(status, Duration::ZERO) {
        if status.header.stamp.as_nanos() < requested_nanos {
            continue;
        }
        if status.state == EXECUTION_REJECTED || status.state == EXECUTION_ABORTED {
            return Some(status);
        }
        heard.corrected |= status.state == EXECUTION_EXECUTING && status.reason.starts_with("corrected");
    }
    None
}

fn take_timing(wiring: &mut Wiring, tally: &mut Tally, heard: &mut Heard) {
    let Some(timing) = wiring.timing.as_mut() else { return };
    while let Some(t) = receive(timing, Duration::ZERO) {
        tally.add_timing(t.frame_to_trajectory_secs, t.inference_secs);
        heard.timing = Some(t);
    }
}

/// Whether the latest frame before the request showed the mark well inside the image (`None`
/// without a detection input or a detection).
fn mark_in_view(wiring: &mut Wiring) -> Option<bool> {
    let detections = wiring.detection.as_mut()?;
    let mut latest = None;
    while let Some(detection) = receive(detections, Duration::ZERO) {
        latest = Some(detection);
    }
    let d = latest?;
    let inside = |at: f64, size: u32| (IN_VIEW_MARGIN_PX..=f64::from(size) - IN_VIEW_MARGIN_PX).contains(&at);
    Some(d.found && inside(d.cx, d.image_width) && inside(d.cy, d.image_height))
}

/// The first joint command stamped after the request: the arm starts to move.
fn take_first_motion(wiring: &mut Wiring, requested_nanos: u64, heard: &mut Heard) {
    let Some(commands) = wiring.joint_commands.as_mut() else { return };
    while let Some(command) = receive(commands, Duration::ZERO) {
        let stamp_nanos = command.header.stamp.as_nanos();
        if heard.request_to_motion_ms.is_none() && stamp_nanos >= requested_nanos {
            heard.request_to_motion_ms = Some((stamp_nanos - requested_nanos) as f64 * 1e-6);
        }
    }
}

/// Drops what arrived between trials (a late verdict, an old status), so it counts for none.
fn drain(wiring: &mut Wiring) {
    while receive(&mut wiring.result, Duration::ZERO).is_some() {}
    if let Some(status) = wiring.status.as_mut() {
        while receive(status, Duration::ZERO).is_some() {}
    }
    if let Some(gaze) = wiring.gaze.as_mut() {
        while receive(gaze, Duration::ZERO).is_some() {}
    }
    if let Some(commands) = wiring.joint_commands.as_mut() {
        while receive(commands, Duration::ZERO).is_some() {}
    }
}

fn scene(setup: &TrialSetup, start_noise_rad: f64) -> SimScene {
    let cube = setup.placement.cube_centre();
    SimScene {
        header: Header::new(Time::now(), "torso"),
        trial: setup.trial,
        torso_from_cube: Point { x: cube.x, y: cube.y, z: cube.z },
        table_height_offset_m: setup.placement.table_offset_m,
        start_noise_rad,
    }
}

fn log_outcome(outcome: &Outcome) {
    let (x_m, y_m) = (outcome.x_m, outcome.y_m);
    let error_mm = outcome.hand_error_mm.unwrap_or(f64::NAN);
    if outcome.success {
        tracing::info!(trial = outcome.trial, x_m, y_m, arm = ?outcome.arm, error_mm, "success");
    } else {
        let failure = outcome.failure.as_deref().unwrap_or("");
        tracing::warn!(trial = outcome.trial, x_m, y_m, arm = ?outcome.arm, error_mm, failure, reason = %outcome.reason, "failure");
    }
}

/// `trials.jsonl` and `success_map.png` beside the report; without a run folder, nothing.
fn write_run_files(ctx: &Context, tally: &Tally, settings: &Settings) {
    let Some(dir) = ctx.spec().report.as_ref().and_then(|p| p.parent()).map(PathBuf::from) else { return };
    let lines = dir.join("trials.jsonl");
    let written = std::fs::File::create(&lines).and_then(|mut file| {
        tally
            .outcomes()
            .iter()
            .try_for_each(|o| writeln!(file, "{}", serde_json::to_string(o).unwrap_or_default()))
    });
    match written {
        Ok(()) => tracing::info!(path = %lines.display(), "per-trial outcomes written"),
        Err(err) => tracing::error!("cannot write {}: {err}", lines.display()),
    }
    let title = format!(
        "{} placements, start noise {} rad, table {:+.0} mm: {} of {} grasped",
        settings.placement.name(),
        settings.start_noise_rad,
        settings.table_height_offset_m * 1000.0,
        tally.outcomes().iter().filter(|o| o.success).count(),
        tally.outcomes().len()
    );
    let map = dir.join("success_map.png");
    match draw_success_map(&map, tally.outcomes(), &title) {
        Ok(()) => tracing::info!(path = %map.display(), "success map drawn"),
        Err(err) => tracing::error!("{err}"),
    }
}

fn open(ctx: &Context) -> Result<Wiring, NodeError> {
    Ok(Wiring {
        scene: ctx.output("scene")?,
        request: ctx.output("grasp_request")?,
        result: ctx.input("grasp_result")?,
        status: ctx.optional_input("status")?,
        timing: ctx.optional_input("timing")?,
        gaze: ctx.optional_input("gaze")?,
        detection: ctx.optional_input("detection")?,
        joint_commands: ctx.optional_input("joint_commands")?,
    })
}

fn settings(ctx: &Context) -> Result<Settings, NodeError> {
    let secs = |name: &str, default: f64| -> Result<Duration, NodeError> {
        Ok(Duration::from_secs_f64(ctx.param_or::<f64>(name, default)?.max(0.0)))
    };
    let placement: String = ctx.param_or("placement", "random".to_string())?;
    let placement = placement.parse().map_err(|err: crate::setup::UnknownPlacement| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter placement: {err}"),
    })?;
    Ok(Settings {
        count: ctx.param_or("count", 20)?,
        seed: ctx.param_or("seed", 0)?,
        placement,
        start_noise_rad: ctx.param_or("start_noise_rad", 0.2)?,
        table_height_offset_m: ctx.param_or("table_height_offset_m", 0.0)?,
        trial_timeout: secs("trial_timeout_secs", 25.0)?,
        pause: secs("pause_secs", 0.3)?,
        startup_timeout: secs("startup_timeout_secs", 60.0)?,
    })
}

fn setups(ctx: &Context, settings: &Settings) -> Result<Vec<TrialSetup>, NodeError> {
    let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
    let pepper = Pepper::load(&urdf).map_err(|err| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter urdf: {err}"),
    })?;
    Ok(plan_trials(
        &pepper,
        settings.placement,
        settings.count,
        settings.seed,
        settings.table_height_offset_m,
    ))
}
