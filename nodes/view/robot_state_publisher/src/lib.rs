//! **`robot_state_publisher`** (as ROS 2's): the robot model and its transform tree.
//! - Subscribes to `joint_states` (`sensor_msgs/msg/JointState`).
//! - Publishes `tf` (`tf2_msgs/msg/TFMessage`: every movable joint of the URDF, parent link to
//!   child link, stamped with the joint state's stamp; joints the state does not name at zero),
//!   `tf_static` (the fixed joints) and `robot_description` (`std_msgs/msg/String`: the URDF,
//!   with a stick figure of primitive visuals added so a 3D panel draws the arm). zenoh keeps no
//!   history, so the last two are latched by publishing them again every `latch_secs`.
//! - Parameters (defaults): `urdf` (the committed Pepper), `max_rate_hz` (30: joint states
//!   beyond this rate are dropped, not queued), `latch_secs` (1.0), `stick_figure` (true).
//!
//! It only reads what the graph already publishes; no robot-side node reads what it writes.

use graspflow_robot::visuals::with_stick_visuals;
use graspflow_robot::{default_urdf, Description};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::StringMsg;
use graspflow_schemas::tf2_msgs::TFMessage;
use graspflow_schemas::Message;
use graspflow_sdk::{
    publish_if_wired, receive, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo,
    Trigger,
};
use graspflow_transport::Publisher;
use graspflow_visualization::TfTree;
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "robot_state_publisher",
    summary: "the robot's transform tree (/tf, /tf_static) from joint states, and its URDF",
    params: &[
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
        ParamInfo::new("max_rate_hz", ParamKind::PositiveNumber, "most transforms per second (30)"),
        ParamInfo::new("latch_secs", ParamKind::PositiveNumber, "republish description and static tf (1.0)"),
        ParamInfo::new("stick_figure", ParamKind::Bool, "add primitive visuals to the URDF (true)"),
    ],
    inputs: Ports::Fixed(&[PortInfo { name: "joint_states", msg_type: Some(JointState::TYPE_NAME) }]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "tf", msg_type: Some(TFMessage::TYPE_NAME) },
        PortInfo { name: "tf_static", msg_type: Some(TFMessage::TYPE_NAME) },
        PortInfo { name: "robot_description", msg_type: Some(StringMsg::TYPE_NAME) },
    ]),
    trigger: Trigger::Clock,
};

struct Outputs {
    tf: Option<Publisher<TFMessage>>,
    tf_static: Option<Publisher<TFMessage>>,
    description: Option<Publisher<StringMsg>>,
}

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let (tree, urdf_text) = load(ctx)?;
    let mut joint_states = ctx.input::<JointState>("joint_states")?;
    let outputs = Outputs {
        tf: ctx.optional_output("tf")?,
        tf_static: ctx.optional_output("tf_static")?,
        description: ctx.optional_output("robot_description")?,
    };
    let tf_period = Duration::from_secs_f64(1.0 / ctx.param_or("max_rate_hz", 30.0)?);
    let latch_period = Duration::from_secs_f64(ctx.param_or("latch_secs", 1.0)?);
    let (mut last_tf, mut next_latch): (Option<Instant>, Instant) = (None, Instant::now());
    let description = StringMsg { data: urdf_text };
    while !ctx.should_stop() {
        if Instant::now() >= next_latch {
            next_latch += latch_period;
            publish_if_wired(&outputs.description, &description)?;
            publish_if_wired(&outputs.tf_static, &tree.fixed(Time::now()))?;
        }
        let Some(state) = receive(&mut joint_states, Duration::from_millis(20)) else { continue };
        if last_tf.is_none_or(|at| at.elapsed() >= tf_period) {
            last_tf = Some(Instant::now());
            publish_if_wired(&outputs.tf, &tree.moving(&state))?;
        }
    }
    Ok(())
}

/// The tree and the URDF text to publish (with the stick figure unless turned off).
fn load(ctx: &Context) -> Result<(TfTree, String), NodeError> {
    let bad = |message: String| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter urdf: {message}"),
    };
    let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
    let text = std::fs::read_to_string(&urdf).map_err(|err| bad(format!("{}: {err}", urdf.display())))?;
    let description =
        Description::parse(&text, &urdf.display().to_string()).map_err(|err| bad(err.to_string()))?;
    let text = match ctx.param_or("stick_figure", true)? {
        true => with_stick_visuals(&description).map_err(|err| bad(err.to_string()))?,
        false => text,
    };
    tracing::info!(urdf = %urdf.display(), "robot description loaded");
    Ok((TfTree::new(&description), text))
}
