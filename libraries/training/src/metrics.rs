//! What an evaluation finds: the errors behind `metrics.json`, the metrics themselves, the SVM
//! sweep and the networks measured. The evaluation fills them; the by-position table and the
//! report read them.

use crate::folder::{DatasetFile, HELDOUT_DIR, ORIGINAL_DIR, SEQ2SEQ_DIR};
use graspflow_learn::store::{StoreError, TrajectoryModel};
use graspflow_learn::svm::{ArmSelector, SvmConfig};
use graspflow_robot::Arm;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Hand-position errors of one model on a set of samples, millimetres.
#[derive(Debug, Default, Serialize)]
pub struct ErrorStats {
    pub count: usize,
    pub mean_error_mm: f64,
    pub variance: f64,
    pub max_error_mm: f64,
}

impl ErrorStats {
    pub fn of(errors: &[f64]) -> Self {
        let count = errors.len();
        let mean = errors.iter().sum::<f64>() / count.max(1) as f64;
        let variance = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / count.max(1) as f64;
        Self {
            count,
            mean_error_mm: mean,
            variance,
            max_error_mm: errors.iter().copied().fold(0.0, f64::max),
        }
    }
}

#[derive(Debug, Serialize)]
pub struct SvmMetrics {
    pub c: f64,
    pub gamma: f64,
    pub test_accuracy: f64,
}

#[derive(Debug, Serialize)]
pub struct HeldoutStats {
    /// The table positions (indices of the marked grid) never trained on.
    pub positions: Vec<usize>,
    #[serde(flatten)]
    pub stats: ErrorStats,
}

#[derive(Debug, Serialize)]
pub struct Metrics {
    pub tool_point: String,
    pub left: ErrorStats,
    pub right: ErrorStats,
    pub perturbation: ErrorStats,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heldout_positions: Option<HeldoutStats>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub original_data: Option<ErrorStats>,
    /// The un-augmented model from the same 1000 perturbed starts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub original_data_perturbation: Option<ErrorStats>,
    /// The sequence-to-sequence networks fed their own points, on the held-out images.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sequence_to_sequence: Option<ErrorStats>,
    pub svm: SvmMetrics,
    /// The paper's Fig. 9 sweep: test accuracy of SVMs trained on the same split.
    pub svm_grid: Vec<SvmMetrics>,
}

impl Metrics {
    /// The metrics as the lines `graspflow eval` prints.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "final hand-position error ({} point):", self.tool_point);
        stats_line(&mut out, "left arm, held-out images", &self.left);
        stats_line(&mut out, "right arm, held-out images", &self.right);
        stats_line(&mut out, "perturbed starts (+-0.2 rad)", &self.perturbation);
        if let Some(heldout) = &self.heldout_positions {
            stats_line(&mut out, &format!("held-out positions {:?}", heldout.positions), &heldout.stats);
        }
        let optional = [
            ("un-augmented training data", &self.original_data),
            ("un-augmented, perturbed starts", &self.original_data_perturbation),
            ("sequence-to-sequence", &self.sequence_to_sequence),
        ];
        for (name, stats) in optional {
            if let Some(stats) = stats {
                stats_line(&mut out, name, stats);
            }
        }
        self.svm_lines(&mut out);
        out
    }

    fn svm_lines(&self, out: &mut String) {
        let svm = &self.svm;
        let accuracy = svm.test_accuracy * 100.0;
        let _ = writeln!(out, "  SVM (C = {}, gamma = {}): test accuracy {accuracy:.1} %", svm.c, svm.gamma);
        let _ = writeln!(out, "  SVM test accuracy (%) by C (rows) and gamma (columns):");
        let _ = writeln!(out, "  {:>8} {}", "C \\ gamma", SVM_GAMMA.map(|g| format!("{g:>7}")).join(""));
        for row in self.svm_grid.chunks(SVM_GAMMA.len()) {
            let cells: String = row.iter().map(|s| format!("{:>7.1}", s.test_accuracy * 100.0)).collect();
            let _ = writeln!(out, "  {:>8} {cells}", row[0].c);
        }
    }
}

fn stats_line(out: &mut String, name: &str, s: &ErrorStats) {
    let _ = writeln!(
        out,
        "  {name:<34} n={:<5} mean {:>6.2} mm  variance {:>7.2} mm^2  max {:>6.2} mm",
        s.count, s.mean_error_mm, s.variance, s.max_error_mm
    );
}

/// Every error behind the metrics, for the report's figures.
#[derive(Debug, Default)]
pub struct Errors {
    pub left: Vec<f64>,
    pub right: Vec<f64>,
    /// The main networks from the demonstrated starts of their own training images, both arms.
    pub training: Vec<f64>,
    pub perturbation: Vec<f64>,
    pub heldout_positions: Vec<f64>,
    pub original_data: Vec<f64>,
    pub original_data_perturbation: Vec<f64>,
    pub sequence_to_sequence: Vec<f64>,
}

/// C and gamma of the SVM sweep, decades around the paper's C = 100, gamma = 0.1.
pub const SVM_C: [f64; 5] = [0.1, 1.0, 10.0, 100.0, 1000.0];
pub const SVM_GAMMA: [f64; 5] = [0.01, 0.1, 1.0, 10.0, 100.0];

/// One (C, gamma) of the sweep: the SVM trained on the training images (none if training failed)
/// and its test accuracy.
#[derive(Debug)]
pub struct SweepCell {
    pub config: SvmConfig,
    pub selector: Option<ArmSelector>,
    pub test_accuracy: f64,
}

/// Every network of a model folder: the main pair and the comparisons `train` wrote.
#[derive(Debug)]
pub struct Models {
    pub main: [TrajectoryModel; 2],
    pub original: Option<[TrajectoryModel; 2]>,
    pub seq2seq: Option<[TrajectoryModel; 2]>,
    pub heldout: Option<[TrajectoryModel; 2]>,
}

impl Models {
    pub fn load(dir: &Path) -> Result<Self, StoreError> {
        Ok(Self {
            main: load_models(dir)?,
            original: optional_models(&dir.join(ORIGINAL_DIR))?,
            seq2seq: optional_models(&dir.join(SEQ2SEQ_DIR))?,
            heldout: optional_models(&dir.join(HELDOUT_DIR))?,
        })
    }
}

/// The left and right models of a folder, indexed by `arm_index`.
fn load_models(dir: &Path) -> Result<[TrajectoryModel; 2], StoreError> {
    Ok([TrajectoryModel::load(dir, Arm::Left)?, TrajectoryModel::load(dir, Arm::Right)?])
}

/// A comparison folder's models, or none when `train --no-baselines` left it out.
fn optional_models(dir: &Path) -> Result<Option<[TrajectoryModel; 2]>, StoreError> {
    if dir.join("gru_left.json").exists() {
        Ok(Some(load_models(dir)?))
    } else {
        Ok(None)
    }
}

/// Everything `eval` looked at, for the report.
#[derive(Debug)]
pub struct Evaluation<'a> {
    pub dir: &'a Path,
    pub dataset: DatasetFile,
    pub models: Models,
    pub sweep: Vec<SweepCell>,
    pub errors: Errors,
    pub metrics: Metrics,
}
