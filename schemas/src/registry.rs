//! Every message type by its ROS 2 name, for tools that meet a type only as a string
//! (pipeline files, topic taps, recordings).

use crate::{
    foxglove_msgs, geometry_msgs, graspflow_msgs, sensor_msgs, std_msgs, tf2_msgs, trajectory_msgs,
    visualization_msgs, DecodeError, Message,
};

/// What a tool needs to know of a message type it only knows by name.
#[derive(Clone, Copy, Debug)]
pub struct TypeInfo {
    pub name: &'static str,
    pub definition: &'static str,
    pub hash: u64,
    /// Decodes a CDR payload of this type into JSON.
    pub decode_json: fn(&[u8]) -> Result<serde_json::Value, DecodeError>,
}

fn decode_json<T: Message>(bytes: &[u8]) -> Result<serde_json::Value, DecodeError> {
    let value = T::decode(bytes)?;
    Ok(serde_json::to_value(value).unwrap_or(serde_json::Value::Null))
}

macro_rules! type_infos {
    ($($ty:ty),* $(,)?) => {
        [$(TypeInfo {
            name: <$ty as Message>::TYPE_NAME,
            definition: <$ty as Message>::DEFINITION,
            hash: crate::type_hash(<$ty as Message>::TYPE_NAME, <$ty as Message>::DEFINITION),
            decode_json: decode_json::<$ty>,
        }),*]
    };
}

/// All message types graspflow knows.
pub static ALL_TYPES: [TypeInfo; 21] = type_infos![
    std_msgs::Header,
    std_msgs::Bool,
    sensor_msgs::Image,
    sensor_msgs::JointState,
    trajectory_msgs::JointTrajectory,
    graspflow_msgs::MarkerDetection,
    graspflow_msgs::ArmChoice,
    graspflow_msgs::GraspRequest,
    graspflow_msgs::SimScene,
    graspflow_msgs::GazeStatus,
    graspflow_msgs::GraspResult,
    graspflow_msgs::TrajectoryTiming,
    graspflow_msgs::ExecutionStatus,
    std_msgs::StringMsg,
    tf2_msgs::TFMessage,
    geometry_msgs::PoseStamped,
    sensor_msgs::CameraInfo,
    visualization_msgs::Marker,
    foxglove_msgs::ImageAnnotations,
    graspflow_msgs::TraceEvents,
    graspflow_msgs::LauncherStatus,
];

/// The type with this ROS 2 name (`sensor_msgs/msg/Image`).
pub fn type_info(name: &str) -> Option<&'static TypeInfo> {
    ALL_TYPES.iter().find(|info| info.name == name)
}

/// The type whose [`Message::type_hash`] is `hash` (as a sample's wire header carries it).
pub fn type_info_by_hash(hash: u64) -> Option<&'static TypeInfo> {
    ALL_TYPES.iter().find(|info| info.hash == hash)
}

/// Runs `$body` with `$T` bound to the message type named `$name`, or evaluates `$unknown`.
#[macro_export]
macro_rules! with_message_type {
    ($name:expr, $T:ident => $body:expr, unknown => $unknown:expr) => {
        match $name {
            "std_msgs/msg/Header" => {
                type $T = $crate::std_msgs::Header;
                $body
            }
            "sensor_msgs/msg/Image" => {
                type $T = $crate::sensor_msgs::Image;
                $body
            }
            "sensor_msgs/msg/JointState" => {
                type $T = $crate::sensor_msgs::JointState;
                $body
            }
            "trajectory_msgs/msg/JointTrajectory" => {
                type $T = $crate::trajectory_msgs::JointTrajectory;
                $body
            }
            "graspflow_msgs/msg/MarkerDetection" => {
                type $T = $crate::graspflow_msgs::MarkerDetection;
                $body
            }
            "graspflow_msgs/msg/ArmChoice" => {
                type $T = $crate::graspflow_msgs::ArmChoice;
                $body
            }
            "graspflow_msgs/msg/GraspRequest" => {
                type $T = $crate::graspflow_msgs::GraspRequest;
                $body
            }
            "graspflow_msgs/msg/SimScene" => {
                type $T = $crate::graspflow_msgs::SimScene;
                $body
            }
            "graspflow_msgs/msg/GazeStatus" => {
                type $T = $crate::graspflow_msgs::GazeStatus;
                $body
            }
            "graspflow_msgs/msg/GraspResult" => {
                type $T = $crate::graspflow_msgs::GraspResult;
                $body
            }
            "std_msgs/msg/Bool" => {
                type $T = $crate::std_msgs::Bool;
                $body
            }
            "graspflow_msgs/msg/TrajectoryTiming" => {
                type $T = $crate::graspflow_msgs::TrajectoryTiming;
                $body
            }
            "graspflow_msgs/msg/ExecutionStatus" => {
                type $T = $crate::graspflow_msgs::ExecutionStatus;
                $body
            }
            "std_msgs/msg/String" => {
                type $T = $crate::std_msgs::StringMsg;
                $body
            }
            "tf2_msgs/msg/TFMessage" => {
                type $T = $crate::tf2_msgs::TFMessage;
                $body
            }
            "geometry_msgs/msg/PoseStamped" => {
                type $T = $crate::geometry_msgs::PoseStamped;
                $body
            }
            "sensor_msgs/msg/CameraInfo" => {
                type $T = $crate::sensor_msgs::CameraInfo;
                $body
            }
            "visualization_msgs/msg/Marker" => {
                type $T = $crate::visualization_msgs::Marker;
                $body
            }
            "foxglove_msgs/msg/ImageAnnotations" => {
                type $T = $crate::foxglove_msgs::ImageAnnotations;
                $body
            }
            "graspflow_msgs/msg/TraceEvents" => {
                type $T = $crate::graspflow_msgs::TraceEvents;
                $body
            }
            "graspflow_msgs/msg/LauncherStatus" => {
                type $T = $crate::graspflow_msgs::LauncherStatus;
                $body
            }
            _ => $unknown,
        }
    };
}
