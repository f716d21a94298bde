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
    /// GATES x input in blocks of [`BLOCK`] gate rows, each block input-major: within a block,
    /// input `c`'s weights for the block's rows are contiguous. A projection is then, block by
    /// block, `input` multiply-adds over BLOCK lanes read in order, which the compiler vectorises
    /// (no reduction: each gate row sums its inputs in order).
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

/// `GATES` x `columns` row-major to the blocked layout of [`Layer::w_ih_t`].
fn blocked(values: &[f32], columns: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(values.len());
    for start in (0..GATES).step_by(BLOCK) {
        for column in 0..columns {
            out.extend((start..start + BLOCK).map(|row| values[row * columns + column]));
        }
    }
    out
}

fn array<const N: usize>(values: Vec<f32>) -> [f32; N] {
    std::array::from_fn(|i| values[i])
}

fn layer(tensors: &HashMap<String, Tensor>, prefix: &str, input: usize) -> Result<Layer, WeightsError> {
    let w_ih = take(tensors, &format!("{prefix}.weight_ih_l0"), GATES * input)?;
    let w_hh = take(tensors, &format!("{prefix}.weight_hh_l0"), GATES * HIDDEN)?;
    Ok(Layer {
        w_ih_t: blocked(&w_ih, input),
        w_hh_t: blocked(&w_hh, HIDDEN),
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
    ///
    /// On a CPU with AVX2 the same code is compiled 8 lanes wide instead of SSE2's 4. Each lane
    /// still sums its inputs in the same order and Rust never fuses a multiply and an add, so both
    /// paths give the same bits (`tests/learning.rs`).
    pub fn forward(&self, input: &[f32; INPUTS]) -> [[f32; JOINTS]; GENERATED] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            #[allow(unsafe_code)]
            // SAFETY: `forward_avx2` only needs AVX2, which the CPU was just found to have.
            return unsafe { self.forward_avx2(input) };
        }
        self.forward_portable(input)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn forward_avx2(&self, input: &[f32; INPUTS]) -> [[f32; JOINTS]; GENERATED] {
        self.forward_portable(input)
    }

    /// [`Self::forward`] for the baseline target (SSE2 on x86-64); public so that a test can check
    /// that both paths agree.
    #[inline(always)]
    pub fn forward_portable(&self, input: &[f32; INPUTS]) -> [[f32; JOINTS]; GENERATED] {
        let projected = project_gates(&self.layer1.b_ih, &self.layer1.w_ih_t, input);
        let (mut h1, mut h2) = ([0.0f32; HIDDEN], [0.0f32; HIDDEN]);
        let mut points = [[0.0f32; JOINTS]; GENERATED];
        for point in &mut points {
            h1 = step(&projected, &project_gates(&self.layer1.b_hh, &self.layer1.w_hh_t, &h1), &h1);
            *point = self.upper(&h1, &mut h2);
        }
        points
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
            let ih = project_gates(&self.layer1.b_ih, &self.layer1.w_ih_t, &input);
            h1 = step(&ih, &project_gates(&self.layer1.b_hh, &self.layer1.w_hh_t, &h1), &h1);
            let output = self.upper(&h1, &mut h2);
            input = next(&output);
            output
        })
    }

    /// Layer 2 (its state `h2` advanced) and the linear head, from layer 1's new state.
    #[inline(always)]
    fn upper(&self, h1: &[f32; HIDDEN], h2: &mut [f32; HIDDEN]) -> [f32; JOINTS] {
        let (ih, hh) = project_gates_pair(
            [&self.layer2.b_ih, &self.layer2.b_hh],
            [&self.layer2.w_ih_t, &self.layer2.w_hh_t],
            [h1, h2],
        );
        *h2 = step(&ih, &hh, h2);
        project(&self.head_b, &self.head_w_t, h2)
    }
}

/// `bias + W x` with `W` stored input-major (`w_t`: one column of N per input).
#[inline(always)]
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

/// [`project`] for the GATES rows from the blocked weights, a block of rows at a time, so that a
/// block's partial sums stay in registers across all the inputs instead of going through memory
/// once per input.
#[inline(always)]
fn project_gates(bias: &[f32; GATES], w_blocked: &[f32], x: &[f32]) -> [f32; GATES] {
    let mut sum = *bias;
    for (block, weights) in sum.chunks_exact_mut(BLOCK).zip(w_blocked.chunks_exact(BLOCK * x.len())) {
        let mut partial: [f32; BLOCK] = std::array::from_fn(|j| block[j]);
        for (column, &value) in weights.chunks_exact(BLOCK).zip(x) {
            for (lane, weight) in partial.iter_mut().zip(column) {
                *lane += weight * value;
            }
        }
        block.copy_from_slice(&partial);
    }
    sum
}

/// Two [`project_gates`] of HIDDEN inputs each in one loop: the two sets of partial sums are
/// independent, so their additions overlap instead of waiting on each other's latency.
#[inline(always)]
fn project_gates_pair(
    bias: [&[f32; GATES]; 2],
    w_blocked: [&[f32]; 2],
    x: [&[f32; HIDDEN]; 2],
) -> ([f32; GATES], [f32; GATES]) {
    let (mut sum_a, mut sum_b) = (*bias[0], *bias[1]);
    for ((block_a, block_b), (weights_a, weights_b)) in sum_a
        .chunks_exact_mut(BLOCK)
        .zip(sum_b.chunks_exact_mut(BLOCK))
        .zip(w_blocked[0].chunks_exact(BLOCK * HIDDEN).zip(w_blocked[1].chunks_exact(BLOCK * HIDDEN)))
    {
        let mut partial_a: [f32; BLOCK] = std::array::from_fn(|j| block_a[j]);
        let mut partial_b: [f32; BLOCK] = std::array::from_fn(|j| block_b[j]);
        let columns = weights_a.chunks_exact(BLOCK).zip(weights_b.chunks_exact(BLOCK));
        for ((column_a, column_b), (&value_a, &value_b)) in columns.zip(x[0].iter().zip(x[1])) {
            for (lane, weight) in partial_a.iter_mut().zip(column_a) {
                *lane += weight * value_a;
            }
            for (lane, weight) in partial_b.iter_mut().zip(column_b) {
                *lane += weight * value_b;
            }
        }
        block_a.copy_from_slice(&partial_a);
        block_b.copy_from_slice(&partial_b);
    }
    (sum_a, sum_b)
}

/// One GRU step from the input's projection `ih` and the state's `hh` (PyTorch's equations, gates
/// r, z, n). Each loop runs over independent lanes, so the compiler vectorises the activations too.
#[inline(always)]
fn step(ih: &[f32; GATES], hh: &[f32; GATES], h: &[f32; HIDDEN]) -> [f32; HIDDEN] {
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

#[inline(always)]
pub(crate) fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + exp(-x))
}

#[inline(always)]
pub(crate) fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / (exp(2.0 * x) + 1.0)
}

/// e^x to within 2 ulp (Cephes' `expf`: x = k ln 2 + r, |r| <= ln 2 / 2, e^r by a degree-6
/// polynomial, 2^k put into the exponent), without branches so that it vectorises where libm's
/// `expf` is a call per value. Inputs are clamped to where e^x is a normal f32.
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    const LOG2_E: f32 = std::f32::consts::LOG2_E;
    // Adding and subtracting 1.5 * 2^23 rounds to the nearest integer in every lane.
    const ROUND: f32 = 12_582_912.0;
    let x = x.clamp(-87.0, 88.0);
    let shifted = x * LOG2_E + ROUND;
    let k = shifted - ROUND;
    // In [2^23, 2^24) one unit is one ulp, so the bits of `shifted` are ROUND's plus k: k as an
    // integer without a float-to-int cast, which Rust saturates lane by lane, unvectorised.
    let k_bits = shifted.to_bits().wrapping_sub(ROUND.to_bits());
    let r = x - k * 0.693_359_4 - k * -2.121_944_4e-4;
    let p = 1.987_569_1e-4;
    let p = p * r + 1.398_199_9e-3;
    let p = p * r + 8.333_452e-3;
    let p = p * r + 4.166_579_6e-2;
    let p = p * r + 1.666_666_5e-1;
    let p = p * r + 0.5;
    let e_r = p * r * r + r + 1.0;
    e_r * f32::from_bits(k_bits.wrapping_add(127) << 23)
}
