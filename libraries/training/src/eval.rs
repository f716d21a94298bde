//! `graspflow eval`: forward kinematics of the generated final points against the demonstrated
//! ones (the NAOqi hand point), on held-out images, perturbed starts, held-out table positions,
//! and for the comparison networks; the SVM's test accuracy and its (C, gamma) sweep.

use crate::demos::{read_demos, DemosError};
use crate::folder::{read_json, write_json, DatasetFile, JsonError};
use crate::measure::{arm_index, features_and_arms, measured, perturbed_starts, BOTH};
use crate::metrics::{
    ErrorStats, Errors, Evaluation, HeldoutStats, Metrics, Models, SvmMetrics, SweepCell, SVM_C, SVM_GAMMA,
};
use graspflow_learn::dataset::Sample;
use graspflow_learn::store::{StoreError, TrajectoryModel};
use graspflow_learn::svm::{ArmSelector, SvmConfig};
use graspflow_learn::trajectory::Point;
use graspflow_robot::{Arm, DescriptionError, Pepper, ToolPoint};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Robot(#[from] DescriptionError),
    #[error(transparent)]
    Json(#[from] JsonError),
    #[error(transparent)]
    Demos(#[from] DemosError),
    #[error("{}: no held-out samples to evaluate on", path.display())]
    NoTestSamples { path: PathBuf },
    #[error(transparent)]
    Model(#[from] StoreError),
    #[error("creating {}: {cause}", path.display())]
    CreateDir { path: PathBuf, cause: std::io::Error },
}

/// Evaluates the model in `dir` on its held-out images, or with `demos` on every demonstration
/// of that recording.
pub fn evaluate<'a>(dir: &'a Path, demos: Option<&Path>) -> Result<Evaluation<'a>, EvalError> {
    let pepper = Pepper::load_default()?;
    let mut dataset: DatasetFile = read_json(&dir.join("dataset.json"))?;
    if let Some(demos) = demos {
        dataset = dataset_on(dataset, demos)?;
    }
    if dataset.test.is_empty() {
        return Err(EvalError::NoTestSamples { path: dir.join("dataset.json") });
    }
    let selector: ArmSelector = read_json(&dir.join("svm.json"))?;
    let models = Models::load(dir)?;
    let errors = all_errors(&pepper, &models, &dataset);
    let sweep = svm_sweep(&dataset);
    let metrics = metrics(&dataset, &selector, &errors, &sweep);
    Ok(Evaluation { dir, dataset, models, sweep, errors, metrics })
}

/// Where `metrics.json` goes: into the model folder for its own held-out images; for another
/// recording's demonstrations only into the report folder, if any, so the model folder keeps the
/// metrics of its own test set.
pub fn metrics_file(dir: &Path, demos: Option<&Path>, report: Option<&Path>) -> Option<PathBuf> {
    match (demos, report) {
        (None, _) => Some(dir.join("metrics.json")),
        (Some(_), Some(report)) => Some(report.join("metrics.json")),
        (Some(_), None) => None,
    }
}

/// Writes `metrics` to `path`, creating its folder.
pub fn write_metrics(metrics: &Metrics, path: &Path) -> Result<(), EvalError> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|cause| EvalError::CreateDir { path: parent.to_path_buf(), cause })?;
    }
    Ok(write_json(path, metrics)?)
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
fn final_error_mm(pepper: &Pepper, model: &TrajectoryModel, sample: &Sample, start: &Point) -> f64 {
    let trajectory = model.generate(&sample.features(), start);
    let hand = |point: &Point| {
        pepper.torso_from_hand(sample.arm, &std::array::from_fn(|i| point[i]), ToolPoint::NaoqiHand)
    };
    (hand(&trajectory[trajectory.len() - 1]) - hand(&sample.final_angles)).norm() * 1000.0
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
        svm_grid: sweep.iter().map(svm_metrics).collect(),
    }
}

fn svm_metrics(cell: &SweepCell) -> SvmMetrics {
    SvmMetrics { c: cell.config.c, gamma: cell.config.gamma, test_accuracy: cell.test_accuracy }
}

/// The model's training images with every sample of `demos` as the test set.
fn dataset_on(model: DatasetFile, demos: &Path) -> Result<DatasetFile, DemosError> {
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
