//! What each arm joint may do, from the robot description.

use graspflow_robot::{Arm, Pepper};

#[derive(Clone, Debug, PartialEq)]
pub struct JointLimit {
    pub name: String,
    pub lower_rad: f64,
    pub upper_rad: f64,
    pub max_velocity_rad_per_s: f64,
}

/// One arm's six joints (five placing joints, then the hand) and their limits.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmLimits {
    pub arm: Arm,
    pub joints: Vec<JointLimit>,
}

impl ArmLimits {
    /// The limits of `arm` as `pepper`'s URDF states them; `None` if it lacks a joint.
    pub fn of(pepper: &Pepper, arm: Arm) -> Option<Self> {
        let joints = arm
            .joint_names()
            .iter()
            .map(|name| {
                let joint = pepper.body_joints().iter().find(|j| j.name == *name)?;
                Some(JointLimit {
                    name: joint.name.clone(),
                    lower_rad: joint.limits.lower_rad,
                    upper_rad: joint.limits.upper_rad,
                    max_velocity_rad_per_s: joint.limits.max_velocity_rad_per_s,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Self { arm, joints })
    }

    /// Both arms.
    pub fn both(pepper: &Pepper) -> Option<[Self; 2]> {
        Some([Self::of(pepper, Arm::Left)?, Self::of(pepper, Arm::Right)?])
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|joint| joint.name.as_str())
    }
}
