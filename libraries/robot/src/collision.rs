//! The arm's collision shape, checked against boxes (a table top, a cube). The shipped URDF has
//! no collision geometry (Pepper's meshes may not be shipped), so every link is a chain of spheres
//! from stated dimensions: the upper arm and forearm as swept spheres along the bones the URDF
//! gives, the palm as a plate of spheres in the wrist frame, and the four fingers and the thumb
//! as lines of spheres from their bases (the finger joint origins of qiBullet's Pepper URDF) to
//! tips that curl from open to closed with the hand's opening.
//!
//! Radii (half the outer thickness, taken generously from Pepper's published 1210 mm height and
//! photographs; no datasheet gives them): shoulder 50 mm, upper arm 35 mm, forearm 30 mm, palm
//! 12 mm thick either side of its plate, fingers 8 mm. A distance below zero is a penetration.

use crate::pepper::{Arm, ArmAngles, Pepper};
use nalgebra::{Isometry3, Point3, Vector3};

/// One link's spheres in the torso frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkShape {
    pub link: String,
    /// Whether the link grips (fingers, thumb): it may touch what the hand holds.
    pub grips: bool,
    pub spheres: Vec<(Point3<f64>, f64)>,
}

/// An axis-aligned box in the torso frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Point3<f64>,
    pub max: Point3<f64>,
}

impl Aabb {
    /// Signed distance from `point` to the box: positive outside, minus the depth inside.
    pub fn signed_distance(&self, point: &Point3<f64>) -> f64 {
        let below = self.min - point;
        let above = point - self.max;
        let outside = below.sup(&above);
        let clamped = outside.map(|v| v.max(0.0));
        if clamped.norm() > 0.0 {
            clamped.norm()
        } else {
            outside.max()
        }
    }
}

/// How thick a table's top board is taken to be: a link inside it is in the table.
pub const TABLE_TOP_THICKNESS_M: f64 = 0.03;

/// A table's top board: `TABLE_TOP_THICKNESS_M` under `top_z_m`, over `x_m` by `y_m` (torso frame).
pub fn table_top(top_z_m: f64, x_m: (f64, f64), y_m: (f64, f64)) -> Aabb {
    Aabb {
        min: Point3::new(x_m.0, y_m.0, top_z_m - TABLE_TOP_THICKNESS_M),
        max: Point3::new(x_m.1, y_m.1, top_z_m),
    }
}

/// The nearest a link comes to a box: its clearance (negative: the depth inside) and its name.
#[derive(Clone, Debug, PartialEq)]
pub struct Nearest {
    pub link: String,
    pub clearance_m: f64,
}

/// The smallest clearance of `links` to `obstacle`; `None` when `links` is empty.
pub fn nearest<'a>(links: impl IntoIterator<Item = &'a LinkShape>, obstacle: &Aabb) -> Option<Nearest> {
    let each = links.into_iter().map(|shape| {
        let clearance_m = shape
            .spheres
            .iter()
            .map(|(centre, radius)| obstacle.signed_distance(centre) - radius)
            .fold(f64::INFINITY, f64::min);
        Nearest { link: shape.link.clone(), clearance_m }
    });
    each.min_by(|a, b| a.clearance_m.total_cmp(&b.clearance_m))
}

const SHOULDER_RADIUS_M: f64 = 0.05;
const UPPER_ARM_RADIUS_M: f64 = 0.035;
const FOREARM_RADIUS_M: f64 = 0.03;
const PALM_RADIUS_M: f64 = 0.012;
const FINGER_RADIUS_M: f64 = 0.008;
/// Spheres along a bone are at most this far apart (well under every radius, so the swept
/// surface is covered to within a millimetre).
const SPACING_M: f64 = 0.01;

/// The right hand's finger bases in the wrist frame (qiBullet's `RFinger{1,2,3,4}1`, `RThumb1`
/// joint origins) and each tip open and closed; the left hand mirrors y. The fingers' three 18 mm
/// phalanges reach 54 mm; closed on a 35 mm cube, they curl round its far face down to the NAOqi
/// hand point's height (z -30 mm, the cube's middle), the thumb against its side.
const FINGERS: [([f64; 3], [f64; 3], [f64; 3]); 5] = [
    ([0.0821, 0.0268, 0.004], [0.135, 0.03, -0.01], [0.095, 0.027, -0.03]),
    ([0.0873, 0.0073, 0.006], [0.14, 0.008, -0.01], [0.10, 0.007, -0.03]),
    ([0.0833, -0.0123, 0.004], [0.135, -0.013, -0.01], [0.095, -0.012, -0.03]),
    ([0.074, -0.0309, 0.0], [0.125, -0.035, -0.01], [0.088, -0.031, -0.03]),
    ([0.0482, 0.0357, -0.0199], [0.06, 0.065, -0.035], [0.06, 0.025, -0.035]),
];

/// Every link of `arm` at `angles` with the hand `opening` (0 closed .. 1 open), torso frame.
pub fn arm_shape(pepper: &Pepper, arm: Arm, angles: &ArmAngles, opening: f64) -> Vec<LinkShape> {
    let frames = pepper.arm(arm).frames(angles);
    // The arm chain is shoulder pitch, shoulder roll, elbow yaw, elbow roll, wrist yaw.
    let pose = |i: usize| frames.get(i).map_or_else(Isometry3::identity, |(_, pose)| *pose);
    let [bicep, elbow, forearm, wrist] = [1, 2, 3, 4].map(pose);
    let names = link_names(arm);
    let wrist_tip = wrist.translation.vector.into();
    let mut shapes = vec![
        bone(names[0], &[bicep.translation.vector.into()], SHOULDER_RADIUS_M),
        bone(
            names[1],
            &[bicep.translation.vector.into(), elbow.translation.vector.into()],
            UPPER_ARM_RADIUS_M,
        ),
        bone(names[2], &[forearm.translation.vector.into(), wrist_tip], FOREARM_RADIUS_M),
        palm(names[3], &wrist),
    ];
    shapes.extend(fingers(arm, &wrist, opening.clamp(0.0, 1.0)));
    shapes
}

/// Shoulder, upper arm, forearm, palm.
fn link_names(arm: Arm) -> [&'static str; 4] {
    match arm {
        Arm::Left => ["LShoulder", "LBicep", "LForeArm", "l_wrist"],
        Arm::Right => ["RShoulder", "RBicep", "RForeArm", "r_wrist"],
    }
}

/// Spheres every `SPACING_M` along the polyline through `points`.
fn bone(link: &str, points: &[Point3<f64>], radius_m: f64) -> LinkShape {
    let mut spheres = vec![(points[0], radius_m)];
    for pair in points.windows(2) {
        let steps = ((pair[1] - pair[0]).norm() / SPACING_M).ceil().max(1.0) as usize;
        spheres.extend(
            (1..=steps).map(|k| (pair[0] + (pair[1] - pair[0]) * (k as f64 / steps as f64), radius_m)),
        );
    }
    LinkShape { link: link.into(), grips: false, spheres }
}

/// The palm: a plate in the wrist frame's x-y plane, x 10..85 mm, y ±30 mm.
fn palm(link: &str, torso_from_wrist: &Isometry3<f64>) -> LinkShape {
    let mut spheres = Vec::new();
    for i in 0..=7 {
        for j in 0..=5 {
            let local =
                Point3::new(0.01 + 0.075 * f64::from(i) / 7.0, -0.03 + 0.06 * f64::from(j) / 5.0, 0.0);
            spheres.push((torso_from_wrist * local, PALM_RADIUS_M));
        }
    }
    LinkShape { link: link.into(), grips: false, spheres }
}

fn fingers(arm: Arm, torso_from_wrist: &Isometry3<f64>, opening: f64) -> Vec<LinkShape> {
    let side = if arm == Arm::Left { -1.0 } else { 1.0 };
    let prefix = if arm == Arm::Left { "L" } else { "R" };
    let names = ["Finger1", "Finger2", "Finger3", "Finger4", "Thumb"];
    FINGERS
        .iter()
        .zip(names)
        .map(|((base, open, closed), name)| {
            let at = |p: [f64; 3]| torso_from_wrist * Point3::new(p[0], side * p[1], p[2]);
            let tip = Vector3::from(*closed) + (Vector3::from(*open) - Vector3::from(*closed)) * opening;
            let mut shape = bone(&format!("{prefix}{name}"), &[at(*base), at(tip.into())], FINGER_RADIUS_M);
            shape.grips = true;
            shape
        })
        .collect()
}
