//! NAOqi's elbow anti-collision limits: the allowed elbow roll depends on the elbow yaw.
//! Table for the left arm (degrees); the right arm is the mirror image.

use crate::pepper::Arm;

/// Where elbow yaw and elbow roll stand among an arm's joints (`Arm::joint_names` order).
pub const ELBOW_YAW_INDEX: usize = 2;
pub const ELBOW_ROLL_INDEX: usize = 3;

/// LElbowYaw (deg) -> (LElbowRoll min, max) (deg), from shared/pepper-facts.md.
const LEFT_ELBOW: [(f64, f64, f64); 5] = [
    (-119.5, -78.0, -0.5),
    (-60.0, -78.0, -0.5),
    (0.0, -89.5, -0.5),
    (99.5, -89.5, -0.5),
    (119.5, -83.0, -0.5),
];

/// The allowed elbow roll `(min, max)` in radians for an elbow yaw in radians, linearly
/// interpolated in the table and held constant beyond its ends.
pub fn elbow_roll_limits(arm: Arm, elbow_yaw_rad: f64) -> (f64, f64) {
    let mirror = if arm == Arm::Right { -1.0 } else { 1.0 };
    let yaw_deg = (elbow_yaw_rad * mirror).to_degrees();
    let (min_deg, max_deg) = interpolate(yaw_deg);
    let (min, max) = (min_deg.to_radians() * mirror, max_deg.to_radians() * mirror);
    if min <= max {
        (min, max)
    } else {
        (max, min)
    }
}

fn interpolate(yaw_deg: f64) -> (f64, f64) {
    let first = LEFT_ELBOW[0];
    let last = LEFT_ELBOW[LEFT_ELBOW.len() - 1];
    if yaw_deg <= first.0 {
        return (first.1, first.2);
    }
    for pair in LEFT_ELBOW.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if yaw_deg <= b.0 {
            let t = (yaw_deg - a.0) / (b.0 - a.0);
            return (a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2));
        }
    }
    (last.1, last.2)
}
