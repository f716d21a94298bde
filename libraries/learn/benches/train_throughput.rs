//! Training speed of the trajectory network: the hand-written loop that `graspflow train` runs
//! (`Trainer`, on 2 threads, on 1, and two networks side by side on 1 thread each), candle's
//! `GruNet` (the reference) and the same architecture built from candle-nn's stock `gru` layers
//! (the baseline), all Adam steps on random mini-batches of the same shape in the same run. See benches/README.md (repository root) for the method.
//!
//! `cargo bench -p graspflow-learn --bench train_throughput [-- --steps N --batch B]`

use candle_core::{DType, Device, Module, Tensor};
use candle_nn::rnn::{gru, GRUConfig, RNN};
use candle_nn::{linear, AdamW, Optimizer, ParamsAdamW, VarBuilder, VarMap};
use graspflow_learn::augment::SplitMix;
use graspflow_learn::bptt::Pairs;
use graspflow_learn::dataset::{GENERATED, INPUTS};
use graspflow_learn::model::{seed_variables, GruNet, HIDDEN};
use graspflow_learn::params::Params;
use graspflow_learn::trainer::Trainer;
use graspflow_learn::trajectory::JOINTS;
use std::time::Instant;

// The root package's bench helpers, shared by path: a crate of its own for one function is not worth it.
#[path = "../../../benches/common/mod.rs"]
mod common;
use common::arg;

/// candle-nn's stock layers in the paper's shape: 2 x GRU(40), a linear output of 6.
struct Stock {
    layer1: candle_nn::rnn::GRU,
    layer2: candle_nn::rnn::GRU,
    head: candle_nn::Linear,
}

impl Stock {
    fn new(vars: &VarMap) -> candle_core::Result<Self> {
        let vb = VarBuilder::from_varmap(vars, DType::F32, &Device::Cpu);
        Ok(Self {
            layer1: gru(INPUTS, HIDDEN, GRUConfig::default(), vb.pp("l1"))?,
            layer2: gru(HIDDEN, HIDDEN, GRUConfig::default(), vb.pp("l2"))?,
            head: linear(HIDDEN, JOINTS, vb.pp("head"))?,
        })
    }

    fn forward(&self, input: &Tensor) -> candle_core::Result<Tensor> {
        let (batch, width) = input.dims2()?;
        let repeated = input.unsqueeze(1)?.broadcast_as((batch, GENERATED, width))?.contiguous()?;
        let states1: Vec<Tensor> = self.layer1.seq(&repeated)?.into_iter().map(|s| s.h().clone()).collect();
        let states2 = self.layer2.seq(&Tensor::stack(&states1, 1)?)?;
        let states2: Vec<Tensor> = states2.into_iter().map(|s| s.h().clone()).collect();
        self.head.forward(&Tensor::stack(&states2, 1)?)
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() as f64 * p).ceil() as usize).clamp(1, sorted.len()) - 1]
}

/// Times `steps` Adam steps of `forward` on random batches; returns the seconds of each step.
fn time_steps(
    vars: &VarMap,
    forward: impl Fn(&Tensor) -> candle_core::Result<Tensor>,
    steps: usize,
    batch: usize,
) -> candle_core::Result<Vec<f64>> {
    let params = ParamsAdamW { lr: 0.001, weight_decay: 0.0, ..Default::default() };
    let mut optimiser = AdamW::new(vars.all_vars(), params)?;
    let mut times = Vec::with_capacity(steps);
    for _ in 0..steps {
        let input = Tensor::rand(0f32, 1f32, (batch, INPUTS), &Device::Cpu)?;
        let target = Tensor::rand(0f32, 1f32, (batch, GENERATED, JOINTS), &Device::Cpu)?;
        let started = Instant::now();
        let loss = candle_nn::loss::mse(&forward(&input)?, &target)?;
        optimiser.backward_step(&loss)?;
        times.push(started.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    Ok(times)
}

/// Random normalised pairs to draw the hand-written loop's batches from.
fn random_pairs(count: usize) -> Pairs {
    let mut rng = SplitMix(7);
    let mut draw = |n: usize| (0..n).map(|_| rng.uniform() as f32).collect::<Vec<f32>>();
    Pairs { input_steps: 1, inputs: draw(count * INPUTS), targets: draw(count * GENERATED * JOINTS) }
}

/// Times `steps` steps of the hand-written loop on random batches of `pairs`.
fn time_trainer(trainer: &mut Trainer, pairs: &Pairs, steps: usize, batch: usize) -> Vec<f64> {
    let mut rng = SplitMix(3);
    (0..steps)
        .map(|_| {
            let picks: Vec<usize> = (0..batch).map(|_| rng.below(pairs.len())).collect();
            let started = Instant::now();
            trainer.step(pairs, &picks, 0.001, 0.0);
            started.elapsed().as_secs_f64()
        })
        .collect()
}

/// Times `steps` steps of two trainers at once, one thread each (what `graspflow train` does with
/// a network per core); each step's time is that of one network, so two sequences per batch slot
/// are done in it.
fn time_side_by_side(pair: &mut [Trainer; 2], pairs: &Pairs, steps: usize, batch: usize) -> Vec<f64> {
    let [first, second] = pair;
    std::thread::scope(|scope| {
        let other = scope.spawn(|| time_trainer(second, pairs, steps, batch));
        let mut times = time_trainer(first, pairs, steps, batch);
        times.extend(other.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)));
        times
    })
}

/// A row: `networks` trained at once, each of its steps taking `times`.
fn report(label: &str, times: &[f64], batch: usize, networks: usize) {
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    println!(
        "{label:<40} step p50 {:>6.1} ms  p99 {:>6.1} ms  {:>6.0} sequences/s  2000 steps: {:>5.0} s",
        percentile(times, 0.5) * 1e3,
        percentile(times, 0.99) * 1e3,
        (networks * batch) as f64 / mean,
        2000.0 * mean
    );
}

fn main() -> candle_core::Result<()> {
    let (steps, batch): (usize, usize) = (arg("--steps", 60), arg("--batch", 256));
    println!("{steps} Adam steps of batch {batch} each (one-to-many, 20 steps of 2 x GRU(40) + Linear(6))");
    let ours = VarMap::new();
    let net = GruNet::new(&ours, &Device::Cpu)?;
    seed_variables(&ours, 0)?;
    let stock_vars = VarMap::new();
    let stock = Stock::new(&stock_vars)?;
    let pairs = random_pairs(8192);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut looped = Trainer::new(Params::from_vars(&ours)?, batch, 1, threads, threads);
    let mut single = Trainer::new(Params::from_vars(&ours)?, batch, 1, 1, 1);
    let one_thread = || Params::from_vars(&ours).map(|params| Trainer::new(params, batch, 1, 2, 1));
    let mut side_by_side = [one_thread()?, one_thread()?];
    // Warm-up, then the four alternately so that the machine's state affects them alike.
    time_trainer(&mut looped, &pairs, 3, batch);
    time_trainer(&mut single, &pairs, 3, batch);
    time_side_by_side(&mut side_by_side, &pairs, 3, batch);
    time_steps(&ours, |x| net.forward(x), 3, batch)?;
    time_steps(&stock_vars, |x| stock.forward(x), 3, batch)?;
    let mut rows = [(); 5].map(|_| Vec::new());
    for _ in 0..steps.div_ceil(10) {
        rows[0].extend(time_trainer(&mut looped, &pairs, 10 * HAND_WRITTEN_SHARE, batch));
        rows[1].extend(time_trainer(&mut single, &pairs, 10 * HAND_WRITTEN_SHARE, batch));
        rows[2].extend(time_steps(&ours, |x| net.forward(x), 10, batch)?);
        rows[3].extend(time_steps(&stock_vars, |x| stock.forward(x), 10, batch)?);
        rows[4].extend(time_side_by_side(&mut side_by_side, &pairs, 10 * HAND_WRITTEN_SHARE, batch));
    }
    rows.iter_mut().for_each(|row| row.sort_by(f64::total_cmp));
    report(&format!("hand-written loop, {threads} threads"), &rows[0], batch, 1);
    report("hand-written loop, 1 thread", &rows[1], batch, 1);
    report("2 networks side by side, 1 thread each", &rows[4], batch, 2);
    report("candle GruNet (reference)", &rows[2], batch, 1);
    report("baseline: candle-nn stock gru x 2", &rows[3], batch, 1);
    Ok(())
}

/// The hand-written loop's steps are some 20x shorter: it takes this many times as many, for
/// percentiles as well resolved in about the same time.
const HAND_WRITTEN_SHARE: usize = 10;
