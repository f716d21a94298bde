//! Trajectory validation: every reason a trajectory must not reach the arm, checked before any
//! motion. A rejection names the point and joint at fault. The only values changed are those
//! within `max_correction_rad` outside a joint limit or the elbow's anti-collision range: they are
//! moved onto it and counted in the plan's [`Corrections`]; anything farther is refused.

use crate::limits::ArmLimits;
use crate::plan::{Corrections, Plan};
use graspflow_robot::anticollision::{elbow_roll_limits, ELBOW_ROLL_INDEX, ELBOW_YAW_INDEX};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::trajectory_msgs::JointTrajectory;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValidationConfig {
    pub start_tolerance_rad: f64,
    pub max_acceleration_rad_per_s2: f64,
    /// The largest excursion past a limit that is corrected rather than refused.
    pub max_correction_rad: f64,
}

impl Default for ValidationConfig {
    fn default() -> Self {
        Self { start_tolerance_rad: 0.1, max_acceleration_rad_per_s2: 40.0, max_correction_rad: 0.05 }
    }
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Rejection {
    #[error("joint names {found:?} are not one arm's six joints (e.g. {expected:?})")]
    WrongJoints { found: Vec<String>, expected: Vec<String> },
    #[error("the trajectory has {points} points; it needs at least 2")]
    TooShort { points: usize },
    #[error("point {point} has {found} positions for {expected} joints")]
    WrongWidth { point: usize, found: usize, expected: usize },
    #[error("point {point}: {joint} is not a finite number ({value})")]
    NotFinite { point: usize, joint: String, value: f64 },
    #[error("point {point}: {joint} = {value:.4} rad is outside its limits [{lower:.4}, {upper:.4}]")]
    OutOfLimits { point: usize, joint: String, value: f64, lower: f64, upper: f64 },
    #[error("point {point}: elbow roll {roll:.4} rad is outside the anti-collision range [{lower:.4}, {upper:.4}] for elbow yaw {yaw:.4} rad")]
    ElbowCollision { point: usize, yaw: f64, roll: f64, lower: f64, upper: f64 },
    #[error("point {point}: time from start {time_secs} s does not come after the previous point's {previous_secs} s")]
    TimeNotIncreasing { point: usize, time_secs: f64, previous_secs: f64 },
    #[error("point {point}: {joint} moves at {speed:.3} rad/s, above its limit of {limit:.3} rad/s")]
    TooFast { point: usize, joint: String, speed: f64, limit: f64 },
    #[error("point {point}: {joint} accelerates at {acceleration:.2} rad/s^2, above the limit of {limit:.2} rad/s^2")]
    TooAbrupt { point: usize, joint: String, acceleration: f64, limit: f64 },
    #[error("no measured position of {joint} to compare the start with")]
    NoMeasuredState { joint: String },
    #[error("the measured position of {joint} is {value} (a fault of the joint sensor)")]
    MeasuredNotFinite { joint: String, value: f64 },
    #[error("{link} would come {clearance_mm:.1} mm from the table top {at_secs:.2} s into the motion (the scene's margin is {margin_mm:.1} mm)")]
    NearTable { link: String, at_secs: f64, clearance_mm: f64, margin_mm: f64 },
    #[error("{joint} starts at {start:.4} rad but is at {measured:.4} rad (more than {tolerance} rad away)")]
    FarFromStart { joint: String, start: f64, measured: f64, tolerance: f64 },
}

/// Checks `trajectory` against the limits of whichever arm its joints name and against the
/// `measured` state; the executable plan when everything holds.
pub fn validate(
    trajectory: &JointTrajectory,
    limits: &[ArmLimits; 2],
    measured: &JointState,
    config: &ValidationConfig,
) -> Result<Plan, Rejection> {
    let arm_limits = arm_of(trajectory, limits)?;
    let mut plan = shape(trajectory, arm_limits)?;
    plan.corrections = correct(&mut plan.positions, arm_limits, config.max_correction_rad);
    for (point, row) in plan.positions.iter().enumerate() {
        within_limits(point, row, arm_limits)?;
    }
    rates(&plan, arm_limits, config)?;
    close_to_measured(&plan, measured, config.start_tolerance_rad)?;
    Ok(plan)
}

fn arm_of<'a>(trajectory: &JointTrajectory, limits: &'a [ArmLimits; 2]) -> Result<&'a ArmLimits, Rejection> {
    limits.iter().find(|arm| arm.names().eq(trajectory.joint_names.iter().map(String::as_str))).ok_or_else(
        || Rejection::WrongJoints {
            found: trajectory.joint_names.clone(),
            expected: limits[0].names().map(str::to_string).collect(),
        },
    )
}

/// Point count, widths, finite values and increasing times.
fn shape(trajectory: &JointTrajectory, limits: &ArmLimits) -> Result<Plan, Rejection> {
    let points = &trajectory.points;
    if points.len() < 2 {
        return Err(Rejection::TooShort { points: points.len() });
    }
    let mut times_secs: Vec<f64> = Vec::with_capacity(points.len());
    for (index, point) in points.iter().enumerate() {
        let expected = limits.joints.len();
        if point.positions.len() != expected {
            return Err(Rejection::WrongWidth { point: index, found: point.positions.len(), expected });
        }
        if let Some((joint, value)) = limits.joints.iter().zip(&point.positions).find(|(_, v)| !v.is_finite())
        {
            return Err(Rejection::NotFinite { point: index, joint: joint.name.clone(), value: *value });
        }
        let time_secs = point.time_from_start.as_secs_f64();
        let previous_secs = times_secs.last().copied().unwrap_or(-1.0);
        if !(time_secs > previous_secs && time_secs >= 0.0) {
            return Err(Rejection::TimeNotIncreasing { point: index, time_secs, previous_secs });
        }
        times_secs.push(time_secs);
    }
    Ok(Plan {
        arm: limits.arm,
        joint_names: trajectory.joint_names.clone(),
        times_secs,
        positions: points.iter().map(|p| p.positions.clone()).collect(),
        frame_stamp: trajectory.header.stamp,
        corrections: Corrections::default(),
    })
}

/// Moves every value within `max_rad` past its joint's limits (then the elbow roll within `max_rad`
/// past its anti-collision range) onto the boundary; farther ones stay, for the checks to refuse.
fn correct(rows: &mut [Vec<f64>], limits: &ArmLimits, max_rad: f64) -> Corrections {
    let mut corrections = Corrections::default();
    let mut nudge = |value: &mut f64, lower: f64, upper: f64| {
        let inside = value.clamp(lower, upper);
        let by = (inside - *value).abs();
        if by > 0.0 && by <= max_rad {
            *value = inside;
            corrections.values += 1;
            corrections.largest_rad = corrections.largest_rad.max(by);
        }
    };
    for row in rows.iter_mut() {
        for (joint, value) in limits.joints.iter().zip(row.iter_mut()) {
            nudge(value, joint.lower_rad, joint.upper_rad);
        }
        let (lower, upper) = elbow_roll_limits(limits.arm, row[ELBOW_YAW_INDEX]);
        nudge(&mut row[ELBOW_ROLL_INDEX], lower, upper);
    }
    corrections
}

fn within_limits(point: usize, row: &[f64], limits: &ArmLimits) -> Result<(), Rejection> {
    for (joint, value) in limits.joints.iter().zip(row) {
        if *value < joint.lower_rad || *value > joint.upper_rad {
            let (lower, upper) = (joint.lower_rad, joint.upper_rad);
            return Err(Rejection::OutOfLimits {
                point,
                joint: joint.name.clone(),
                value: *value,
                lower,
                upper,
            });
        }
    }
    let (yaw, roll) = (row[ELBOW_YAW_INDEX], row[ELBOW_ROLL_INDEX]);
    let (lower, upper) = elbow_roll_limits(limits.arm, yaw);
    if roll < lower || roll > upper {
        return Err(Rejection::ElbowCollision { point, yaw, roll, lower, upper });
    }
    Ok(())
}

/// Per-segment velocities against the URDF, then their changes against the acceleration limit.
fn rates(plan: &Plan, limits: &ArmLimits, config: &ValidationConfig) -> Result<(), Rejection> {
    let velocities = segment_velocities(plan);
    for (segment, velocity) in velocities.iter().enumerate() {
        for (joint, speed) in limits.joints.iter().zip(velocity) {
            if speed.abs() > joint.max_velocity_rad_per_s {
                let (speed, limit) = (speed.abs(), joint.max_velocity_rad_per_s);
                return Err(Rejection::TooFast {
                    point: segment + 1,
                    joint: joint.name.clone(),
                    speed,
                    limit,
                });
            }
        }
    }
    let limit = config.max_acceleration_rad_per_s2;
    for point in 1..velocities.len() {
        // Velocities belong to segment midpoints; they are this far apart in time.
        let span_secs = (plan.times_secs[point + 1] - plan.times_secs[point - 1]) / 2.0;
        let (before, after) = (&velocities[point - 1], &velocities[point]);
        for ((joint, then), now) in limits.joints.iter().zip(before).zip(after) {
            let acceleration = ((now - then) / span_secs).abs();
            if acceleration > limit {
                return Err(Rejection::TooAbrupt { point, joint: joint.name.clone(), acceleration, limit });
            }
        }
    }
    Ok(())
}

/// The velocity of each joint on each segment between consecutive points.
fn segment_velocities(plan: &Plan) -> Vec<Vec<f64>> {
    plan.positions
        .windows(2)
        .zip(plan.times_secs.windows(2))
        .map(|(rows, times)| {
            let dt = times[1] - times[0];
            rows[1].iter().zip(&rows[0]).map(|(b, a)| (b - a) / dt).collect()
        })
        .collect()
}

fn close_to_measured(plan: &Plan, measured: &JointState, tolerance: f64) -> Result<(), Rejection> {
    for (joint, start) in plan.joint_names.iter().zip(&plan.positions[0]) {
        let measured =
            measured.position_of(joint).ok_or_else(|| Rejection::NoMeasuredState { joint: joint.clone() })?;
        if !measured.is_finite() {
            return Err(Rejection::MeasuredNotFinite { joint: joint.clone(), value: measured });
        }
        if (start - measured).abs() > tolerance {
            return Err(Rejection::FarFromStart { joint: joint.clone(), start: *start, measured, tolerance });
        }
    }
    Ok(())
}
