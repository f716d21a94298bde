//! The trajectory generator: two GRU layers of 40 units and a linear layer of 6 outputs without
//! activation, run one-to-many: the first point's input {Cx, Cy, Hp, Hy, J0} is given at each of the
//! 20 steps and each step's output is the next point (normalised). Built on candle.

use crate::augment::SplitMix;
use crate::dataset::{GENERATED, INPUTS};
use crate::trajectory::JOINTS;
use candle_core::{DType, Device, Tensor, Var};
use candle_nn::init::DEFAULT_KAIMING_NORMAL;
use candle_nn::ops::sigmoid;
use candle_nn::{linear, Linear, Module, VarBuilder, VarMap};

pub const HIDDEN: usize = 40;

/// One GRU layer with PyTorch's (and candle's `rnn::GRU`) variable names and gate order (reset,
/// update, new). Unlike `rnn::GRU::step`, the input projection of a whole sequence is one matrix
/// product, and each gate has its own contiguous rows: at this size, per-operation overhead and
/// strided element-wise kernels, not arithmetic, bound training speed.
#[derive(Debug)]
struct GruLayer {
    w_ih: Tensor,
    w_hh: Tensor,
    b_ih: Tensor,
    b_hh: Tensor,
}

fn per_gate(make: impl Fn(usize) -> candle_core::Result<Tensor>) -> candle_core::Result<[Tensor; 3]> {
    Ok([make(0)?, make(1)?, make(2)?])
}

/// One gate's share of a layer's weights, transposed for `x @ w`.
struct Gate {
    w_hh_t: Tensor,
    b_hh: Tensor,
}

impl GruLayer {
    fn new(inputs: usize, vb: VarBuilder) -> candle_core::Result<Self> {
        let init = DEFAULT_KAIMING_NORMAL;
        Ok(Self {
            w_ih: vb.get_with_hints((3 * HIDDEN, inputs), "weight_ih_l0", init)?,
            w_hh: vb.get_with_hints((3 * HIDDEN, HIDDEN), "weight_hh_l0", init)?,
            b_ih: vb.get_with_hints(3 * HIDDEN, "bias_ih_l0", candle_nn::Init::Const(0.0))?,
            b_hh: vb.get_with_hints(3 * HIDDEN, "bias_hh_l0", candle_nn::Init::Const(0.0))?,
        })
    }

    /// `x` (rows, inputs) -> per gate (rows, 40): W_i x + b_i.
    fn project(&self, x: &Tensor) -> candle_core::Result<[Tensor; 3]> {
        per_gate(|g| {
            let w = self.w_ih.narrow(0, g * HIDDEN, HIDDEN)?;
            x.matmul(&w.t()?)?.broadcast_add(&self.b_ih.narrow(0, g * HIDDEN, HIDDEN)?)
        })
    }

    fn gates(&self) -> candle_core::Result<[Gate; 3]> {
        let gate = |g: usize| -> candle_core::Result<Gate> {
            let w_hh_t = self.w_hh.narrow(0, g * HIDDEN, HIDDEN)?.t()?.contiguous()?;
            Ok(Gate { w_hh_t, b_hh: self.b_hh.narrow(0, g * HIDDEN, HIDDEN)? })
        };
        Ok([gate(0)?, gate(1)?, gate(2)?])
    }

    /// One step from the projected input `x` (per gate) and the state `h`.
    fn step(x: &[Tensor; 3], h: &Tensor, gates: &[Gate; 3]) -> candle_core::Result<Tensor> {
        let recur = |g: usize| h.matmul(&gates[g].w_hh_t)?.broadcast_add(&gates[g].b_hh);
        let reset = sigmoid(&(&x[0] + recur(0)?)?)?;
        let update = sigmoid(&(&x[1] + recur(1)?)?)?;
        let new = (&x[2] + (reset * recur(2)?)?)?.tanh()?;
        // h' = z h + (1 - z) n = n + z (h - n)
        &new + (update * (h - &new)?)?
    }
}

#[derive(Debug)]
pub struct GruNet {
    layer1: GruLayer,
    layer2: GruLayer,
    head: Linear,
}

impl GruNet {
    /// A network whose variables live in `vars` (names `layer1.*`, `layer2.*`, `head.*`).
    pub fn new(vars: &VarMap, device: &Device) -> candle_core::Result<Self> {
        let vb = VarBuilder::from_varmap(vars, DType::F32, device);
        Ok(Self {
            layer1: GruLayer::new(INPUTS, vb.pp("layer1"))?,
            layer2: GruLayer::new(HIDDEN, vb.pp("layer2"))?,
            head: linear(HIDDEN, JOINTS, vb.pp("head"))?,
        })
    }

    /// `input` (batch, 10) -> (batch, 20, 6).
    pub fn forward(&self, input: &Tensor) -> candle_core::Result<Tensor> {
        let batch = input.dim(0)?;
        // One-to-many: the same input at every step, so layer 1's projection is made once.
        let x1 = self.layer1.project(input)?;
        let gates1 = self.layer1.gates()?;
        let mut h1 = Tensor::zeros((batch, HIDDEN), DType::F32, input.device())?;
        let mut states1 = Vec::with_capacity(GENERATED);
        for _ in 0..GENERATED {
            h1 = GruLayer::step(&x1, &h1, &gates1)?;
            states1.push(h1.clone());
        }
        // Layer 2's inputs are all known now: one projection for the whole sequence.
        let all1 = Tensor::stack(&states1, 1)?.reshape((batch * GENERATED, HIDDEN))?;
        let x2 = self.layer2.project(&all1)?;
        let x2 = per_gate(|g| x2[g].reshape((batch, GENERATED, HIDDEN)))?;
        let gates2 = self.layer2.gates()?;
        let mut h2 = Tensor::zeros((batch, HIDDEN), DType::F32, input.device())?;
        let mut states2 = Vec::with_capacity(GENERATED);
        for t in 0..GENERATED {
            let x = per_gate(|g| x2[g].narrow(1, t, 1)?.squeeze(1))?;
            h2 = GruLayer::step(&x, &h2, &gates2)?;
            states2.push(h2.clone());
        }
        self.head.forward(&Tensor::stack(&states2, 1)?)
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
