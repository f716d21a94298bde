//! The whole joint tree of a description, link to link: what a transform tree (`/tf`) is made of.

use crate::chain::{chain_joint, ChainJoint, Description};
use nalgebra::{Isometry3, UnitQuaternion};

/// One joint of the tree with the links it connects.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkJoint {
    pub parent_link: String,
    pub child_link: String,
    pub joint: ChainJoint,
}

impl LinkJoint {
    /// The child link's frame in the parent link's frame at this angle (ignored when fixed).
    pub fn parent_from_child(&self, angle_rad: f64) -> Isometry3<f64> {
        match &self.joint.motion {
            None => self.joint.parent_from_joint,
            Some(revolute) => {
                self.joint.parent_from_joint * UnitQuaternion::from_axis_angle(&revolute.axis, angle_rad)
            }
        }
    }

    pub fn is_fixed(&self) -> bool {
        self.joint.motion.is_none()
    }
}

impl Description {
    /// Every joint of the URDF in file order.
    pub fn link_joints(&self) -> Vec<LinkJoint> {
        let to_link_joint = |joint: &urdf_rs::Joint| LinkJoint {
            parent_link: joint.parent.link.clone(),
            child_link: joint.child.link.clone(),
            joint: chain_joint(joint),
        };
        self.robot.joints.iter().map(to_link_joint).collect()
    }

    /// The link no joint leads to (the first such, in file order).
    pub fn root_link(&self) -> Option<&str> {
        let is_child = |name: &str| self.robot.joints.iter().any(|joint| joint.child.link == name);
        self.robot.links.iter().map(|link| link.name.as_str()).find(|name| !is_child(name))
    }
}
