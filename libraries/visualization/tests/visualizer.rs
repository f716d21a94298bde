//! The transform tree, the annotations and the hand path, called directly.

use graspflow_robot::{default_urdf, Arm, Description, Pepper, ToolPoint};
use graspflow_schemas::builtin_interfaces::{Duration, Time};
use graspflow_schemas::geometry_msgs::TransformStamped;
use graspflow_schemas::graspflow_msgs::MarkerDetection;
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use graspflow_schemas::visualization_msgs::MARKER_LINE_STRIP;
use graspflow_visualization::{annotate, HandPath, HandPathError, TfTree};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

const STAMP: Time = Time { sec: 1_765_000_000, nanosec: 5 };

fn tree() -> TfTree {
    TfTree::new(&Description::load(&default_urdf().expect("urdf")).expect("parses"))
}

fn isometry(t: &TransformStamped) -> Isometry3<f64> {
    let (v, q) = (t.transform.translation, t.transform.rotation);
    Isometry3::from_parts(
        Translation3::new(v.x, v.y, v.z),
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

/// Chains the transforms from `root` down to `tip`, as a viewer does.
fn lookup(transforms: &[TransformStamped], root: &str, tip: &str) -> Isometry3<f64> {
    let mut pose = Isometry3::identity();
    let mut frame = tip.to_string();
    while frame != root {
        let t = transforms
            .iter()
            .find(|t| t.child_frame_id == frame)
            .unwrap_or_else(|| panic!("no parent of {frame}"));
        pose = isometry(t) * pose;
        frame = t.header.frame_id.clone();
    }
    pose
}

#[test]
fn the_transforms_chain_from_the_torso_to_each_hand_as_forward_kinematics_says() {
    let angles = [0.5, 0.2, -1.2, -0.7, 0.3];
    let mut names: Vec<String> = Arm::Right.joint_names()[..5].iter().map(|s| s.to_string()).collect();
    names.push("HeadYaw".into());
    let mut position = angles.to_vec();
    position.push(0.25);
    let state =
        JointState { header: Header::new(STAMP, "torso"), name: names, position, ..Default::default() };
    let tree = tree();
    let moving = tree.moving(&state);
    assert_eq!(moving.transforms.len(), 17, "every revolute joint");
    assert!(moving.transforms.iter().all(|t| t.header.stamp == STAMP));
    let mut all = moving.transforms;
    all.extend(tree.fixed(STAMP).transforms);
    let pepper = Pepper::load_default().expect("loads");
    let by_tf = lookup(&all, "torso", "r_wrist");
    let by_fk = pepper.torso_from_wrist(Arm::Right, &angles);
    assert!((by_tf.translation.vector - by_fk.translation.vector).norm() < 1e-9);
    let poses = graspflow_visualization::tf_tree::poses_in("torso", &all);
    assert_eq!(poses.len(), 21, "every link reached from the torso");
    assert!((poses["r_wrist"].translation.vector - by_fk.translation.vector).norm() < 1e-9);
    let camera = lookup(&all, "torso", "CameraBottom_optical_frame");
    assert!(
        (camera.translation.vector - pepper.torso_from_camera(0.25, 0.0).translation.vector).norm() < 1e-9
    );
}

#[test]
fn a_non_finite_reading_draws_the_joint_at_zero_instead_of_poisoning_the_tree() {
    let state =
        JointState { name: vec!["LElbowRoll".into()], position: vec![f64::NAN], ..Default::default() };
    let moving = tree().moving(&state);
    assert!(moving.transforms.iter().all(|t| t.transform.rotation.w.is_finite()));
}

#[test]
fn the_annotation_sits_on_the_centroid_and_carries_the_frame_stamp() {
    let detection = MarkerDetection {
        header: Header::new(STAMP, "CameraBottom_optical_frame"),
        found: true,
        cx: 100.0,
        cy: 50.0,
        area_px: 400,
        ..Default::default()
    };
    let drawn = annotate(&detection);
    let circle = &drawn.circles[0];
    assert_eq!((circle.position.x, circle.position.y), (100.5, 50.5));
    assert_eq!(circle.timestamp, STAMP);
    assert!((circle.diameter - (1600.0 / std::f64::consts::PI).sqrt()).abs() < 1e-9);
    assert_eq!(drawn.points.len(), 2);
    let none = annotate(&MarkerDetection { found: false, ..detection });
    assert!(none.circles.is_empty());
    assert_eq!(none.texts[0].text, "no mark");
}

fn trajectory(arm: Arm, points: usize) -> JointTrajectory {
    JointTrajectory {
        header: Header::new(STAMP, "torso"),
        joint_names: arm.joint_names().iter().map(|s| s.to_string()).collect(),
        points: (0..points)
            .map(|i| JointTrajectoryPoint {
                positions: vec![1.4 - 0.05 * i as f64, 0.1, -1.0, -0.5, 0.0, 0.6],
                time_from_start: Duration::from_secs_f64(0.125 * i as f64),
                ..Default::default()
            })
            .collect(),
    }
}

#[test]
fn the_hand_path_passes_through_the_tool_point_of_every_trajectory_point() {
    let pepper = Pepper::load_default().expect("loads");
    let path = HandPath::new(pepper.clone(), ToolPoint::NaoqiHand);
    let planned = trajectory(Arm::Left, 21);
    let [line, spheres] = path.markers(&planned).expect("an arm's trajectory");
    assert_eq!(
        (line.marker_type, line.points.len(), line.header.frame_id.as_str()),
        (MARKER_LINE_STRIP, 21, "torso")
    );
    assert_eq!(spheres.points, line.points);
    let last = planned.points[20].positions[..5].try_into().expect("five");
    let hand = pepper.torso_from_hand(Arm::Left, &last, ToolPoint::NaoqiHand);
    let drawn = line.points[20];
    assert!((drawn.x - hand.x).abs() + (drawn.y - hand.y).abs() + (drawn.z - hand.z).abs() < 1e-12);
}

#[test]
fn a_trajectory_of_no_arm_or_with_short_points_is_refused_with_what_is_wrong() {
    let path = HandPath::new(Pepper::load_default().expect("loads"), ToolPoint::NaoqiHand);
    let mut head = trajectory(Arm::Left, 2);
    head.joint_names = vec!["HeadYaw".into()];
    assert!(matches!(path.markers(&head), Err(HandPathError::NotAnArm(_))));
    let mut short = trajectory(Arm::Right, 3);
    short.points[2].positions.truncate(2);
    let err = path.markers(&short).expect_err("short");
    assert_eq!(err.to_string(), "trajectory: point 2 has 2 positions for 6 joints");
}
