//! Training speed of the trajectory network: graspflow's `GruNet` (layer 1's input projection made
//! once per sequence, layer 2's for the whole sequence in one product) against the same
//! architecture built from candle-nn's stock `gru` layers, both trained with Adam on the same
//! random mini-batches in the same run. See benches/README.md (repository root) for the method.
//!
//! `cargo bench -p graspflow-learn --bench train_throughput [-- --steps N --batch B]`

use candle_core::{DType, Device, Module, Tensor};
use candle_nn::rnn::{gru, GRUConfig, RNN};
use candle_nn::{linear, AdamW, Optimizer, ParamsAdamW, VarBuilder, VarMap};
use graspflow_learn::dataset::{GENERATED, INPUTS};
use graspflow_learn::model::{GruNet, HIDDEN};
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

fn report(label: &str, times: &[f64], batch: usize) {
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    println!(
        "{label:<34} step p50 {:>6.1} ms  p99 {:>6.1} ms  {:>6.0} sequences/s  2000 steps: {:>5.0} s",
        percentile(times, 0.5) * 1e3,
        percentile(times, 0.99) * 1e3,
        batch as f64 / mean,
        2000.0 * mean
    );
}

fn main() -> candle_core::Result<()> {
    let (steps, batch): (usize, usize) = (arg("--steps", 60), arg("--batch", 256));
    println!("{steps} Adam steps of batch {batch} each (one-to-many, 20 steps of 2 x GRU(40) + Linear(6))");
    let ours = VarMap::new();
    let net = GruNet::new(&ours, &Device::Cpu)?;
    let stock_vars = VarMap::new();
    let stock = Stock::new(&stock_vars)?;
    // Warm-up, then the two alternately so that the machine's state affects both alike.
    time_steps(&ours, |x| net.forward(x), 3, batch)?;
    time_steps(&stock_vars, |x| stock.forward(x), 3, batch)?;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for _ in 0..steps.div_ceil(10) {
        a.extend(time_steps(&ours, |x| net.forward(x), 10, batch)?);
        b.extend(time_steps(&stock_vars, |x| stock.forward(x), 10, batch)?);
    }
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    report("graspflow GruNet", &a, batch);
    report("baseline: candle-nn stock gru x 2", &b, batch);
    Ok(())
}
