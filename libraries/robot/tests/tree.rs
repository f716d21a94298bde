//! The joint tree (what `/tf` is made of) against the arm chains, and the viewers' stick figure.

use graspflow_robot::camera::Calibration;
use graspflow_robot::visuals::with_stick_visuals;
use graspflow_robot::{default_urdf, Arm, Description, LinkJoint, Pepper};
use nalgebra::Isometry3;
use std::collections::HashMap;

fn description() -> Description {
    Description::load(&default_urdf().expect("shipped URDF")).expect("parses")
}

/// Composes the tree's transforms from `root` to `tip` at the given joint angles.
fn compose(joints: &[LinkJoint], root: &str, tip: &str, angles: &HashMap<&str, f64>) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    let mut link = tip.to_string();
    while link != root {
        let joint = joints.iter().find(|j| j.child_link == link).expect("a joint leads to every link");
        let angle = angles.get(joint.joint.name.as_str()).copied().unwrap_or(0.0);
        pose = joint.parent_from_child(angle) * pose;
        link = joint.parent_link.clone();
    }
    pose
}

#[test]
fn the_tree_composes_to_the_arm_chain_and_the_camera() {
    let joints = description().link_joints();
    let pepper = Pepper::load_default().expect("loads");
    let arm_angles = [0.4, 0.3, -1.0, -0.6, 0.2];
    let names = Arm::Left.joint_names();
    let angles: HashMap<&str, f64> = names.iter().copied().zip(arm_angles).collect();
    let by_tree = compose(&joints, "torso", "l_wrist", &angles);
    let by_chain = pepper.torso_from_wrist(Arm::Left, &arm_angles);
    assert!((by_tree.translation.vector - by_chain.translation.vector).norm() < 1e-12);
    assert!(by_tree.rotation.angle_to(&by_chain.rotation) < 1e-12);
    let head: HashMap<&str, f64> = [("HeadYaw", 0.3), ("HeadPitch", 0.2)].into_iter().collect();
    let camera = compose(&joints, "torso", "CameraBottom_optical_frame", &head);
    assert!(
        (camera.translation.vector - pepper.torso_from_camera(0.3, 0.2).translation.vector).norm() < 1e-12
    );
}

#[test]
fn every_link_but_the_root_has_one_parent() {
    let description = description();
    assert_eq!(description.root_link(), Some("torso"));
    let joints = description.link_joints();
    assert_eq!(joints.len(), 20);
    assert_eq!(joints.iter().filter(|j| j.is_fixed()).count(), 3);
}

#[test]
fn the_stick_figure_keeps_the_kinematics_and_draws_every_link() {
    let urdf = with_stick_visuals(&description()).expect("writes");
    let figure = Description::parse(&urdf, "stick figure").expect("parses back");
    assert_eq!(figure.link_joints(), description().link_joints());
    assert_eq!(urdf.matches("<sphere").count(), 21, "a sphere at every link");
    // Torso to neck and shoulders, the upper arms and forearms, the leg: the long segments.
    assert!(urdf.matches("<cylinder").count() >= 10, "{urdf}");
}

#[test]
fn camera_info_holds_the_facts_intrinsics_and_scales() {
    let info = Calibration::PEPPER_BOTTOM.camera_info(Default::default());
    assert_eq!((info.width, info.height, info.distortion_model.as_str()), (320, 240, "plumb_bob"));
    assert_eq!(info.k, [278.236, 0.0, 156.194, 0.0, 279.380, 126.007, 0.0, 0.0, 1.0]);
    assert_eq!(info.d, vec![-0.0481870, 0.0201858, 0.0030362, -0.0017224, 0.0]);
    let doubled = Calibration::PEPPER_BOTTOM.scaled_to(640, 480);
    assert!((doubled.fx - 2.0 * 278.236).abs() < 1e-9 && (doubled.cy - 2.0 * 126.007).abs() < 1e-9);
}
