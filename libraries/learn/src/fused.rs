//! The GRU forward pass on plain arrays, for the online node: the same arithmetic as candle's
//! `GRU::step` (PyTorch's gate order r, z, n) without per-operation overhead. Checked against the
//! candle network to 1e-5.

use crate::dataset::{GENERATED, INPUTS};
use crate::model::HIDDEN;
use crate::trajectory::JOINTS;
use candle_core::Tensor;
use std::collections::HashMap;

/// The three gates' rows (r, z, n) of one layer, stacked.
const GATES: usize = 3 * HIDDEN;

#[derive(Clone, Debug)]
struct Layer {
    /// input x GATES, input-major: column `c` holds input `c`'s weight in every gate row, so a
    /// projection is `input` multiply-adds over GATES contiguous lanes, which the compiler
    /// vectorises (no reduction: each gate row sums its inputs in order).
    w_ih_t: Vec<f32>,
    w_hh_t: Vec<f32>,
    b_ih: [f32; GATES],
    b_hh: [f32; GATES],
}

/// The trained network's weights as plain arrays.
#[derive(Clone, Debug)]
pub struct FusedGru {
    layer1: Layer,
    layer2: Layer,
    /// HIDDEN x JOINTS, input-major like the layers'.
    head_w_t: Vec<f32>,
    head_b: [f32; JOINTS],
}

#[derive(Debug, thiserror::Error)]
pub enum WeightsError {
    #[error("the weights have no tensor {0:?}")]
    Missing(String),
    #[error("tensor {name:?} has {got} values, the network needs {expected}")]
    Shape { name: String, got: usize, expected: usize },
    #[error(transparent)]
    Candle(#[from] candle_core::Error),
}

fn take(tensors: &HashMap<String, Tensor>, name: &str, expected: usize) -> Result<Vec<f32>, WeightsError> {
    let tensor = tensors.get(name).ok_or_else(|| WeightsError::Missing(name.into()))?;
    let values = tensor.flatten_all()?.to_dtype(candle_core::DType::F32)?.to_vec1::<f32>()?;
    if values.len() != expected {
        return Err(WeightsError::Shape { name: name.into(), got: values.len(), expected });
    }
    Ok(values)
}

/// `rows` x `columns` row-major to `columns` x `rows` row-major.
fn transposed(values: &[f32], rows: usize, columns: usize) -> Vec<f32> {
    (0..columns * rows).map(|k| values[(k % rows) * columns + k / rows]).collect()
}

fn array<const N: usize>(values: Vec<f32>) -> [f32; N] {
    std::array::from_fn(|i| values[i])
}

fn layer(tensors: &HashMap<String, Tensor>, prefix: &str, input: usize) -> Result<Layer, WeightsError> {
    let w_ih = take(tensors, &format!("{prefix}.weight_ih_l0"), GATES * input)?;
    let w_hh = take(tensors, &format!("{prefix}.weight_hh_l0"), GATES * HIDDEN)?;
    Ok(Layer {
        w_ih_t: transposed(&w_ih, GATES, input),
        w_hh_t: transposed(&w_hh, GATES, HIDDEN),
        b_ih: array(take(tensors, &format!("{prefix}.bias_ih_l0"), GATES)?),
        b_hh: array(take(tensors, &format!("{prefix}.bias_hh_l0"), GATES)?),
    })
}

impl FusedGru {
    /// From the named tensors of a saved network (`layer1.*`, `layer2.*`, `head.*`).
    pub fn from_tensors(tensors: &HashMap<String, Tensor>) -> Result<Self, WeightsError> {
        Ok(Self {
            layer1: layer(tensors, "layer1", INPUTS)?,
            layer2: layer(tensors, "layer2", HIDDEN)?,
            head_w_t: transposed(&take(tensors, "head.weight", JOINTS * HIDDEN)?, JOINTS, HIDDEN),
            head_b: array(take(tensors, "head.bias", JOINTS)?),
        })
    }

    /// The 20 generated points (normalised) for one normalised input, given at every step
    /// (one-to-many): layer 1's input projection is made once.
    pub fn forward(&self, input: &[f32; INPUTS]) -> [[f32; JOINTS]; GENERATED] {
        let projected = project_gates(&self.layer1.b_ih, &self.layer1.w_ih_t, input);
        let (mut h1, mut h2) = ([0.0f32; HIDDEN], [0.0f32; HIDDEN]);
        std::array::from_fn(|_| {
            h1 = step(&self.layer1, &projected, &h1);
            self.upper(&h1, &mut h2)
        })
    }

    /// The 20 points (normalised) from `first`, step t + 1's input made by `next` from step t's
    /// output (sequence-to-sequence at inference: the network is fed its own points).
    pub fn run(
        &self,
        first: &[f32; INPUTS],
        mut next: impl FnMut(&[f32; JOINTS]) -> [f32; INPUTS],
    ) -> [[f32; JOINTS]; GENERATED] {
        let (mut h1, mut h2, mut input) = ([0.0f32; HIDDEN], [0.0f32; HIDDEN], *first);
        std::array::from_fn(|_| {
            h1 = step(&self.layer1, &project_gates(&self.layer1.b_ih, &self.layer1.w_ih_t, &input), &h1);
            let output = self.upper(&h1, &mut h2);
            input = next(&output);
            output
        })
    }

    /// Layer 2 (its state `h2` advanced) and the linear head, from layer 1's new state.
    fn upper(&self, h1: &[f32; HIDDEN], h2: &mut [f32; HIDDEN]) -> [f32; JOINTS] {
        *h2 = step(&self.layer2, &project_gates(&self.layer2.b_ih, &self.layer2.w_ih_t, h1), h2);
        project(&self.head_b, &self.head_w_t, h2)
    }
}

/// `bias + W x` with `W` stored input-major (`w_t`: one column of N per input).
fn project<const N: usize>(bias: &[f32; N], w_t: &[f32], x: &[f32]) -> [f32; N] {
    let mut sum = *bias;
    for (column, &value) in w_t.chunks_exact(N).zip(x) {
        for (lane, weight) in sum.iter_mut().zip(column) {
            *lane += weight * value;
        }
    }
    sum
}

/// Gate rows summed together in [`project_gates`]; divides GATES.
const BLOCK: usize = 40;

/// [`project`] for the GATES rows, a block of rows at a time, so that a block's partial sums stay
/// in registers across all the inputs instead of going through memory once per input.
fn project_gates(bias: &[f32; GATES], w_t: &[f32], x: &[f32]) -> [f32; GATES] {
    let mut sum = *bias;
    for (start, block) in (0..GATES).step_by(BLOCK).zip(sum.chunks_exact_mut(BLOCK)) {
        let mut partial: [f32; BLOCK] = std::array::from_fn(|j| block[j]);
        for (column, &value) in w_t.chunks_exact(GATES).zip(x) {
            for (lane, weight) in partial.iter_mut().zip(&column[start..start + BLOCK]) {
                *lane += weight * value;
            }
        }
        block.copy_from_slice(&partial);
    }
    sum
}

/// One GRU step from the input's projection `ih` (PyTorch's equations, gates r, z, n). Each loop
/// runs over independent lanes, so the compiler vectorises the activations too.
fn step(layer: &Layer, ih: &[f32; GATES], h: &[f32; HIDDEN]) -> [f32; HIDDEN] {
    let hh = project_gates(&layer.b_hh, &layer.w_hh_t, h);
    let (mut reset, mut update, mut next) = ([0.0f32; HIDDEN], [0.0f32; HIDDEN], [0.0f32; HIDDEN]);
    for i in 0..HIDDEN {
        reset[i] = sigmoid(ih[i] + hh[i]);
        update[i] = sigmoid(ih[HIDDEN + i] + hh[HIDDEN + i]);
    }
    for i in 0..HIDDEN {
        let candidate = tanh(ih[2 * HIDDEN + i] + reset[i] * hh[2 * HIDDEN + i]);
        next[i] = candidate + update[i] * (h[i] - candidate);
    }
    next
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + exp(-x))
}

fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / (exp(2.0 * x) + 1.0)
}

/// e^x to within 2 ulp (Cephes' `expf`: x = k ln 2 + r, |r| <= ln 2 / 2, e^r by a degree-6
/// polynomial, 2^k put into the exponent), without branches so that it vectorises where libm's
/// `expf` is a call per value. Inputs are clamped to where e^x is a normal f32.
pub fn exp(x: f32) -> f32 {
    const LOG2_E: f32 = std::f32::consts::LOG2_E;
    // Adding and subtracting 1.5 * 2^23 rounds to the nearest integer in every lane.
    const ROUND: f32 = 12_582_912.0;
    let x = x.clamp(-87.0, 88.0);
    let k = (x * LOG2_E + ROUND) - ROUND;
    let r = x - k * 0.693_359_4 - k * -2.121_944_4e-4;
    let p = 1.987_569_1e-4;
    let p = p * r + 1.398_199_9e-3;
    let p = p * r + 8.333_452e-3;
    let p = p * r + 4.166_579_6e-2;
    let p = p * r + 1.666_666_5e-1;
    let p = p * r + 0.5;
    let e_r = p * r * r + r + 1.0;
    e_r * f32::from_bits(((k as i32 + 127) as u32) << 23)
}
