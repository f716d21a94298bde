//! Trial set-ups are seeded and inside the reachable band; the report adds outcomes up.

use graspflow_robot::{Arm, Pepper};
use graspflow_sim::scene::{marked_positions, REACH_ABS_Y_M, REACH_X_M};
use graspflow_trials::{plan_trials, Outcome, PlacementMode, Tally};

fn pepper() -> Pepper {
    Pepper::load_default().expect("committed URDF")
}

#[test]
fn random_placements_are_seeded_and_reachable() {
    let pepper = pepper();
    let a = plan_trials(&pepper, PlacementMode::Random, 30, 7).expect("plans");
    let b = plan_trials(&pepper, PlacementMode::Random, 30, 7).expect("plans");
    let c = plan_trials(&pepper, PlacementMode::Random, 30, 8).expect("plans");
    assert_eq!(a, b);
    assert_ne!(a, c);
    for setup in &a {
        let p = setup.placement;
        assert!((REACH_X_M.0..=REACH_X_M.1).contains(&p.x_m), "{p:?}");
        assert!((REACH_ABS_Y_M.0..=REACH_ABS_Y_M.1).contains(&p.y_m.abs()), "{p:?}");
        let side = if p.y_m > 0.0 { Arm::Left } else { Arm::Right };
        assert!(setup.expected_arm.is_none() || setup.expected_arm == Some(side));
    }
    assert!(a.iter().any(|s| s.placement.y_m > 0.0) && a.iter().any(|s| s.placement.y_m < 0.0));
}

#[test]
fn grid_placements_visit_the_marked_positions_in_turn() {
    let setups = plan_trials(&pepper(), PlacementMode::Grid, 26, 0).expect("plans");
    let grid = marked_positions();
    assert_eq!(setups[0].placement, grid[0]);
    assert_eq!(setups[25].placement, grid[1]);
}

#[test]
fn the_report_counts_successes_errors_arms_and_latency_percentiles() {
    let mut tally = Tally::default();
    let outcome = |trial, success, arm, error| Outcome {
        trial,
        success,
        arm: Some(arm),
        expected_arm: Some(Arm::Left),
        hand_error_mm: Some(error),
        reason: if success { String::new() } else { "far".into() },
    };
    tally.add(outcome(0, true, Arm::Left, 4.0), (0.25, 0.1));
    tally.add(outcome(1, true, Arm::Left, 8.0), (0.25, 0.1));
    tally.add(outcome(2, false, Arm::Right, 30.0), (0.25, 0.1));
    for ms in 1..=100 {
        tally.add_timing(f64::from(ms) * 1e-3, 1e-4);
    }
    let report = tally.report("random", 3, "naoqi_hand");
    assert_eq!((report.trials, report.successes), (3, 2));
    assert!((report.success_rate - 2.0 / 3.0).abs() < 1e-12);
    assert!((report.mean_error_mm - 14.0).abs() < 1e-12);
    assert_eq!(report.max_error_mm, 30.0);
    assert!((report.arm_choice_accuracy - 2.0 / 3.0).abs() < 1e-12);
    assert!((report.latency_p50_ms - 50.0).abs() < 1e-9);
    assert!((report.latency_p99_ms - 99.0).abs() < 1e-9);
    assert_eq!(report.failures.len(), 1);
    assert!(report.failures[0].contains("trial 2"), "{:?}", report.failures);
}
