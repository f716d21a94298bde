//! `sensor_msgs`: camera images, their calibration, and joint states.

use crate::std_msgs::Header;
use crate::Message;
use serde::{Deserialize, Serialize};

/// ROS 2 `sensor_msgs/msg/Image`; graspflow's cameras publish `rgb8` frames.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Image {
    pub header: Header,
    pub height: u32,
    pub width: u32,
    pub encoding: String,
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

impl Image {
    /// An `rgb8` image of the given size, every pixel black.
    pub fn rgb8(header: Header, width: u32, height: u32) -> Self {
        let step = width * 3;
        let data = vec![0; step as usize * height as usize];
        Self { header, height, width, encoding: "rgb8".into(), is_bigendian: 0, step, data }
    }
}

impl Message for Image {
    const TYPE_NAME: &'static str = "sensor_msgs/msg/Image";
    const DEFINITION: &'static str = concat!(
        image_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );

    fn trace_stamp(&self) -> Option<i64> {
        Some(self.header.stamp.as_nanos() as i64)
    }
}

/// ROS 2 `sensor_msgs/msg/JointState`: positions in radians, velocities in rad/s.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

impl JointState {
    /// The position of the named joint, if this state has it.
    pub fn position_of(&self, joint: &str) -> Option<f64> {
        let index = self.name.iter().position(|name| name == joint)?;
        self.position.get(index).copied()
    }
}

impl Message for JointState {
    const TYPE_NAME: &'static str = "sensor_msgs/msg/JointState";
    const DEFINITION: &'static str = concat!(
        joint_state_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
    );
}

/// ROS 2 `sensor_msgs/msg/CameraInfo`: a camera's calibration, published beside its images
/// with the same header. `k` is row-major 3x3, `p` row-major 3x4, `d` per `distortion_model`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    pub header: Header,
    pub height: u32,
    pub width: u32,
    pub distortion_model: String,
    pub d: Vec<f64>,
    pub k: [f64; 9],
    pub r: [f64; 9],
    pub p: [f64; 12],
    pub binning_x: u32,
    pub binning_y: u32,
    pub roi: RegionOfInterest,
}

/// ROS 2 `sensor_msgs/msg/RegionOfInterest`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RegionOfInterest {
    pub x_offset: u32,
    pub y_offset: u32,
    pub height: u32,
    pub width: u32,
    pub do_rectify: bool,
}

impl Message for CameraInfo {
    const TYPE_NAME: &'static str = "sensor_msgs/msg/CameraInfo";
    const DEFINITION: &'static str = concat!(
        camera_info_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
        dependency!("sensor_msgs/RegionOfInterest", region_of_interest_msg!()),
    );
}

/// ROS 2 `sensor_msgs/msg/CompressedImage` (here only as a part of `Marker`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    pub header: Header,
    pub format: String,
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}
