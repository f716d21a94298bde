//! `graspflow_msgs`: the messages of the grasping graph that ROS 2 has no standard type for.

use crate::geometry_msgs::Point;
use crate::std_msgs::Header;
use crate::Message;
use serde::{Deserialize, Serialize};

/// Which arm; encoded as the `uint8` constants `LEFT=0` and `RIGHT=1`.
pub const ARM_LEFT: u8 = 0;
pub const ARM_RIGHT: u8 = 1;

/// The red mark found in one camera frame, or an explicit "no marker" (`found == false`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerDetection {
    /// Stamp of the camera frame this detection was computed from.
    pub header: Header,
    pub found: bool,
    /// Centroid column in pixels from the left edge.
    pub cx: f64,
    /// Centroid row in pixels from the top edge.
    pub cy: f64,
    pub area_px: u32,
    pub confidence: f32,
    pub image_width: u32,
    pub image_height: u32,
}

impl Message for MarkerDetection {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/MarkerDetection";
    const DEFINITION: &'static str = concat!(
        marker_detection_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );

    fn trace_stamp(&self) -> Option<i64> {
        Some(self.header.stamp.as_nanos() as i64)
    }
}

/// The arm chosen for a detection, with the features {Cx, Cy, Hp, Hy} it was chosen from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ArmChoice {
    /// Stamp of the camera frame the detection came from.
    pub header: Header,
    /// [`ARM_LEFT`] or [`ARM_RIGHT`].
    pub arm: u8,
    pub cx: f64,
    pub cy: f64,
    pub head_pitch: f64,
    pub head_yaw: f64,
    pub decision_value: f64,
}

impl Message for ArmChoice {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/ArmChoice";
    const DEFINITION: &'static str = concat!(
        arm_choice_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );

    fn trace_stamp(&self) -> Option<i64> {
        Some(self.header.stamp.as_nanos() as i64)
    }
}

/// "Grasp now": the robot finds the cube itself; nothing here says where it is.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GraspRequest {
    pub header: Header,
    pub trial: u32,
}

impl Message for GraspRequest {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/GraspRequest";
    const DEFINITION: &'static str = concat!(
        grasp_request_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );
}

/// The simulator's world for one trial: ground truth, for `pepper_sim` and `trials` only.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SimScene {
    pub header: Header,
    pub trial: u32,
    pub torso_from_cube: Point,
    pub table_height_offset_m: f64,
    pub start_noise_rad: f64,
}

impl Message for SimScene {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/SimScene";
    const DEFINITION: &'static str = concat!(
        sim_scene_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
        dependency!("geometry_msgs/Point", point_msg!()),
    );
}

/// The gaze node's states for [`GazeStatus::state`].
pub const GAZE_IDLE: &str = "idle";
pub const GAZE_SEARCHING: &str = "searching";
pub const GAZE_CONFIRMING: &str = "confirming";
pub const GAZE_SERVOING: &str = "servoing";
pub const GAZE_READY: &str = "ready";
pub const GAZE_NOT_FOUND: &str = "not_found";

/// What the gaze node is doing (see [`GAZE_IDLE`] and the other states).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GazeStatus {
    pub header: Header,
    pub trial: u32,
    pub state: String,
    pub cx: f64,
    pub cy: f64,
    pub head_yaw: f64,
    pub head_pitch: f64,
    pub elapsed_secs: f64,
    pub reason: String,
}

impl Message for GazeStatus {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/GazeStatus";
    const DEFINITION: &'static str = concat!(
        gaze_status_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );
}

/// The outcome of one grasp trial.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GraspResult {
    pub header: Header,
    pub trial: u32,
    pub success: bool,
    /// [`ARM_LEFT`] or [`ARM_RIGHT`].
    pub arm: u8,
    /// Hand tool point to the cube's grasp point (3 mm above its centre) when the hand closed.
    pub hand_error_mm: f64,
    /// Its part in the table's plane, and along the vertical.
    pub lateral_error_mm: f64,
    pub vertical_error_mm: f64,
    /// The nearest any link of the arm (shoulder to fingertips) came to the table top during the
    /// trial; negative inside it.
    pub table_clearance_mm: f64,
    /// The named tool point the error is measured at.
    pub tool_point: String,
    /// Empty on success, else [`FAILURE_MISSED`], [`FAILURE_COLLISION`] or [`FAILURE_TIMEOUT`].
    pub failure: String,
    /// Why the trial failed, in words; empty on success.
    pub reason: String,
}

/// The simulator's verdicts for [`GraspResult::failure`].
pub const FAILURE_MISSED: &str = "missed";
pub const FAILURE_COLLISION: &str = "collision";
pub const FAILURE_TIMEOUT: &str = "timeout";

impl Message for GraspResult {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/GraspResult";
    const DEFINITION: &'static str = concat!(
        grasp_result_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );
}

/// How long one trajectory took to make (published beside the trajectory).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryTiming {
    /// Stamp of the camera frame the trajectory came from.
    pub header: Header,
    pub arm: u8,
    pub inference_secs: f64,
    pub frame_to_trajectory_secs: f64,
    /// Generated joint values outside the trained range (published as generated); non-zero flags
    /// an extrapolating model.
    pub clamped_values: u32,
    /// Generated points whose elbow roll is outside the anti-collision range (published as
    /// generated: the executor corrects or refuses them).
    pub projected_points: u32,
}

impl Message for TrajectoryTiming {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/TrajectoryTiming";
    const DEFINITION: &'static str = concat!(
        trajectory_timing_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );

    fn trace_stamp(&self) -> Option<i64> {
        Some(self.header.stamp.as_nanos() as i64)
    }
}

/// The executor's states for [`ExecutionStatus::state`].
pub const EXECUTION_REJECTED: &str = "rejected";
pub const EXECUTION_EXECUTING: &str = "executing";
pub const EXECUTION_SUCCEEDED: &str = "succeeded";
pub const EXECUTION_ABORTED: &str = "aborted";

/// What the executor did with one trajectory.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ExecutionStatus {
    /// Stamp of the camera frame the trajectory came from.
    pub header: Header,
    pub arm: u8,
    /// One of the `EXECUTION_*` states.
    pub state: String,
    pub reason: String,
    pub max_tracking_error_rad: f64,
}

impl Message for ExecutionStatus {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/ExecutionStatus";
    const DEFINITION: &'static str = concat!(
        execution_status_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );
}

/// [`TraceEvents::kinds`]: the node took the message from its queue.
pub const TRACE_RECEIVED: u8 = 0;
/// [`TraceEvents::kinds`]: the node published the message.
pub const TRACE_PUBLISHED: u8 = 1;

/// A batch of one node's hop-trace events, parallel arrays (one entry per event).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TraceEvents {
    pub node: String,
    /// The host's boot id: monotonic times with the same one compare.
    pub clock_id: String,
    pub topics: Vec<String>,
    /// The message's header stamp, nanoseconds since the epoch.
    pub stamp_nanos: Vec<i64>,
    /// [`TRACE_RECEIVED`] or [`TRACE_PUBLISHED`].
    pub kinds: Vec<u8>,
    /// CLOCK_MONOTONIC at the event.
    pub monotonic_nanos: Vec<i64>,
}

impl Message for TraceEvents {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/TraceEvents";
    const DEFINITION: &'static str = trace_events_msg!();
}

/// [`LauncherStatus::state`] while the launcher runs.
pub const LAUNCHER_RUNNING: &str = "running";
/// [`LauncherStatus::state`] when it ends.
pub const LAUNCHER_ENDED: &str = "ended";

/// A launcher's word to the launchers of the same pipeline on other hosts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LauncherStatus {
    pub host: String,
    pub pipeline: String,
    /// [`LAUNCHER_RUNNING`] or [`LAUNCHER_ENDED`].
    pub state: String,
    /// Why it ended; empty while it runs.
    pub reason: String,
    /// Its wall clock when it sent this, nanoseconds since the epoch.
    pub stamp_nanos: i64,
}

impl Message for LauncherStatus {
    const TYPE_NAME: &'static str = "graspflow_msgs/msg/LauncherStatus";
    const DEFINITION: &'static str = launcher_status_msg!();
}
