//! Pepper's arms, head and bottom camera, built from its URDF.

use crate::chain::{Chain, Description, DescriptionError, Revolute};
use crate::tool::ToolPoint;
use nalgebra::{Isometry3, Point3};
use std::path::{Path, PathBuf};

/// The number of joints that place the hand (the hand's opening is a sixth value).
pub const ARM_JOINTS: usize = 5;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arm {
    Left,
    Right,
}

impl Arm {
    /// The arm a joint belongs to, by its name (`L...` or `R...`); `None` for head joints.
    pub fn of_joint(name: &str) -> Option<Self> {
        if name.starts_with('L') {
            Some(Self::Left)
        } else {
            name.starts_with('R').then_some(Self::Right)
        }
    }

    /// The `uint8` that `graspflow_msgs` messages carry (`LEFT=0`, `RIGHT=1`).
    pub fn code(self) -> u8 {
        match self {
            Self::Left => graspflow_schemas::graspflow_msgs::ARM_LEFT,
            Self::Right => graspflow_schemas::graspflow_msgs::ARM_RIGHT,
        }
    }

    /// The arm of a message's `uint8` code; anything but `LEFT` is the right arm.
    pub fn from_code(code: u8) -> Self {
        if code == graspflow_schemas::graspflow_msgs::ARM_LEFT {
            Self::Left
        } else {
            Self::Right
        }
    }

    /// Shoulder pitch, shoulder roll, elbow yaw, elbow roll, wrist yaw, then the hand.
    pub fn joint_names(&self) -> [&'static str; ARM_JOINTS + 1] {
        match self {
            Self::Left => {
                ["LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "LHand"]
            }
            Self::Right => {
                ["RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw", "RHand"]
            }
        }
    }

    fn gripper_link(&self) -> &'static str {
        match self {
            Self::Left => "l_gripper",
            Self::Right => "r_gripper",
        }
    }

    fn wrist_link(&self) -> &'static str {
        match self {
            Self::Left => "l_wrist",
            Self::Right => "r_wrist",
        }
    }
}

/// The joint angles (radians) that place one arm's hand.
pub type ArmAngles = [f64; ARM_JOINTS];

/// Pepper's kinematics: forward kinematics of both arms to a tool point, and of the camera.
#[derive(Clone, Debug)]
pub struct Pepper {
    left: Chain,
    right: Chain,
    camera: Chain,
    /// Every movable joint of the head, both arms and both hands, in `joint_states` order.
    body_joints: Vec<BodyJoint>,
}

/// One movable joint and its limits as the URDF states them.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyJoint {
    pub name: String,
    pub limits: Revolute,
}

/// The shipped description (`models/pepper/pepper.urdf`), found as `graspflow-assets` says.
pub fn default_urdf() -> Result<PathBuf, graspflow_assets::AssetError> {
    graspflow_assets::pepper_urdf()
}

impl Pepper {
    /// The shipped description ([`default_urdf`]).
    pub fn load_default() -> Result<Self, DescriptionError> {
        Self::load(&default_urdf()?)
    }

    pub fn load(urdf: &Path) -> Result<Self, DescriptionError> {
        let description = Description::load(urdf)?;
        let camera = description.chain("torso", "CameraBottom_optical_frame")?;
        let mut body_joints = movable_joints(&camera);
        for arm in [Arm::Left, Arm::Right] {
            body_joints.extend(movable_joints(&description.chain("torso", arm.gripper_link())?));
        }
        Ok(Self {
            left: description.chain("torso", Arm::Left.wrist_link())?,
            right: description.chain("torso", Arm::Right.wrist_link())?,
            camera,
            body_joints,
        })
    }

    pub fn arm(&self, arm: Arm) -> &Chain {
        match arm {
            Arm::Left => &self.left,
            Arm::Right => &self.right,
        }
    }

    /// The wrist frame in the torso frame.
    pub fn torso_from_wrist(&self, arm: Arm, angles: &ArmAngles) -> Isometry3<f64> {
        self.arm(arm).root_from_tip(angles)
    }

    /// Where the tool point is, in the torso frame, metres.
    pub fn torso_from_hand(&self, arm: Arm, angles: &ArmAngles, tool: ToolPoint) -> Point3<f64> {
        self.torso_from_wrist(arm, angles) * Point3::from(tool.wrist_from_tool())
    }

    /// The bottom camera's optical frame (z forward, x right, y down) in the torso frame.
    pub fn torso_from_camera(&self, head_yaw_rad: f64, head_pitch_rad: f64) -> Isometry3<f64> {
        self.camera.root_from_tip(&[head_yaw_rad, head_pitch_rad])
    }

    /// Head yaw, head pitch, then each arm's five joints and hand: the joints a body simulates.
    pub fn body_joints(&self) -> &[BodyJoint] {
        &self.body_joints
    }

    /// Joint limits of one arm's five placing joints, `(lower, upper)` radians.
    pub fn limits(&self, arm: Arm) -> [(f64, f64); ARM_JOINTS] {
        let mut limits = [(0.0, 0.0); ARM_JOINTS];
        for (slot, joint) in limits.iter_mut().zip(self.arm(arm).movable()) {
            if let Some(revolute) = &joint.motion {
                *slot = (revolute.lower_rad, revolute.upper_rad);
            }
        }
        limits
    }
}

fn movable_joints(chain: &Chain) -> Vec<BodyJoint> {
    let with_limits = |j: &crate::chain::ChainJoint| j.motion.clone().map(|limits| (j.name.clone(), limits));
    chain.joints.iter().filter_map(with_limits).map(|(name, limits)| BodyJoint { name, limits }).collect()
}
