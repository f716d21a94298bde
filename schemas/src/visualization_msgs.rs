//! `visualization_msgs`: markers (the hand path, the cube) as RViz and Foxglove draw them.

use crate::builtin_interfaces::Duration;
use crate::geometry_msgs::{Point, Pose, Vector3};
use crate::sensor_msgs::CompressedImage;
use crate::std_msgs::{ColorRGBA, Header};
use crate::Message;
use serde::{Deserialize, Serialize};

pub const MARKER_CUBE: i32 = 1;
pub const MARKER_SPHERE: i32 = 2;
pub const MARKER_LINE_STRIP: i32 = 4;
pub const MARKER_SPHERE_LIST: i32 = 7;
pub const MARKER_ADD: i32 = 0;
pub const MARKER_DELETE: i32 = 2;

/// ROS 2 `visualization_msgs/msg/Marker` (Humble and later). `pose` places the shape in
/// `header.frame_id`; `points` are in the pose's frame; a zero `lifetime` lasts until replaced.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    #[serde(rename = "type")]
    pub marker_type: i32,
    pub action: i32,
    pub pose: Pose,
    pub scale: Vector3,
    pub color: ColorRGBA,
    pub lifetime: Duration,
    pub frame_locked: bool,
    pub points: Vec<Point>,
    pub colors: Vec<ColorRGBA>,
    pub texture_resource: String,
    pub texture: CompressedImage,
    pub uv_coordinates: Vec<UVCoordinate>,
    pub text: String,
    pub mesh_resource: String,
    pub mesh_file: MeshFile,
    pub mesh_use_embedded_materials: bool,
}

/// ROS 2 `visualization_msgs/msg/UVCoordinate`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UVCoordinate {
    pub u: f32,
    pub v: f32,
}

/// ROS 2 `visualization_msgs/msg/MeshFile`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    pub filename: String,
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

impl Message for Marker {
    const TYPE_NAME: &'static str = "visualization_msgs/msg/Marker";
    const DEFINITION: &'static str = concat!(
        marker_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
        dependency!("geometry_msgs/Pose", pose_msg!()),
        dependency!("geometry_msgs/Point", point_msg!()),
        dependency!("geometry_msgs/Quaternion", quaternion_msg!()),
        dependency!("geometry_msgs/Vector3", vector3_msg!()),
        dependency!("std_msgs/ColorRGBA", color_rgba_msg!()),
        dependency!("builtin_interfaces/Duration", duration_msg!()),
        dependency!("sensor_msgs/CompressedImage", compressed_image_msg!()),
        dependency!("visualization_msgs/UVCoordinate", uv_coordinate_msg!()),
        dependency!("visualization_msgs/MeshFile", mesh_file_msg!()),
    );
}
