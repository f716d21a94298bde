//! The whole-hand grasp IK against the numbers of the qiBullet recipe (libraries/qibullet/
//! grasp_recipe.py, an independent numpy solver on the same URDF), and its refusal of the unreachable.

use graspflow_robot::grasp_ik::{
    pose_error, solve_grasp, WristGrasp, POSITION_TOLERANCE_M, TILT_TOLERANCE_RAD,
};
use graspflow_robot::ik::within_limits;
use graspflow_robot::{Arm, ArmAngles, Pepper};
use nalgebra::{Point3, Unit, Vector3};

fn recipe() -> WristGrasp {
    WristGrasp {
        wrist_from_object: Vector3::new(0.085, 0.005, -0.045),
        up_in_wrist: Unit::new_normalize(Vector3::new(0.0, 0.25, (1.0_f64 - 0.0625).sqrt())),
    }
}

const RIGHT_SEED: ArmAngles = [0.146, -0.785, 0.090, 1.334, 0.307];

#[test]
fn the_right_arm_matches_the_recipe_at_the_bands_centre() {
    let pepper = Pepper::load_default().expect("the committed URDF");
    // grasp_recipe.grasp_pose("right", 0.25, -0.15): the cube's centre on a table top at 0.010 m.
    let cube = Point3::new(0.25, -0.15, 0.010 + 0.0175);
    let angles = solve_grasp(&pepper, Arm::Right, &recipe(), &cube, &[[0.3, -0.7, 0.4, 1.3, 0.0]])
        .expect("the recipe's pose is reachable");
    for (got, want) in angles.iter().zip(RIGHT_SEED) {
        assert!((got - want).abs() < 2e-3, "{angles:?} against the recipe's {RIGHT_SEED:?}");
    }
    assert!(within_limits(&pepper, Arm::Right, &angles));
}

#[test]
fn the_left_arm_is_the_mirror_and_meets_the_tolerances() {
    let pepper = Pepper::load_default().expect("the committed URDF");
    let cube = Point3::new(0.25, 0.15, 0.0275);
    let seed = [0.146, 0.785, -0.090, -1.334, -0.307];
    let angles =
        solve_grasp(&pepper, Arm::Left, &recipe(), &cube, &[seed]).expect("the mirrored pose is reachable");
    let (position_m, tilt_rad) = pose_error(&pepper, Arm::Left, &recipe(), &cube, &angles);
    assert!(
        position_m < POSITION_TOLERANCE_M && tilt_rad < TILT_TOLERANCE_RAD,
        "{position_m} m, {tilt_rad} rad"
    );
    for (left, right) in angles.iter().zip(RIGHT_SEED).skip(1) {
        assert!((left + right).abs() < 2e-3, "{angles:?} is not the mirror of {RIGHT_SEED:?}");
    }
}

#[test]
fn a_cube_out_of_reach_is_refused_with_its_position() {
    let pepper = Pepper::load_default().expect("the committed URDF");
    let far = Point3::new(0.9, -0.15, 0.0275);
    let err = solve_grasp(&pepper, Arm::Right, &recipe(), &far, &[RIGHT_SEED])
        .expect_err("a target out of reach is refused");
    assert!(err.residual_mm > 100.0 && (err.x - 0.9).abs() < 1e-12, "{err:?}");
}
