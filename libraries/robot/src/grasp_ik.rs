//! Inverse kinematics of a whole grasp pose: a point of the wrist frame at a target and a direction
//! of the wrist frame pointing straight up (the hand's tilt over the table fixed; only its yaw about
//! the vertical free). Five joints, five constraints: damped least squares on a numerical Jacobian,
//! every step kept inside the joint and elbow anti-collision limits.

use crate::ik::{clamp, Unreachable};
use crate::pepper::{Arm, ArmAngles, Pepper, ARM_JOINTS};
use crate::tool::ToolPoint;
use nalgebra::{Point3, SMatrix, SVector, Unit, Vector3};

const MAX_ITERATIONS: usize = 200;
const DAMPING: f64 = 1e-4;
const STEP_RAD: f64 = 1e-6;
const MAX_STEP_RAD: f64 = 0.2;
/// How much a radian of tilt counts against a metre of position.
const TILT_WEIGHT: f64 = 0.3;
/// How close a pose must come: metres, and radians of tilt.
pub const POSITION_TOLERANCE_M: f64 = 1e-3;
pub const TILT_TOLERANCE_RAD: f64 = 0.02;

/// A grasp pose of the right arm's wrist frame; the left arm's is its mirror in the torso's x-z
/// plane (every y component changes sign).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WristGrasp {
    /// Where the grasped object's centre sits in the wrist frame, metres.
    pub wrist_from_object: Vector3<f64>,
    /// The wrist-frame direction that points straight up (torso +z) at the grasp.
    pub up_in_wrist: Unit<Vector3<f64>>,
}

impl WristGrasp {
    /// The same grasp for `arm`.
    pub fn for_arm(&self, arm: Arm) -> (Vector3<f64>, Vector3<f64>) {
        let mirror = |v: Vector3<f64>| if arm == Arm::Left { Vector3::new(v.x, -v.y, v.z) } else { v };
        (mirror(self.wrist_from_object), mirror(self.up_in_wrist.into_inner()))
    }
}

/// Angles that put the object of `grasp` at `torso_from_object` with the grasp's up direction
/// vertical, from the first of `seeds` that reaches it.
pub fn solve_grasp(
    pepper: &Pepper,
    arm: Arm,
    grasp: &WristGrasp,
    torso_from_object: &Point3<f64>,
    seeds: &[ArmAngles],
) -> Result<ArmAngles, Unreachable> {
    let mut best: Option<(ArmAngles, f64)> = None;
    for seed in seeds {
        let angles = descend(pepper, arm, grasp, torso_from_object, *seed);
        let (position_m, tilt_rad) = pose_error(pepper, arm, grasp, torso_from_object, &angles);
        if position_m < POSITION_TOLERANCE_M && tilt_rad < TILT_TOLERANCE_RAD {
            return Ok(angles);
        }
        let cost = position_m + 0.01 * tilt_rad;
        if best.is_none_or(|(_, c)| cost < c) {
            best = Some((angles, cost));
        }
    }
    let residual_mm = best.map_or(f64::INFINITY, |(_, cost)| cost * 1000.0);
    let [x, y, z] = [torso_from_object.x, torso_from_object.y, torso_from_object.z];
    Err(Unreachable { arm, tool: ToolPoint::default(), x, y, z, residual_mm })
}

/// Position error (metres) and tilt error (radians) of `angles` for the grasp.
pub fn pose_error(
    pepper: &Pepper,
    arm: Arm,
    grasp: &WristGrasp,
    target: &Point3<f64>,
    angles: &ArmAngles,
) -> (f64, f64) {
    let (object, up) = placed(pepper, arm, grasp, angles);
    ((object - target).norm(), up.z.clamp(-1.0, 1.0).acos())
}

/// Where `angles` put the grasp's object point and its up direction, in the torso frame.
fn placed(pepper: &Pepper, arm: Arm, grasp: &WristGrasp, angles: &ArmAngles) -> (Point3<f64>, Vector3<f64>) {
    let (object, up) = grasp.for_arm(arm);
    let wrist = pepper.torso_from_wrist(arm, angles);
    (wrist * Point3::from(object), wrist.rotation * up)
}

fn residual(
    pepper: &Pepper,
    arm: Arm,
    grasp: &WristGrasp,
    target: &Point3<f64>,
    angles: &ArmAngles,
) -> SVector<f64, 6> {
    let (object, up) = placed(pepper, arm, grasp, angles);
    let (position, tilt) = (object - target, (up - Vector3::z()) * TILT_WEIGHT);
    SVector::from_column_slice(&[position.x, position.y, position.z, tilt.x, tilt.y, tilt.z])
}

fn descend(
    pepper: &Pepper,
    arm: Arm,
    grasp: &WristGrasp,
    target: &Point3<f64>,
    seed: ArmAngles,
) -> ArmAngles {
    let limits = pepper.limits(arm);
    let mut angles = clamp(arm, &limits, seed);
    for _ in 0..MAX_ITERATIONS {
        let here = residual(pepper, arm, grasp, target, &angles);
        let mut jacobian = SMatrix::<f64, 6, ARM_JOINTS>::zeros();
        for joint in 0..ARM_JOINTS {
            let mut moved = angles;
            moved[joint] += STEP_RAD;
            jacobian.set_column(joint, &((residual(pepper, arm, grasp, target, &moved) - here) / STEP_RAD));
        }
        let normal =
            jacobian.transpose() * jacobian + SMatrix::<f64, ARM_JOINTS, ARM_JOINTS>::identity() * DAMPING;
        let Some(step) = normal.lu().solve(&(-jacobian.transpose() * here)) else { break };
        let step = step.map(|s| s.clamp(-MAX_STEP_RAD, MAX_STEP_RAD));
        angles = clamp(arm, &limits, std::array::from_fn(|i| angles[i] + step[i]));
        if step.norm() < 1e-9 {
            break;
        }
    }
    angles
}
