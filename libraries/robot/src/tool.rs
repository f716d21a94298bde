//! Which point of the hand a position means. Pepper has three published definitions; every
//! reported error names the one it used.

use nalgebra::Vector3;
use std::fmt;
use std::str::FromStr;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ToolPoint {
    /// The URDF gripper origin: wrist + (0.025, 0, 0).
    UrdfGripper,
    /// NAOqi's `LArm`/`RArm` effector: wrist + (0.0695, 0, -0.0303).
    #[default]
    NaoqiHand,
    /// qibullet's gripper: wrist + (0.07, 0, -0.018).
    Qibullet,
}

impl ToolPoint {
    pub const ALL: [ToolPoint; 3] = [ToolPoint::UrdfGripper, ToolPoint::NaoqiHand, ToolPoint::Qibullet];

    /// The tool point in the wrist frame, metres.
    pub fn wrist_from_tool(&self) -> Vector3<f64> {
        match self {
            Self::UrdfGripper => Vector3::new(0.025, 0.0, 0.0),
            Self::NaoqiHand => Vector3::new(0.0695, 0.0, -0.0303),
            Self::Qibullet => Vector3::new(0.07, 0.0, -0.018),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Self::UrdfGripper => "urdf_gripper",
            Self::NaoqiHand => "naoqi_hand",
            Self::Qibullet => "qibullet",
        }
    }
}

impl fmt::Display for ToolPoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A tool point name that is none of [`ToolPoint::ALL`].
#[derive(Debug, thiserror::Error)]
#[error("unknown tool point {0:?}: urdf_gripper, naoqi_hand or qibullet")]
pub struct UnknownToolPoint(pub String);

impl FromStr for ToolPoint {
    type Err = UnknownToolPoint;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|t| t.name() == text).ok_or_else(|| UnknownToolPoint(text.to_string()))
    }
}
