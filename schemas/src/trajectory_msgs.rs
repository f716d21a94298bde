//! `trajectory_msgs`: timed joint trajectories.

use crate::builtin_interfaces::Duration;
use crate::std_msgs::Header;
use crate::Message;
use serde::{Deserialize, Serialize};

/// ROS 2 `trajectory_msgs/msg/JointTrajectory`: positions in radians, in `joint_names` order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    pub header: Header,
    pub joint_names: Vec<String>,
    pub points: Vec<JointTrajectoryPoint>,
}

/// One timed point of a [`JointTrajectory`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    pub accelerations: Vec<f64>,
    pub effort: Vec<f64>,
    pub time_from_start: Duration,
}

impl Message for JointTrajectory {
    const TYPE_NAME: &'static str = "trajectory_msgs/msg/JointTrajectory";
    const DEFINITION: &'static str = concat!(
        joint_trajectory_msg!(),
        dependency!("std_msgs/Header", header_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
        dependency!("trajectory_msgs/JointTrajectoryPoint", joint_trajectory_point_msg!()),
        dependency!("builtin_interfaces/Duration", duration_msg!()),
    );

    fn trace_stamp(&self) -> Option<i64> {
        Some(self.header.stamp.as_nanos() as i64)
    }
}
