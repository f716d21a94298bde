//! Outcomes as they come in, and the report they add up to.

use graspflow_robot::Arm;
use serde::Serialize;
use std::collections::BTreeMap;

/// Why a trial failed: every failure has one.
pub const NOT_FOUND: &str = "not_found";
pub const WRONG_ARM: &str = "wrong_arm";
pub const REJECTED: &str = "rejected";
pub const ABORTED: &str = "aborted";
pub const COLLISION: &str = "collision";
pub const MISSED: &str = "missed";
pub const TIMEOUT: &str = "timeout";

/// How one trial ended (also one line of the per-trial JSON Lines file).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Outcome {
    pub trial: u32,
    pub x_m: f64,
    pub y_m: f64,
    pub table_height_offset_m: f64,
    pub success: bool,
    /// `None` on success, else one of the reasons above.
    pub failure: Option<String>,
    /// The failure in words.
    pub reason: String,
    /// The arm that moved (or was to), if any.
    pub arm: Option<&'static str>,
    pub expected_arm: Option<&'static str>,
    /// At the tool point when the hand closed: all of it, across, vertically (millimetres).
    pub hand_error_mm: Option<f64>,
    pub lateral_error_mm: Option<f64>,
    pub vertical_error_mm: Option<f64>,
    pub table_clearance_mm: Option<f64>,
    /// From the request to the gaze's ready view.
    pub search_secs: Option<f64>,
    /// From the request to the first joint command, and whether the frame before the request
    /// showed the mark well inside the image.
    pub request_to_motion_ms: Option<f64>,
    pub mark_in_view_at_request: Option<bool>,
    pub frame_to_trajectory_ms: Option<f64>,
    /// Generated values outside the trained range, and points with the elbow roll outside its
    /// anti-collision range (as the generator published them).
    pub clamped_values: u32,
    pub projected_points: u32,
    /// The executor corrected the trajectory (within its stated `max_correction_rad`).
    pub corrected: bool,
}

pub fn arm_name(arm: Arm) -> &'static str {
    match arm {
        Arm::Left => "left",
        Arm::Right => "right",
    }
}

/// The experiment's report (`graspflow run --json` prints it as its last line).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    pub trials: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub mean_error_mm: f64,
    pub max_error_mm: f64,
    pub mean_lateral_error_mm: f64,
    pub arm_choice_accuracy: f64,
    pub latency_p50_ms: f64,
    pub latency_p99_ms: f64,
    pub latency_samples: usize,
    pub inference_p50_ms: f64,
    pub inference_p99_ms: f64,
    pub search_time_p50_ms: f64,
    pub search_time_p99_ms: f64,
    /// From "grasp now" to the first joint command: every trial that moved, and those whose
    /// mark was already in view at the request (how many).
    pub request_to_motion_p50_ms: f64,
    pub request_to_motion_p99_ms: f64,
    pub request_to_motion_in_view_p50_ms: f64,
    pub request_to_motion_in_view_p99_ms: f64,
    pub request_to_motion_in_view_samples: usize,
    /// Failed trials by reason (`not_found`, `wrong_arm`, `rejected`, `collision`, `missed`,
    /// `timeout`, `aborted`).
    pub failures_by_reason: BTreeMap<String, usize>,
    /// Trajectories with generated values outside the trained range, or with an elbow roll
    /// outside its anti-collision range, as generated (nothing bounds them on the way)...
    pub clamped_trajectories: usize,
    pub projected_trajectories: usize,
    /// ... and those the executor corrected within its `max_correction_rad` before moving.
    pub corrected_trajectories: usize,
    /// The nearest any link of the moving arm came to the table, over every judged trial
    /// (negative: into it), and the trial.
    pub min_table_clearance_mm: f64,
    pub min_table_clearance_trial: Option<u32>,
    pub placement: String,
    pub start_noise_rad: f64,
    pub table_height_offset_m: f64,
    pub seed: u64,
    pub tool_point: String,
    /// From `graspflow run` to the first frame through the camera chain, seconds.
    pub launch_to_first_frame_secs: f64,
    /// `trial N at (x, y): reason: words`, one per failed trial.
    pub failures: Vec<String>,
}

/// What the report says about the conditions it was measured under.
#[derive(Clone, Debug, PartialEq)]
pub struct Conditions {
    pub placement: String,
    pub start_noise_rad: f64,
    pub table_height_offset_m: f64,
    pub seed: u64,
    pub tool_point: String,
    /// From `graspflow run` to the first frame through the camera chain, seconds.
    pub launch_to_first_frame_secs: f64,
}

#[derive(Debug, Default)]
pub struct Tally {
    outcomes: Vec<Outcome>,
    latencies_secs: Vec<f64>,
    inference_secs: Vec<f64>,
}

impl Tally {
    pub fn add(&mut self, outcome: Outcome) {
        self.outcomes.push(outcome);
    }

    pub fn add_timing(&mut self, frame_to_trajectory_secs: f64, inference_secs: f64) {
        self.latencies_secs.push(frame_to_trajectory_secs);
        self.inference_secs.push(inference_secs);
    }

    pub fn outcomes(&self) -> &[Outcome] {
        &self.outcomes
    }

    pub fn report(&self, conditions: Conditions) -> Report {
        let trials = self.outcomes.len();
        let successes = self.outcomes.iter().filter(|o| o.success).count();
        let errors: Vec<f64> =
            self.outcomes.iter().filter_map(|o| o.hand_error_mm).filter(|e| e.is_finite()).collect();
        let lateral: Vec<f64> =
            self.outcomes.iter().filter_map(|o| o.lateral_error_mm).filter(|e| e.is_finite()).collect();
        let chosen: Vec<&Outcome> = self.outcomes.iter().filter(|o| o.arm.is_some()).collect();
        let right_arm = chosen.iter().filter(|o| o.expected_arm.is_none() || o.expected_arm == o.arm).count();
        let search: Vec<f64> = self.outcomes.iter().filter_map(|o| o.search_secs).collect();
        let to_motion: Vec<f64> = self.outcomes.iter().filter_map(|o| o.request_to_motion_ms).collect();
        let in_view: Vec<f64> = self
            .outcomes
            .iter()
            .filter(|o| o.mark_in_view_at_request == Some(true))
            .filter_map(|o| o.request_to_motion_ms)
            .collect();
        let nearest = self
            .outcomes
            .iter()
            .filter_map(|o| o.table_clearance_mm.map(|c| (c, o.trial)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let mut failures_by_reason = BTreeMap::new();
        for failure in self.outcomes.iter().filter_map(|o| o.failure.clone()) {
            *failures_by_reason.entry(failure).or_insert(0) += 1;
        }
        Report {
            trials,
            successes,
            success_rate: ratio(successes, trials),
            mean_error_mm: mean(&errors),
            max_error_mm: errors.iter().copied().fold(f64::NAN, f64::max),
            mean_lateral_error_mm: mean(&lateral),
            arm_choice_accuracy: ratio(right_arm, chosen.len()),
            latency_p50_ms: percentile(&self.latencies_secs, 0.50) * 1e3,
            latency_p99_ms: percentile(&self.latencies_secs, 0.99) * 1e3,
            latency_samples: self.latencies_secs.len(),
            inference_p50_ms: percentile(&self.inference_secs, 0.50) * 1e3,
            inference_p99_ms: percentile(&self.inference_secs, 0.99) * 1e3,
            search_time_p50_ms: percentile(&search, 0.50) * 1e3,
            search_time_p99_ms: percentile(&search, 0.99) * 1e3,
            request_to_motion_p50_ms: percentile(&to_motion, 0.50),
            request_to_motion_p99_ms: percentile(&to_motion, 0.99),
            request_to_motion_in_view_p50_ms: percentile(&in_view, 0.50),
            request_to_motion_in_view_p99_ms: percentile(&in_view, 0.99),
            request_to_motion_in_view_samples: in_view.len(),
            failures_by_reason,
            clamped_trajectories: self.outcomes.iter().filter(|o| o.clamped_values > 0).count(),
            projected_trajectories: self.outcomes.iter().filter(|o| o.projected_points > 0).count(),
            corrected_trajectories: self.outcomes.iter().filter(|o| o.corrected).count(),
            min_table_clearance_mm: nearest.map_or(f64::NAN, |(c, _)| c),
            min_table_clearance_trial: nearest.map(|(_, t)| t),
            placement: conditions.placement,
            start_noise_rad: conditions.start_noise_rad,
            table_height_offset_m: conditions.table_height_offset_m,
            seed: conditions.seed,
            tool_point: conditions.tool_point,
            launch_to_first_frame_secs: conditions.launch_to_first_frame_secs,
            failures: self.outcomes.iter().filter(|o| !o.success).map(describe_failure).collect(),
        }
    }
}

fn describe_failure(o: &Outcome) -> String {
    let reason = o.failure.as_deref().unwrap_or("unknown");
    format!("trial {} at ({:.3}, {:.3}) m: {reason}: {}", o.trial, o.x_m, o.y_m, o.reason)
}

fn ratio(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        f64::NAN
    } else {
        part as f64 / whole as f64
    }
}

fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        f64::NAN
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

/// The nearest-rank percentile (`share` in 0..1); NaN for no values.
pub fn percentile(values: &[f64], share: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = (share * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}
