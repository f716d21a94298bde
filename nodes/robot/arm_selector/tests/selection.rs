//! The selector pairs a detection with the head state at or before its stamp, skips what it cannot
//! use, and asks the SVM.

use graspflow_arm_selector::{Selector, SelectorConfig, Skip};
use graspflow_learn::svm::{ArmSelector, SvmConfig};
use graspflow_robot::Arm;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{MarkerDetection, ARM_LEFT, ARM_RIGHT};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;

const T0: u64 = 1_800_000_000_000_000_000;

/// An SVM that says left for marks on the left of the image (small Cx).
fn selector() -> Selector {
    let mut features = Vec::new();
    let mut arms = Vec::new();
    for i in 0..40 {
        let cx = 20.0 + 7.0 * f64::from(i);
        features.push([cx, 120.0 + f64::from(i % 5), 0.2, 0.0]);
        arms.push(if cx < 160.0 { Arm::Left } else { Arm::Right });
    }
    let svm = ArmSelector::train(&features, &arms, SvmConfig::default()).expect("trains");
    Selector::new(svm, SelectorConfig::default())
}

fn head(stamp_nanos: u64, yaw: f64, pitch: f64, speed: f64) -> JointState {
    JointState {
        header: Header::new(Time::from_nanos(stamp_nanos), "torso"),
        name: vec!["HeadYaw".into(), "HeadPitch".into()],
        position: vec![yaw, pitch],
        velocity: vec![speed, 0.0],
        effort: vec![],
    }
}

fn detection(stamp_nanos: u64, cx: f64) -> MarkerDetection {
    MarkerDetection {
        header: Header::new(Time::from_nanos(stamp_nanos), "CameraBottom_optical_frame"),
        found: true,
        cx,
        cy: 122.0,
        area_px: 80,
        confidence: 1.0,
        image_width: 320,
        image_height: 240,
    }
}

#[test]
fn a_detection_takes_the_head_angles_at_or_before_its_stamp() {
    let mut selector = selector();
    selector.on_joint_state(&head(T0, 0.10, 0.20, 0.0));
    selector.on_joint_state(&head(T0 + 10_000_000, 0.105, 0.205, 0.0));
    selector.on_joint_state(&head(T0 + 16_000_000, 0.11, 0.21, 0.0));
    let choice = selector.on_detection(&detection(T0 + 15_000_000, 60.0)).expect("a choice");
    assert_eq!(
        (choice.head_yaw, choice.head_pitch),
        (0.105, 0.205),
        "the latest before, not the nearest after"
    );
    assert_eq!(choice.header.stamp, Time::from_nanos(T0 + 15_000_000), "the frame's stamp");
    assert_eq!(choice.arm, ARM_LEFT);
    assert!(choice.decision_value < 0.0, "left side of the boundary: {}", choice.decision_value);
    let right = selector.on_detection(&detection(T0 + 15_000_000, 290.0)).expect("a choice");
    assert_eq!(right.arm, ARM_RIGHT);
    assert!(right.decision_value > 0.0);
}

#[test]
fn unusable_detections_are_skipped_with_the_reason() {
    let mut selector = selector();
    let mut nothing = detection(T0, 100.0);
    nothing.found = false;
    assert_eq!(selector.on_detection(&nothing), Err(Skip::NoMark));
    assert!(matches!(
        selector.on_detection(&detection(T0, 100.0)),
        Err(Skip::NoHeadState { age_secs: None, .. })
    ));
    selector.on_joint_state(&head(T0, 0.0, 0.2, 0.0));
    let late = detection(T0 + 100_000_000, 100.0);
    assert!(matches!(selector.on_detection(&late), Err(Skip::NoHeadState { age_secs: Some(_), .. })));
    selector.on_joint_state(&head(T0 + 100_000_000, 0.0, 0.2, 0.8));
    assert!(matches!(selector.on_detection(&late), Err(Skip::HeadMoving { .. })));
}
