//! A stick figure for viewers: the shipped URDF is kinematics only (no meshes), so a 3D panel
//! would draw nothing but frames. [`with_stick_visuals`] gives every link a sphere at its origin
//! and a cylinder to each child joint, so the robot is seen moving in Foxglove or RViz.

use crate::chain::{Description, DescriptionError};
use nalgebra::{UnitQuaternion, Vector3};
use urdf_rs::{Color, Geometry, Material, Pose, Vec3, Vec4, Visual};

/// Links shorter than this get no cylinder (the hand's offsets, coincident frames).
const MIN_SEGMENT_M: f64 = 0.005;
const LIMB_RADIUS_M: f64 = 0.02;
const JOINT_RADIUS_M: f64 = 0.028;

/// The URDF text of `description` with primitive visuals added to each link.
pub fn with_stick_visuals(description: &Description) -> Result<String, DescriptionError> {
    let mut robot = description.robot.clone();
    let segments: Vec<(String, Vector3<f64>)> = robot
        .joints
        .iter()
        .map(|joint| (joint.parent.link.clone(), Vector3::from(*joint.origin.xyz)))
        .collect();
    for link in &mut robot.links {
        link.visual.push(joint_sphere());
        for (_, offset) in segments.iter().filter(|(parent, _)| parent == &link.name) {
            if offset.norm() >= MIN_SEGMENT_M {
                link.visual.push(limb(offset));
            }
        }
    }
    urdf_rs::write_to_string(&robot)
        .map_err(|err| DescriptionError::Parse { path: "stick visuals".into(), message: err.to_string() })
}

fn joint_sphere() -> Visual {
    Visual {
        name: None,
        origin: Pose::default(),
        geometry: Geometry::Sphere { radius: JOINT_RADIUS_M },
        material: Some(material("joint", [0.35, 0.38, 0.42, 1.0])),
    }
}

/// A cylinder from the link origin to `offset` (URDF cylinders lie along z, centred).
fn limb(offset: &Vector3<f64>) -> Visual {
    let rotation = UnitQuaternion::rotation_between(&Vector3::z(), offset)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let (roll, pitch, yaw) = rotation.euler_angles();
    let middle = offset / 2.0;
    Visual {
        name: None,
        origin: Pose { xyz: Vec3([middle.x, middle.y, middle.z]), rpy: Vec3([roll, pitch, yaw]) },
        geometry: Geometry::Cylinder { radius: LIMB_RADIUS_M, length: offset.norm() },
        material: Some(material("shell", [0.92, 0.92, 0.90, 1.0])),
    }
}

fn material(name: &str, rgba: [f64; 4]) -> Material {
    Material { name: name.into(), color: Some(Color { rgba: Vec4(rgba) }), texture: None }
}
