// Each test file uses its own part of these helpers.
#![allow(dead_code)]

//! A valid left-arm trajectory, the measured state it starts from, and the limits of the
//! committed Pepper.

use graspflow_executor::ArmLimits;
use graspflow_robot::{Arm, Pepper};
use graspflow_schemas::builtin_interfaces::{Duration, Time};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};

pub const START: [f64; 6] = [1.0, 0.3, -1.0, -0.6, 0.0, 0.3];
pub const GOAL: [f64; 6] = [0.5, 0.2, -1.1, -0.8, 0.1, 0.9];
pub const DURATION_SECS: f64 = 2.0;

pub fn limits() -> [ArmLimits; 2] {
    let pepper = Pepper::load_default().expect("committed URDF");
    ArmLimits::both(&pepper).expect("both arms")
}

pub fn names() -> Vec<String> {
    Arm::Left.joint_names().iter().map(|n| n.to_string()).collect()
}

/// START to GOAL along a cubic with zero end velocities, 21 points.
pub fn trajectory(frame_stamp: Time) -> JointTrajectory {
    let points = (0..21)
        .map(|k| {
            let s = k as f64 / 20.0;
            let blend = 3.0 * s * s - 2.0 * s * s * s;
            JointTrajectoryPoint {
                positions: START.iter().zip(GOAL).map(|(a, b)| a + blend * (b - a)).collect(),
                time_from_start: Duration::from_secs_f64(s * DURATION_SECS),
                ..Default::default()
            }
        })
        .collect();
    JointTrajectory { header: Header::new(frame_stamp, "torso"), joint_names: names(), points }
}

pub fn measured(positions: &[f64; 6]) -> JointState {
    JointState {
        header: Header::new(Time::now(), "torso"),
        name: names(),
        position: positions.to_vec(),
        ..Default::default()
    }
}
