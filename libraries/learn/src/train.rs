//! Training the trajectory generator: Adam (candle's AdamW without weight decay) at 0.001 on the
//! mean squared error of normalised points, `iterations` mini-batch steps of `batch` trajectories
//! drawn at random (seeded) from the training set, in either of the paper's modes.

use crate::augment::SplitMix;
use crate::dataset::{Trajectories, GENERATED, INPUTS};
use crate::model::{seed_variables, GruNet, Mode};
use crate::normalise::MinMax;
use crate::trajectory::JOINTS;
use candle_core::{Device, Tensor};
use candle_nn::{AdamW, Optimizer, ParamsAdamW, VarMap};
use serde::{Deserialize, Serialize};
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    /// Mini-batch steps (the paper's "iterations").
    pub iterations: usize,
    pub batch: usize,
    pub learning_rate: f64,
    pub seed: u64,
    #[serde(default)]
    pub mode: Mode,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self { iterations: 2000, batch: 256, learning_rate: 0.001, seed: 0, mode: Mode::OneToMany }
    }
}

/// What a training run did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingReport {
    pub config: TrainConfig,
    pub trajectories: usize,
    /// (iteration, loss) every `LOSS_EVERY` iterations and at the end.
    pub losses: Vec<(usize, f32)>,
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

/// Normalised inputs, (n, 10) one-to-many or (n, 20, 10) sequence-to-sequence, and targets
/// (n, 20, 6), as f32 tensors.
pub fn tensors(
    data: &Trajectories,
    mode: Mode,
    input_norm: &MinMax,
    output_norm: &MinMax,
) -> candle_core::Result<(Tensor, Tensor)> {
    let n = data.len();
    let normalised =
        |row: &[f64; INPUTS]| (0..INPUTS).map(|i| input_norm.apply(i, row[i]) as f32).collect::<Vec<_>>();
    let device = Device::Cpu;
    let inputs = match mode {
        Mode::OneToMany => {
            Tensor::from_vec(data.inputs.iter().flat_map(normalised).collect(), (n, INPUTS), &device)?
        }
        Mode::SequenceToSequence => {
            let rows = (0..n).flat_map(|i| step_inputs(data, i, mode)).flat_map(|row| normalised(&row));
            Tensor::from_vec(rows.collect(), (n, GENERATED, INPUTS), &device)?
        }
    };
    let targets: Vec<f32> = data
        .targets
        .iter()
        .flat_map(|points| {
            points.iter().flat_map(|p| (0..JOINTS).map(move |j| output_norm.apply(j, p[j]) as f32))
        })
        .collect();
    Ok((inputs, Tensor::from_vec(targets, (n, GENERATED, JOINTS), &device)?))
}

/// Trains a fresh network on `data`; `progress` hears (iteration, loss) every `LOSS_EVERY` steps.
pub fn train(
    data: &Trajectories,
    config: &TrainConfig,
    mut progress: impl FnMut(usize, f32),
) -> candle_core::Result<Trained> {
    let start = Instant::now();
    let (input_norm, output_norm) = fit_norms(data, config.mode);
    let (inputs, targets) = tensors(data, config.mode, &input_norm, &output_norm)?;
    let vars = VarMap::new();
    let net = GruNet::new(&vars, &Device::Cpu)?;
    seed_variables(&vars, config.seed)?;
    let params = ParamsAdamW { lr: config.learning_rate, weight_decay: 0.0, ..Default::default() };
    let mut optimiser = AdamW::new(vars.all_vars(), params)?;
    let mut rng = SplitMix(config.seed ^ 0x0ba7_c4e5);
    let mut losses = Vec::new();
    for iteration in 1..=config.iterations {
        let picks: Vec<u32> = (0..config.batch).map(|_| rng.below(data.len()) as u32).collect();
        let picks = Tensor::from_vec(picks, config.batch, &Device::Cpu)?;
        let batch = inputs.index_select(&picks, 0)?;
        let predicted = match config.mode {
            Mode::OneToMany => net.forward(&batch)?,
            Mode::SequenceToSequence => net.forward_sequence(&batch)?,
        };
        let loss = candle_nn::loss::mse(&predicted, &targets.index_select(&picks, 0)?)?;
        optimiser.backward_step(&loss)?;
        if iteration % LOSS_EVERY == 0 || iteration == config.iterations {
            let value = loss.to_scalar::<f32>()?;
            losses.push((iteration, value));
            progress(iteration, value);
        }
    }
    let wall_secs = start.elapsed().as_secs_f64();
    let sequences_per_sec = (config.iterations * config.batch) as f64 / wall_secs;
    let report =
        TrainingReport { config: *config, trajectories: data.len(), losses, wall_secs, sequences_per_sec };
    Ok(Trained { vars, net, input_norm, output_norm, report })
}
