//! The `gaze` node program (ports and parameters in the crate docs).

use crate::{Gaze, GazeConfig, GazeOutput, HeadAngles, HeadLimits};
use graspflow_naoqi::{backend_from_params, NaoqiSidecar};
use graspflow_robot::{default_urdf, Pepper};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{GazeStatus, GraspRequest, MarkerDetection, GAZE_IDLE};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{
    receive, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger,
};
use graspflow_transport::{InputWait, Publisher, Subscriber};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Pepper's head limits (the facts file): what a pipeline may ask the gaze to search within.
const YAW_LIMITS: ParamKind = ParamKind::Range(-2.08567, 2.08567);
const PITCH_LIMITS: ParamKind = ParamKind::Range(-0.706858, 0.637045);

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "gaze",
    summary: "find the mark with the head, turn to it, publish the view taken with the head at rest",
    params: &[
        ParamInfo::new(
            "target_cx_px",
            ParamKind::Number,
            "where the head brings a mark it turns to, column (160)",
        ),
        ParamInfo::new(
            "target_cy_px",
            ParamKind::Number,
            "where the head brings a mark it turns to, row (120)",
        ),
        ParamInfo::new(
            "tolerance_px",
            ParamKind::PositiveNumber,
            "ready with the mark this near the target (unset: anywhere edge_margin_px inside)",
        ),
        ParamInfo::new(
            "edge_margin_px",
            ParamKind::PositiveNumber,
            "a ready view's mark this far inside (15)",
        ),
        ParamInfo::new(
            "confirm_frames",
            ParamKind::Count,
            "consecutive sightings before a view is ready (3)",
        ),
        ParamInfo::new(
            "lost_frames",
            ParamKind::Count,
            "misses while turning to the mark that restart the search (4)",
        ),
        ParamInfo::new("dwell_frames", ParamKind::Count, "frames looked at near each scan view (1)"),
        ParamInfo::new("search_budget_secs", ParamKind::PositiveNumber, "not_found after (8)"),
        ParamInfo::new("settle_secs", ParamKind::PositiveNumber, "the head at rest over this window (0.1)"),
        ParamInfo::new(
            "settle_tolerance_rad",
            ParamKind::PositiveNumber,
            "readings of the window within (0.006)",
        ),
        ParamInfo::new(
            "settle_speed_rad_per_s",
            ParamKind::PositiveNumber,
            "the head turning slower than this (0.05)",
        ),
        ParamInfo::new("yaw_min_rad", YAW_LIMITS, "search and servo range (-0.6)"),
        ParamInfo::new("yaw_max_rad", YAW_LIMITS, "search and servo range (0.6)"),
        ParamInfo::new("pitch_min_rad", PITCH_LIMITS, "search and servo range (-0.3)"),
        ParamInfo::new("pitch_max_rad", PITCH_LIMITS, "search and servo range (0.5)"),
        ParamInfo::new("speed_fraction", ParamKind::Range(0.01, 1.0), "share of the head's top speed (0.6)"),
        ParamInfo::new(
            "servo_gain",
            ParamKind::Range(0.05, 1.0),
            "share of the error corrected per step (0.9)",
        ),
        ParamInfo::new(
            "hold_half_width_px",
            ParamKind::Range(0.0, 160.0),
            "a turn brings the mark this near the target, column (110)",
        ),
        ParamInfo::new(
            "hold_half_height_px",
            ParamKind::Range(0.0, 120.0),
            "a turn brings the mark this near the target, row (75)",
        ),
        ParamInfo::new("command_rate_hz", ParamKind::PositiveNumber, "head set-points per second (50)"),
        ParamInfo::new("backend", ParamKind::String, "topic | naoqi (topic)"),
        ParamInfo::new(
            "naoqi_sidecar",
            ParamKind::String,
            "the NAOqi sidecar's unix socket (/tmp/graspflow-naoqi/sidecar.sock)",
        ),
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "request", msg_type: Some(GraspRequest::TYPE_NAME) },
        PortInfo { name: "detection", msg_type: Some(MarkerDetection::TYPE_NAME) },
        PortInfo { name: "joint_states", msg_type: Some(JointState::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "head_commands", msg_type: Some(JointState::TYPE_NAME) },
        PortInfo { name: "ready", msg_type: Some(MarkerDetection::TYPE_NAME) },
        PortInfo { name: "status", msg_type: Some(GazeStatus::TYPE_NAME) },
    ]),
    trigger: Trigger::Clock,
};

const HEARTBEAT: Duration = Duration::from_millis(500);

struct Wiring {
    request: Subscriber<GraspRequest>,
    detection: Subscriber<MarkerDetection>,
    joint_states: Subscriber<JointState>,
    head_commands: Publisher<JointState>,
    ready: Publisher<MarkerDetection>,
    status: Publisher<GazeStatus>,
    naoqi: Option<NaoqiSidecar>,
    speed_fraction: f64,
    /// One wait over all the inputs.
    arrivals: InputWait,
}

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let mut wiring = open(ctx)?;
    let config = config(ctx)?;
    let mut gaze = Gaze::new(config, limits(ctx)?);
    let period = Duration::from_secs_f64(1.0 / ctx.param_or::<f64>("command_rate_hz", 50.0)?);
    let (mut next_tick, mut next_beat) = (Instant::now(), Instant::now());
    let mut flowing = false;
    while !ctx.should_stop() {
        let mut outputs = Vec::new();
        while let Some(detection) = receive(&mut wiring.detection, Duration::ZERO) {
            take_states(&mut gaze, &mut wiring, &mut flowing);
            outputs.extend(gaze.on_detection(&detection));
        }
        take_states(&mut gaze, &mut wiring, &mut flowing);
        while let Some(request) = receive(&mut wiring.request, Duration::ZERO) {
            tracing::info!(trial = request.trial, "grasp requested: looking for the mark");
            outputs.extend(gaze.on_request(request.trial, now_secs()));
        }
        if Instant::now() >= next_tick {
            next_tick += period;
            outputs.extend(tick(&mut gaze));
        }
        if flowing && gaze.is_idle() && Instant::now() >= next_beat {
            next_beat = Instant::now() + HEARTBEAT;
            wiring.status.publish(&idle())?;
        }
        publish(&mut gaze, &mut wiring, outputs)?;
        // A detection, a joint state or a request ends the wait: each is taken when it comes.
        wiring.arrivals.wait(next_tick);
    }
    Ok(())
}

fn take_states(gaze: &mut Gaze, wiring: &mut Wiring, flowing: &mut bool) {
    while let Some(state) = receive(&mut wiring.joint_states, Duration::ZERO) {
        gaze.on_joint_state(&state);
        *flowing = true;
    }
}

fn tick(gaze: &mut Gaze) -> Vec<GazeOutput> {
    let now = now_secs();
    gaze.tick(now).unwrap_or_else(|refused| {
        tracing::error!("head command refused: {refused}");
        gaze.abandon(now, &format!("head command refused: {refused}"))
    })
}

fn publish(gaze: &mut Gaze, wiring: &mut Wiring, outputs: Vec<GazeOutput>) -> Result<(), NodeError> {
    for output in outputs {
        match output {
            GazeOutput::Command(angles) => {
                wiring.head_commands.publish(&head_command(angles))?;
                if let Some(Err(err)) = wiring
                    .naoqi
                    .as_mut()
                    .map(|robot| robot.set_angles(&HEAD, &[angles.0, angles.1], wiring.speed_fraction))
                {
                    let reason = format!("the robot did not take the head command: {err}");
                    tracing::error!("{reason}");
                    for status in gaze.abandon(now_secs(), &reason) {
                        if let GazeOutput::Status(status) = status {
                            wiring.status.publish(&status)?;
                        }
                    }
                }
            }
            GazeOutput::Ready(detection) => wiring.ready.publish(&detection)?,
            GazeOutput::Status(status) => {
                tracing::info!(state = %status.state, elapsed_secs = status.elapsed_secs, reason = %status.reason, "gaze");
                wiring.status.publish(&status)?;
            }
        }
    }
    Ok(())
}

const HEAD: [&str; 2] = ["HeadYaw", "HeadPitch"];

fn head_command((yaw, pitch): HeadAngles) -> JointState {
    JointState {
        header: Header::new(Time::now(), "torso"),
        name: HEAD.map(String::from).to_vec(),
        position: vec![yaw, pitch],
        ..Default::default()
    }
}

fn idle() -> GazeStatus {
    GazeStatus {
        header: Header::new(Time::now(), ""),
        state: GAZE_IDLE.to_string(),
        cx: f64::NAN,
        cy: f64::NAN,
        head_yaw: f64::NAN,
        head_pitch: f64::NAN,
        ..Default::default()
    }
}

fn now_secs() -> f64 {
    Time::now().as_nanos() as f64 * 1e-9
}

fn open(ctx: &Context) -> Result<Wiring, NodeError> {
    let request: Subscriber<GraspRequest> = ctx.input("request")?;
    let detection: Subscriber<MarkerDetection> = ctx.input("detection")?;
    let joint_states: Subscriber<JointState> = ctx.input("joint_states")?;
    let arrivals = ctx.input_wait(&[request.raw(), detection.raw(), joint_states.raw()])?;
    Ok(Wiring {
        request,
        detection,
        joint_states,
        arrivals,
        head_commands: ctx.output("head_commands")?,
        ready: ctx.output("ready")?,
        status: ctx.output("status")?,
        naoqi: backend_from_params(ctx)?,
        speed_fraction: ctx.param_or("speed_fraction", GazeConfig::default().speed_fraction)?,
    })
}

fn limits(ctx: &Context) -> Result<HeadLimits, NodeError> {
    let fail = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
    let pepper = Pepper::load(&urdf).map_err(|err| fail(format!("parameter urdf: {err}")))?;
    HeadLimits::of(&pepper)
        .ok_or_else(|| fail(format!("{}: HeadYaw or HeadPitch is missing", urdf.display())))
}

fn config(ctx: &Context) -> Result<GazeConfig, NodeError> {
    let d = GazeConfig::default();
    let config = GazeConfig {
        target_px: (
            ctx.param_or("target_cx_px", d.target_px.0)?,
            ctx.param_or("target_cy_px", d.target_px.1)?,
        ),
        tolerance_px: ctx.param_or("tolerance_px", d.tolerance_px)?,
        edge_margin_px: ctx.param_or("edge_margin_px", d.edge_margin_px)?,
        confirm_frames: ctx.param_or("confirm_frames", d.confirm_frames)?,
        lost_frames: ctx.param_or("lost_frames", d.lost_frames)?,
        dwell_frames: ctx.param_or("dwell_frames", d.dwell_frames)?,
        search_budget_secs: ctx.param_or("search_budget_secs", d.search_budget_secs)?,
        settle_secs: ctx.param_or("settle_secs", d.settle_secs)?,
        settle_tolerance_rad: ctx.param_or("settle_tolerance_rad", d.settle_tolerance_rad)?,
        settle_speed_rad_per_s: ctx.param_or("settle_speed_rad_per_s", d.settle_speed_rad_per_s)?,
        yaw_range_rad: (
            ctx.param_or("yaw_min_rad", d.yaw_range_rad.0)?,
            ctx.param_or("yaw_max_rad", d.yaw_range_rad.1)?,
        ),
        pitch_range_rad: (
            ctx.param_or("pitch_min_rad", d.pitch_range_rad.0)?,
            ctx.param_or("pitch_max_rad", d.pitch_range_rad.1)?,
        ),
        speed_fraction: ctx.param_or("speed_fraction", d.speed_fraction)?,
        servo_gain: ctx.param_or("servo_gain", d.servo_gain)?,
        hold_box_px: (
            ctx.param_or("hold_half_width_px", d.hold_box_px.0)?,
            ctx.param_or("hold_half_height_px", d.hold_box_px.1)?,
        ),
        ..d
    };
    if config.yaw_range_rad.0 > config.yaw_range_rad.1 || config.pitch_range_rad.0 > config.pitch_range_rad.1
    {
        return Err(NodeError::Failed {
            node: ctx.id().to_string(),
            message: "parameters yaw_min_rad/yaw_max_rad or pitch_min_rad/pitch_max_rad: the minimum is above the maximum".into(),
        });
    }
    Ok(config)
}
