//! A validated trajectory, ready to be sampled at the control rate.

use graspflow_robot::Arm;
use graspflow_schemas::builtin_interfaces::Time;

#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub arm: Arm,
    pub joint_names: Vec<String>,
    /// Seconds from the start, strictly increasing, the first 0 or more.
    pub times_secs: Vec<f64>,
    /// One row per time, in `joint_names` order.
    pub positions: Vec<Vec<f64>>,
    /// Stamp of the camera frame the trajectory came from.
    pub frame_stamp: Time,
    /// What validation had to correct to bring it inside the limits.
    pub corrections: Corrections,
}

/// Values of a trajectory moved onto a joint limit or the elbow's anti-collision range: each by
/// at most the validation's `max_correction_rad`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Corrections {
    pub values: usize,
    pub largest_rad: f64,
}

impl Plan {
    pub fn duration_secs(&self) -> f64 {
        self.times_secs.last().copied().unwrap_or(0.0)
    }

    pub fn goal(&self) -> &[f64] {
        self.positions.last().map_or(&[], Vec::as_slice)
    }

    /// The set-point `t_secs` after the start: linear between points (so it never leaves the
    /// box the validated points span), held at the ends.
    pub fn at(&self, t_secs: f64) -> Vec<f64> {
        let times = &self.times_secs;
        let next = times.partition_point(|time| *time <= t_secs);
        if next == 0 {
            return self.positions.first().cloned().unwrap_or_default();
        }
        if next == times.len() {
            return self.goal().to_vec();
        }
        let (t0, t1) = (times[next - 1], times[next]);
        let share = (t_secs - t0) / (t1 - t0);
        let (a, b) = (&self.positions[next - 1], &self.positions[next]);
        a.iter().zip(b).map(|(a, b)| a + share * (b - a)).collect()
    }
}
