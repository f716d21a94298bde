//! A serial chain of joints read from a URDF, from a root link to a tip link.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{path}: no chain of joints leads from link {root:?} to link {tip:?}")]
    NoChain { path: String, root: String, tip: String },
    #[error(transparent)]
    Asset(#[from] graspflow_assets::AssetError),
}

/// One joint of a chain; movable ones take one angle (radians).
#[derive(Clone, Debug, PartialEq)]
pub struct ChainJoint {
    pub name: String,
    /// The joint frame in its parent's frame, at angle zero.
    pub parent_from_joint: Isometry3<f64>,
    /// `None` for a fixed joint.
    pub motion: Option<Revolute>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Revolute {
    pub axis: Unit<Vector3<f64>>,
    pub lower_rad: f64,
    pub upper_rad: f64,
    pub max_velocity_rad_per_s: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Chain {
    pub root: String,
    pub tip: String,
    pub joints: Vec<ChainJoint>,
}

/// The robot's joints as the URDF states them.
#[derive(Clone, Debug)]
pub struct Description {
    path: String,
    pub(crate) robot: urdf_rs::Robot,
}

impl Description {
    pub fn load(path: &Path) -> Result<Self, DescriptionError> {
        let shown = path.display().to_string();
        let robot = urdf_rs::read_file(path)
            .map_err(|err| DescriptionError::Parse { path: shown.clone(), message: err.to_string() })?;
        Ok(Self { path: shown, robot })
    }

    /// A description from URDF text; `name` is what errors call it (a file name, a topic).
    pub fn parse(urdf_text: &str, name: &str) -> Result<Self, DescriptionError> {
        let robot = urdf_rs::read_from_string(urdf_text)
            .map_err(|err| DescriptionError::Parse { path: name.into(), message: err.to_string() })?;
        Ok(Self { path: name.into(), robot })
    }

    /// The joints from `root` to `tip`, in order.
    pub fn chain(&self, root: &str, tip: &str) -> Result<Chain, DescriptionError> {
        let mut joints = Vec::new();
        let mut link = tip.to_string();
        while link != root {
            let Some(joint) = self.robot.joints.iter().find(|j| j.child.link == link) else {
                return Err(DescriptionError::NoChain {
                    path: self.path.clone(),
                    root: root.into(),
                    tip: tip.into(),
                });
            };
            joints.push(chain_joint(joint));
            link = joint.parent.link.clone();
        }
        joints.reverse();
        Ok(Chain { root: root.into(), tip: tip.into(), joints })
    }
}

pub(crate) fn chain_joint(joint: &urdf_rs::Joint) -> ChainJoint {
    let [x, y, z] = *joint.origin.xyz;
    let [roll, pitch, yaw] = *joint.origin.rpy;
    let parent_from_joint = Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    );
    let motion = matches!(joint.joint_type, urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous)
        .then(|| {
            let [ax, ay, az] = *joint.axis.xyz;
            Revolute {
                axis: Unit::new_normalize(Vector3::new(ax, ay, az)),
                lower_rad: joint.limit.lower,
                upper_rad: joint.limit.upper,
                max_velocity_rad_per_s: joint.limit.velocity,
            }
        });
    ChainJoint { name: joint.name.clone(), parent_from_joint, motion }
}

impl Chain {
    pub fn movable(&self) -> impl Iterator<Item = &ChainJoint> {
        self.joints.iter().filter(|j| j.motion.is_some())
    }

    /// The tip's pose in the root frame for the angles of the movable joints, in chain order;
    /// missing angles count as zero.
    pub fn root_from_tip(&self, angles_rad: &[f64]) -> Isometry3<f64> {
        self.frames(angles_rad).last().map_or_else(Isometry3::identity, |(_, pose)| *pose)
    }

    /// Each joint's child frame in the root frame, with the joint's name, in chain order.
    pub fn frames(&self, angles_rad: &[f64]) -> Vec<(&str, Isometry3<f64>)> {
        let mut angles = angles_rad.iter();
        let mut pose = Isometry3::identity();
        let mut frames = Vec::with_capacity(self.joints.len());
        for joint in &self.joints {
            let step = match &joint.motion {
                None => joint.parent_from_joint,
                Some(revolute) => {
                    let angle = angles.next().copied().unwrap_or(0.0);
                    joint.parent_from_joint * UnitQuaternion::from_axis_angle(&revolute.axis, angle)
                }
            };
            pose *= step;
            frames.push((joint.name.as_str(), pose));
        }
        frames
    }
}
