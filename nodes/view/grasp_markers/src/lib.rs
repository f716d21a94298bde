//! **`grasp_markers`**: the detection over the image and the planned hand path in 3D.
//! - Subscribes to `detection` (`graspflow_msgs/msg/MarkerDetection`) and `trajectory`
//!   (`trajectory_msgs/msg/JointTrajectory`).
//! - Publishes `annotations` (`foxglove_msgs/msg/ImageAnnotations`: a circle on the mark's
//!   centroid sized by its area, a cross, and a label; stamped with the frame's stamp so the
//!   image panel pairs it with its frame) and `hand_path` (`visualization_msgs/msg/Marker`: a
//!   line strip through the tool point of every trajectory point by forward kinematics, in the
//!   `torso` frame, plus a sphere list at the points).
//! - Parameters (defaults): `urdf` (the committed Pepper), `tool` (`naoqi_hand`).
//!
//! It only reads what the graph already publishes; no robot-side node reads what it writes.

use graspflow_robot::{default_urdf, Pepper, ToolPoint};
use graspflow_schemas::foxglove_msgs::ImageAnnotations;
use graspflow_schemas::graspflow_msgs::MarkerDetection;
use graspflow_schemas::trajectory_msgs::JointTrajectory;
use graspflow_schemas::visualization_msgs::Marker;
use graspflow_schemas::Message;
use graspflow_sdk::{
    receive, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger, POLL_INTERVAL,
};
use graspflow_visualization::{annotate, HandPath};
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "grasp_markers",
    summary: "the detection as image annotations and the planned hand path as a 3D marker",
    params: &[
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
        ParamInfo::new("tool", ParamKind::String, "hand point the path follows (naoqi_hand)"),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "detection", msg_type: Some(MarkerDetection::TYPE_NAME) },
        PortInfo { name: "trajectory", msg_type: Some(JointTrajectory::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "annotations", msg_type: Some(ImageAnnotations::TYPE_NAME) },
        PortInfo { name: "hand_path", msg_type: Some(Marker::TYPE_NAME) },
    ]),
    trigger: Trigger::Inputs,
};

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let mut detections = ctx.input::<MarkerDetection>("detection")?;
    let mut trajectories = ctx.input::<JointTrajectory>("trajectory")?;
    let annotations = ctx.output::<ImageAnnotations>("annotations")?;
    let hand_path = ctx.output::<Marker>("hand_path")?;
    let path = hand_path_of(ctx)?;
    let arrivals = ctx.input_wait(&[detections.raw(), trajectories.raw()])?;
    while !ctx.should_stop() {
        while let Some(detection) = receive(&mut detections, Duration::ZERO) {
            annotations.publish(&annotate(&detection))?;
        }
        while let Some(trajectory) = receive(&mut trajectories, Duration::ZERO) {
            match path.markers(&trajectory) {
                Ok(markers) => markers.iter().try_for_each(|marker| hand_path.publish(marker))?,
                Err(err) => tracing::warn!("no hand path: {err}"),
            }
        }
        // Either input ends the wait: a trajectory is drawn when it comes, not after a frame.
        arrivals.wait(Instant::now() + POLL_INTERVAL);
    }
    Ok(())
}

fn hand_path_of(ctx: &Context) -> Result<HandPath, NodeError> {
    let bad = |param: &str, message: String| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter {param}: {message}"),
    };
    let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
    let pepper = Pepper::load(&urdf).map_err(|err| bad("urdf", err.to_string()))?;
    let tool: String = ctx.param_or("tool", ToolPoint::default().name().to_string())?;
    let tool: ToolPoint =
        tool.parse().map_err(|err: graspflow_robot::UnknownToolPoint| bad("tool", err.to_string()))?;
    Ok(HandPath::new(pepper, tool))
}
