//! Every kind of bad trajectory is rejected with its reason; a good one passes untouched.

mod common;

use common::{limits, measured, trajectory, START};
use graspflow_executor::{validate, Rejection, ValidationConfig};
use graspflow_schemas::builtin_interfaces::{Duration, Time};
use graspflow_schemas::trajectory_msgs::JointTrajectory;

fn check(trajectory: &JointTrajectory) -> Result<(), Rejection> {
    validate(trajectory, &limits(), &measured(&START), &ValidationConfig::default()).map(|_| ())
}

fn with(edit: impl FnOnce(&mut JointTrajectory)) -> JointTrajectory {
    let mut t = trajectory(Time::now());
    edit(&mut t);
    t
}

#[test]
fn a_smooth_trajectory_within_limits_passes_unchanged() {
    let good = trajectory(Time::now());
    let plan = validate(&good, &limits(), &measured(&START), &ValidationConfig::default()).expect("valid");
    assert_eq!(plan.positions.len(), 21);
    assert_eq!(plan.positions[20], good.points[20].positions);
    assert_eq!(plan.duration_secs(), 2.0);
}

/// A name, a bad trajectory, and the rejection it must get.
type Case = (&'static str, JointTrajectory, fn(&Rejection) -> bool);

#[test]
fn each_fault_is_rejected_with_its_reason() {
    let cases: Vec<Case> = vec![
        (
            "NaN",
            with(|t| t.points[7].positions[1] = f64::NAN),
            |r| matches!(r, Rejection::NotFinite { point: 7, joint, .. } if joint == "LShoulderRoll"),
        ),
        ("infinite", with(|t| t.points[3].positions[0] = f64::INFINITY), |r| {
            matches!(r, Rejection::NotFinite { point: 3, .. })
        }),
        (
            "out of limits",
            with(|t| t.points[20].positions[1] = 1.7),
            |r| matches!(r, Rejection::OutOfLimits { point: 20, joint, .. } if joint == "LShoulderRoll"),
        ),
        ("elbow anti-collision", with(|t| t.points[20].positions[3] = -1.5), |r| {
            // -1.5 rad is inside LElbowRoll's URDF range but beyond the table at this elbow yaw.
            matches!(r, Rejection::ElbowCollision { point: 20, .. })
        }),
        (
            "too fast",
            with(|t| {
                for (k, p) in t.points.iter_mut().enumerate() {
                    p.time_from_start = Duration::from_secs_f64(k as f64 * 0.002);
                }
            }),
            |r| matches!(r, Rejection::TooFast { .. }),
        ),
        (
            "too abrupt",
            with(|t| {
                // Still, then a 0.6 rad step in one 0.1 s segment (6 rad/s, under the velocity limit),
                // then still again.
                let held = t.points[10].positions[0];
                for p in &mut t.points[11..] {
                    p.positions[0] = held - 0.6;
                }
            }),
            |r| matches!(r, Rejection::TooAbrupt { joint, .. } if joint == "LShoulderPitch"),
        ),
        ("wrong joint names", with(|t| t.joint_names[2] = "RElbowYaw".into()), |r| {
            matches!(r, Rejection::WrongJoints { .. })
        }),
        (
            "a joint missing",
            with(|t| {
                t.joint_names.pop();
                for p in &mut t.points {
                    p.positions.pop();
                }
            }),
            |r| matches!(r, Rejection::WrongJoints { .. }),
        ),
        (
            "a point too narrow",
            with(|t| {
                t.points[5].positions.pop();
            }),
            |r| matches!(r, Rejection::WrongWidth { point: 5, found: 5, expected: 6 }),
        ),
        ("time going back", with(|t| t.points[9].time_from_start = Duration::from_secs_f64(0.1)), |r| {
            matches!(r, Rejection::TimeNotIncreasing { point: 9, .. })
        }),
        ("time standing still", with(|t| t.points[4].time_from_start = t.points[3].time_from_start), |r| {
            matches!(r, Rejection::TimeNotIncreasing { point: 4, .. })
        }),
        (
            "far from the measured state",
            with(|t| {
                for p in &mut t.points[..3] {
                    p.positions[0] += 0.3;
                }
            }),
            |r| matches!(r, Rejection::FarFromStart { joint, .. } if joint == "LShoulderPitch"),
        ),
        ("a single point", with(|t| t.points.truncate(1)), |r| {
            matches!(r, Rejection::TooShort { points: 1 })
        }),
    ];
    for (name, bad, expected) in cases {
        match check(&bad) {
            Ok(()) => panic!("{name}: accepted"),
            Err(rejection) => {
                assert!(expected(&rejection), "{name}: rejected for another reason: {rejection}");
                assert!(!rejection.to_string().is_empty());
            }
        }
    }
}

#[test]
fn a_start_without_a_measured_joint_is_rejected() {
    let mut state = measured(&START);
    state.name.pop();
    state.position.pop();
    let err = validate(&trajectory(Time::now()), &limits(), &state, &ValidationConfig::default())
        .expect_err("LHand unmeasured");
    assert_eq!(err, Rejection::NoMeasuredState { joint: "LHand".into() });
}
