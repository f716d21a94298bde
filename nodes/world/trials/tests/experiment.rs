//! Trial set-ups are seeded and inside their mode's band; the report adds outcomes up, reason by
//! reason; the success map is drawn.

use graspflow_robot::{Arm, Pepper};
use graspflow_sim::scene::{marked_positions, REACH_ABS_Y_M, REACH_X_M};
use graspflow_trials::{
    draw_success_map, plan_trials, Conditions, Outcome, PlacementMode, Tally, EXTRAPOLATE_M,
};

fn pepper() -> Pepper {
    Pepper::load_default().expect("committed URDF")
}

#[test]
fn random_placements_are_seeded_and_reachable() {
    let pepper = pepper();
    let a = plan_trials(&pepper, PlacementMode::Random, 30, 7, 0.0);
    let b = plan_trials(&pepper, PlacementMode::Random, 30, 7, 0.0);
    let c = plan_trials(&pepper, PlacementMode::Random, 30, 8, 0.0);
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
fn extrapolated_placements_lie_outside_the_band_by_at_most_15_mm() {
    let setups = plan_trials(&pepper(), PlacementMode::Extrapolate, 40, 3, 0.01);
    for setup in &setups {
        let p = setup.placement;
        let (x, y) = (p.x_m, p.y_m.abs());
        let inside =
            (REACH_X_M.0..=REACH_X_M.1).contains(&x) && (REACH_ABS_Y_M.0..=REACH_ABS_Y_M.1).contains(&y);
        assert!(!inside, "{p:?} is inside the demonstrated band");
        assert!((REACH_X_M.0 - EXTRAPOLATE_M..=REACH_X_M.1 + EXTRAPOLATE_M).contains(&x), "{p:?}");
        assert!(y <= REACH_ABS_Y_M.1 + EXTRAPOLATE_M && y >= REACH_ABS_Y_M.0 - EXTRAPOLATE_M, "{p:?}");
        assert_eq!(p.table_offset_m, 0.01);
    }
}

#[test]
fn grid_placements_visit_the_marked_positions_in_turn() {
    let setups = plan_trials(&pepper(), PlacementMode::Grid, 26, 0, 0.0);
    let grid = marked_positions();
    assert_eq!(setups[0].placement, grid[0]);
    assert_eq!(setups[25].placement, grid[1]);
}

fn outcome(trial: u32, failure: Option<&str>, error_mm: f64) -> Outcome {
    Outcome {
        trial,
        x_m: 0.25,
        y_m: 0.1 * f64::from(trial),
        success: failure.is_none(),
        failure: failure.map(String::from),
        reason: failure.map_or(String::new(), |_| "far".into()),
        arm: Some("left"),
        expected_arm: Some("left"),
        hand_error_mm: Some(error_mm),
        search_secs: Some(0.5 + f64::from(trial)),
        ..Default::default()
    }
}

#[test]
fn the_report_counts_successes_errors_reasons_and_percentiles() {
    let mut tally = Tally::default();
    tally.add(outcome(0, None, 4.0));
    tally.add(outcome(1, None, 8.0));
    tally.add(outcome(2, Some("missed"), 30.0));
    tally.add(Outcome {
        arm: None,
        hand_error_mm: None,
        search_secs: None,
        ..outcome(3, Some("not_found"), 0.0)
    });
    for ms in 1..=100 {
        tally.add_timing(f64::from(ms) * 1e-3, 1e-4);
    }
    let conditions = Conditions {
        placement: "random".into(),
        start_noise_rad: 0.2,
        table_height_offset_m: 0.0,
        seed: 3,
        tool_point: "naoqi_hand".into(),
        launch_to_first_frame_secs: 1.5,
    };
    let report = tally.report(conditions);
    assert_eq!((report.trials, report.successes), (4, 2));
    assert_eq!(report.success_rate, 0.5);
    assert!((report.mean_error_mm - 14.0).abs() < 1e-12);
    assert_eq!(report.max_error_mm, 30.0);
    assert_eq!(report.arm_choice_accuracy, 1.0);
    assert!((report.latency_p50_ms - 50.0).abs() < 1e-9);
    assert!((report.latency_p99_ms - 99.0).abs() < 1e-9);
    assert!((report.search_time_p50_ms - 1500.0).abs() < 1e-9);
    assert_eq!(report.failures_by_reason.get("missed"), Some(&1));
    assert_eq!(report.failures_by_reason.get("not_found"), Some(&1));
    assert_eq!(report.failures.len(), 2);
    assert!(
        report.failures[0].contains("trial 2") && report.failures[0].contains("missed"),
        "{:?}",
        report.failures
    );
}

#[test]
fn the_success_map_is_a_png() {
    let dir = std::env::temp_dir().join(format!("graspflow-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch");
    let path = dir.join("map.png");
    let outcomes = [outcome(0, None, 3.0), outcome(1, Some("collision"), 9.0)];
    draw_success_map(&path, &outcomes, "a test").expect("drawn");
    let bytes = std::fs::read(&path).expect("written");
    assert_eq!(&bytes[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).ok();
}
