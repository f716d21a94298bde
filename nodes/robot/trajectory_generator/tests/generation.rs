//! The generator turns a choice and the arm's measured state into a 21-point trajectory from
//! exactly that state, with the committed default model.

use graspflow_learn::store::default_model_dir;
use graspflow_robot::anticollision::elbow_roll_limits;
use graspflow_robot::Arm;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{ArmChoice, ARM_RIGHT};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_trajectory_generator::{GenerateError, Generator};

const RIGHT_START: [f64; 6] = [1.0, -0.3, 1.0, 0.6, 0.0, 0.3];

fn choice() -> ArmChoice {
    ArmChoice {
        header: Header::new(Time::from_nanos(1_800_000_000_123_000_000), "CameraBottom_optical_frame"),
        arm: ARM_RIGHT,
        cx: 200.0,
        cy: 150.0,
        head_pitch: 0.2,
        head_yaw: -0.2,
        decision_value: 1.0,
    }
}

fn right_arm_state() -> JointState {
    let names = ["RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw", "RHand"];
    JointState {
        header: Header::new(Time::now(), "torso"),
        name: names.iter().map(|n| n.to_string()).collect(),
        position: RIGHT_START.to_vec(),
        ..Default::default()
    }
}

#[test]
fn a_choice_gives_21_timed_points_from_the_measured_state() {
    let mut generator =
        Generator::load(&default_model_dir().expect("shipped model"), 2.5).expect("committed model");
    assert!(matches!(generator.generate(&choice()), Err(GenerateError::NoArmState { .. })));
    generator.on_joint_state(right_arm_state());
    let generated = generator.generate(&choice()).expect("a trajectory");
    let trajectory = &generated.trajectory;
    assert_eq!(trajectory.header.stamp, choice().header.stamp, "stamped with the frame");
    assert_eq!(trajectory.joint_names[0], "RShoulderPitch");
    assert_eq!(trajectory.points.len(), 21);
    assert_eq!(trajectory.points[0].positions, RIGHT_START.to_vec(), "starts exactly at J0");
    assert_eq!(trajectory.points[20].time_from_start.as_secs_f64(), 2.5);
    let times: Vec<f64> = trajectory.points.iter().map(|p| p.time_from_start.as_secs_f64()).collect();
    assert!(times.windows(2).all(|w| w[1] > w[0]));
    assert!(trajectory
        .points
        .iter()
        .all(|p| p.positions.len() == 6 && p.positions.iter().all(|v| v.is_finite())));
    assert!(generated.inference_secs > 0.0);
    for point in &trajectory.points[1..] {
        let (lower, upper) = elbow_roll_limits(Arm::Right, point.positions[2]);
        assert!((lower..=upper).contains(&point.positions[3]), "elbow inside the anti-collision range");
    }
}

fn stamped(nanos: u64, shoulder_pitch: f64) -> JointState {
    let mut state = right_arm_state();
    state.header.stamp = Time::from_nanos(nanos);
    state.position[0] = shoulder_pitch;
    state
}

#[test]
fn a_joint_state_stamped_after_the_frame_is_never_used() {
    let frame_nanos = choice().header.stamp.as_nanos();
    let mut generator =
        Generator::load(&default_model_dir().expect("shipped model"), 2.5).expect("committed model");
    generator.on_joint_state(stamped(frame_nanos + 1, 1.1));
    assert!(
        matches!(generator.generate(&choice()), Err(GenerateError::NoArmState { .. })),
        "only a later state: no trajectory rather than one from the wrong start"
    );
    generator.on_joint_state(stamped(frame_nanos - 20_000_000, 0.9));
    generator.on_joint_state(stamped(frame_nanos + 20_000_000, 1.2));
    let generated = generator.generate(&choice()).expect("a trajectory");
    assert_eq!(generated.trajectory.points[0].positions[0], 0.9, "the state at the frame, not the latest");
}
