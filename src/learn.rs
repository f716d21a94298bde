//! `graspflow collect`, `train` and `eval`: the arguments, and what they print; the learning and
//! its evaluation are `graspflow_training`'s.

use crate::sim_collect;
use anyhow::{bail, Result};
use graspflow_learn::augment::Perturbation;
use graspflow_learn::svm::SvmConfig;
use graspflow_learn::train::{machine_threads, Schedule, TrainConfig};
use graspflow_training::train::{add_comparisons, recorded, train_model, TrainOptions};
use graspflow_training::{by_position, eval, report};
use std::path::PathBuf;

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
    /// The scripted person: `pepper_sim` grasps as our simulator's judge accepts, `qibullet` as
    /// Bullet's Pepper holds the cube (libraries/qibullet/FINDINGS.md).
    #[arg(long, default_value = "pepper_sim")]
    demonstrator: String,
}

impl CollectArgs {
    pub fn run(self) -> Result<()> {
        let written = sim_collect::collect_to_file(&self.output, &self.demonstrator, self.images, self.seed)?;
        println!("{written}");
        Ok(())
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
    /// The scripted person collecting from the simulator: `pepper_sim` or `qibullet` (see
    /// `graspflow collect --help`).
    #[arg(long, default_value = "pepper_sim", conflicts_with = "demos")]
    demonstrator: String,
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
        self.check()?;
        let (add_comparisons_only, images) = (self.add_comparisons, self.images);
        let demos_file = self.demos.clone();
        let demonstrator = self.demonstrator.clone();
        let options = self.options();
        if add_comparisons_only {
            return Ok(add_comparisons(&options)?);
        }
        let demos = match demos_file {
            Some(path) => recorded(&path)?,
            None => sim_collect::collect_from_sim(&demonstrator, images, options.seed)?,
        };
        Ok(train_model(&options, demos)?)
    }

    /// Refuses values training cannot run with, before anything is collected or written.
    fn check(&self) -> Result<()> {
        if self.batch == 0 || self.iterations == 0 || self.shards == 0 || self.jobs == Some(0) {
            bail!("--batch, --iterations, --shards and --jobs must be at least 1");
        }
        if self.shards > self.batch {
            bail!("--shards {} cannot cut a batch of {} sequences", self.shards, self.batch);
        }
        if !(self.input_noise.is_finite() && self.input_noise >= 0.0) {
            bail!("--input-noise {} must be a standard deviation of 0 or more", self.input_noise);
        }
        if !(self.lr_floor > 0.0 && self.lr_floor <= 1.0) {
            bail!("--lr-floor {} must be in (0, 1]", self.lr_floor);
        }
        Ok(())
    }

    fn config(&self) -> TrainConfig {
        let schedule =
            if self.lr_floor == 1.0 { Schedule::Constant } else { Schedule::Cosine { floor: self.lr_floor } };
        TrainConfig {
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
        }
    }

    fn options(self) -> TrainOptions {
        let config = self.config();
        TrainOptions {
            out: self.out,
            seed: self.seed,
            positions_y_m: sim_collect::positions_y_m(),
            test_fraction: self.test_fraction,
            config,
            svm: SvmConfig { c: self.svm_c, gamma: self.svm_gamma },
            baselines: !self.no_baselines,
            perturbation: match self.perturbation {
                Augmentation::Grid => Perturbation::grid(),
                Augmentation::Random => Perturbation::random(self.seed),
            },
            lanes: self.jobs.unwrap_or_else(machine_threads),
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
        let (demos, report_dir) = (self.demos.as_deref(), self.report.as_deref());
        let evaluation = eval::evaluate(&self.model, demos)?;
        if let Some(path) = eval::metrics_file(&self.model, demos, report_dir) {
            eval::write_metrics(&evaluation.metrics, &path)?;
        }
        print!("{}", evaluation.metrics.table());
        if self.by_position {
            print!("{}", by_position::table(&evaluation.dataset, &evaluation.errors));
        }
        if let Some(report_dir) = report_dir {
            report::write(&evaluation, report_dir)?;
            println!("report written to {}", report_dir.join("report.md").display());
        }
        if self.json {
            println!("{}", serde_json::to_string(&evaluation.metrics)?);
        }
        Ok(())
    }
}
