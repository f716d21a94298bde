//! `graspflow train`: collect, split, train the arm selector and both arms' generators, and the
//! comparison networks of the paper's evaluation.

use crate::demos::{read_demos, DemosError};
use crate::folder::{
    read_json, write_json, DatasetFile, JsonError, PositionSplit, HELDOUT_DIR, ORIGINAL_DIR, SEQ2SEQ_DIR,
};
use crate::networks::{train_all, Job, NetworkError};
use graspflow_learn::augment::{Perturbation, SplitMix};
use graspflow_learn::dataset::{split_by_image, split_by_position, Sample, Split};
use graspflow_learn::model::Mode;
use graspflow_learn::store;
use graspflow_learn::svm::{ArmSelector, SvmConfig, SvmError};
use graspflow_learn::train::TrainConfig;
use graspflow_robot::Arm;
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error(transparent)]
    Demos(#[from] DemosError),
    #[error("creating {}: {cause}", path.display())]
    CreateDir { path: PathBuf, cause: std::io::Error },
    #[error(transparent)]
    Json(#[from] JsonError),
    #[error(transparent)]
    Svm(#[from] SvmError),
    #[error(transparent)]
    Network(#[from] NetworkError),
}

/// What `graspflow train` trains, and where.
#[derive(Debug)]
pub struct TrainOptions {
    pub out: PathBuf,
    pub seed: u64,
    /// The lateral offset (m) of each demonstrated table position, in position order: which
    /// positions the `heldout_positions/` networks hold out.
    pub positions_y_m: Vec<f64>,
    pub test_fraction: f64,
    pub config: TrainConfig,
    pub svm: SvmConfig,
    /// Also the comparison networks (`original/`, `seq2seq/`, `heldout_positions/`).
    pub baselines: bool,
    /// The augmentation of the main, sequence-to-sequence and held-out-position networks.
    pub perturbation: Perturbation,
    /// Networks trained at once.
    pub lanes: usize,
}

/// Table positions the `heldout_positions/` networks never see: two per side, drawn (seeded) from
/// the columns that have a demonstrated neighbour on both sides, so the test is interpolation
/// between demonstrated places, as a random placement on the table is.
const HELDOUT_PER_SIDE: usize = 2;

/// Demonstrations to learn from: the samples, the frames without a detection and where they came
/// from.
#[derive(Debug)]
pub struct Demonstrations {
    pub samples: Vec<Sample>,
    pub missed: usize,
    pub source: String,
}

/// Splits the demonstrations and trains the SVM, both arms' generators and (with `baselines`) the
/// comparison networks into `out`.
pub fn train_model(args: &TrainOptions, demos: Demonstrations) -> Result<(), TrainError> {
    let dataset = dataset(demos.samples, demos.missed, demos.source, args);
    std::fs::create_dir_all(&args.out)
        .map_err(|cause| TrainError::CreateDir { path: args.out.clone(), cause })?;
    write_json(&args.out.join("dataset.json"), &dataset)?;
    train_svm(&dataset, args)?;
    let mut jobs: Vec<Job> = [Arm::Left, Arm::Right]
        .map(|arm| Job {
            arm,
            train_set: &dataset.train,
            perturbation: args.perturbation,
            out: args.out.clone(),
            config: args.config,
            name: format!("{arm:?}"),
        })
        .into();
    if args.baselines {
        jobs.extend(baselines(&dataset, args, false));
    }
    train_all(&dataset.samples, &jobs, args.lanes)?;
    eprintln!("model written to {}", args.out.display());
    Ok(())
}

/// The demonstrations of a recording (`graspflow collect`).
pub fn recorded(path: &std::path::Path) -> Result<Demonstrations, DemosError> {
    eprintln!("reading demonstrations from {}", path.display());
    let (samples, missed) = read_demos(path)?;
    Ok(Demonstrations { samples, missed, source: format!("recording {}", path.display()) })
}

/// Trains the comparison networks a model folder lacks, on its stored demonstrations; a folder
/// written before the held-out-positions split existed gets the split added to its dataset.json.
pub fn add_comparisons(args: &TrainOptions) -> Result<(), TrainError> {
    let path = args.out.join("dataset.json");
    let mut dataset: DatasetFile = read_json(&path)?;
    if dataset.heldout_positions.is_none() {
        dataset.heldout_positions = Some(position_split(&dataset.samples, dataset.seed, &args.positions_y_m));
        write_json(&path, &dataset)?;
    }
    train_all(&dataset.samples, &baselines(&dataset, args, true), args.lanes)?;
    eprintln!("comparison networks written to {}", args.out.display());
    Ok(())
}

/// Holds out table positions: on the marked grid, two inner ones per side; for a recording of other
/// demonstrations, a sixth of them (at least one), drawn with `seed`.
fn position_split(samples: &[Sample], seed: u64, positions_y_m: &[f64]) -> PositionSplit {
    let present: std::collections::BTreeSet<usize> = samples.iter().map(|s| s.position).collect();
    let positions = if present.iter().copied().eq(0..positions_y_m.len()) {
        heldout_positions(seed, positions_y_m)
    } else {
        let mut pool: Vec<usize> = present.into_iter().collect();
        let mut rng = SplitMix(seed ^ 0x4e1d);
        let count = (pool.len() / 6).max(1).min(pool.len().saturating_sub(1));
        let mut chosen: Vec<usize> = (0..count).map(|_| pool.swap_remove(rng.below(pool.len()))).collect();
        chosen.sort_unstable();
        chosen
    };
    let Split { train, test } = split_by_position(samples, &positions);
    PositionSplit { positions, train, test }
}

fn dataset(samples: Vec<Sample>, missed: usize, source: String, args: &TrainOptions) -> DatasetFile {
    let Split { train, test } = split_by_image(&samples, args.test_fraction, args.seed);
    eprintln!(
        "{} samples ({missed} frames without a detection), {} for training, {} held out",
        samples.len(),
        train.len(),
        test.len()
    );
    let heldout_positions = Some(position_split(&samples, args.seed, &args.positions_y_m));
    DatasetFile {
        source,
        images: samples.len() + missed,
        missed_detections: missed,
        seed: args.seed,
        samples,
        train,
        test,
        heldout_positions,
    }
}

fn heldout_positions(seed: u64, positions_y_m: &[f64]) -> Vec<usize> {
    let abs_y: Vec<f64> = positions_y_m.iter().map(|y| y.abs()).collect();
    let (narrowest, widest) = abs_y.iter().fold((f64::MAX, 0.0_f64), |(lo, hi), y| (lo.min(*y), hi.max(*y)));
    let inner = |i: &usize| abs_y[*i] > narrowest + 1e-9 && abs_y[*i] < widest - 1e-9;
    let mut rng = SplitMix(seed ^ 0x4e1d);
    let mut chosen = Vec::new();
    for left in [false, true] {
        let mut side: Vec<usize> =
            (0..positions_y_m.len()).filter(|i| (positions_y_m[*i] > 0.0) == left && inner(i)).collect();
        for _ in 0..HELDOUT_PER_SIDE.min(side.len()) {
            chosen.push(side.swap_remove(rng.below(side.len())));
        }
    }
    chosen.sort_unstable();
    chosen
}

/// The comparison networks of `eval`; with `skip_existing`, those whose card is already there are
/// left out.
fn baselines<'a>(dataset: &'a DatasetFile, args: &TrainOptions, skip_existing: bool) -> Vec<Job<'a>> {
    let config = args.config;
    let seq2seq = TrainConfig { mode: Mode::SequenceToSequence, ..config };
    let far_train = dataset.heldout_positions.as_ref().map(|split| split.train.as_slice());
    let kinds = [
        (ORIGINAL_DIR, Some(dataset.train.as_slice()), Perturbation::None, config),
        (SEQ2SEQ_DIR, Some(dataset.train.as_slice()), args.perturbation, seq2seq),
        (HELDOUT_DIR, far_train, args.perturbation, config),
    ];
    let mut jobs = Vec::new();
    for arm in [Arm::Left, Arm::Right] {
        for (folder, train_set, perturbation, config) in kinds {
            let out = args.out.join(folder);
            let (Some(train_set), false) = (train_set, skip_existing && store::card_path(&out, arm).exists())
            else {
                continue;
            };
            let name = format!("{folder} {arm:?}");
            jobs.push(Job { arm, train_set, perturbation, out, config, name });
        }
    }
    jobs
}

fn train_svm(dataset: &DatasetFile, args: &TrainOptions) -> Result<(), TrainError> {
    let features: Vec<[f64; 4]> = dataset.train.iter().map(|i| dataset.samples[*i].features()).collect();
    let arms: Vec<Arm> = dataset.train.iter().map(|i| dataset.samples[*i].arm).collect();
    let selector = ArmSelector::train(&features, &arms, args.svm)?;
    Ok(write_json(&args.out.join("svm.json"), &selector)?)
}
