//! Training the trajectory generator: Adam at the paper's 0.001 on the mean squared error of
//! normalised points, mini-batches drawn at random (seeded) from the training set, in either of
//! the paper's modes, by the hand-written loop of [`crate::bptt`] (candle's autograd is its
//! reference in the tests). Beside the paper: the learning rate falls along a cosine to
//! [`Schedule`]'s floor, and with a validation set the run keeps the variables of its best
//! validation loss and stops once that has not improved for `patience` validations.

use crate::augment::SplitMix;
use crate::bptt::Pairs;
use crate::dataset::{Trajectories, GENERATED, INPUTS, VIEW_FEATURES as VIEW};
use crate::model::{seed_variables, GruNet, Mode};
use crate::normalise::MinMax;
use crate::params::Params;
use crate::trainer::Trainer;
use crate::trajectory::JOINTS;
use candle_core::{Device, Tensor};
use candle_nn::VarMap;
use serde::{Deserialize, Serialize};
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// The most mini-batch steps (the paper's "iterations"); early stopping may end sooner.
    pub iterations: usize,
    pub batch: usize,
    /// The learning rate of the first step: the paper's 0.001, then falling along the cosine
    /// (faster rates fit the demonstrated places closer and grasp between them worse:
    /// docs/learning.md).
    pub learning_rate: f64,
    pub seed: u64,
    pub mode: Mode,
    pub schedule: Schedule,
    /// Steps between validations (with a validation set).
    pub validate_every: usize,
    /// Validations without a new best before the run stops; 0 never stops early.
    pub patience: usize,
    /// Decoupled weight decay (AdamW's), per unit of learning rate; 0 is Adam (and what a card
    /// written without the field means).
    #[serde(default)]
    pub weight_decay: f64,
    /// Standard deviation of the Gaussian noise added to each training sequence's view features
    /// (Cx, Cy, HeadPitch, HeadYaw, normalised to [0, 1]) at every step it is drawn; 0 adds none
    /// (and is what a card written without the field means).
    #[serde(default)]
    pub input_noise: f64,
    /// The equal parts a mini-batch is cut into, whose gradients are summed in order. The result
    /// depends on it (float sums), not on how many threads run the parts; a card written without
    /// the field was trained with one part per thread, on this project's 2-core machine 2.
    #[serde(default = "default_shards")]
    pub shards: usize,
}

fn default_shards() -> usize {
    2
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            iterations: 18_000,
            batch: 256,
            learning_rate: 0.001,
            seed: 0,
            mode: Mode::OneToMany,
            schedule: Schedule::default(),
            validate_every: 250,
            patience: 12,
            weight_decay: 0.0,
            input_noise: 0.0,
            shards: default_shards(),
        }
    }
}

/// The learning rate over a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Schedule {
    /// The paper's: the same rate throughout.
    Constant,
    /// Half a cosine from the first rate down to `floor` times it at the last step.
    Cosine { floor: f64 },
}

impl Default for Schedule {
    fn default() -> Self {
        Self::Cosine { floor: 0.01 }
    }
}

impl Schedule {
    /// The rate at `iteration` (1-based) of `iterations`, from `first`.
    pub fn at(&self, iteration: usize, iterations: usize, first: f64) -> f64 {
        match *self {
            Self::Constant => first,
            Self::Cosine { floor } => {
                let done = (iteration.saturating_sub(1)) as f64 / (iterations.max(2) - 1) as f64;
                let factor = floor + (1.0 - floor) * 0.5 * (1.0 + (std::f64::consts::PI * done).cos());
                first * factor
            }
        }
    }
}

/// What a training run did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingReport {
    pub config: TrainConfig,
    pub trajectories: usize,
    pub validation_trajectories: usize,
    /// (iteration, mini-batch loss) every `LOSS_EVERY` iterations and at the end.
    pub losses: Vec<(usize, f32)>,
    /// (iteration, mean loss over the validation set) at each validation.
    pub validation_losses: Vec<(usize, f64)>,
    /// The iteration whose variables were kept: the best validation, or the last step.
    pub best_iteration: usize,
    /// The last step run: `config.iterations`, or sooner when early stopping ended the run.
    pub stopped_at: usize,
    /// The threads that ran the shards (which does not change the result).
    pub threads: usize,
    pub wall_secs: f64,
    pub sequences_per_sec: f64,
}

pub const LOSS_EVERY: usize = 10;

/// A trained network with the statistics its inputs and outputs were normalised by.
pub struct Trained {
    pub vars: VarMap,
    pub net: GruNet,
    pub input_norm: MinMax,
    pub output_norm: MinMax,
    pub report: TrainingReport,
}

impl std::fmt::Debug for Trained {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trained").field("report", &self.report).finish_non_exhaustive()
    }
}

/// Where a run is, for a progress display.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    pub iteration: usize,
    pub loss: f32,
    pub learning_rate: f64,
    /// The last validation loss, and the best so far.
    pub validation: Option<(f64, f64)>,
}

/// The network's input at each step: the first point's input at all 20 (one-to-many), or the
/// features with point t at step t (sequence-to-sequence, teacher forcing).
pub fn step_inputs(data: &Trajectories, index: usize, mode: Mode) -> [[f64; INPUTS]; GENERATED] {
    let first = data.inputs[index];
    std::array::from_fn(|t| match (mode, t) {
        (Mode::OneToMany, _) | (Mode::SequenceToSequence, 0) => first,
        (Mode::SequenceToSequence, t) => {
            let mut input = first;
            input[4..].copy_from_slice(&data.targets[index][t - 1]);
            input
        }
    })
}

/// The normalisation statistics of a training set: per input column over every step's input, and
/// per joint over all points.
pub fn fit_norms(data: &Trajectories, mode: Mode) -> (MinMax, MinMax) {
    let inputs = match mode {
        Mode::OneToMany => MinMax::fit(&data.inputs),
        Mode::SequenceToSequence => MinMax::fit((0..data.len()).flat_map(|i| step_inputs(data, i, mode))),
    };
    let outputs = MinMax::fit(data.targets.iter().flatten());
    (inputs, outputs)
}

/// The normalised pairs of `data` as f32 rows: one input row per sequence (one-to-many) or 20.
pub fn pairs(data: &Trajectories, mode: Mode, input_norm: &MinMax, output_norm: &MinMax) -> Pairs {
    let normalised =
        |row: &[f64; INPUTS]| (0..INPUTS).map(|i| input_norm.apply(i, row[i]) as f32).collect::<Vec<_>>();
    let (input_steps, inputs) = match mode {
        Mode::OneToMany => (1, data.inputs.iter().flat_map(normalised).collect()),
        Mode::SequenceToSequence => {
            let rows = (0..data.len()).flat_map(|i| step_inputs(data, i, mode));
            (GENERATED, rows.flat_map(|row| normalised(&row)).collect())
        }
    };
    let targets = data
        .targets
        .iter()
        .flat_map(|points| {
            points.iter().flat_map(|p| (0..JOINTS).map(move |j| output_norm.apply(j, p[j]) as f32))
        })
        .collect();
    Pairs { input_steps, inputs, targets }
}

/// Normalised inputs, (n, 10) one-to-many or (n, 20, 10) sequence-to-sequence, and targets
/// (n, 20, 6), as f32 tensors for candle's network.
pub fn tensors(
    data: &Trajectories,
    mode: Mode,
    input_norm: &MinMax,
    output_norm: &MinMax,
) -> candle_core::Result<(Tensor, Tensor)> {
    let (n, pairs) = (data.len(), pairs(data, mode, input_norm, output_norm));
    let inputs = match mode {
        Mode::OneToMany => Tensor::from_vec(pairs.inputs, (n, INPUTS), &Device::Cpu)?,
        Mode::SequenceToSequence => Tensor::from_vec(pairs.inputs, (n, GENERATED, INPUTS), &Device::Cpu)?,
    };
    Ok((inputs, Tensor::from_vec(pairs.targets, (n, GENERATED, JOINTS), &Device::Cpu)?))
}

/// This machine's threads.
pub fn machine_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The best validation so far, with its variables.
struct Best {
    loss: f64,
    iteration: usize,
    params: Params,
}

/// Trains a fresh network on `data`, validated on `validation` when given, its shards run on up
/// to `threads` threads; `progress` hears of every `LOSS_EVERY`-th step.
pub fn train(
    data: &Trajectories,
    validation: Option<&Trajectories>,
    config: &TrainConfig,
    threads: usize,
    mut progress: impl FnMut(Progress),
) -> candle_core::Result<Trained> {
    let start = Instant::now();
    let (input_norm, output_norm) = fit_norms(data, config.mode);
    let training = pairs(data, config.mode, &input_norm, &output_norm);
    let held = validation.filter(|v| !v.is_empty()).map(|v| pairs(v, config.mode, &input_norm, &output_norm));
    let mut vars = VarMap::new();
    let net = GruNet::new(&vars, &Device::Cpu)?;
    seed_variables(&vars, config.seed)?;
    let (batch, steps) = (config.batch, training.input_steps);
    let mut trainer = Trainer::new(Params::from_vars(&vars)?, batch, steps, config.shards, threads);
    let mut rng = SplitMix(config.seed ^ 0x0ba7_c4e5);
    let (mut losses, mut validation_losses) = (Vec::new(), Vec::new());
    let mut best: Option<Best> = None;
    let mut stopped_at = 0;
    let mut noisy = Noisy::new(config, training.input_steps);
    for iteration in 1..=config.iterations {
        let picks: Vec<usize> = (0..config.batch).map(|_| rng.below(training.len())).collect();
        let learning_rate = config.schedule.at(iteration, config.iterations, config.learning_rate);
        let (batch, picks) =
            noisy.as_mut().map_or((&training, picks.as_slice()), |n| n.draw(&training, &picks));
        let loss = trainer.step(batch, picks, learning_rate, config.weight_decay) as f32;
        stopped_at = iteration;
        let last = iteration == config.iterations;
        if let Some(held) = held.as_ref().filter(|_| iteration % config.validate_every.max(1) == 0 || last) {
            let value = trainer.mean_loss(held);
            validation_losses.push((iteration, value));
            if best.as_ref().is_none_or(|b| value < b.loss) {
                best = Some(Best { loss: value, iteration, params: trainer.params().clone() });
            }
        }
        if iteration % LOSS_EVERY == 0 || last {
            losses.push((iteration, loss));
            let validation = validation_losses.last().zip(best.as_ref()).map(|((_, v), b)| (*v, b.loss));
            progress(Progress { iteration, loss, learning_rate, validation });
        }
        if best.as_ref().is_some_and(|b| patience_ran_out(config, iteration, b.iteration)) {
            break;
        }
    }
    let (best_iteration, params) = match best {
        Some(best) => (best.iteration, best.params),
        None => (stopped_at, trainer.params().clone()),
    };
    params.write_to(&mut vars)?;
    let wall_secs = start.elapsed().as_secs_f64();
    let report = TrainingReport {
        config: *config,
        trajectories: data.len(),
        validation_trajectories: held.as_ref().map_or(0, Pairs::len),
        losses,
        validation_losses,
        best_iteration,
        stopped_at,
        threads: trainer.threads(),
        wall_secs,
        sequences_per_sec: (stopped_at * config.batch) as f64 / wall_secs,
    };
    Ok(Trained { vars, net, input_norm, output_norm, report })
}

/// A mini-batch copied out of the training pairs with its view features moved by noise, so the
/// network cannot tell apart views closer than the noise (one position's images all end at the
/// same demonstrated state).
struct Noisy {
    sigma: f32,
    rng: SplitMix,
    batch: Pairs,
    picks: Vec<usize>,
}

impl Noisy {
    fn new(config: &TrainConfig, input_steps: usize) -> Option<Self> {
        (config.input_noise > 0.0).then(|| Self {
            sigma: config.input_noise as f32,
            rng: SplitMix(config.seed ^ 0x05ee_d0f0_a15e),
            batch: Pairs { input_steps, inputs: Vec::new(), targets: Vec::new() },
            picks: (0..config.batch).collect(),
        })
    }

    /// The rows `picks` of `pairs`, noised, and the picks that take them in order.
    fn draw(&mut self, pairs: &Pairs, picks: &[usize]) -> (&Pairs, &[usize]) {
        let row = pairs.input_steps * INPUTS;
        let target_row = GENERATED * JOINTS;
        self.batch.inputs.clear();
        self.batch.targets.clear();
        for &pick in picks {
            let view: [f32; VIEW] = std::array::from_fn(|_| self.sigma * self.gaussian());
            let inputs = &pairs.inputs[pick * row..(pick + 1) * row];
            for step in inputs.chunks_exact(INPUTS) {
                self.batch
                    .inputs
                    .extend(step.iter().enumerate().map(|(i, x)| x + view.get(i).copied().unwrap_or(0.0)));
            }
            self.batch.targets.extend_from_slice(&pairs.targets[pick * target_row..(pick + 1) * target_row]);
        }
        (&self.batch, &self.picks[..picks.len()])
    }

    /// A standard normal draw (Box-Muller).
    fn gaussian(&mut self) -> f32 {
        let u = self.rng.uniform().max(f64::MIN_POSITIVE);
        let v = self.rng.uniform();
        ((-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()) as f32
    }
}

fn patience_ran_out(config: &TrainConfig, iteration: usize, best_iteration: usize) -> bool {
    config.patience > 0 && iteration - best_iteration >= config.patience * config.validate_every.max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(n: usize) -> Pairs {
        let inputs = (0..n * INPUTS).map(|k| k as f32 / (n * INPUTS) as f32).collect();
        let targets = (0..n * GENERATED * JOINTS).map(|k| k as f32).collect();
        Pairs { input_steps: 1, inputs, targets }
    }

    #[test]
    fn input_noise_moves_only_the_view_features_of_the_picked_rows() {
        let data = pairs(8);
        let config = TrainConfig { input_noise: 0.05, batch: 3, ..TrainConfig::default() };
        let mut noisy = Noisy::new(&config, 1).expect("noise is on");
        let (batch, picks) = noisy.draw(&data, &[5, 0, 5]);
        assert_eq!(picks, &[0, 1, 2]);
        for (row, &pick) in [5, 0, 5].iter().enumerate() {
            let (got, was) =
                (&batch.inputs[row * INPUTS..][..INPUTS], &data.inputs[pick * INPUTS..][..INPUTS]);
            assert!((0..VIEW).all(|i| got[i] != was[i]), "view features not moved: {got:?}");
            assert_eq!(got[VIEW..], was[VIEW..], "the first point's joints moved");
            let target_row = GENERATED * JOINTS;
            assert_eq!(
                batch.targets[row * target_row..][..target_row],
                data.targets[pick * target_row..][..target_row]
            );
        }
        assert_ne!(batch.inputs[..VIEW], batch.inputs[2 * INPUTS..][..VIEW], "one draw per pick");
        assert!(Noisy::new(&TrainConfig::default(), 1).is_none(), "no noise by default");
    }
}
