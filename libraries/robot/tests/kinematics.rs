//! Forward kinematics against poses computed by hand from the joint table, and IK round trips.

use graspflow_robot::anticollision::elbow_roll_limits;
use graspflow_robot::ik::{self, within_limits};
use graspflow_robot::{Arm, ArmAngles, Pepper, ToolPoint};
use nalgebra::{Point3, Vector3};

fn pepper() -> Pepper {
    Pepper::load_default().expect("the committed URDF loads")
}

fn close(a: &Point3<f64>, b: &Point3<f64>, tolerance_m: f64) -> bool {
    (a - b).norm() < tolerance_m
}

/// At the zero pose the elbow frame is pitched by -0.157079 rad about y; the forearm and the
/// tool offsets turn with it: R_y(t) (x, 0, z) = (x cos t + z sin t, 0, -x sin t + z cos t).
fn by_hand(side: f64, tool: Vector3<f64>) -> Point3<f64> {
    let t: f64 = -0.157079;
    let turn =
        |v: Vector3<f64>| Vector3::new(v.x * t.cos() + v.z * t.sin(), v.y, -v.x * t.sin() + v.z * t.cos());
    let shoulder = Vector3::new(-0.057, 0.14974 * side, 0.08682);
    let elbow = Vector3::new(0.1812, 0.015 * side, 0.00013);
    Point3::from(shoulder + elbow + turn(Vector3::new(0.15, 0.0, 0.0) + tool))
}

#[test]
fn zero_pose_matches_the_hand_computation_for_every_tool_point() {
    let pepper = pepper();
    for tool in ToolPoint::ALL {
        let left = pepper.torso_from_hand(Arm::Left, &[0.0; 5], tool);
        let right = pepper.torso_from_hand(Arm::Right, &[0.0; 5], tool);
        assert!(close(&left, &by_hand(1.0, tool.wrist_from_tool()), 1e-9), "{tool}: {left}");
        assert!(close(&right, &by_hand(-1.0, tool.wrist_from_tool()), 1e-9), "{tool}: {right}");
    }
}

#[test]
fn shoulder_pitch_of_a_quarter_turn_points_the_arm_down() {
    let pepper = pepper();
    // Pitch about +y by +90 deg turns forward (x) into down (-z) around the shoulder.
    let wrist = pepper.torso_from_wrist(Arm::Left, &[std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]);
    let shoulder = Vector3::new(-0.057, 0.14974, 0.08682);
    let reach = wrist.translation.vector - shoulder;
    assert!(reach.z < -0.3 && reach.x.abs() < 0.05, "{reach}");
}

#[test]
fn the_camera_looks_forward_and_40_degrees_down_at_zero_head() {
    let camera = pepper().torso_from_camera(0.0, 0.0);
    let position = camera.translation.vector;
    assert!((position - Vector3::new(-0.038 + 0.0936, 0.0, 0.1699 + 0.0616)).norm() < 1e-9, "{position}");
    let forward = camera * Vector3::z();
    let down = 40f64.to_radians();
    assert!((forward - Vector3::new(down.cos(), 0.0, -down.sin())).norm() < 1e-6, "{forward}");
    let right = camera * Vector3::x();
    assert!((right - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-6, "image x is the robot's right: {right}");
}

#[test]
fn anticollision_limits_interpolate_and_mirror() {
    let (min, max) = elbow_roll_limits(Arm::Left, 0.0);
    assert!((min.to_degrees() + 89.5).abs() < 1e-9 && (max.to_degrees() + 0.5).abs() < 1e-9);
    let (min, _) = elbow_roll_limits(Arm::Left, (-30.0f64).to_radians());
    assert!((min.to_degrees() + 83.75).abs() < 1e-9, "halfway between -78 and -89.5");
    let (rmin, rmax) = elbow_roll_limits(Arm::Right, (30.0f64).to_radians());
    assert!((rmin.to_degrees() - 0.5).abs() < 1e-9 && (rmax.to_degrees() - 83.75).abs() < 1e-9);
}

/// A deterministic spread of postures within the limits.
fn postures(pepper: &Pepper, arm: Arm) -> Vec<ArmAngles> {
    let limits = pepper.limits(arm);
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..60)
        .map(|_| {
            ik::clamp(
                arm,
                &limits,
                std::array::from_fn(|i| {
                    let (lo, hi) = limits[i];
                    lo + (hi - lo) * (0.15 + 0.7 * next())
                }),
            )
        })
        .collect()
}

#[test]
fn ik_round_trips_within_a_millimetre() {
    let pepper = pepper();
    for arm in [Arm::Left, Arm::Right] {
        let mut solved = 0;
        for posture in postures(&pepper, arm) {
            let target = pepper.torso_from_hand(arm, &posture, ToolPoint::NaoqiHand);
            let seed = [0.3, if arm == Arm::Left { 0.3 } else { -0.3 }, 0.0, 0.0, 0.0];
            let angles = ik::solve(&pepper, arm, ToolPoint::NaoqiHand, &target, &seed)
                .expect("reachable by construction");
            let reached = pepper.torso_from_hand(arm, &angles, ToolPoint::NaoqiHand);
            assert!(close(&reached, &target, 1e-3), "{arm:?} {posture:?}: {reached} vs {target}");
            assert!(within_limits(&pepper, arm, &angles), "{angles:?}");
            solved += 1;
        }
        assert_eq!(solved, 60);
    }
}

#[test]
fn an_unreachable_target_is_an_error_with_the_distance() {
    let err = ik::solve(&pepper(), Arm::Left, ToolPoint::NaoqiHand, &Point3::new(2.0, 0.0, 0.0), &[0.0; 5])
        .expect_err("two metres away");
    assert!(err.residual_mm > 1000.0, "{err}");
    assert!(err.to_string().contains("naoqi_hand"), "{err}");
}

/// Targets 1 cm apart over the table band the demonstrations use (the left arm's side), table
/// height at the cube centre.
fn table_band() -> impl Iterator<Item = (usize, usize, Point3<f64>)> {
    (0..6).flat_map(|i| {
        (0..26).map(move |j| (i, j, Point3::new(0.225 + 0.01 * i as f64, 0.025 + 0.01 * j as f64, 0.0275)))
    })
}

#[test]
fn ik_near_a_posture_reaches_and_varies_smoothly_over_the_table() {
    let pepper = pepper();
    let preferred = [0.8, 0.3, -0.3, -1.2, 0.0];
    let mut previous: Option<(usize, ArmAngles)> = None;
    for (row, _, target) in table_band() {
        let angles = ik::solve_near(&pepper, Arm::Left, ToolPoint::NaoqiHand, &target, &preferred)
            .unwrap_or_else(|e| panic!("{target}: {e}"));
        let reached = pepper.torso_from_hand(Arm::Left, &angles, ToolPoint::NaoqiHand);
        assert!(close(&reached, &target, ik::TOLERANCE_M), "{target}: reached {reached}");
        assert!(within_limits(&pepper, Arm::Left, &angles), "{angles:?}");
        if let Some((previous_row, before)) = previous.filter(|(r, _)| *r == row) {
            let jump = angles.iter().zip(before).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(jump < 0.1, "row {previous_row}: {jump} rad between neighbours at {target}");
        }
        previous = Some((row, angles));
    }
}
