//! The trajectory generator: two GRU layers of 40 units and a linear layer of 6 outputs without
//! activation, run one-to-many: the first point's input {Cx, Cy, Hp, Hy, J0} is given at each of the
//! 20 steps and each step's output is the next point (normalised). Built on candle.

use crate::augment::SplitMix;
use crate::dataset::{GENERATED, INPUTS};
use crate::trajectory::JOINTS;
use candle_core::{DType, Device, Tensor, Var};
use candle_nn::rnn::{gru, GRUConfig, GRU, RNN};
use candle_nn::{linear, Linear, Module, VarBuilder, VarMap};

pub const HIDDEN: usize = 40;

#[derive(Debug)]
pub struct GruNet {
    layer1: GRU,
    layer2: GRU,
    head: Linear,
}

impl GruNet {
    /// A network whose variables live in `vars` (names `layer1.*`, `layer2.*`, `head.*`).
    pub fn new(vars: &VarMap, device: &Device) -> candle_core::Result<Self> {
        let vb = VarBuilder::from_varmap(vars, DType::F32, device);
        Ok(Self {
            layer1: gru(INPUTS, HIDDEN, GRUConfig::default(), vb.pp("layer1"))?,
            layer2: gru(HIDDEN, HIDDEN, GRUConfig::default(), vb.pp("layer2"))?,
            head: linear(HIDDEN, JOINTS, vb.pp("head"))?,
        })
    }

    /// `input` (batch, 10) -> (batch, 20, 6).
    pub fn forward(&self, input: &Tensor) -> candle_core::Result<Tensor> {
        let batch = input.dim(0)?;
        let (mut state1, mut state2) = (self.layer1.zero_state(batch)?, self.layer2.zero_state(batch)?);
        let mut hidden = Vec::with_capacity(GENERATED);
        for _ in 0..GENERATED {
            state1 = self.layer1.step(input, &state1)?;
            state2 = self.layer2.step(state1.h(), &state2)?;
            hidden.push(state2.h().clone());
        }
        self.head.forward(&Tensor::stack(&hidden, 1)?)
    }
}

/// Re-draws every variable from `seed` in PyTorch's default range for these layers, uniform
/// within 1/sqrt(40) (GRU: 1/sqrt(hidden); linear: 1/sqrt(fan_in), also 40), so training is
/// reproducible: candle's CPU generator cannot be seeded.
pub fn seed_variables(vars: &VarMap, seed: u64) -> candle_core::Result<()> {
    let mut rng = SplitMix(seed);
    let data = vars.data().lock().map_err(|_| candle_core::Error::Msg("variable map poisoned".into()))?;
    let mut names: Vec<&String> = data.keys().collect();
    names.sort();
    for name in names {
        let var: &Var = &data[name];
        let bound = (1.0 / HIDDEN as f64).sqrt();
        let values: Vec<f32> =
            (0..var.elem_count()).map(|_| ((rng.uniform() * 2.0 - 1.0) * bound) as f32).collect();
        var.set(&Tensor::from_vec(values, var.shape(), var.device())?)?;
    }
    Ok(())
}
