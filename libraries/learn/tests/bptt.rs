//! The hand-written training loop against candle: the loss, every gradient (candle's autograd and
//! central finite differences) and Adam's update, in both of the paper's modes.

use candle_core::{Device, Tensor};
use candle_nn::{AdamW, Optimizer, ParamsAdamW, VarMap};
use graspflow_learn::adam::Adam;
use graspflow_learn::augment::SplitMix;
use graspflow_learn::bptt::{Pairs, Shard};
use graspflow_learn::dataset::{GENERATED, INPUTS};
use graspflow_learn::model::{seed_variables, GruNet, Mode};
use graspflow_learn::params::{Params, NAMES};
use graspflow_learn::trajectory::JOINTS;

const BATCH: usize = 7;

fn network(seed: u64) -> (VarMap, GruNet) {
    let vars = VarMap::new();
    let net = GruNet::new(&vars, &Device::Cpu).expect("network");
    seed_variables(&vars, seed).expect("seed");
    (vars, net)
}

fn pairs(mode: Mode, seed: u64) -> Pairs {
    let mut rng = SplitMix(seed);
    let input_steps = if mode == Mode::OneToMany { 1 } else { GENERATED };
    let mut draw = |n: usize| (0..n).map(|_| rng.uniform() as f32).collect::<Vec<f32>>();
    Pairs {
        input_steps,
        inputs: draw(BATCH * input_steps * INPUTS),
        targets: draw(BATCH * GENERATED * JOINTS),
    }
}

/// candle's loss and the network's forward pass on the same pairs.
fn candle_loss(net: &GruNet, pairs: &Pairs, mode: Mode) -> Tensor {
    let device = Device::Cpu;
    let targets = Tensor::from_slice(&pairs.targets, (BATCH, GENERATED, JOINTS), &device).expect("targets");
    let predicted = match mode {
        Mode::OneToMany => {
            let inputs = Tensor::from_slice(&pairs.inputs, (BATCH, INPUTS), &device).expect("inputs");
            net.forward(&inputs)
        }
        Mode::SequenceToSequence => {
            let inputs =
                Tensor::from_slice(&pairs.inputs, (BATCH, GENERATED, INPUTS), &device).expect("inputs");
            net.forward_sequence(&inputs)
        }
    };
    candle_nn::loss::mse(&predicted.expect("forward"), &targets).expect("loss")
}

const SCALE: f32 = 1.0 / (BATCH * GENERATED * JOINTS) as f32;

fn ours(params: &Params, pairs: &Pairs) -> (f64, Params) {
    let mut shard = Shard::new(BATCH + 3, pairs.input_steps);
    shard.load(pairs, &(0..BATCH).collect::<Vec<_>>());
    let sum = shard.loss_and_gradients(params, SCALE);
    (sum * f64::from(SCALE), shard.gradients.clone())
}

fn largest(values: &[f32]) -> f32 {
    values.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn gradients_match_autograd(mode: Mode) {
    let (vars, net) = network(11);
    let params = Params::from_vars(&vars).expect("params");
    let pairs = pairs(mode, 3);
    let loss = candle_loss(&net, &pairs, mode);
    let grads = loss.backward().expect("backward");
    let (our_loss, our_grads) = ours(&params, &pairs);
    let candle_value = f64::from(loss.to_scalar::<f32>().expect("scalar"));
    assert!(
        (our_loss - candle_value).abs() < 1e-6 * candle_value.max(1.0),
        "{our_loss} against {candle_value}"
    );
    let data = vars.data().lock().expect("vars");
    for (ours, (name, _, _)) in our_grads.slices().into_iter().zip(NAMES) {
        let grad = grads.get(data[name].as_tensor()).expect("a gradient");
        let theirs = grad.flatten_all().expect("flat").to_vec1::<f32>().expect("values");
        let bound = 1e-6 + 1e-4 * largest(&theirs);
        for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            assert!((a - b).abs() <= bound, "{mode:?} {name}[{k}]: {a} against candle's {b}");
        }
    }
}

#[test]
fn one_to_many_gradients_equal_candles_autograd() {
    gradients_match_autograd(Mode::OneToMany);
}

#[test]
fn sequence_to_sequence_gradients_equal_candles_autograd() {
    gradients_match_autograd(Mode::SequenceToSequence);
}

/// Central differences of the loss, which needs no autograd at all, on a few values of each
/// variable.
fn gradients_match_finite_differences(mode: Mode) {
    let (vars, _) = network(5);
    let params = Params::from_vars(&vars).expect("params");
    let pairs = pairs(mode, 8);
    let (_, grads) = ours(&params, &pairs);
    let h = 2e-3;
    for (index, (name, _, _)) in NAMES.iter().enumerate() {
        let analytic = grads.slices()[index];
        let picks = [0, analytic.len() / 3, analytic.len() - 1];
        for k in picks {
            let loss_at = |delta: f32| {
                let mut moved = params.clone();
                moved.slices_mut()[index][k] += delta;
                ours(&moved, &pairs).0
            };
            let numeric = (loss_at(h) - loss_at(-h)) / f64::from(2.0 * h);
            let a = f64::from(analytic[k]);
            assert!(
                (a - numeric).abs() <= 2e-5 + 0.03 * numeric.abs(),
                "{mode:?} {name}[{k}]: {a} against {numeric}"
            );
        }
    }
}

#[test]
fn one_to_many_gradients_equal_finite_differences() {
    gradients_match_finite_differences(Mode::OneToMany);
}

#[test]
fn sequence_to_sequence_gradients_equal_finite_differences() {
    gradients_match_finite_differences(Mode::SequenceToSequence);
}

/// Three steps of ours and of candle's AdamW from the same variables, with `weight_decay`.
fn adam_matches_candle(weight_decay: f64) {
    let (vars, net) = network(2);
    let mut params = Params::from_vars(&vars).expect("params");
    let pairs = pairs(Mode::OneToMany, 4);
    let settings = ParamsAdamW { lr: 0.01, weight_decay, ..Default::default() };
    let mut candle_adam = AdamW::new(vars.all_vars(), settings).expect("adamw");
    let mut adam = Adam::default();
    for _ in 0..3 {
        candle_adam.backward_step(&candle_loss(&net, &pairs, Mode::OneToMany)).expect("step");
        let (_, grads) = ours(&params, &pairs);
        adam.step(&mut params, &grads, 0.01, weight_decay);
    }
    let theirs = Params::from_vars(&vars).expect("params");
    for ((a, b), (name, _, _)) in params.slices().into_iter().zip(theirs.slices()).zip(NAMES) {
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() < 2e-5, "decay {weight_decay}: {name}[{k}]: {x} against candle's {y}");
        }
    }
}

#[test]
fn adam_moves_the_variables_as_candles_adamw_does() {
    adam_matches_candle(0.0);
}

#[test]
fn weight_decay_shrinks_the_variables_as_candles_adamw_does() {
    adam_matches_candle(0.5);
}
