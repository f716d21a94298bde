//! The executor's run-time safety, on a simulated clock: the emergency stop and the watchdog hold
//! the arm within one control period, tracking errors abort, and nothing runs unrequested.

mod common;

use common::{measured, trajectory, GOAL, START};
use graspflow_executor::{Executor, ExecutorConfig, Output};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::ExecutionStatus;
use graspflow_schemas::sensor_msgs::JointState;

const PERIOD_SECS: f64 = 0.02;

fn executor(require_request: bool) -> Executor {
    Executor::new(common::limits(), ExecutorConfig { require_request, ..Default::default() })
}

fn statuses(outputs: &[Output]) -> Vec<&ExecutionStatus> {
    outputs.iter().filter_map(|o| if let Output::Status(s) = o { Some(s) } else { None }).collect()
}

fn commands(outputs: &[Output]) -> Vec<&JointState> {
    outputs.iter().filter_map(|o| if let Output::Command(c) = o { Some(c) } else { None }).collect()
}

/// Starts executing at t = 0 with a perfect arm; returns the executor.
fn started() -> Executor {
    let mut executor = executor(false);
    executor.on_joint_state(0.0, measured(&START));
    let outputs = executor.on_trajectory(0.0, &trajectory(Time::now()));
    assert_eq!(statuses(&outputs)[0].state, "executing", "{outputs:?}");
    assert_eq!(commands(&outputs).len(), 1, "the first set-point goes out at once");
    executor
}

/// Runs control periods with the arm following the set-points exactly, up to `until_secs`.
fn follow(executor: &mut Executor, from_secs: f64, until_secs: f64) -> Vec<Output> {
    let mut all = Vec::new();
    let mut t = from_secs;
    let mut position = START.to_vec();
    while t < until_secs {
        t += PERIOD_SECS;
        let mut state = measured(&START);
        state.position = position.clone();
        all.extend(executor.on_joint_state(t, state));
        let outputs = executor.tick(t);
        if let Some(command) = commands(&outputs).last() {
            position = command.position.clone();
        }
        all.extend(outputs);
    }
    all
}

#[test]
fn a_followed_trajectory_succeeds_at_its_goal() {
    let mut executor = started();
    let outputs = follow(&mut executor, 0.0, 2.5);
    let done = statuses(&outputs);
    assert_eq!(done.last().map(|s| s.state.as_str()), Some("succeeded"), "{done:?}");
    let last = commands(&outputs).last().map(|c| c.position.clone()).expect("set-points");
    let goal = trajectory(Time::now()).points[20].positions.clone();
    assert_eq!(last, goal, "the last set-point is the trajectory's goal, exactly");
    assert!(last.iter().zip(GOAL).all(|(a, b)| (a - b).abs() < 1e-12));
    assert!(!executor.is_executing());
}

#[test]
fn the_emergency_stop_holds_the_arm_at_once_and_blocks_new_motion() {
    let mut executor = started();
    follow(&mut executor, 0.0, 0.5);
    let outputs = executor.on_estop(true);
    let hold = commands(&outputs);
    assert_eq!(hold.len(), 1, "one hold command, in the same call: {outputs:?}");
    assert_eq!(statuses(&outputs)[0].state, "aborted");
    assert_eq!(statuses(&outputs)[0].reason, "emergency stop");
    assert!(commands(&executor.tick(0.52)).is_empty(), "no set-point after the stop");
    executor.on_joint_state(0.53, measured(&START));
    let refused = executor.on_trajectory(0.53, &trajectory(Time::now()));
    assert_eq!(statuses(&refused)[0].state, "rejected");
    executor.on_estop(false);
    let again = executor.on_trajectory(0.54, &trajectory(Time::now()));
    assert_eq!(statuses(&again)[0].state, "executing", "released: runs again");
}

#[test]
fn a_silent_joint_state_feed_stops_motion_within_one_control_period() {
    let mut executor = started();
    follow(&mut executor, 0.0, 0.4);
    let mut t = 0.4;
    let stopped_at = loop {
        t += PERIOD_SECS;
        let outputs = executor.tick(t);
        if let Some(status) = statuses(&outputs).first() {
            assert_eq!(status.state, "aborted");
            assert!(status.reason.contains("watchdog"), "{}", status.reason);
            assert!(commands(&outputs).len() == 1, "held: {outputs:?}");
            break t;
        }
        assert!(t < 1.0, "never stopped");
    };
    let watchdog_secs = ExecutorConfig::default().watchdog_secs;
    assert!(stopped_at - 0.4 <= watchdog_secs + PERIOD_SECS + 1e-9, "stopped {stopped_at} s");
}

#[test]
fn a_tracking_error_beyond_the_path_tolerance_aborts() {
    let mut executor = started();
    follow(&mut executor, 0.0, 0.3);
    let mut stuck = measured(&START);
    stuck.position[0] += 0.4;
    let outputs = executor.on_joint_state(0.32, stuck);
    let status = statuses(&outputs);
    assert_eq!(status[0].state, "aborted");
    assert!(status[0].reason.contains("path tolerance"), "{}", status[0].reason);
}

#[test]
fn with_requests_only_a_frame_after_the_request_and_its_settling_is_executed() {
    let mut executor = executor(true);
    executor.on_joint_state(0.0, measured(&START));
    assert!(executor.on_trajectory(0.0, &trajectory(Time::now())).is_empty(), "not armed");
    let request = Time::now();
    executor.on_request(request);
    let early = Time::from_nanos(request.as_nanos() + 100_000_000);
    assert!(executor.on_trajectory(0.01, &trajectory(early)).is_empty(), "frame before settling");
    let late = Time::from_nanos(request.as_nanos() + 600_000_000);
    let outputs = executor.on_trajectory(0.02, &trajectory(late));
    assert_eq!(statuses(&outputs)[0].state, "executing");
}

#[test]
fn a_trajectory_without_a_recent_joint_state_is_rejected() {
    let mut executor = executor(false);
    executor.on_joint_state(0.0, measured(&START));
    let outputs = executor.on_trajectory(1.0, &trajectory(Time::now()));
    assert_eq!(statuses(&outputs)[0].reason, "no recent joint state");
}

/// Every set-point in `outputs` is finite.
fn all_finite(outputs: &[Output]) -> bool {
    commands(outputs).iter().all(|c| c.position.iter().all(|v| v.is_finite()))
}

#[test]
fn a_non_finite_or_missing_measurement_in_any_joint_holds_the_arm_and_aborts() {
    let mut cases: Vec<(usize, Option<f64>)> = Vec::new();
    for joint in 0..START.len() {
        cases.extend([
            (joint, Some(f64::NAN)),
            (joint, Some(f64::INFINITY)),
            (joint, Some(f64::NEG_INFINITY)),
            (joint, None),
        ]);
    }
    for (joint, bad) in cases {
        let mut executor = started();
        let mut outputs = follow(&mut executor, 0.0, 0.5);
        let mut state = measured(&START);
        match bad {
            Some(value) => state.position[joint] = value,
            None => {
                state.name.remove(joint);
                state.position.remove(joint);
            }
        }
        let fault = executor.on_joint_state(0.52, state);
        let status = statuses(&fault);
        assert_eq!(status.len(), 1, "joint {joint} = {bad:?}: {fault:?}");
        assert_eq!(status[0].state, "aborted");
        assert!(status[0].reason.contains("sensor fault"), "{}", status[0].reason);
        assert_eq!(commands(&fault).len(), 1, "held at once: {fault:?}");
        outputs.extend(fault);
        outputs.extend(executor.tick(0.54));
        assert!(all_finite(&outputs), "joint {joint} = {bad:?}: a non-finite set-point went out");
        assert!(commands(&executor.tick(0.56)).is_empty(), "no motion after the fault");
        assert!(!executor.is_executing());
    }
}

#[test]
fn a_trajectory_is_rejected_when_the_measured_start_is_not_finite() {
    for value in [f64::NAN, f64::INFINITY] {
        let mut executor = executor(false);
        let mut state = measured(&START);
        state.position[3] = value;
        executor.on_joint_state(0.0, state);
        let outputs = executor.on_trajectory(0.0, &trajectory(Time::now()));
        assert_eq!(statuses(&outputs)[0].state, "rejected", "{outputs:?}");
        assert!(
            statuses(&outputs)[0].reason.contains("not finite")
                || statuses(&outputs)[0].reason.contains("fault")
        );
        assert!(commands(&outputs).is_empty());
    }
}

#[test]
fn with_a_grasp_configured_the_hand_closes_at_the_goal_before_success() {
    let config = ExecutorConfig { close_hand_to: Some(0.02), close_secs: 0.5, ..Default::default() };
    let mut executor = Executor::new(common::limits(), config);
    executor.on_joint_state(0.0, measured(&START));
    executor.on_trajectory(0.0, &trajectory(Time::now()));
    let outputs = follow(&mut executor, 0.0, 3.5);
    let states: Vec<&str> = statuses(&outputs).iter().map(|s| s.state.as_str()).collect();
    assert_eq!(states, ["succeeded"], "{states:?}");
    let last = commands(&outputs).last().map(|c| c.position.clone()).expect("set-points");
    assert_eq!(last[5], 0.02, "the hand was closed last");
    assert!(last[..5].iter().zip(GOAL).all(|(a, b)| (a - b).abs() < 1e-12), "the arm held its goal");
}

#[test]
fn the_closed_hand_waits_its_grip_time_then_lifts_from_rest() {
    let config = ExecutorConfig {
        close_hand_to: Some(0.02),
        close_secs: 0.5,
        grip_secs: 0.3,
        lift_rad: 0.15,
        lift_secs: 1.0,
        ..Default::default()
    };
    let mut executor = Executor::new(common::limits(), config);
    executor.on_joint_state(0.0, measured(&START));
    executor.on_trajectory(0.0, &trajectory(Time::now()));
    let outputs = follow(&mut executor, 0.0, 5.5);
    let states: Vec<&str> = statuses(&outputs).iter().map(|s| s.state.as_str()).collect();
    assert_eq!(states, ["succeeded"], "{states:?}");
    let pitches: Vec<f64> = commands(&outputs).iter().map(|c| c.position[0]).collect();
    let lift_starts = pitches.iter().position(|p| *p < GOAL[0] - 1e-9).expect("the shoulder pitched up");
    let hand_shut = commands(&outputs).iter().position(|c| c.position[5] == 0.02).expect("the hand closed");
    assert!((lift_starts - hand_shut) as f64 * PERIOD_SECS >= 0.3 - 1e-9, "lifted before the grip time");
    let first_step = GOAL[0] - pitches[lift_starts];
    assert!(first_step < 0.15 * 0.01, "the lift jerked: {first_step} rad in the first period");
    let lifted_to = pitches.last().expect("set-points were sent");
    assert!((lifted_to - (GOAL[0] - 0.15)).abs() < 1e-9, "lifted to {lifted_to}");
}

#[test]
fn a_hand_stalled_on_the_object_is_not_a_tracking_error_once_closing() {
    let config =
        ExecutorConfig { close_hand_to: Some(0.02), close_secs: 0.5, lift_rad: 0.15, ..Default::default() };
    let mut executor = Executor::new(common::limits(), config);
    executor.on_joint_state(0.0, measured(&START));
    executor.on_trajectory(0.0, &trajectory(Time::now()));
    let (mut t, mut position, mut all) = (0.0, START.to_vec(), Vec::new());
    while t < 5.0 {
        t += PERIOD_SECS;
        let mut state = measured(&START);
        state.position = position.clone();
        // Fingers closed on a cube stop at about 0.4 open, far from the 0.02 asked.
        state.position[5] = state.position[5].max(0.4);
        all.extend(executor.on_joint_state(t, state));
        let outputs = executor.tick(t);
        if let Some(command) = commands(&outputs).last() {
            position = command.position.clone();
        }
        all.extend(outputs);
    }
    let states: Vec<&str> = statuses(&all).iter().map(|s| s.state.as_str()).collect();
    assert_eq!(states, ["succeeded"], "{states:?}");
}
