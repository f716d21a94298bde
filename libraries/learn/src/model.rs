//! The trajectory generator: two GRU layers of 40 units and a linear layer of 6 outputs without
//! activation (candle). Run one-to-many (the paper's choice): the first point's input {Cx, Cy, Hp,
//! Hy, J0} is given at each of the 20 steps and each step's output is the next point
//! (normalised). Or sequence-to-sequence (the paper's Fig. 3 alternative): step t's input holds
//! point t, and its output is point t + 1.

use crate::augment::SplitMix;
use crate::dataset::{GENERATED, INPUTS};
use crate::trajectory::JOINTS;
use candle_core::{DType, Device, Tensor, Var};
use candle_nn::init::DEFAULT_KAIMING_NORMAL;
use candle_nn::ops::sigmoid;
use candle_nn::{linear, Linear, Module, VarBuilder, VarMap};

pub const HIDDEN: usize = 40;

/// How the network is fed, the paper's Fig. 3.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    #[default]
    OneToMany,
    SequenceToSequence,
}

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

    /// One-to-many: `input` (batch, 10), the first point's, given at each of the 20 steps ->
    /// (batch, 20, 6). Layer 1's projection is made once.
    pub fn forward(&self, input: &Tensor) -> candle_core::Result<Tensor> {
        let x1 = self.layer1.project(input)?;
        let states1 = run(&self.layer1, input.dim(0)?, |_| Ok(x1.clone()))?;
        self.rest(&states1)
    }

    /// Sequence-to-sequence: `inputs` (batch, 20, 10), step t's input holding point t, ->
    /// (batch, 20, 6), step t's output point t + 1.
    pub fn forward_sequence(&self, inputs: &Tensor) -> candle_core::Result<Tensor> {
        let states1 = self.layer_over(&self.layer1, inputs)?;
        self.rest(&states1)
    }

    /// Layer 2 and the head over layer 1's states.
    fn rest(&self, states1: &[Tensor]) -> candle_core::Result<Tensor> {
        let states2 = self.layer_over(&self.layer2, &Tensor::stack(states1, 1)?)?;
        self.head.forward(&Tensor::stack(&states2, 1)?)
    }

    /// A layer over a whole known sequence (batch, 20, inputs): one projection for all steps.
    fn layer_over(&self, layer: &GruLayer, sequence: &Tensor) -> candle_core::Result<Vec<Tensor>> {
        let (batch, steps, width) = sequence.dims3()?;
        let x = layer.project(&sequence.reshape((batch * steps, width))?)?;
        let x = per_gate(|g| x[g].reshape((batch, steps, HIDDEN)))?;
        run(layer, batch, |t| per_gate(|g| x[g].narrow(1, t, 1)?.squeeze(1)))
    }
}

/// The states of `layer` over the 20 steps, from zero, step t's projected input from `input`.
fn run(
    layer: &GruLayer,
    batch: usize,
    input: impl Fn(usize) -> candle_core::Result<[Tensor; 3]>,
) -> candle_core::Result<Vec<Tensor>> {
    let gates = layer.gates()?;
    let mut h = Tensor::zeros((batch, HIDDEN), DType::F32, layer.w_hh.device())?;
    let mut states = Vec::with_capacity(GENERATED);
    for t in 0..GENERATED {
        h = GruLayer::step(&input(t)?, &h, &gates)?;
        states.push(h.clone());
    }
    Ok(states)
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
