//! The `trials` node program (ports and parameters in the crate docs).

use crate::{plan_trials, Outcome, PlacementMode, Tally, TrialSetup};
use graspflow_robot::{default_urdf, Arm, Pepper};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::geometry_msgs::Point;
use graspflow_schemas::graspflow_msgs::{
    ExecutionStatus, GraspRequest, GraspResult, TrajectoryTiming, EXECUTION_ABORTED, EXECUTION_REJECTED,
};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{
    receive, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger,
};
use graspflow_transport::{Publisher, Subscriber};
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "trials",
    summary: "run N grasp trials (cube placement, head), collect outcomes and latency, report",
    params: &[
        ParamInfo::new("count", ParamKind::Count, "number of trials (20)"),
        ParamInfo::new("seed", ParamKind::Count, "seed of placements and head orientations (0)"),
        ParamInfo::new("placement", ParamKind::String, "random | grid (random)"),
        ParamInfo::new("trial_timeout_secs", ParamKind::PositiveNumber, "a trial without outcome fails (15)"),
        ParamInfo::new("pause_secs", ParamKind::Number, "between trials (0.3)"),
        ParamInfo::new("startup_timeout_secs", ParamKind::PositiveNumber, "wait for the graph (60)"),
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "grasp_result", msg_type: Some(GraspResult::TYPE_NAME) },
        PortInfo { name: "status", msg_type: Some(ExecutionStatus::TYPE_NAME) },
        PortInfo { name: "timing", msg_type: Some(TrajectoryTiming::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[PortInfo { name: "grasp_request", msg_type: Some(GraspRequest::TYPE_NAME) }]),
    trigger: Trigger::Clock,
};

const WAIT: Duration = Duration::from_millis(10);

struct Wiring {
    request: Publisher<GraspRequest>,
    result: Subscriber<GraspResult>,
    status: Option<Subscriber<ExecutionStatus>>,
    timing: Option<Subscriber<TrajectoryTiming>>,
}

#[derive(Debug)]
struct Settings {
    count: u32,
    seed: u64,
    placement: String,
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
    if !wait_for_graph(ctx, &mut wiring, &mut tally, settings.startup_timeout) {
        return Ok(());
    }
    let mut tool_point = String::from("naoqi_hand");
    for setup in &setups {
        if ctx.should_stop() {
            break;
        }
        let outcome =
            run_trial(ctx, &mut wiring, &mut tally, setup, settings.trial_timeout, &mut tool_point)?;
        log_outcome(&outcome, setup);
        tally.add(outcome, (setup.placement.x_m, setup.placement.y_m));
        collect_for(&mut wiring, &mut tally, settings.pause);
    }
    let report = tally.report(&settings.placement, settings.seed, &tool_point);
    tracing::info!(
        trials = report.trials,
        successes = report.successes,
        mean_error_mm = report.mean_error_mm,
        latency_p99_ms = report.latency_p99_ms,
        "experiment done"
    );
    ctx.write_report(&serde_json::to_value(&report).unwrap_or_default())
}

/// Waits until trajectories flow (the first timing message), so no request is lost to a graph
/// still starting; false when stopped or timed out (logged).
fn wait_for_graph(ctx: &Context, wiring: &mut Wiring, tally: &mut Tally, timeout: Duration) -> bool {
    let Some(timing) = wiring.timing.as_mut() else {
        std::thread::sleep(Duration::from_secs(2));
        return true;
    };
    let deadline = Instant::now() + timeout;
    while !ctx.should_stop() && Instant::now() < deadline {
        if let Some(first) = receive(timing, WAIT) {
            tally.add_timing(first.frame_to_trajectory_secs, first.inference_secs);
            tracing::info!("trajectories are flowing; starting the trials");
            return true;
        }
    }
    if !ctx.should_stop() {
        tracing::error!("no trajectory timing within {timeout:?}: is the camera-to-generator chain running?");
    }
    false
}

fn run_trial(
    ctx: &Context,
    wiring: &mut Wiring,
    tally: &mut Tally,
    setup: &TrialSetup,
    timeout: Duration,
    tool_point: &mut String,
) -> Result<Outcome, NodeError> {
    let request = request(setup);
    let requested_nanos = request.header.stamp.as_nanos();
    wiring.request.publish(&request)?;
    let deadline = Instant::now() + timeout;
    let base = Outcome {
        trial: setup.trial,
        success: false,
        arm: None,
        expected_arm: setup.expected_arm,
        hand_error_mm: None,
        reason: String::new(),
    };
    while !ctx.should_stop() && Instant::now() < deadline {
        collect_for(wiring, tally, Duration::ZERO);
        if let Some(status) = failed_execution(wiring, requested_nanos) {
            if status.state == EXECUTION_REJECTED {
                tally.rejected += 1;
            } else {
                tally.aborted += 1;
            }
            let reason = format!("{}: {}", status.state, status.reason);
            return Ok(Outcome { arm: Some(Arm::from_code(status.arm)), reason, ..base });
        }
        if let Some(result) = receive(&mut wiring.result, WAIT).filter(|r| r.trial == setup.trial) {
            tool_point.clone_from(&result.tool_point);
            let hand_error_mm = Some(result.hand_error_mm).filter(|e| e.is_finite());
            let arm = hand_error_mm.map(|_| Arm::from_code(result.arm));
            return Ok(Outcome {
                success: result.success,
                arm,
                hand_error_mm,
                reason: result.reason,
                ..base
            });
        }
    }
    tally.timed_out += 1;
    Ok(Outcome { reason: format!("no outcome within {timeout:?}"), ..base })
}

/// A rejected or aborted execution of a trajectory from a frame taken after the request.
fn failed_execution(wiring: &mut Wiring, requested_nanos: u64) -> Option<ExecutionStatus> {
    let status = wiring.status.as_mut()?;
    while let Some(status) = receive(status, Duration::ZERO) {
        let failed = status.state == EXECUTION_REJECTED || status.state == EXECUTION_ABORTED;
        if failed && status.header.stamp.as_nanos() >= requested_nanos {
            return Some(status);
        }
    }
    None
}

/// Takes in timing messages for `span` (at least once).
fn collect_for(wiring: &mut Wiring, tally: &mut Tally, span: Duration) {
    let deadline = Instant::now() + span;
    loop {
        if let Some(timing) = wiring.timing.as_mut() {
            while let Some(t) = receive(timing, Duration::ZERO) {
                tally.add_timing(t.frame_to_trajectory_secs, t.inference_secs);
            }
        }
        if Instant::now() >= deadline {
            return;
        }
        std::thread::sleep(WAIT.min(deadline.saturating_duration_since(Instant::now())));
    }
}

fn request(setup: &TrialSetup) -> GraspRequest {
    let cube = setup.placement.cube_centre();
    GraspRequest {
        header: Header::new(Time::now(), "torso"),
        trial: setup.trial,
        torso_from_cube: Point { x: cube.x, y: cube.y, z: cube.z },
        head_pitch: setup.head_pitch_rad,
        head_yaw: setup.head_yaw_rad,
    }
}

fn log_outcome(outcome: &Outcome, setup: &TrialSetup) {
    let (x_m, y_m) = (setup.placement.x_m, setup.placement.y_m);
    let error_mm = outcome.hand_error_mm.unwrap_or(f64::NAN);
    if outcome.success {
        tracing::info!(trial = outcome.trial, x_m, y_m, arm = ?outcome.arm, error_mm, "success");
    } else {
        tracing::warn!(trial = outcome.trial, x_m, y_m, arm = ?outcome.arm, error_mm, reason = %outcome.reason, "failure");
    }
}

fn open(ctx: &Context) -> Result<Wiring, NodeError> {
    Ok(Wiring {
        request: ctx.output("grasp_request")?,
        result: ctx.input("grasp_result")?,
        status: ctx.has_input("status").then(|| ctx.input("status")).transpose()?,
        timing: ctx.has_input("timing").then(|| ctx.input("timing")).transpose()?,
    })
}

fn settings(ctx: &Context) -> Result<Settings, NodeError> {
    let secs = |name: &str, default: f64| -> Result<Duration, NodeError> {
        Ok(Duration::from_secs_f64(ctx.param_or::<f64>(name, default)?.max(0.0)))
    };
    Ok(Settings {
        count: ctx.param_or("count", 20)?,
        seed: ctx.param_or("seed", 0)?,
        placement: ctx.param_or("placement", "random".to_string())?,
        trial_timeout: secs("trial_timeout_secs", 15.0)?,
        pause: secs("pause_secs", 0.3)?,
        startup_timeout: secs("startup_timeout_secs", 60.0)?,
    })
}

fn setups(ctx: &Context, settings: &Settings) -> Result<Vec<TrialSetup>, NodeError> {
    let fail = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let mode: PlacementMode =
        settings.placement.parse().map_err(|err: String| fail(format!("parameter placement: {err}")))?;
    let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
    let pepper = Pepper::load(&urdf).map_err(|err| fail(format!("parameter urdf: {err}")))?;
    plan_trials(&pepper, mode, settings.count, settings.seed).map_err(|err| fail(err.to_string()))
}
