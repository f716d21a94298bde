//! `graspflow collect`, `train` and `eval`: the paper's learning and its evaluation on
//! demonstrations collected from the simulated Pepper (the scripted demonstrator, the rendered
//! camera and the detector: (Cx, Cy) are detected, not taken from ground truth), either straight
//! from the simulator or from a demonstrations recording (`demos`).
//!
//! A model folder holds the arm selector (`svm.json`), the two arms' generators (`gru_*`), the
//! demonstrations with their splits (`dataset.json`) and, for the paper's comparisons, the same
//! networks trained on the un-augmented data (`original/`), sequence-to-sequence (`seq2seq/`) and
//! without the held-out table positions (`heldout_positions/`). `eval` writes `metrics.json` and,
//! with `--report`, the figures and `report.md`.

mod by_position;
mod collect;
mod demos;
mod eval;
mod networks;
pub mod plots;
mod report;
mod train;
mod training_figure;

use anyhow::{Context as _, Result};
use graspflow_learn::dataset::Sample;
use graspflow_learn::train::{Schedule, TrainConfig};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Record demonstrations from the simulator into an MCAP file (images, head states, grasps).
#[derive(clap::Args, Debug)]
pub struct CollectArgs {
    #[arg(short, long, default_value = "recordings/demonstrations.mcap")]
    output: PathBuf,
    /// Demonstration images over the 24 positions (the paper's 574).
    #[arg(long, default_value_t = 574)]
    images: usize,
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

impl CollectArgs {
    pub fn run(self) -> Result<()> {
        collect::collect_cmd(&self.output, self.images, self.seed)
    }
}

/// Learn from demonstrations: collect them from the simulator (or read a recording), train the
/// SVM and the GRUs.
#[derive(clap::Args, Debug)]
pub struct TrainCli {
    /// Folder the model is written to.
    #[arg(long, default_value = "models/pepper-sim")]
    out: PathBuf,
    /// Learn from this demonstrations recording (`graspflow collect`) instead of the simulator.
    #[arg(long)]
    demos: Option<PathBuf>,
    /// Demonstration images over the 24 positions (the paper's 574).
    #[arg(long, default_value_t = 574)]
    images: usize,
    /// The most mini-batch steps per network (the paper's iterations); early stopping may end a
    /// network sooner.
    #[arg(long, default_value_t = TrainConfig::default().iterations)]
    iterations: usize,
    #[arg(long, default_value_t = TrainConfig::default().batch)]
    batch: usize,
    /// The first step's learning rate (the paper's Adam at 0.001, which it kept throughout).
    #[arg(long, default_value_t = TrainConfig::default().learning_rate)]
    learning_rate: f64,
    /// The last step's learning rate as a share of the first, along a cosine; 1 keeps the
    /// paper's constant rate.
    #[arg(long, default_value_t = 0.01)]
    lr_floor: f64,
    /// Steps between validations on the held-back tenth of the training images.
    #[arg(long, default_value_t = TrainConfig::default().validate_every)]
    validate_every: usize,
    /// Validations without a new best before a network stops; 0 runs every step.
    #[arg(long, default_value_t = TrainConfig::default().patience)]
    patience: usize,
    /// Decoupled weight decay (AdamW's) per unit of learning rate; 0 trains with Adam.
    #[arg(long, default_value_t = TrainConfig::default().weight_decay)]
    weight_decay: f64,
    /// Standard deviation of the Gaussian noise on the normalised view features (Cx, Cy,
    /// HeadPitch, HeadYaw) of each training sequence drawn; 0 adds none.
    #[arg(long, default_value_t = TrainConfig::default().input_noise)]
    input_noise: f64,
    /// The equal parts each mini-batch is cut into, their gradients summed in order: the result
    /// depends on it, and not on the threads or `--jobs`.
    #[arg(long, default_value_t = TrainConfig::default().shards)]
    shards: usize,
    /// Networks trained at once, each on its share of the threads [default: this machine's
    /// threads, at most the networks to train].
    #[arg(long, short = 'j')]
    jobs: Option<usize>,
    /// The perturbed initial states of each training image: the demonstrated state and 242 drawn
    /// uniformly within +-0.2 rad (`random`, seeded per image: the paper's "randomly changing the
    /// initial state within a small range"), or every combination of {-0.2, 0, +0.2} rad on the
    /// five arm joints (`grid`).
    #[arg(long, value_enum, default_value_t = Augmentation::Random)]
    perturbation: Augmentation,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Share of the images held out for evaluation.
    #[arg(long, default_value_t = 0.2)]
    test_fraction: f64,
    /// SVM C.
    #[arg(long, default_value_t = 100.0)]
    svm_c: f64,
    /// SVM RBF gamma.
    #[arg(long, default_value_t = 0.1)]
    svm_gamma: f64,
    /// Skip the comparison networks of `eval` (un-augmented data, sequence-to-sequence,
    /// held-out positions).
    #[arg(long)]
    no_baselines: bool,
    /// Keep the SVM and the main networks of `--out` and train only the comparison networks it
    /// lacks, on the demonstrations its dataset.json holds.
    #[arg(long, conflicts_with = "no_baselines")]
    add_comparisons: bool,
}

impl TrainCli {
    pub fn run(self) -> Result<()> {
        if self.batch == 0 || self.iterations == 0 || self.shards == 0 || self.jobs == Some(0) {
            anyhow::bail!("--batch, --iterations, --shards and --jobs must be at least 1");
        }
        if self.shards > self.batch {
            anyhow::bail!("--shards {} cannot cut a batch of {} sequences", self.shards, self.batch);
        }
        if !(self.input_noise.is_finite() && self.input_noise >= 0.0) {
            anyhow::bail!("--input-noise {} must be a standard deviation of 0 or more", self.input_noise);
        }
        if !(self.lr_floor > 0.0 && self.lr_floor <= 1.0) {
            anyhow::bail!("--lr-floor {} must be in (0, 1]", self.lr_floor);
        }
        let schedule =
            if self.lr_floor == 1.0 { Schedule::Constant } else { Schedule::Cosine { floor: self.lr_floor } };
        let config = TrainConfig {
            iterations: self.iterations,
            batch: self.batch,
            learning_rate: self.learning_rate,
            seed: self.seed,
            schedule,
            validate_every: self.validate_every,
            patience: self.patience,
            weight_decay: self.weight_decay,
            input_noise: self.input_noise,
            shards: self.shards,
            ..Default::default()
        };
        let args = train::TrainArgs {
            out: self.out,
            demos: self.demos,
            images: self.images,
            seed: self.seed,
            test_fraction: self.test_fraction,
            config,
            svm: graspflow_learn::svm::SvmConfig { c: self.svm_c, gamma: self.svm_gamma },
            baselines: !self.no_baselines,
            perturbation: match self.perturbation {
                Augmentation::Grid => graspflow_learn::augment::Perturbation::grid(),
                Augmentation::Random => graspflow_learn::augment::Perturbation::random(self.seed),
            },
            lanes: self.jobs.unwrap_or_else(graspflow_learn::train::machine_threads),
        };
        if self.add_comparisons {
            train::add_comparisons_cmd(&args)
        } else {
            train::train_cmd(&args)
        }
    }
}

/// How `train` perturbs the demonstrated initial states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Augmentation {
    Grid,
    Random,
}

/// Evaluate a trained model on its held-out images by forward kinematics.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    #[arg(long, default_value = "models/pepper-sim")]
    model: PathBuf,
    /// Evaluate on every demonstration of this recording instead of the held-out images
    /// (the model folder's metrics.json is then left alone).
    #[arg(long)]
    demos: Option<PathBuf>,
    /// Also write the paper's figures (PNG) and report.md into this folder.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Also print metrics.json as the last line of standard output.
    #[arg(long)]
    json: bool,
    /// Also print the errors by the table position the cube stood at.
    #[arg(long)]
    by_position: bool,
}

impl EvalArgs {
    pub fn run(self) -> Result<()> {
        eval::eval_cmd(&self)
    }
}

/// The demonstrations a model was trained on, and which were held out.
#[derive(Debug, Serialize, Deserialize)]
pub struct DatasetFile {
    pub source: String,
    pub images: usize,
    pub missed_detections: usize,
    pub seed: u64,
    pub samples: Vec<Sample>,
    pub train: Vec<usize>,
    pub test: Vec<usize>,
    /// The split of `heldout_positions/`: every image of these table positions held out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heldout_positions: Option<PositionSplit>,
}

#[derive(Debug, Serialize, Deserialize)]
pub struct PositionSplit {
    pub positions: Vec<usize>,
    pub train: Vec<usize>,
    pub test: Vec<usize>,
}

/// Sub-folders of a model folder with the comparison networks.
pub const ORIGINAL_DIR: &str = "original";
pub const SEQ2SEQ_DIR: &str = "seq2seq";
pub const HELDOUT_DIR: &str = "heldout_positions";

/// A bar on standard error for a long step; it draws only on a terminal, so logs stay clean.
fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let style = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, eta {eta})",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    indicatif::ProgressBar::new(len).with_style(style).with_prefix(what.to_string())
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}
