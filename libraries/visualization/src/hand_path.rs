//! A planned trajectory as the path its hand will take, by forward kinematics.

use graspflow_robot::{Arm, ArmAngles, Pepper, ToolPoint, ARM_JOINTS};
use graspflow_schemas::geometry_msgs::{Point, Vector3};
use graspflow_schemas::std_msgs::{ColorRGBA, Header};
use graspflow_schemas::trajectory_msgs::JointTrajectory;
use graspflow_schemas::visualization_msgs::{Marker, MARKER_ADD, MARKER_LINE_STRIP, MARKER_SPHERE_LIST};

const PATH_WIDTH_M: f64 = 0.004;
const POINT_DIAMETER_M: f64 = 0.012;

#[derive(Debug, thiserror::Error)]
pub enum HandPathError {
    #[error("trajectory: joint names {0:?} are not one arm's five placing joints")]
    NotAnArm(Vec<String>),
    #[error("trajectory: point {point} has {len} positions for {joints} joints")]
    ShortPoint { point: usize, len: usize, joints: usize },
}

/// Forward kinematics of trajectories of either arm to one tool point.
#[derive(Clone, Debug)]
pub struct HandPath {
    pepper: Pepper,
    tool: ToolPoint,
}

impl HandPath {
    pub fn new(pepper: Pepper, tool: ToolPoint) -> Self {
        Self { pepper, tool }
    }

    /// The tool point at every trajectory point, torso frame, metres.
    pub fn points(&self, trajectory: &JointTrajectory) -> Result<(Arm, Vec<Point>), HandPathError> {
        let (arm, columns) = self.columns(&trajectory.joint_names)?;
        let mut points = Vec::with_capacity(trajectory.points.len());
        for (index, point) in trajectory.points.iter().enumerate() {
            let short = || HandPathError::ShortPoint {
                point: index,
                len: point.positions.len(),
                joints: trajectory.joint_names.len(),
            };
            let mut angles: ArmAngles = [0.0; ARM_JOINTS];
            for (slot, column) in angles.iter_mut().zip(&columns) {
                *slot = *point.positions.get(*column).ok_or_else(short)?;
            }
            let hand = self.pepper.torso_from_hand(arm, &angles, self.tool);
            points.push(Point { x: hand.x, y: hand.y, z: hand.z });
        }
        Ok((arm, points))
    }

    /// Where each of the arm's five placing joints is among `names`.
    fn columns(&self, names: &[String]) -> Result<(Arm, [usize; ARM_JOINTS]), HandPathError> {
        let not_an_arm = || HandPathError::NotAnArm(names.to_vec());
        let arm = names.first().and_then(|name| Arm::of_joint(name)).ok_or_else(not_an_arm)?;
        let mut columns = [0; ARM_JOINTS];
        for (slot, joint) in columns.iter_mut().zip(arm.joint_names()) {
            *slot = names.iter().position(|name| name == joint).ok_or_else(not_an_arm)?;
        }
        Ok((arm, columns))
    }

    /// The path as a line strip (id 0) and its points as spheres (id 1), in `torso`.
    pub fn markers(&self, trajectory: &JointTrajectory) -> Result<[Marker; 2], HandPathError> {
        let (arm, points) = self.points(trajectory)?;
        let color = match arm {
            Arm::Left => ColorRGBA::new(0.2, 0.6, 1.0, 1.0),
            Arm::Right => ColorRGBA::new(1.0, 0.6, 0.1, 1.0),
        };
        let marker = |id: i32, marker_type: i32, width_m: f64| Marker {
            header: Header::new(trajectory.header.stamp, "torso"),
            ns: "hand_path".into(),
            id,
            marker_type,
            action: MARKER_ADD,
            scale: Vector3 { x: width_m, y: width_m, z: width_m },
            color,
            points: points.clone(),
            ..Default::default()
        };
        Ok([marker(0, MARKER_LINE_STRIP, PATH_WIDTH_M), marker(1, MARKER_SPHERE_LIST, POINT_DIAMETER_M)])
    }
}
