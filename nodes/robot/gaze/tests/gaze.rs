//! The gaze behaviour on a simulated clock against a small camera model: a mark in view is taken
//! where it is, one far off centre or out of view is turned to (frames taken while the head turns
//! count for finding it), a view is ready only with the head at rest, the search ends as
//! not_found when the detections stop, and every head set-point it sends passes the limit and
//! speed check.

use graspflow_gaze::{
    scan_from, scan_rows, Gaze, GazeConfig, GazeOutput, HeadAngles, HeadCommandError, HeadLimits,
};
use graspflow_robot::Pepper;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{GazeStatus, MarkerDetection, GAZE_NOT_FOUND, GAZE_READY};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;

const DT_SECS: f64 = 0.02;
const START_SECS: f64 = 1_800_000_000.0;

fn limits() -> HeadLimits {
    HeadLimits::of(&Pepper::load_default().expect("committed URDF")).expect("head joints")
}

/// Where the mark at head angles (yaw, pitch) seen from `mark_at` (the angles that centre it)
/// appears: a pinhole in angle space, 279 px per radian, visible inside the 320x240 frame.
fn project(head: HeadAngles, mark_at: HeadAngles) -> Option<(f64, f64)> {
    let (cx, cy) = (160.0 - 279.0 * (mark_at.0 - head.0), 120.0 + 279.0 * (mark_at.1 - head.1));
    ((0.0..320.0).contains(&cx) && (0.0..240.0).contains(&cy)).then_some((cx, cy))
}

fn detection(at_secs: f64, seen: Option<(f64, f64)>) -> MarkerDetection {
    MarkerDetection {
        header: Header::new(Time::from_nanos((at_secs * 1e9) as u64), "camera"),
        found: seen.is_some(),
        cx: seen.map_or(f64::NAN, |s| s.0),
        cy: seen.map_or(f64::NAN, |s| s.1),
        image_width: 320,
        image_height: 240,
        ..Default::default()
    }
}

fn reading(at_secs: f64, head: HeadAngles) -> JointState {
    JointState {
        header: Header::new(Time::from_nanos((at_secs * 1e9) as u64), "torso"),
        name: vec!["HeadYaw".into(), "HeadPitch".into()],
        position: vec![head.0, head.1],
        ..Default::default()
    }
}

struct Run {
    statuses: Vec<GazeStatus>,
    /// Each ready detection, the head then, and how far it turned over the 60 ms before.
    ready: Vec<(MarkerDetection, HeadAngles, f64)>,
    commands: usize,
    head: HeadAngles,
}

/// Runs the gaze against a head with a first-order lag (0.1 s) and a camera at 25 Hz, the mark
/// where `mark_at` says (`None`: no mark at all); `frames_until` ends the detection stream early.
fn simulate(mark_at: Option<HeadAngles>, seconds: f64, frames_until: f64) -> Run {
    let limits = limits();
    let mut gaze = Gaze::new(GazeConfig::default(), limits);
    let mut head: HeadAngles = (0.0, 0.2);
    let mut setpoint = head;
    let mut previous = head;
    let mut history = vec![head];
    let mut run = Run { statuses: Vec::new(), ready: Vec::new(), commands: 0, head };
    gaze.on_joint_state(&reading(START_SECS, head));
    let mut outputs = gaze.on_request(7, START_SECS);
    let steps = (seconds / DT_SECS) as usize;
    for step in 1..=steps {
        let now = START_SECS + step as f64 * DT_SECS;
        head.0 += (setpoint.0 - head.0) * DT_SECS / 0.1;
        head.1 += (setpoint.1 - head.1) * DT_SECS / 0.1;
        history.push(head);
        gaze.on_joint_state(&reading(now, head));
        if step % 2 == 0 && now - START_SECS < frames_until {
            let seen = mark_at.and_then(|m| project(head, m));
            outputs.extend(gaze.on_detection(&detection(now, seen)));
        }
        outputs.extend(gaze.tick(now).expect("every set-point passes the check"));
        for output in outputs.drain(..) {
            match output {
                GazeOutput::Command(next) => {
                    // The gaze times its steps on epoch seconds (a few hundred ns of rounding).
                    limits
                        .check(previous, next, DT_SECS * 1.001, GazeConfig::default().speed_fraction)
                        .expect("checked");
                    previous = next;
                    setpoint = next;
                    run.commands += 1;
                }
                GazeOutput::Ready(found) => {
                    let before = history[history.len().saturating_sub(4)];
                    run.ready.push((found, head, (head.0 - before.0).abs().max((head.1 - before.1).abs())));
                }
                GazeOutput::Status(status) => run.statuses.push(status),
            }
        }
    }
    run.head = head;
    run
}

fn final_state(run: &Run) -> &str {
    run.statuses.last().map_or("", |s| s.state.as_str())
}

#[test]
fn a_mark_in_view_is_taken_where_it_is_without_turning_the_head() {
    // Seen at (118, 153) from the start: well inside the image.
    let run = simulate(Some((0.15, 0.32)), 6.0, f64::INFINITY);
    assert_eq!(final_state(&run), GAZE_READY, "{:?}", run.statuses);
    let (ready, head, _) = run.ready.first().cloned().expect("one ready view");
    assert!((ready.cx - 118.15).abs() < 1.0 && (ready.cy - 153.48).abs() < 1.0, "{ready:?}");
    assert_eq!(head, (0.0, 0.2), "the head did not move");
    let elapsed = run.statuses.last().expect("status").elapsed_secs;
    assert!(elapsed < 0.2, "ready on the first frames after the request: {elapsed} s");
    assert_eq!(run.ready.len(), 1, "one ready view per request");
}

#[test]
fn a_mark_at_the_edge_of_the_image_is_turned_to_and_ready_only_with_the_head_at_rest() {
    // Seen at (12, 120) from the start: inside the 15 px margin the demonstrations kept clear.
    let run = simulate(Some((0.53, 0.2)), 6.0, f64::INFINITY);
    assert_eq!(final_state(&run), GAZE_READY, "{:?}", run.statuses);
    let (ready, head, turned) = run.ready.first().cloned().expect("one ready view");
    // Turned by the least that brings it into the box 110 px either side of the centre.
    assert!((40.0..=70.0).contains(&ready.cx) && (ready.cy - 120.0).abs() < 10.0, "{ready:?}");
    assert!(head.0 > 0.1 && head.0 < 0.53, "{head:?}");
    assert!(turned <= 0.006, "the head turned {turned} rad over the 60 ms before the ready frame");
    assert_eq!(run.ready.len(), 1, "one ready view per request");
}

#[test]
fn a_mark_out_of_view_is_found_by_the_scan() {
    let run = simulate(Some((-0.5, -0.2)), 8.0, f64::INFINITY);
    assert_eq!(final_state(&run), GAZE_READY, "{:?}", run.statuses);
    let ready = run.statuses.last().expect("status");
    assert!(ready.elapsed_secs > 0.5, "it had to search: {ready:?}");
}

#[test]
fn no_mark_ends_as_not_found_within_the_budget_with_no_ready_view() {
    let run = simulate(None, 10.0, f64::INFINITY);
    assert_eq!(final_state(&run), GAZE_NOT_FOUND, "{:?}", run.statuses);
    let last = run.statuses.last().expect("status");
    assert!(last.elapsed_secs <= GazeConfig::default().search_budget_secs + 2.0 * DT_SECS, "{last:?}");
    assert!(run.ready.is_empty());
    assert!(run.commands > 10, "it searched with the head");
}

#[test]
fn a_detection_stream_that_stops_mid_search_ends_as_not_found() {
    let run = simulate(Some((-0.5, -0.2)), 10.0, 0.3);
    assert_eq!(final_state(&run), GAZE_NOT_FOUND, "{:?}", run.statuses);
    assert!(run.ready.is_empty());
}

#[test]
fn head_commands_outside_the_limits_or_too_fast_are_refused() {
    let limits = limits();
    assert!(matches!(
        limits.check((0.0, 0.0), (2.5, 0.0), 10.0, 1.0),
        Err(HeadCommandError::OutsideLimits { joint: "HeadYaw", .. })
    ));
    assert!(matches!(
        limits.check((0.0, 0.0), (0.0, 0.2), 0.02, 0.3),
        Err(HeadCommandError::TooFast { joint: "HeadPitch", .. })
    ));
    assert!(matches!(
        limits.check((0.0, 0.0), (f64::NAN, 0.0), 0.02, 0.3),
        Err(HeadCommandError::NotFinite { .. })
    ));
    assert_eq!(limits.check((0.0, 0.0), (0.04, 0.05), 0.02, 0.3), Ok(()));
}

#[test]
fn the_search_skips_what_the_head_already_sees_and_sweeps_to_the_far_end_first() {
    let config = GazeConfig::default();
    let rows = scan_rows(config.yaw_range_rad, config.pitch_range_rad);
    let order = scan_from(&rows, (0.55, 0.05));
    let near = |a: HeadAngles, b: HeadAngles| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9;
    assert!(near(order[0], (-0.6, 0.1)) && near(order[1], (0.0, 0.1)), "{order:?}");
    assert_eq!(order.len(), rows.iter().map(Vec::len).sum::<usize>() - 1, "{order:?}");
    let everything = scan_from(&rows, (2.0, 2.0));
    assert_eq!(everything.len(), rows.iter().map(Vec::len).sum::<usize>(), "{everything:?}");
}
