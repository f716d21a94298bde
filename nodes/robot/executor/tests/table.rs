//! The table check: a crafted trajectory through the table top is refused before any motion,
//! naming the link and the time; one that stays above passes; small excursions past a limit are
//! corrected and counted, larger ones refused.

mod common;

use common::{limits, measured, names};
use graspflow_executor::{
    validate, Corrections, Executor, ExecutorConfig, Output, Plan, Rejection, TableGuard, TableScene,
    ValidationConfig,
};
use graspflow_robot::Pepper;
use graspflow_schemas::builtin_interfaces::{Duration, Time};
use graspflow_schemas::graspflow_msgs::{EXECUTION_EXECUTING, EXECUTION_REJECTED};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};

/// The hand held up in front of the chest, above the table (the demonstrations' start).
const ABOVE: [f64; 6] = [-0.1, 0.3, -1.2, -1.1, 0.0, 0.3];
/// A grasp at (0.25, 0.1) m, every link clear of the table.
const GRASP: [f64; 6] = [0.17, 0.47, -0.04, -0.9, -0.09, 0.9];
/// The same with the shoulder pitched 0.4 rad further down: the forearm and hand in the table.
const THROUGH: [f64; 6] = [0.57, 0.47, -0.04, -0.9, -0.09, 0.9];

fn table() -> TableScene {
    TableScene { top_z_m: 0.010, x_m: (0.12, 0.70), y_m: (-0.5, 0.5), margin_m: 0.003 }
}

fn guard() -> TableGuard {
    TableGuard { pepper: Pepper::load_default().expect("committed URDF"), scene: table() }
}

fn cubic(from: &[f64; 6], to: &[f64; 6], duration_secs: f64) -> JointTrajectory {
    let points = (0..21)
        .map(|k| {
            let s = f64::from(k) / 20.0;
            let blend = 3.0 * s * s - 2.0 * s * s * s;
            JointTrajectoryPoint {
                positions: from.iter().zip(to).map(|(a, b)| a + blend * (b - a)).collect(),
                time_from_start: Duration::from_secs_f64(s * duration_secs),
                ..Default::default()
            }
        })
        .collect();
    JointTrajectory { header: Header::new(Time::now(), "torso"), joint_names: names(), points }
}

#[test]
fn a_reach_that_stays_above_the_table_passes_the_check() {
    let plan =
        validate(&cubic(&ABOVE, &GRASP, 2.5), &limits(), &measured(&ABOVE), &ValidationConfig::default())
            .expect("valid");
    assert_eq!(guard().check(&plan, Some(0.02)), Ok(()));
}

#[test]
fn a_reach_through_the_table_is_refused_naming_the_link_and_the_time() {
    let plan =
        validate(&cubic(&ABOVE, &THROUGH, 2.5), &limits(), &measured(&ABOVE), &ValidationConfig::default())
            .expect("valid joint-wise");
    let too_close = guard().check(&plan, Some(0.02)).expect_err("through the table");
    assert!(too_close.link.starts_with('L'), "{too_close:?}");
    assert!(too_close.at_secs > 0.0 && too_close.at_secs <= 2.5, "{too_close:?}");
    assert!(too_close.clearance_m < 0.003, "{too_close:?}");
}

/// The check samples sparsely where the arm is far above the table; a dip into it lasting tens
/// of milliseconds in the middle of a plan that starts and ends high is still found.
#[test]
fn a_brief_dip_into_the_table_between_high_ends_is_found() {
    let plan = Plan {
        arm: graspflow_robot::Arm::Left,
        joint_names: names(),
        times_secs: vec![0.0, 1.2, 1.25, 1.3, 2.5],
        positions: [ABOVE, ABOVE, THROUGH, ABOVE, ABOVE].iter().map(|row| row.to_vec()).collect(),
        frame_stamp: Time::now(),
        corrections: Corrections::default(),
    };
    let too_close = guard().check(&plan, None).expect_err("the dip is in the table");
    assert!(too_close.at_secs > 1.2 && too_close.at_secs < 1.3, "{too_close:?}");
}

#[test]
fn the_executor_rejects_it_before_commanding_anything() {
    let mut executor = Executor::new(limits(), ExecutorConfig::default()).with_table(guard());
    executor.on_joint_state(0.0, measured(&ABOVE));
    let outputs = executor.on_trajectory(0.01, &cubic(&ABOVE, &THROUGH, 2.5));
    assert!(!outputs.iter().any(|o| matches!(o, Output::Command(_) | Output::Start(_))), "{outputs:?}");
    let reason = outputs
        .iter()
        .find_map(|o| match o {
            Output::Status(status) if status.state == EXECUTION_REJECTED => Some(status.reason.clone()),
            _ => None,
        })
        .expect("a rejection");
    assert!(reason.contains("from the table top") && reason.contains("s into the motion"), "{reason}");
    assert!(!executor.is_executing());
}

/// ABOVE to GRASP with the shoulder roll held at its upper limit from the start, then `past` beyond
/// it at every later point (a network's output beside a demonstrated limit).
fn past_the_roll_limit(past: f64) -> (JointTrajectory, [f64; 6]) {
    let upper = 1.56207; // LShoulderRoll's upper limit
    let mut start = ABOVE;
    start[1] = upper;
    let mut trajectory = cubic(&start, &GRASP, 2.5);
    for (k, point) in trajectory.points.iter_mut().enumerate() {
        point.positions[1] = if k == 0 { upper } else { upper + past };
    }
    (trajectory, start)
}

#[test]
fn a_small_excursion_past_a_limit_is_corrected_and_counted_a_large_one_refused() {
    let config = ValidationConfig::default();
    let (small, start) = past_the_roll_limit(0.03);
    let plan = validate(&small, &limits(), &measured(&start), &config).expect("corrected");
    assert_eq!(plan.corrections.values, 20);
    assert!((plan.corrections.largest_rad - 0.03).abs() < 1e-9, "{:?}", plan.corrections);
    assert!(plan.positions.iter().all(|row| (row[1] - start[1]).abs() < 1e-9));
    let (large, _) = past_the_roll_limit(0.08);
    let refused = validate(&large, &limits(), &measured(&start), &config).expect_err("too far");
    assert!(matches!(refused, Rejection::OutOfLimits { point: 1, .. }), "{refused:?}");
    let mut executor = Executor::new(limits(), ExecutorConfig::default());
    executor.on_joint_state(0.0, measured(&start));
    let outputs = executor.on_trajectory(0.01, &small);
    let said = outputs.iter().any(|o| {
        matches!(o, Output::Status(s) if s.state == EXECUTION_EXECUTING && s.reason.starts_with("corrected 20 values"))
    });
    assert!(said, "{outputs:?}");
}
