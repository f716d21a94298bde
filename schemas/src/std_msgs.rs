//! `std_msgs`: the standard header, `Bool` (the emergency stop), `String` (the robot
//! description) and `ColorRGBA` (markers).

use crate::builtin_interfaces::Time;
use crate::Message;
use serde::{Deserialize, Serialize};

/// ROS 2 `std_msgs/msg/Header`: when the data was taken and in which frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

impl Header {
    pub fn new(stamp: Time, frame_id: impl Into<String>) -> Self {
        Self { stamp, frame_id: frame_id.into() }
    }
}

impl Message for Header {
    const TYPE_NAME: &'static str = "std_msgs/msg/Header";
    const DEFINITION: &'static str =
        concat!(header_msg!(), dependency!("builtin_interfaces/Time", time_msg!()));
}

/// ROS 2 `std_msgs/msg/Bool`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Bool {
    pub data: bool,
}

impl Message for Bool {
    const TYPE_NAME: &'static str = "std_msgs/msg/Bool";
    const DEFINITION: &'static str = bool_msg!();
}

/// ROS 2 `std_msgs/msg/String` (named so that it does not shadow Rust's `String`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StringMsg {
    pub data: String,
}

impl Message for StringMsg {
    const TYPE_NAME: &'static str = "std_msgs/msg/String";
    const DEFINITION: &'static str = string_msg!();
}

/// ROS 2 `std_msgs/msg/ColorRGBA`, each channel 0..1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRGBA {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

impl ColorRGBA {
    pub const fn new(r: f32, g: f32, b: f32, a: f32) -> Self {
        Self { r, g, b, a }
    }
}
