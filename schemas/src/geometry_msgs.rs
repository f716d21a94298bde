//! `geometry_msgs`: points, vectors, rotations, poses and transforms.

use crate::std_msgs::Header;
use crate::Message;
use serde::{Deserialize, Serialize};

/// ROS 2 `geometry_msgs/msg/Point`; the frame and unit are those of the field that holds it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// ROS 2 `geometry_msgs/msg/Vector3`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// ROS 2 `geometry_msgs/msg/Quaternion`; the default is the identity, as in ROS 2.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

/// ROS 2 `geometry_msgs/msg/Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}

/// ROS 2 `geometry_msgs/msg/PoseStamped`: a pose in `header.frame_id`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    pub header: Header,
    pub pose: Pose,
}

impl Message for PoseStamped {
    const TYPE_NAME: &'static str = "geometry_msgs/msg/PoseStamped";
    const DEFINITION: &'static str = concat!(
        pose_stamped_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
        dependency!("geometry_msgs/Pose", pose_msg!()),
        dependency!("geometry_msgs/Point", point_msg!()),
        dependency!("geometry_msgs/Quaternion", quaternion_msg!()),
    );
}

/// ROS 2 `geometry_msgs/msg/Transform`: the child frame in the parent frame, metres.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// ROS 2 `geometry_msgs/msg/TransformStamped`: `header.frame_id` is the parent frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub transform: Transform,
}
