//! `graspflow eval`: forward kinematics of the generated final points against the demonstrated
//! ones (the NAOqi hand point), on held-out images, perturbed starts, held-out table positions,
//! and for the comparison networks; the SVM's test accuracy and its (C, gamma) sweep.

use super::demos::read_demos;
use super::{
    by_position, read_json, report, write_json, DatasetFile, EvalArgs, HELDOUT_DIR, ORIGINAL_DIR, SEQ2SEQ_DIR,
};
use anyhow::{bail, Result};
use graspflow_learn::augment::SplitMix;
use graspflow_learn::dataset::Sample;
use graspflow_learn::store::TrajectoryModel;
use graspflow_learn::svm::{ArmSelector, SvmConfig};
use graspflow_learn::trajectory::Point;
use graspflow_robot::{Arm, Pepper, ToolPoint};
use serde::Serialize;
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

pub fn features_and_arms(dataset: &DatasetFile, indices: &[usize]) -> (Vec<[f64; 4]>, Vec<Arm>) {
    indices.iter().map(|i| (dataset.samples[*i].features(), dataset.samples[*i].arm)).unzip()
}

/// One (C, gamma) of the sweep: the SVM trained on the training images (none if training failed)
/// and its test accuracy.
#[derive(Debug)]
pub struct SweepCell {
    pub config: SvmConfig,
    pub selector: Option<ArmSelector>,
    pub test_accuracy: f64,
}

fn svm_sweep(dataset: &DatasetFile) -> Vec<SweepCell> {
    let (train_x, train_y) = features_and_arms(dataset, &dataset.train);
    let (test_x, test_y) = features_and_arms(dataset, &dataset.test);
    let configs = SVM_C.iter().flat_map(|&c| SVM_GAMMA.iter().map(move |&gamma| SvmConfig { c, gamma }));
    configs
        .map(|config| match ArmSelector::train(&train_x, &train_y, config) {
            Ok(selector) => {
                let test_accuracy = selector.accuracy(&test_x, &test_y);
                SweepCell { config, selector: Some(selector), test_accuracy }
            }
            Err(err) => {
                eprintln!("warning: {err}");
                SweepCell { config, selector: None, test_accuracy: f64::NAN }
            }
        })
        .collect()
}

/// Where the final generated point puts the hand, against where the demonstration put it.
pub fn final_error_mm(pepper: &Pepper, model: &TrajectoryModel, sample: &Sample, start: &Point) -> f64 {
    let trajectory = model.generate(&sample.features(), start);
    let hand = |point: &Point| {
        pepper.torso_from_hand(sample.arm, &std::array::from_fn(|i| point[i]), ToolPoint::NaoqiHand)
    };
    (hand(&trajectory[trajectory.len() - 1]) - hand(&sample.final_angles)).norm() * 1000.0
}

/// The left and right models of a folder, indexed by `arm_index`.
fn load_models(dir: &Path) -> Result<[TrajectoryModel; 2]> {
    Ok([TrajectoryModel::load(dir, Arm::Left)?, TrajectoryModel::load(dir, Arm::Right)?])
}

pub fn arm_index(arm: Arm) -> usize {
    usize::from(arm == Arm::Right)
}

/// The `indices` whose samples are of one of `arms`, in order: those [`errors_on`] measures.
pub fn measured(samples: &[Sample], indices: &[usize], arms: &[Arm]) -> Vec<usize> {
    indices.iter().copied().filter(|i| arms.contains(&samples[*i].arm)).collect()
}

/// Errors of `models` from the demonstrated starts of the `indices` samples of `arms`.
fn errors_on(
    pepper: &Pepper,
    models: &[TrajectoryModel; 2],
    samples: &[Sample],
    indices: &[usize],
    arms: &[Arm],
) -> Vec<f64> {
    let chosen = measured(samples, indices, arms).into_iter().map(|i| &samples[i]);
    chosen.map(|s| final_error_mm(pepper, &models[arm_index(s.arm)], s, &s.initial)).collect()
}

/// `initial` with each arm joint moved uniformly within +-0.2 rad (the hand left as it is).
pub fn perturbed(initial: &Point, rng: &mut SplitMix) -> Point {
    let mut start = *initial;
    for angle in start.iter_mut().take(5) {
        *angle += (rng.uniform() * 2.0 - 1.0) * 0.2;
    }
    start
}

/// 1000 initial states perturbed within +-0.2 rad per joint, spread over the test samples.
pub fn perturbed_starts(dataset: &DatasetFile) -> Vec<(usize, Point)> {
    let mut rng = SplitMix(0x0070_e27b);
    (0..1000)
        .map(|_| {
            let index = dataset.test[rng.below(dataset.test.len())];
            (index, perturbed(&dataset.samples[index].initial, &mut rng))
        })
        .collect()
}

fn perturbation_errors(pepper: &Pepper, models: &[TrajectoryModel; 2], dataset: &DatasetFile) -> Vec<f64> {
    let starts = perturbed_starts(dataset);
    starts
        .iter()
        .map(|(index, start)| {
            let sample = &dataset.samples[*index];
            final_error_mm(pepper, &models[arm_index(sample.arm)], sample, start)
        })
        .collect()
}

pub const BOTH: [Arm; 2] = [Arm::Left, Arm::Right];

/// Every network of a model folder: the main pair and the comparisons `train` wrote.
#[derive(Debug)]
pub struct Models {
    pub main: [TrajectoryModel; 2],
    pub original: Option<[TrajectoryModel; 2]>,
    pub seq2seq: Option<[TrajectoryModel; 2]>,
    pub heldout: Option<[TrajectoryModel; 2]>,
}

impl Models {
    fn load(dir: &Path) -> Result<Self> {
        Ok(Self {
            main: load_models(dir)?,
            original: optional_models(&dir.join(ORIGINAL_DIR))?,
            seq2seq: optional_models(&dir.join(SEQ2SEQ_DIR))?,
            heldout: optional_models(&dir.join(HELDOUT_DIR))?,
        })
    }
}

/// The errors of every network.
fn all_errors(pepper: &Pepper, models: &Models, dataset: &DatasetFile) -> Errors {
    let (samples, test) = (&dataset.samples, &dataset.test);
    let main = &models.main;
    let mut errors = Errors {
        left: errors_on(pepper, main, samples, test, &[Arm::Left]),
        right: errors_on(pepper, main, samples, test, &[Arm::Right]),
        training: errors_on(pepper, main, samples, &dataset.train, &BOTH),
        perturbation: perturbation_errors(pepper, main, dataset),
        ..Errors::default()
    };
    if let Some(original) = &models.original {
        errors.original_data = errors_on(pepper, original, samples, test, &BOTH);
        errors.original_data_perturbation = perturbation_errors(pepper, original, dataset);
    }
    if let Some(seq2seq) = &models.seq2seq {
        errors.sequence_to_sequence = errors_on(pepper, seq2seq, samples, test, &BOTH);
    }
    if let (Some(split), Some(far)) = (&dataset.heldout_positions, &models.heldout) {
        errors.heldout_positions = errors_on(pepper, far, samples, &split.test, &BOTH);
    }
    errors
}

/// A comparison folder's models, or none when `train --no-baselines` left it out.
fn optional_models(dir: &Path) -> Result<Option<[TrajectoryModel; 2]>> {
    if dir.join("gru_left.json").exists() {
        Ok(Some(load_models(dir)?))
    } else {
        Ok(None)
    }
}

fn stats_if_any(errors: &[f64]) -> Option<ErrorStats> {
    (!errors.is_empty()).then(|| ErrorStats::of(errors))
}

fn metrics(dataset: &DatasetFile, selector: &ArmSelector, errors: &Errors, sweep: &[SweepCell]) -> Metrics {
    let (features, arms) = features_and_arms(dataset, &dataset.test);
    let heldout_positions = dataset.heldout_positions.as_ref().and_then(|split| {
        let stats = stats_if_any(&errors.heldout_positions)?;
        Some(HeldoutStats { positions: split.positions.clone(), stats })
    });
    Metrics {
        tool_point: ToolPoint::NaoqiHand.name().into(),
        left: ErrorStats::of(&errors.left),
        right: ErrorStats::of(&errors.right),
        perturbation: ErrorStats::of(&errors.perturbation),
        heldout_positions,
        original_data: stats_if_any(&errors.original_data),
        original_data_perturbation: stats_if_any(&errors.original_data_perturbation),
        sequence_to_sequence: stats_if_any(&errors.sequence_to_sequence),
        svm: SvmMetrics {
            c: selector.config.c,
            gamma: selector.config.gamma,
            test_accuracy: selector.accuracy(&features, &arms),
        },
        svm_grid: sweep
            .iter()
            .map(|cell| SvmMetrics {
                c: cell.config.c,
                gamma: cell.config.gamma,
                test_accuracy: cell.test_accuracy,
            })
            .collect(),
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

/// The model's training images with every sample of `demos` as the test set.
fn dataset_on(model: DatasetFile, demos: &Path) -> Result<DatasetFile> {
    let (samples, missed) = read_demos(demos)?;
    let mut combined: Vec<Sample> = model.train.iter().map(|i| model.samples[*i].clone()).collect();
    let train = (0..combined.len()).collect();
    let test = (combined.len()..combined.len() + samples.len()).collect();
    combined.extend(samples);
    let source = format!("{}, tested on {}", model.source, demos.display());
    Ok(DatasetFile {
        source,
        missed_detections: missed,
        samples: combined,
        train,
        test,
        heldout_positions: None,
        ..model
    })
}

pub fn eval_cmd(args: &EvalArgs) -> Result<()> {
    let (dir, demos, report_dir) = (args.model.as_path(), args.demos.as_deref(), args.report.as_deref());
    let pepper = Pepper::load_default()?;
    let mut dataset: DatasetFile = read_json(&dir.join("dataset.json"))?;
    if let Some(demos) = demos {
        dataset = dataset_on(dataset, demos)?;
    }
    if dataset.test.is_empty() {
        bail!("{}: no held-out samples to evaluate on", dir.join("dataset.json").display());
    }
    let selector: ArmSelector = read_json(&dir.join("svm.json"))?;
    let models = Models::load(dir)?;
    let errors = all_errors(&pepper, &models, &dataset);
    let sweep = svm_sweep(&dataset);
    let metrics = metrics(&dataset, &selector, &errors, &sweep);
    match (demos, report_dir) {
        (None, _) => write_json(&dir.join("metrics.json"), &metrics)?,
        (Some(_), Some(report_dir)) => {
            std::fs::create_dir_all(report_dir)?;
            write_json(&report_dir.join("metrics.json"), &metrics)?
        }
        (Some(_), None) => {}
    }
    print_metrics(&metrics);
    if args.by_position {
        by_position::print(&dataset, &errors);
    }
    let evaluation = Evaluation { dir, dataset, models, sweep, errors, metrics };
    if let Some(report_dir) = report_dir {
        report::write(&evaluation, report_dir)?;
        println!("report written to {}", report_dir.join("report.md").display());
    }
    if args.json {
        println!("{}", serde_json::to_string(&evaluation.metrics)?);
    }
    Ok(())
}

fn print_metrics(m: &Metrics) {
    println!("final hand-position error ({} point):", m.tool_point);
    let row = |name: &str, s: &ErrorStats| {
        println!(
            "  {name:<34} n={:<5} mean {:>6.2} mm  variance {:>7.2} mm^2  max {:>6.2} mm",
            s.count, s.mean_error_mm, s.variance, s.max_error_mm
        );
    };
    row("left arm, held-out images", &m.left);
    row("right arm, held-out images", &m.right);
    row("perturbed starts (+-0.2 rad)", &m.perturbation);
    if let Some(heldout) = &m.heldout_positions {
        row(&format!("held-out positions {:?}", heldout.positions), &heldout.stats);
    }
    let optional = [
        ("un-augmented training data", &m.original_data),
        ("un-augmented, perturbed starts", &m.original_data_perturbation),
        ("sequence-to-sequence", &m.sequence_to_sequence),
    ];
    for (name, stats) in optional {
        if let Some(stats) = stats {
            row(name, stats);
        }
    }
    println!(
        "  SVM (C = {}, gamma = {}): test accuracy {:.1} %",
        m.svm.c,
        m.svm.gamma,
        m.svm.test_accuracy * 100.0
    );
    println!("  SVM test accuracy (%) by C (rows) and gamma (columns):");
    println!("  {:>8} {}", "C \\ gamma", SVM_GAMMA.map(|g| format!("{g:>7}")).join(""));
    for row in m.svm_grid.chunks(SVM_GAMMA.len()) {
        let cells: String = row.iter().map(|s| format!("{:>7.1}", s.test_accuracy * 100.0)).collect();
        println!("  {:>8} {cells}", row[0].c);
    }
}
