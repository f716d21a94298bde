//! The GRU forward pass on plain arrays, for the online node: the same arithmetic as candle's
//! `GRU::step` (PyTorch's gate order r, z, n) without per-operation overhead. Checked against the
//! candle network to 1e-5.

use crate::dataset::{GENERATED, INPUTS};
use crate::model::HIDDEN;
use crate::trajectory::JOINTS;
use candle_core::Tensor;
use std::collections::HashMap;

#[derive(Clone, Debug)]
struct Layer {
    input: usize,
    /// (3 * HIDDEN) x input, row-major; rows are the r, z and n gates.
    w_ih: Vec<f32>,
    w_hh: Vec<f32>,
    b_ih: Vec<f32>,
    b_hh: Vec<f32>,
}

/// The trained network's weights as plain arrays.
#[derive(Clone, Debug)]
pub struct FusedGru {
    layer1: Layer,
    layer2: Layer,
    /// JOINTS x HIDDEN, row-major.
    head_w: Vec<f32>,
    head_b: Vec<f32>,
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

fn layer(tensors: &HashMap<String, Tensor>, prefix: &str, input: usize) -> Result<Layer, WeightsError> {
    Ok(Layer {
        input,
        w_ih: take(tensors, &format!("{prefix}.weight_ih_l0"), 3 * HIDDEN * input)?,
        w_hh: take(tensors, &format!("{prefix}.weight_hh_l0"), 3 * HIDDEN * HIDDEN)?,
        b_ih: take(tensors, &format!("{prefix}.bias_ih_l0"), 3 * HIDDEN)?,
        b_hh: take(tensors, &format!("{prefix}.bias_hh_l0"), 3 * HIDDEN)?,
    })
}

impl FusedGru {
    /// From the named tensors of a saved network (`layer1.*`, `layer2.*`, `head.*`).
    pub fn from_tensors(tensors: &HashMap<String, Tensor>) -> Result<Self, WeightsError> {
        Ok(Self {
            layer1: layer(tensors, "layer1", INPUTS)?,
            layer2: layer(tensors, "layer2", HIDDEN)?,
            head_w: take(tensors, "head.weight", JOINTS * HIDDEN)?,
            head_b: take(tensors, "head.bias", JOINTS)?,
        })
    }

    /// The 20 generated points (normalised) for one normalised input, given at every step
    /// (one-to-many).
    pub fn forward(&self, input: &[f32; INPUTS]) -> [[f32; JOINTS]; GENERATED] {
        self.run(input, |_| *input)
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
            h1 = step(&self.layer1, &input, &h1);
            h2 = step(&self.layer2, &h1, &h2);
            let output: [f32; JOINTS] = std::array::from_fn(|j| {
                let row = &self.head_w[j * HIDDEN..(j + 1) * HIDDEN];
                self.head_b[j] + dot(row, &h2)
            });
            input = next(&output);
            output
        })
    }
}

fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

fn step(layer: &Layer, x: &[f32], h: &[f32; HIDDEN]) -> [f32; HIDDEN] {
    let gate = |g: usize, i: usize| {
        let row = g * HIDDEN + i;
        let ih = layer.b_ih[row] + dot(&layer.w_ih[row * layer.input..(row + 1) * layer.input], x);
        let hh = layer.b_hh[row] + dot(&layer.w_hh[row * HIDDEN..(row + 1) * HIDDEN], h);
        (ih, hh)
    };
    std::array::from_fn(|i| {
        let (r_ih, r_hh) = gate(0, i);
        let (z_ih, z_hh) = gate(1, i);
        let (n_ih, n_hh) = gate(2, i);
        let (r, z) = (sigmoid(r_ih + r_hh), sigmoid(z_ih + z_hh));
        let n = (n_ih + r * n_hh).tanh();
        (1.0 - z) * n + z * h[i]
    })
}
