//! Outcomes as they come in, and the report they add up to.

use graspflow_robot::Arm;
use serde::Serialize;

/// How one trial ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub trial: u32,
    pub success: bool,
    /// The arm that moved (or was to), if any.
    pub arm: Option<Arm>,
    pub expected_arm: Option<Arm>,
    /// Final hand error at the tool point, when the motion ended and was judged.
    pub hand_error_mm: Option<f64>,
    /// Empty on success.
    pub reason: String,
}

/// The experiment's report (`graspflow run --json` prints it as its last line).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    pub trials: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub mean_error_mm: f64,
    pub max_error_mm: f64,
    pub arm_choice_accuracy: f64,
    pub latency_p50_ms: f64,
    pub latency_p99_ms: f64,
    pub latency_samples: usize,
    pub inference_p50_ms: f64,
    pub inference_p99_ms: f64,
    pub rejected: usize,
    pub aborted: usize,
    pub timed_out: usize,
    pub placement: String,
    pub seed: u64,
    pub tool_point: String,
    /// `trial N at (x, y): reason`, one per failed trial.
    pub failures: Vec<String>,
}

#[derive(Debug, Default)]
pub struct Tally {
    outcomes: Vec<Outcome>,
    latencies_secs: Vec<f64>,
    inference_secs: Vec<f64>,
    pub rejected: usize,
    pub aborted: usize,
    pub timed_out: usize,
    failures: Vec<String>,
}

impl Tally {
    pub fn add(&mut self, outcome: Outcome, where_m: (f64, f64)) {
        if !outcome.success {
            let (x, y) = where_m;
            self.failures.push(format!("trial {} at ({x:.3}, {y:.3}) m: {}", outcome.trial, outcome.reason));
        }
        self.outcomes.push(outcome);
    }

    pub fn add_timing(&mut self, frame_to_trajectory_secs: f64, inference_secs: f64) {
        self.latencies_secs.push(frame_to_trajectory_secs);
        self.inference_secs.push(inference_secs);
    }

    pub fn outcomes(&self) -> &[Outcome] {
        &self.outcomes
    }

    pub fn report(&self, placement: &str, seed: u64, tool_point: &str) -> Report {
        let trials = self.outcomes.len();
        let successes = self.outcomes.iter().filter(|o| o.success).count();
        let errors: Vec<f64> =
            self.outcomes.iter().filter_map(|o| o.hand_error_mm).filter(|e| e.is_finite()).collect();
        let chosen: Vec<&Outcome> = self.outcomes.iter().filter(|o| o.arm.is_some()).collect();
        let right_arm = chosen.iter().filter(|o| o.expected_arm.is_none() || o.expected_arm == o.arm).count();
        Report {
            trials,
            successes,
            success_rate: ratio(successes, trials),
            mean_error_mm: mean(&errors),
            max_error_mm: errors.iter().copied().fold(f64::NAN, f64::max),
            arm_choice_accuracy: ratio(right_arm, chosen.len()),
            latency_p50_ms: percentile(&self.latencies_secs, 0.50) * 1e3,
            latency_p99_ms: percentile(&self.latencies_secs, 0.99) * 1e3,
            latency_samples: self.latencies_secs.len(),
            inference_p50_ms: percentile(&self.inference_secs, 0.50) * 1e3,
            inference_p99_ms: percentile(&self.inference_secs, 0.99) * 1e3,
            rejected: self.rejected,
            aborted: self.aborted,
            timed_out: self.timed_out,
            placement: placement.to_string(),
            seed,
            tool_point: tool_point.to_string(),
            failures: self.failures.clone(),
        }
    }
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
