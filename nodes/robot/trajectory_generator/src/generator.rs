//! The generation logic, free of any transport.

use graspflow_learn::store::{StoreError, TrajectoryModel};
use graspflow_learn::trajectory::{Point, JOINTS, POINTS};
use graspflow_robot::anticollision::{elbow_roll_limits, ELBOW_ROLL_INDEX, ELBOW_YAW_INDEX};
use graspflow_robot::Arm;
use graspflow_schemas::builtin_interfaces::Duration;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::ArmChoice;
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use std::collections::VecDeque;
use std::path::Path;
use std::time::Instant;

/// Joint states kept to find the one at a frame's stamp (a second at 50 Hz).
const HISTORY: usize = 50;

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenerateError {
    #[error("no joint state with {joint} stamped at or before the frame ({stamp_nanos} ns)")]
    NoArmState { joint: String, stamp_nanos: u64 },
}

/// A trajectory and how long the network took for it.
#[derive(Clone, Debug, PartialEq)]
pub struct Generated {
    pub trajectory: JointTrajectory,
    pub arm: Arm,
    pub inference_secs: f64,
    /// Generated points whose elbow roll is outside NAOqi's anti-collision range for their elbow
    /// yaw (left as generated: the executor corrects or refuses them).
    pub projected_points: usize,
    /// Generated joint values outside the range the network was trained on.
    pub clamped_values: usize,
}

/// How many generated points have their elbow roll outside the anti-collision range for their
/// elbow yaw: demonstrations of near positions end on that boundary, so a network trained on them
/// lands on either side of it.
fn outside_elbow_range(arm: Arm, points: &[Point; POINTS]) -> usize {
    let outside = |point: &&Point| {
        let (lower, upper) = elbow_roll_limits(arm, point[ELBOW_YAW_INDEX]);
        !(lower..=upper).contains(&point[ELBOW_ROLL_INDEX])
    };
    points.iter().skip(1).filter(outside).count()
}

/// Both arms' networks and the arm state they start from.
#[derive(Debug)]
pub struct Generator {
    models: [TrajectoryModel; 2],
    duration_secs: f64,
    /// Recent joint states, oldest first.
    states: VecDeque<JointState>,
}

impl Generator {
    pub fn load(model_dir: &Path, duration_secs: f64) -> Result<Self, StoreError> {
        let models =
            [TrajectoryModel::load(model_dir, Arm::Left)?, TrajectoryModel::load(model_dir, Arm::Right)?];
        Ok(Self::new(models, duration_secs))
    }

    pub fn new(models: [TrajectoryModel; 2], duration_secs: f64) -> Self {
        Self { models, duration_secs, states: VecDeque::with_capacity(HISTORY) }
    }

    pub fn on_joint_state(&mut self, state: JointState) {
        if self.states.len() == HISTORY {
            self.states.pop_front();
        }
        self.states.push_back(state);
    }

    /// The latest state stamped at or before `stamp`; never a later one: the arm may have moved
    /// since the frame, and whether it had arrived would depend on which message came first.
    fn state_at(&self, stamp: &Time) -> Option<&JointState> {
        let at = stamp.as_nanos();
        self.states.iter().rev().find(|s| s.header.stamp.as_nanos() <= at)
    }

    pub fn generate(&self, choice: &ArmChoice) -> Result<Generated, GenerateError> {
        let arm = Arm::from_code(choice.arm);
        let start = self.start_of(arm, &choice.header.stamp)?;
        let model = &self.models[usize::from(arm == Arm::Right)];
        let features = [choice.cx, choice.cy, choice.head_pitch, choice.head_yaw];
        let began = Instant::now();
        let (points, clamped_values) = model.generate_flagged(&features, &start);
        let inference_secs = began.elapsed().as_secs_f64();
        let projected_points = outside_elbow_range(arm, &points);
        let trajectory = self.trajectory(arm, &choice.header, &points);
        Ok(Generated { trajectory, arm, inference_secs, projected_points, clamped_values })
    }

    /// J0: the arm's measured joints when the frame was taken, in the network's order.
    fn start_of(&self, arm: Arm, stamp: &Time) -> Result<Point, GenerateError> {
        let names = arm.joint_names();
        let state = self.state_at(stamp);
        let mut start = [0.0; JOINTS];
        for (value, joint) in start.iter_mut().zip(names) {
            let position = state.and_then(|state| state.position_of(joint));
            *value = position.ok_or_else(|| GenerateError::NoArmState {
                joint: joint.to_string(),
                stamp_nanos: stamp.as_nanos(),
            })?;
        }
        Ok(start)
    }

    fn trajectory(&self, arm: Arm, frame: &Header, points: &[Point; POINTS]) -> JointTrajectory {
        let step_secs = self.duration_secs / (POINTS - 1) as f64;
        let points = points
            .iter()
            .enumerate()
            .map(|(k, point)| JointTrajectoryPoint {
                positions: point.to_vec(),
                time_from_start: Duration::from_secs_f64(k as f64 * step_secs),
                ..Default::default()
            })
            .collect();
        JointTrajectory {
            header: Header::new(frame.stamp, "torso"),
            joint_names: arm.joint_names().iter().map(|name| name.to_string()).collect(),
            points,
        }
    }
}
