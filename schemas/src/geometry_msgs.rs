//! `geometry_msgs`: points.

use serde::{Deserialize, Serialize};

/// ROS 2 `geometry_msgs/msg/Point`; the frame and unit are those of the field that holds it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}
