//! Position inverse kinematics of one arm's tool point: damped least squares on a numerical
//! Jacobian, every step kept inside the joint limits and NAOqi's elbow anti-collision limits.

use crate::anticollision::elbow_roll_limits;
use crate::pepper::{Arm, ArmAngles, Pepper, ARM_JOINTS};
use crate::tool::ToolPoint;
use nalgebra::{Matrix3, Point3, SMatrix, SVector, Vector3};

const ELBOW_YAW: usize = 2;
const ELBOW_ROLL: usize = 3;
const MAX_ITERATIONS: usize = 1000;
const DAMPING: f64 = 0.02;
const STEP_RAD: f64 = 1e-6;
const COVERING_SEEDS: usize = 40;

/// How close a solution must come, metres.
pub const TOLERANCE_M: f64 = 1e-4;

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{arm:?} arm cannot reach ({x:.3}, {y:.3}, {z:.3}) m with its {tool} point within its limits; closest {residual_mm:.1} mm away")]
pub struct Unreachable {
    pub arm: Arm,
    pub tool: ToolPoint,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub residual_mm: f64,
}

/// Angles that put `tool` of `arm` at `torso_from_target`, starting from `seed` and, if that
/// fails, from a few spread-out postures.
pub fn solve(
    pepper: &Pepper,
    arm: Arm,
    tool: ToolPoint,
    torso_from_target: &Point3<f64>,
    seed: &ArmAngles,
) -> Result<ArmAngles, Unreachable> {
    let mut best: Option<(ArmAngles, f64)> = None;
    let limits = pepper.limits(arm);
    for start in std::iter::once(*seed).chain(spread_seeds(arm)).chain(covering_seeds(limits)) {
        let (angles, residual) = descend(pepper, arm, tool, torso_from_target, start, None);
        if residual < TOLERANCE_M {
            return Ok(angles);
        }
        if best.is_none_or(|(_, r)| residual < r) {
            best = Some((angles, residual));
        }
    }
    let residual_mm = best.map_or(f64::INFINITY, |(_, r)| r * 1000.0);
    let [x, y, z] = [torso_from_target.x, torso_from_target.y, torso_from_target.z];
    Err(Unreachable { arm, tool, x, y, z, residual_mm })
}

/// Of all the ways `tool` of `arm` reaches `torso_from_target`, the one nearest to the
/// `preferred` posture: each start descends with the posture error projected into the Jacobian's
/// null space, so the answer varies smoothly with the target (a person keeps a similar posture
/// across nearby grasps).
pub fn solve_near(
    pepper: &Pepper,
    arm: Arm,
    tool: ToolPoint,
    torso_from_target: &Point3<f64>,
    preferred: &ArmAngles,
) -> Result<ArmAngles, Unreachable> {
    let limits = pepper.limits(arm);
    let starts = std::iter::once(*preferred).chain(spread_seeds(arm)).chain(covering_seeds(limits));
    let reached = starts
        .map(|start| descend(pepper, arm, tool, torso_from_target, start, Some(preferred)))
        .filter(|(_, residual)| *residual < TOLERANCE_M)
        .map(|(angles, _)| angles);
    let nearest = reached.min_by(|a, b| posture_cost(a, preferred).total_cmp(&posture_cost(b, preferred)));
    match nearest {
        Some(angles) => Ok(angles),
        None => solve(pepper, arm, tool, torso_from_target, preferred),
    }
}

fn posture_cost(angles: &ArmAngles, preferred: &ArmAngles) -> f64 {
    angles.iter().zip(preferred).map(|(a, p)| (a - p).powi(2)).sum()
}

/// Postures spread over the workspace in front of the robot.
fn spread_seeds(arm: Arm) -> impl Iterator<Item = ArmAngles> {
    let side = if arm == Arm::Left { 1.0 } else { -1.0 };
    [
        [0.5, 0.3, -1.0, -0.8, 0.0],
        [0.0, 0.1, -1.5, -0.3, 0.0],
        [1.0, 0.6, -0.5, -1.2, 0.0],
        [0.3, 0.9, 0.0, -0.5, 0.0],
    ]
    .into_iter()
    .map(move |[sp, sr, ey, er, wy]| [sp, sr * side, ey * side, er * side, wy])
}

/// Starts that cover the whole joint box evenly (a Kronecker sequence), for targets whose basin
/// the hand-picked postures miss.
fn covering_seeds(limits: [(f64, f64); ARM_JOINTS]) -> impl Iterator<Item = ArmAngles> {
    const STEPS: [f64; ARM_JOINTS] = [0.414_213_6, 0.732_050_8, 0.236_068_0, 0.645_751_3, 0.316_624_8];
    (1..=COVERING_SEEDS).map(move |k| {
        std::array::from_fn(|i| {
            let (lower, upper) = limits[i];
            lower + (upper - lower) * (0.5 + k as f64 * STEPS[i]).fract()
        })
    })
}

/// Null-space gain: the fraction of the posture error corrected per step.
const POSTURE_GAIN: f64 = 0.05;

/// Damped least squares from `start`; with a `posture`, each step also moves towards it within the
/// Jacobian's null space (so it runs all iterations rather than stopping on reaching the target).
fn descend(
    pepper: &Pepper,
    arm: Arm,
    tool: ToolPoint,
    target: &Point3<f64>,
    start: ArmAngles,
    posture: Option<&ArmAngles>,
) -> (ArmAngles, f64) {
    let limits = pepper.limits(arm);
    let mut angles = clamp(arm, &limits, start);
    for _ in 0..MAX_ITERATIONS {
        let error = target - pepper.torso_from_hand(arm, &angles, tool);
        if posture.is_none() && error.norm() < TOLERANCE_M * 0.1 {
            break;
        }
        let jacobian = jacobian(pepper, arm, tool, &angles);
        let damped = jacobian * jacobian.transpose() + Matrix3::identity() * DAMPING * DAMPING;
        let Some(inverse) = damped.try_inverse() else { break };
        let pseudo_inverse = jacobian.transpose() * inverse;
        let mut step = pseudo_inverse * error;
        if let Some(preferred) = posture {
            let null_space = SMatrix::<f64, ARM_JOINTS, ARM_JOINTS>::identity() - pseudo_inverse * jacobian;
            let towards: SVector<f64, ARM_JOINTS> = SVector::from_fn(|i, _| preferred[i] - angles[i]);
            step += null_space * towards * POSTURE_GAIN;
        }
        let next: ArmAngles = std::array::from_fn(|i| angles[i] + step[i]);
        angles = clamp(arm, &limits, next);
    }
    let residual = (target - pepper.torso_from_hand(arm, &angles, tool)).norm();
    (angles, residual)
}

fn jacobian(pepper: &Pepper, arm: Arm, tool: ToolPoint, angles: &ArmAngles) -> SMatrix<f64, 3, ARM_JOINTS> {
    let here = pepper.torso_from_hand(arm, angles, tool);
    let mut jacobian = SMatrix::<f64, 3, ARM_JOINTS>::zeros();
    for joint in 0..ARM_JOINTS {
        let mut moved = *angles;
        moved[joint] += STEP_RAD;
        let column: Vector3<f64> = (pepper.torso_from_hand(arm, &moved, tool) - here) / STEP_RAD;
        jacobian.set_column(joint, &column);
    }
    jacobian
}

/// Joint limits first, then the elbow roll range that the elbow yaw allows.
pub fn clamp(arm: Arm, limits: &[(f64, f64); ARM_JOINTS], angles: ArmAngles) -> ArmAngles {
    let mut clamped: ArmAngles = std::array::from_fn(|i| angles[i].clamp(limits[i].0, limits[i].1));
    let (min, max) = elbow_roll_limits(arm, clamped[ELBOW_YAW]);
    clamped[ELBOW_ROLL] = clamped[ELBOW_ROLL].clamp(min, max);
    clamped
}

/// Whether `angles` respect the joint limits and the elbow anti-collision limits.
pub fn within_limits(pepper: &Pepper, arm: Arm, angles: &ArmAngles) -> bool {
    let limits = pepper.limits(arm);
    let joints_ok = angles.iter().zip(limits).all(|(a, (lo, hi))| (lo..=hi).contains(a));
    let (min, max) = elbow_roll_limits(arm, angles[ELBOW_YAW]);
    joints_ok && (min..=max).contains(&angles[ELBOW_ROLL])
}
