//! The `executor` node program (ports and parameters in the crate docs).

use crate::{ArmLimits, Executor, ExecutorConfig, Output, TableGuard, TableScene, ValidationConfig};
use graspflow_naoqi::{backend_from_params, NaoqiSidecar};
use graspflow_robot::{default_urdf, Pepper};
use graspflow_schemas::graspflow_msgs::{ExecutionStatus, GraspRequest};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Bool;
use graspflow_schemas::trajectory_msgs::JointTrajectory;
use graspflow_schemas::Message;
use graspflow_sdk::{
    receive, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger,
};
use graspflow_transport::{InputWait, Publisher, Subscriber};
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "executor",
    summary: "validate joint trajectories and execute them safely: tolerances, e-stop, watchdog",
    params: &[
        ParamInfo::new("control_rate_hz", ParamKind::PositiveNumber, "set-points per second (50)"),
        ParamInfo::new("path_tolerance_rad", ParamKind::PositiveNumber, "largest tracking error (0.25)"),
        ParamInfo::new("goal_tolerance_rad", ParamKind::PositiveNumber, "goal reached within (0.05)"),
        ParamInfo::new("goal_time_secs", ParamKind::PositiveNumber, "time allowed to reach the goal (1.0)"),
        ParamInfo::new("watchdog_secs", ParamKind::PositiveNumber, "joint-state silence that stops (0.1)"),
        ParamInfo::new("start_tolerance_rad", ParamKind::PositiveNumber, "start to measured state (0.1)"),
        ParamInfo::new("max_acceleration_rad_per_s2", ParamKind::PositiveNumber, "per joint (40)"),
        ParamInfo::new("settle_secs", ParamKind::Number, "request to usable frame (0.5)"),
        ParamInfo::new(
            "close_hand_to",
            ParamKind::Number,
            "after the goal, close the hand to (none: no grasp)",
        ),
        ParamInfo::new("close_secs", ParamKind::PositiveNumber, "time the hand takes to close (0.6)"),
        ParamInfo::new(
            "grip_secs",
            ParamKind::Range(0.0, 10.0),
            "closed hand held still before the lift (0)",
        ),
        ParamInfo::new(
            "lift_rad",
            ParamKind::Number,
            "after closing, pitch the shoulder up by this (0: no lift)",
        ),
        ParamInfo::new("lift_secs", ParamKind::PositiveNumber, "duration of the lift (1.0)"),
        ParamInfo::new(
            "max_correction_rad",
            ParamKind::Number,
            "largest excursion past a limit corrected, not refused (0.05)",
        ),
        ParamInfo::new(
            "table_top_z_m",
            ParamKind::Number,
            "table top height, torso frame (none: no table check)",
        ),
        ParamInfo::new("table_x_m", ParamKind::Interval, "table extent forward, torso frame [near, far]"),
        ParamInfo::new("table_y_m", ParamKind::Interval, "table extent sideways, torso frame [right, left]"),
        ParamInfo::new(
            "table_margin_m",
            ParamKind::PositiveNumber,
            "nearest a link may come to the table (0.003)",
        ),
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
        ParamInfo::new("backend", ParamKind::String, "topic (set-points on joint_commands) | naoqi (topic)"),
        ParamInfo::new(
            "naoqi_sidecar",
            ParamKind::String,
            "the NAOqi sidecar's unix socket (/tmp/graspflow-naoqi/sidecar.sock)",
        ),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "trajectory", msg_type: Some(JointTrajectory::TYPE_NAME) },
        PortInfo { name: "joint_states", msg_type: Some(JointState::TYPE_NAME) },
        PortInfo { name: "estop", msg_type: Some(Bool::TYPE_NAME) },
        PortInfo { name: "grasp_request", msg_type: Some(GraspRequest::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "joint_commands", msg_type: Some(JointState::TYPE_NAME) },
        PortInfo { name: "status", msg_type: Some(ExecutionStatus::TYPE_NAME) },
    ]),
    trigger: Trigger::Clock,
};

struct Wiring {
    trajectory: Subscriber<JointTrajectory>,
    joint_states: Subscriber<JointState>,
    estop: Option<Subscriber<Bool>>,
    grasp_request: Option<Subscriber<GraspRequest>>,
    joint_commands: Publisher<JointState>,
    status: Publisher<ExecutionStatus>,
    /// With `backend: naoqi`, the robot runs whole trajectories; set-points are still published.
    naoqi: Option<NaoqiSidecar>,
    /// One wait over all the inputs.
    arrivals: InputWait,
    /// The frame stamp of a trajectory that has just started, until its first set-point is
    /// published (noted in the hop trace as that frame's: the run's motion latency).
    first_setpoint_of: Option<i64>,
}

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let mut wiring = open(ctx)?;
    let (limits, pepper) = limits(ctx)?;
    let mut executor = Executor::new(limits, config(ctx, wiring.grasp_request.is_some())?);
    match table_scene(ctx)? {
        Some(scene) => executor = executor.with_table(TableGuard { pepper, scene }),
        None => tracing::warn!(
            "node {}: no table described (table_top_z_m, table_x_m, table_y_m): nothing keeps the arm off the table",
            ctx.id()
        ),
    }
    let period = Duration::from_secs_f64(1.0 / ctx.param_or::<f64>("control_rate_hz", 50.0)?);
    let clock = Instant::now();
    let mut next_tick = clock;
    while !ctx.should_stop() {
        let outputs = step(&mut executor, &mut wiring, clock);
        publish(&mut executor, &mut wiring, outputs)?;
        if Instant::now() >= next_tick {
            next_tick += period;
            let outputs = executor.tick(clock.elapsed().as_secs_f64());
            publish(&mut executor, &mut wiring, outputs)?;
        } else {
            // Whatever arrives (or arrived while the inputs were taken) ends the wait at once:
            // a trajectory or an e-stop is handled when it comes, not at the next tick.
            wiring.arrivals.wait(next_tick);
        }
    }
    Ok(())
}

/// Takes in whatever has arrived, most urgent first.
fn step(executor: &mut Executor, wiring: &mut Wiring, clock: Instant) -> Vec<Output> {
    let now = || clock.elapsed().as_secs_f64();
    let mut outputs = Vec::new();
    while let Some(signal) = wiring.estop.as_mut().and_then(|estop| receive(estop, Duration::ZERO)) {
        outputs.extend(executor.on_estop(signal.data));
    }
    while let Some(state) = receive(&mut wiring.joint_states, Duration::ZERO) {
        outputs.extend(executor.on_joint_state(now(), state));
    }
    while let Some(request) = wiring.grasp_request.as_mut().and_then(|r| receive(r, Duration::ZERO)) {
        executor.on_request(request.header.stamp);
    }
    while let Some(trajectory) = receive(&mut wiring.trajectory, Duration::ZERO) {
        let started = executor.on_trajectory(now(), &trajectory);
        if started.iter().any(|o| matches!(o, Output::Start(_))) {
            wiring.first_setpoint_of = Some(trajectory.header.stamp.as_nanos() as i64);
        }
        outputs.extend(started);
    }
    outputs
}

fn publish(executor: &mut Executor, wiring: &mut Wiring, outputs: Vec<Output>) -> Result<(), NodeError> {
    let mut pending = std::collections::VecDeque::from(outputs);
    while let Some(output) = pending.pop_front() {
        match output {
            Output::Command(command) => match wiring.first_setpoint_of.take() {
                Some(frame_stamp_nanos) => {
                    wiring.joint_commands.publish_for_frame(&command, frame_stamp_nanos)?
                }
                None => wiring.joint_commands.publish(&command)?,
            },
            Output::Status(status) => {
                tracing::info!(state = %status.state, reason = %status.reason, "execution");
                wiring.status.publish(&status)?;
            }
            Output::Start(plan) => {
                if let Some(Err(err)) = wiring
                    .naoqi
                    .as_mut()
                    .map(|robot| robot.execute(&plan.joint_names, &plan.times_secs, &plan.positions))
                {
                    pending.extend(executor.abort(err.to_string()));
                }
            }
            Output::Stop(names) => {
                if let Some(Err(err)) = wiring.naoqi.as_mut().map(|robot| robot.stop(&names)) {
                    tracing::error!("the robot did not take the stop: {err}");
                }
            }
        }
    }
    Ok(())
}

fn open(ctx: &Context) -> Result<Wiring, NodeError> {
    let trajectory: Subscriber<JointTrajectory> = ctx.input("trajectory")?;
    let joint_states: Subscriber<JointState> = ctx.input("joint_states")?;
    let estop: Option<Subscriber<Bool>> = ctx.optional_input("estop")?;
    let grasp_request: Option<Subscriber<GraspRequest>> = ctx.optional_input("grasp_request")?;
    let mut inputs = vec![trajectory.raw(), joint_states.raw()];
    inputs.extend(estop.iter().map(Subscriber::raw));
    inputs.extend(grasp_request.iter().map(Subscriber::raw));
    let arrivals = ctx.input_wait(&inputs)?;
    Ok(Wiring {
        trajectory,
        joint_states,
        estop,
        grasp_request,
        joint_commands: ctx.output("joint_commands")?,
        status: ctx.output("status")?,
        naoqi: backend_from_params(ctx)?,
        arrivals,
        first_setpoint_of: None,
    })
}

fn limits(ctx: &Context) -> Result<([ArmLimits; 2], Pepper), NodeError> {
    let fail = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
    let pepper = Pepper::load(&urdf).map_err(|err| fail(format!("parameter urdf: {err}")))?;
    let limits = ArmLimits::both(&pepper)
        .ok_or_else(|| fail(format!("{}: an arm joint is missing", urdf.display())))?;
    Ok((limits, pepper))
}

/// The table from the parameters: all three of its parameters, or none.
fn table_scene(ctx: &Context) -> Result<Option<TableScene>, NodeError> {
    let top: Option<f64> = ctx.param_or("table_top_z_m", None)?;
    let x: Option<[f64; 2]> = ctx.param_or("table_x_m", None)?;
    let y: Option<[f64; 2]> = ctx.param_or("table_y_m", None)?;
    let margin_m = ctx.param_or("table_margin_m", 0.003)?;
    match (top, x, y) {
        (Some(top_z_m), Some(x), Some(y)) => {
            Ok(Some(TableScene { top_z_m, x_m: (x[0], x[1]), y_m: (y[0], y[1]), margin_m }))
        }
        (None, None, None) => Ok(None),
        _ => Err(NodeError::Failed {
            node: ctx.id().to_string(),
            message: "a table needs all of table_top_z_m, table_x_m and table_y_m".into(),
        }),
    }
}

fn config(ctx: &Context, require_request: bool) -> Result<ExecutorConfig, NodeError> {
    let d = ExecutorConfig::default();
    let v = d.validation;
    Ok(ExecutorConfig {
        validation: ValidationConfig {
            start_tolerance_rad: ctx.param_or("start_tolerance_rad", v.start_tolerance_rad)?,
            max_acceleration_rad_per_s2: ctx
                .param_or("max_acceleration_rad_per_s2", v.max_acceleration_rad_per_s2)?,
            max_correction_rad: ctx.param_or("max_correction_rad", v.max_correction_rad)?,
        },
        path_tolerance_rad: ctx.param_or("path_tolerance_rad", d.path_tolerance_rad)?,
        goal_tolerance_rad: ctx.param_or("goal_tolerance_rad", d.goal_tolerance_rad)?,
        goal_time_secs: ctx.param_or("goal_time_secs", d.goal_time_secs)?,
        watchdog_secs: ctx.param_or("watchdog_secs", d.watchdog_secs)?,
        settle_secs: ctx.param_or("settle_secs", d.settle_secs)?,
        require_request,
        close_hand_to: ctx.param_or("close_hand_to", d.close_hand_to)?,
        close_secs: ctx.param_or("close_secs", d.close_secs)?,
        grip_secs: ctx.param_or("grip_secs", d.grip_secs)?,
        lift_rad: ctx.param_or("lift_rad", d.lift_rad)?,
        lift_secs: ctx.param_or("lift_secs", d.lift_secs)?,
    })
}
