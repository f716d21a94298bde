//! `std_msgs`: the standard header, and `Bool` (the emergency stop).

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
