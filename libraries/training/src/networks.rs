//! The networks of a model folder, trained several at once: a queue of [`Job`]s worked off by
//! `lanes` threads, each network on its share of the machine's threads, with a progress bar for
//! each network that is running. A network's result depends on its [`TrainConfig`] alone
//! (`shards` included), so it is the same whichever lane and however many threads train it.

use crate::progress::progress_bar;
use graspflow_learn::augment::Perturbation;
use graspflow_learn::dataset::{split_count, Sample, Split, Trajectories};
use graspflow_learn::store::{self, Architecture, ModelCard, StoreError};
use graspflow_learn::train::{machine_threads, train, Progress, TrainConfig, Trained, TrainingReport};
use graspflow_robot::Arm;
use indicatif::MultiProgress;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Share of an arm's training images set aside to validate on (early stopping, model selection).
pub const VALIDATION_FRACTION: f64 = 0.1;

#[derive(Debug, thiserror::Error)]
pub enum NetworkError {
    #[error("no training demonstrations for the {arm:?} arm ({})", out.display())]
    NoDemonstrations { arm: Arm, out: PathBuf },
    #[error("training {name} into {}: {cause}", out.display())]
    Train { name: String, out: PathBuf, cause: Box<candle_core::Error> },
    #[error(transparent)]
    Save(#[from] StoreError),
}

/// One network to train and save: an arm's generator on some of the demonstrations.
#[derive(Debug)]
pub struct Job<'a> {
    pub arm: Arm,
    /// Indices into the samples of the images it may learn from (a tenth of them validate).
    pub train_set: &'a [usize],
    pub perturbation: Perturbation,
    pub out: PathBuf,
    pub config: TrainConfig,
    /// How the progress display names it: "Left", "original Right".
    pub name: String,
}

/// Trains every job, `lanes` at a time; after a job fails no new one starts, and the first
/// failure (in lane order) is returned once the running ones have finished.
pub fn train_all(samples: &[Sample], jobs: &[Job], lanes: usize) -> Result<(), NetworkError> {
    let lanes = lanes.clamp(1, jobs.len().max(1));
    let threads = (machine_threads() / lanes).max(1);
    eprintln!("training {} networks, {lanes} at a time on {threads} thread(s) each", jobs.len());
    let queue = Queue { jobs, next: AtomicUsize::new(0), failed: AtomicBool::new(false) };
    let bars = MultiProgress::new();
    std::thread::scope(|scope| {
        let lanes: Vec<_> = (0..lanes).map(|_| scope.spawn(|| queue.work(samples, threads, &bars))).collect();
        let ends: Vec<Result<(), NetworkError>> = lanes
            .into_iter()
            .map(|lane| lane.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
            .collect();
        ends.into_iter().collect()
    })
}

struct Queue<'a> {
    jobs: &'a [Job<'a>],
    next: AtomicUsize,
    failed: AtomicBool,
}

impl Queue<'_> {
    /// One lane: the next job until there is none, or until one (of any lane) failed.
    fn work(&self, samples: &[Sample], threads: usize, bars: &MultiProgress) -> Result<(), NetworkError> {
        while !self.failed.load(Ordering::Relaxed) {
            let Some(job) = self.jobs.get(self.next.fetch_add(1, Ordering::Relaxed)) else { break };
            if let Err(error) = train_one(samples, job, threads, bars) {
                self.failed.store(true, Ordering::Relaxed);
                return Err(error);
            }
        }
        Ok(())
    }
}

fn train_one(
    samples: &[Sample],
    job: &Job,
    threads: usize,
    bars: &MultiProgress,
) -> Result<(), NetworkError> {
    let (fit, validation) = validation_split(samples, job.train_set, job.arm, job.config.seed);
    let data = Trajectories::build(fit.iter().map(|i| &samples[*i]), &job.perturbation);
    if data.is_empty() {
        return Err(NetworkError::NoDemonstrations { arm: job.arm, out: job.out.clone() });
    }
    let validation = Trajectories::build(validation.iter().map(|i| &samples[*i]), &job.perturbation);
    bars.suspend(|| announce(job, &data, &validation));
    let bar = bars.add(progress_bar(job.config.iterations as u64, &format!("  {}", job.name)));
    let trained = train(&data, Some(&validation), &job.config, threads, |p| show(&p, &bar, bars, job))
        .map_err(|cause| NetworkError::Train {
            name: job.name.clone(),
            out: job.out.clone(),
            cause: Box::new(cause),
        })?;
    bar.finish_and_clear();
    bars.remove(&bar);
    bars.suspend(|| done(&job.name, &trained.report));
    Ok(save(job, &trained)?)
}

fn announce(job: &Job, data: &Trajectories, validation: &Trajectories) {
    eprintln!(
        "training the {:?} arm into {} ({:?}, {:?}) on {} trajectories, validating on {}",
        job.arm,
        job.out.display(),
        job.config.mode,
        job.perturbation,
        data.len(),
        validation.len()
    );
}

fn done(name: &str, report: &TrainingReport) {
    eprintln!(
        "  {name} done in {:.1} s, {:.0} sequences/s; kept iteration {} of {}",
        report.wall_secs, report.sequences_per_sec, report.best_iteration, report.stopped_at
    );
}

/// The bar's position and message, and a line every 1000 steps for logs (the bars draw only on a
/// terminal).
fn show(p: &Progress, bar: &indicatif::ProgressBar, bars: &MultiProgress, job: &Job) {
    bar.set_position(p.iteration as u64);
    let validated =
        p.validation.map_or(String::new(), |(last, best)| format!(" val {last:.3e} best {best:.3e}"));
    bar.set_message(format!("loss {:.3e}{validated} lr {:.1e}", p.loss, p.learning_rate));
    if p.iteration.is_multiple_of(1000) {
        let (name, iterations) = (&job.name, job.config.iterations);
        bars.suspend(|| {
            eprintln!("  {name} iteration {}/{iterations}: loss {:.3e}{validated}", p.iteration, p.loss)
        });
    }
}

fn save(job: &Job, trained: &Trained) -> Result<(), StoreError> {
    let card = ModelCard {
        format: store::CARD_FORMAT,
        arm: job.arm,
        architecture: Architecture::with_mode(job.config.mode),
        joint_names: job.arm.joint_names().map(String::from).to_vec(),
        input_norm: trained.input_norm.clone(),
        output_norm: trained.output_norm.clone(),
        perturbation: job.perturbation,
        training: trained.report.clone(),
    };
    store::save(&job.out, trained, &card)
}

/// The arm's training images, split by image (seeded) into those it learns from and those it is
/// validated on.
fn validation_split(
    samples: &[Sample],
    train_set: &[usize],
    arm: Arm,
    seed: u64,
) -> (Vec<usize>, Vec<usize>) {
    let chosen: Vec<usize> = train_set.iter().copied().filter(|i| samples[*i].arm == arm).collect();
    let Split { train, test } = split_count(chosen.len(), VALIDATION_FRACTION, seed ^ 0x7a11d);
    (train.iter().map(|k| chosen[*k]).collect(), test.iter().map(|k| chosen[*k]).collect())
}
