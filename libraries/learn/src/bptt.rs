//! Forward and backward through time for the paper's network (2 GRU layers of 40, a linear head
//! of 6, 20 steps), written for this shape: every buffer is allocated once per [`Shard`], each
//! layer's input projection and every weight gradient is one matrix product over all 20 steps,
//! and only the two recurrent products per step stay inside the time loop. The gate arithmetic
//! and its derivatives are fused loops over a batch's rows.
//!
//! Buffers are step-major: row `t * batch + b` holds sequence b at step t, so that a step's rows
//! and the rows of steps 1..20 are contiguous ranges a product can take at once.

use crate::dataset::{GENERATED, INPUTS};
use crate::fused::{sigmoid, tanh};
use crate::matmul::{matmul, Matrix};
use crate::model::HIDDEN;
use crate::params::{LayerParams, Params, GATES};
use crate::trajectory::JOINTS;

/// Normalised training pairs as f32, sequence-major: `inputs` holds `input_steps` (1 for
/// one-to-many, 20 for sequence-to-sequence) rows of INPUTS per sequence, `targets` 20 rows of
/// JOINTS.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pairs {
    pub input_steps: usize,
    pub inputs: Vec<f32>,
    pub targets: Vec<f32>,
}

impl Pairs {
    pub fn len(&self) -> usize {
        self.targets.len() / (GENERATED * JOINTS)
    }

    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }
}

/// What one layer keeps from its forward pass for its backward pass, and its gradients there.
#[derive(Clone, Debug)]
struct Tape {
    /// W_hh h(t-1) per step (20 x batch x GATES), with b_hh added in its n part, the one part the
    /// backward pass reads.
    hp: Vec<f32>,
    /// r, z, n per step (20 x batch x GATES).
    gates: Vec<f32>,
    /// The state after each step (20 x batch x HIDDEN).
    h: Vec<f32>,
    /// The loss's gradient by the input projection and by `hp` (20 x batch x GATES).
    dxp: Vec<f32>,
    dhp: Vec<f32>,
    /// The gradient carried back into the previous step's state (batch x HIDDEN).
    dh_next: Vec<f32>,
    /// The state before the first step.
    zeros: Vec<f32>,
}

impl Tape {
    fn new(capacity: usize) -> Self {
        let (gates, states) = (GENERATED * capacity * GATES, GENERATED * capacity * HIDDEN);
        Self {
            hp: vec![0.0; gates],
            gates: vec![0.0; gates],
            h: vec![0.0; states],
            dxp: vec![0.0; gates],
            dhp: vec![0.0; gates],
            dh_next: vec![0.0; capacity * HIDDEN],
            zeros: vec![0.0; capacity * HIDDEN],
        }
    }
}

/// One thread's share of a mini-batch, with every buffer its passes need.
#[derive(Clone, Debug)]
pub struct Shard {
    capacity: usize,
    batch: usize,
    input_steps: usize,
    /// Step-major inputs (input_steps x batch x INPUTS) and targets (20 x batch x JOINTS).
    inputs: Vec<f32>,
    targets: Vec<f32>,
    xp1: Vec<f32>,
    xp2: Vec<f32>,
    layer1: Tape,
    layer2: Tape,
    /// The head's outputs, then the loss's gradient by them (20 x batch x JOINTS).
    y: Vec<f32>,
    /// The loss's gradient by layer 2's and layer 1's states through their outputs.
    dh2: Vec<f32>,
    dh1: Vec<f32>,
    /// Layer 1's input-projection gradient summed over the steps (one-to-many).
    dxp1_sum: Vec<f32>,
    pub gradients: Params,
}

impl Shard {
    /// Buffers for up to `capacity` sequences of `input_steps` input rows each.
    pub fn new(capacity: usize, input_steps: usize) -> Self {
        let (steps, capacity_rows) = (GENERATED, GENERATED * capacity);
        Self {
            capacity,
            batch: 0,
            input_steps,
            inputs: vec![0.0; input_steps * capacity * INPUTS],
            targets: vec![0.0; steps * capacity * JOINTS],
            xp1: vec![0.0; input_steps * capacity * GATES],
            xp2: vec![0.0; capacity_rows * GATES],
            layer1: Tape::new(capacity),
            layer2: Tape::new(capacity),
            y: vec![0.0; capacity_rows * JOINTS],
            dh2: vec![0.0; capacity_rows * HIDDEN],
            dh1: vec![0.0; capacity_rows * HIDDEN],
            dxp1_sum: vec![0.0; capacity * GATES],
            gradients: Params::zeros(),
        }
    }

    /// Copies the sequences `picks` of `pairs` in, step-major.
    ///
    /// # Panics
    /// With more picks than the shard holds or another number of input steps: a caller's bug.
    pub fn load(&mut self, pairs: &Pairs, picks: &[usize]) {
        assert!(picks.len() <= self.capacity && pairs.input_steps == self.input_steps);
        self.batch = picks.len();
        for (b, &pick) in picks.iter().enumerate() {
            for t in 0..self.input_steps {
                let from = (pick * self.input_steps + t) * INPUTS;
                let to = (t * self.batch + b) * INPUTS;
                self.inputs[to..to + INPUTS].copy_from_slice(&pairs.inputs[from..from + INPUTS]);
            }
            for t in 0..GENERATED {
                let from = (pick * GENERATED + t) * JOINTS;
                let to = (t * self.batch + b) * JOINTS;
                self.targets[to..to + JOINTS].copy_from_slice(&pairs.targets[from..from + JOINTS]);
            }
        }
    }

    /// The forward pass; returns the sum of squared errors over the loaded sequences.
    pub fn forward(&mut self, params: &Params) -> f64 {
        let (batch, input_rows) = (self.batch, self.input_steps * self.batch);
        project(&mut self.xp1, &self.inputs[..input_rows * INPUTS], input_rows, &params.layer1);
        layer_forward(&params.layer1, &self.xp1, self.input_steps > 1, &mut self.layer1, batch);
        let rows = GENERATED * batch;
        project(&mut self.xp2, &self.layer1.h[..rows * HIDDEN], rows, &params.layer2);
        layer_forward(&params.layer2, &self.xp2, true, &mut self.layer2, batch);
        let y = &mut self.y[..rows * JOINTS];
        y.chunks_exact_mut(JOINTS).for_each(|row| row.copy_from_slice(&params.head_b));
        let h2 = Matrix::new(&self.layer2.h, rows, HIDDEN);
        matmul(y, h2, Matrix::new(&params.head_w, JOINTS, HIDDEN).t(), true);
        y.iter().zip(&self.targets).map(|(y, t)| f64::from(y - t).powi(2)).sum()
    }

    /// The forward pass and the gradients of `loss_scale` times the summed squared error into
    /// [`Self::gradients`]; returns the sum of squared errors. The mean over a mini-batch of
    /// `n` sequences is `loss_scale = 1 / (n * 20 * JOINTS)`.
    pub fn loss_and_gradients(&mut self, params: &Params, loss_scale: f32) -> f64 {
        let sum = self.forward(params);
        let rows = GENERATED * self.batch;
        let dy = &mut self.y[..rows * JOINTS];
        dy.iter_mut().zip(&self.targets).for_each(|(y, t)| *y = 2.0 * loss_scale * (*y - t));
        self.head_backward(params);
        let batch = self.batch;
        layer_backward(&params.layer2, &mut self.layer2, &self.dh2, batch);
        weight_gradients(&self.layer2, &mut self.gradients.layer2, batch);
        let h1 = Matrix::new(&self.layer1.h, rows, HIDDEN);
        let dxp2 = Matrix::new(&self.layer2.dxp, rows, GATES);
        matmul(&mut self.gradients.layer2.w_ih, dxp2.t(), h1, false);
        matmul(&mut self.dh1, dxp2, Matrix::new(&params.layer2.w_ih, GATES, HIDDEN), false);
        layer_backward(&params.layer1, &mut self.layer1, &self.dh1, batch);
        weight_gradients(&self.layer1, &mut self.gradients.layer1, batch);
        self.input_weight_gradient();
        sum
    }

    /// The head's gradients, and the loss's gradient by layer 2's states into `dh2`.
    fn head_backward(&mut self, params: &Params) {
        let rows = GENERATED * self.batch;
        let dy = Matrix::new(&self.y, rows, JOINTS);
        matmul(&mut self.gradients.head_w, dy.t(), Matrix::new(&self.layer2.h, rows, HIDDEN), false);
        column_sums(&self.y[..rows * JOINTS], &mut self.gradients.head_b);
        matmul(&mut self.dh2, dy, Matrix::new(&params.head_w, JOINTS, HIDDEN), false);
    }

    /// Layer 1's input weights: one-to-many feeds the same input at every step, so its projection's
    /// gradient is summed over the steps first.
    fn input_weight_gradient(&mut self) {
        let (batch, step) = (self.batch, self.batch * GATES);
        let x = Matrix::new(&self.inputs, self.input_steps * batch, INPUTS);
        let w_ih = &mut self.gradients.layer1.w_ih;
        if self.input_steps > 1 {
            matmul(w_ih, Matrix::new(&self.layer1.dxp, GENERATED * batch, GATES).t(), x, false);
            return;
        }
        let sum = &mut self.dxp1_sum[..step];
        sum.copy_from_slice(&self.layer1.dxp[..step]);
        for t in 1..GENERATED {
            let dxp = &self.layer1.dxp[t * step..(t + 1) * step];
            sum.iter_mut().zip(dxp).for_each(|(s, d)| *s += d);
        }
        matmul(w_ih, Matrix::new(sum, batch, GATES).t(), x, false);
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The outputs of the last forward pass (20 x batch x JOINTS, step-major).
    pub fn outputs(&self) -> &[f32] {
        &self.y[..GENERATED * self.batch * JOINTS]
    }
}

/// `out = x W_ih^T` for `rows` rows of `x`; the gate loops add b_ih (a pass less over `out` than
/// filling it with the bias for the product to add to, and the same sums).
fn project(out: &mut [f32], x: &[f32], rows: usize, layer: &LayerParams) {
    let w_ih = Matrix::new(&layer.w_ih, GATES, layer.inputs());
    matmul(&mut out[..rows * GATES], Matrix::new(x, rows, layer.inputs()), w_ih.t(), false);
}

/// A layer over the 20 steps from its input projection `xp` (one step's rows, or each step's).
fn layer_forward(p: &LayerParams, xp: &[f32], xp_per_step: bool, tape: &mut Tape, batch: usize) {
    let (gate_rows, state_rows) = (batch * GATES, batch * HIDDEN);
    let biases = Biases { ih: fixed_gates(&p.b_ih), hh: fixed_gates(&p.b_hh) };
    for t in 0..GENERATED {
        let (before, from_t) = tape.h.split_at_mut(t * state_rows);
        let h_prev = if t == 0 { &tape.zeros[..state_rows] } else { &before[(t - 1) * state_rows..] };
        let hp = &mut tape.hp[t * gate_rows..(t + 1) * gate_rows];
        if t > 0 {
            matmul(hp, Matrix::new(h_prev, batch, HIDDEN), Matrix::new(&p.w_hh, GATES, HIDDEN).t(), false);
        } else {
            hp.fill(0.0);
        }
        let xp_t = if xp_per_step { &xp[t * gate_rows..(t + 1) * gate_rows] } else { &xp[..gate_rows] };
        let step = StepOut {
            gates: &mut tape.gates[t * gate_rows..(t + 1) * gate_rows],
            hp,
            h: &mut from_t[..state_rows],
        };
        gates_forward(xp_t, &biases, h_prev, step);
    }
}

/// A layer's two biases, added to its projections in the gate loops.
struct Biases<'a> {
    ih: &'a [f32; GATES],
    hh: &'a [f32; GATES],
}

/// What one step's forward pass writes: the gates and the state, and b_hh into hp's n part.
struct StepOut<'a> {
    gates: &'a mut [f32],
    hp: &'a mut [f32],
    h: &'a mut [f32],
}

/// PyTorch's GRU equations for each row: r and z from the sum of both projections, n = tanh(xp_n
/// + r hp_n), h = n + z (h_prev - n).
fn gates_forward(xp: &[f32], biases: &Biases, h_prev: &[f32], out: StepOut) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: `gates_forward_avx2` only needs AVX2, which the CPU was just found to have.
        return unsafe { gates_forward_avx2(xp, biases, h_prev, out) };
    }
    gates_forward_portable(xp, biases, h_prev, out);
}

/// The same loops compiled 8 lanes wide (the activations are most of a step's arithmetic outside
/// the matrix products, which `gemm` dispatches on its own).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn gates_forward_avx2(xp: &[f32], biases: &Biases, h_prev: &[f32], out: StepOut) {
    gates_forward_portable(xp, biases, h_prev, out);
}

#[inline(always)]
fn gates_forward_portable(xp: &[f32], biases: &Biases, h_prev: &[f32], out: StepOut) {
    let (b_x, b_p) = (split3(biases.ih), split3(biases.hh));
    let rows =
        xp.chunks_exact(GATES).zip(out.hp.chunks_exact_mut(GATES)).zip(out.gates.chunks_exact_mut(GATES));
    for (((x, p), g), (prev, h)) in rows.zip(h_prev.chunks_exact(HIDDEN).zip(out.h.chunks_exact_mut(HIDDEN)))
    {
        let (x, p, g, prev, h) = (split3(x), split3_mut(p), split3_mut(g), fixed(prev), fixed_mut(h));
        let (g_r, g_z, g_n) = g;
        for i in 0..HIDDEN {
            g_r[i] = sigmoid((x.0[i] + b_x.0[i]) + (p.0[i] + b_p.0[i]));
            g_z[i] = sigmoid((x.1[i] + b_x.1[i]) + (p.1[i] + b_p.1[i]));
        }
        for i in 0..HIDDEN {
            p.2[i] += b_p.2[i];
            g_n[i] = tanh((x.2[i] + b_x.2[i]) + g_r[i] * p.2[i]);
            h[i] = g_n[i] + g_z[i] * (prev[i] - g_n[i]);
        }
    }
}

/// # Panics
/// On a slice of another length: biases and the rows cut from gate buffers hold GATES values.
fn fixed_gates(values: &[f32]) -> &[f32; GATES] {
    values.try_into().expect("GATES values")
}

fn fixed_gates_mut(values: &mut [f32]) -> &mut [f32; GATES] {
    values.try_into().expect("GATES values")
}

/// A row of GATES as its r, z and n parts, sized so that loops over them need no bounds checks
/// and vectorise.
#[inline(always)]
fn split3(row: &[f32]) -> (&[f32; HIDDEN], &[f32; HIDDEN], &[f32; HIDDEN]) {
    let (r, rest) = row.split_at(HIDDEN);
    let (z, n) = rest.split_at(HIDDEN);
    (fixed(r), fixed(z), fixed(n))
}

#[inline(always)]
fn split3_mut(row: &mut [f32]) -> (&mut [f32; HIDDEN], &mut [f32; HIDDEN], &mut [f32; HIDDEN]) {
    let (r, rest) = row.split_at_mut(HIDDEN);
    let (z, n) = rest.split_at_mut(HIDDEN);
    (fixed_mut(r), fixed_mut(z), fixed_mut(n))
}

/// # Panics
/// On a slice of another length: the callers cut rows of exactly HIDDEN.
#[inline(always)]
fn fixed(values: &[f32]) -> &[f32; HIDDEN] {
    values.try_into().expect("a row of HIDDEN values")
}

#[inline(always)]
fn fixed_mut(values: &mut [f32]) -> &mut [f32; HIDDEN] {
    values.try_into().expect("a row of HIDDEN values")
}

/// Back through a layer's 20 steps from `dh_out`, the loss's gradient by each step's state
/// through what reads it above; fills the tape's `dxp` and `dhp`.
fn layer_backward(p: &LayerParams, tape: &mut Tape, dh_out: &[f32], batch: usize) {
    let (gate_rows, state_rows) = (batch * GATES, batch * HIDDEN);
    let dh_next = &mut tape.dh_next[..state_rows];
    dh_next.fill(0.0);
    for t in (0..GENERATED).rev() {
        let h_prev =
            if t == 0 { &tape.zeros[..state_rows] } else { &tape.h[(t - 1) * state_rows..t * state_rows] };
        let gates = t * gate_rows..(t + 1) * gate_rows;
        let dhp = &mut tape.dhp[gates.clone()];
        let step = StepTape { gates: &tape.gates[gates.clone()], hp: &tape.hp[gates.clone()], h_prev };
        gates_backward(
            &dh_out[t * state_rows..(t + 1) * state_rows],
            dh_next,
            &step,
            &mut tape.dxp[gates],
            dhp,
        );
        if t > 0 {
            matmul(dh_next, Matrix::new(dhp, batch, GATES), Matrix::new(&p.w_hh, GATES, HIDDEN), true);
        }
    }
}

/// What one step's backward pass reads from the forward pass.
struct StepTape<'a> {
    gates: &'a [f32],
    hp: &'a [f32],
    h_prev: &'a [f32],
}

/// The derivatives of [`gates_forward`] for each row. `dh_next` comes in as the gradient by the
/// state from the next step and leaves as the direct part of the gradient by `h_prev` (z dh); the
/// caller adds the part through W_hh.
fn gates_backward(dh_out: &[f32], dh_next: &mut [f32], step: &StepTape, dxp: &mut [f32], dhp: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: `gates_backward_avx2` only needs AVX2, which the CPU was just found to have.
        return unsafe { gates_backward_avx2(dh_out, dh_next, step, dxp, dhp) };
    }
    gates_backward_portable(dh_out, dh_next, step, dxp, dhp);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn gates_backward_avx2(
    dh_out: &[f32],
    dh_next: &mut [f32],
    step: &StepTape,
    dxp: &mut [f32],
    dhp: &mut [f32],
) {
    gates_backward_portable(dh_out, dh_next, step, dxp, dhp);
}

#[inline(always)]
fn gates_backward_portable(
    dh_out: &[f32],
    dh_next: &mut [f32],
    step: &StepTape,
    dxp: &mut [f32],
    dhp: &mut [f32],
) {
    let tape =
        step.gates.chunks_exact(GATES).zip(step.hp.chunks_exact(GATES)).zip(step.h_prev.chunks_exact(HIDDEN));
    let grads = dxp.chunks_exact_mut(GATES).zip(dhp.chunks_exact_mut(GATES));
    let states = dh_out.chunks_exact(HIDDEN).zip(dh_next.chunks_exact_mut(HIDDEN));
    for (((g, p), prev), ((dx, dp), (out, next))) in tape.zip(grads.zip(states)) {
        let ((r, z, n), (_, _, p_n), prev) = (split3(g), split3(p), fixed(prev));
        let ((dx_r, dx_z, dx_n), (dp_r, dp_z, dp_n)) = (split3_mut(dx), split3_mut(dp));
        let (out, next) = (fixed(out), fixed_mut(next));
        for i in 0..HIDDEN {
            let dh = out[i] + next[i];
            let da_n = dh * (1.0 - z[i]) * (1.0 - n[i] * n[i]);
            let da_r = da_n * p_n[i] * r[i] * (1.0 - r[i]);
            let da_z = dh * (prev[i] - n[i]) * z[i] * (1.0 - z[i]);
            (dx_r[i], dx_z[i], dx_n[i]) = (da_r, da_z, da_n);
            (dp_r[i], dp_z[i], dp_n[i]) = (da_r, da_z, da_n * r[i]);
            next[i] = dh * z[i];
        }
    }
}

/// A layer's recurrent weights and both biases from its tape: W_hh's gradient sums dhp(t)^T
/// h(t-1) over steps 1..20 (step 0's previous state is zero), one product over all of them.
fn weight_gradients(tape: &Tape, grads: &mut LayerParams, batch: usize) {
    let rows = GENERATED * batch;
    let later = Matrix::new(&tape.dhp[batch * GATES..rows * GATES], rows - batch, GATES);
    matmul(&mut grads.w_hh, later.t(), Matrix::new(&tape.h, rows - batch, HIDDEN), false);
    bias_gradients(&tape.dxp[..rows * GATES], &tape.dhp[..rows * GATES], grads);
}

/// Both biases' gradients, the column sums of `dxp` and `dhp`. Their r and z parts hold the same
/// values, so those columns are summed once.
fn bias_gradients(dxp: &[f32], dhp: &[f32], grads: &mut LayerParams) {
    let (b_hh, b_ih_n) = (fixed_gates_mut(&mut grads.b_hh), &mut [0.0; HIDDEN]);
    b_hh.fill(0.0);
    for (x, p) in dxp.chunks_exact(GATES).zip(dhp.chunks_exact(GATES)) {
        add_row(b_hh, fixed_gates(p));
        add_row(b_ih_n, fixed(&x[2 * HIDDEN..]));
    }
    grads.b_ih[..2 * HIDDEN].copy_from_slice(&b_hh[..2 * HIDDEN]);
    grads.b_ih[2 * HIDDEN..].copy_from_slice(b_ih_n);
}

#[inline(always)]
fn add_row<const N: usize>(sums: &mut [f32; N], row: &[f32; N]) {
    sums.iter_mut().zip(row).for_each(|(s, v)| *s += v);
}

/// `out[j]` = the sum of column j of the row-major `values`, `out.len()` columns wide.
fn column_sums(values: &[f32], out: &mut [f32]) {
    out.fill(0.0);
    for row in values.chunks_exact(out.len()) {
        out.iter_mut().zip(row).for_each(|(o, v)| *o += v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::augment::SplitMix;

    const ROWS: usize = 37;

    type Forward = fn(&[f32], &Biases, &[f32], StepOut);
    type Backward = fn(&[f32], &mut [f32], &StepTape, &mut [f32], &mut [f32]);

    /// Values over [-scale, scale], wide enough at 60 to reach `exp`'s clamps.
    fn values(count: usize, scale: f64, rng: &mut SplitMix) -> Vec<f32> {
        (0..count).map(|_| ((rng.uniform() * 2.0 - 1.0) * scale) as f32).collect()
    }

    fn bits(values: &[f32]) -> Vec<u32> {
        values.iter().map(|v| v.to_bits()).collect()
    }

    /// A step's inputs to both gate loops.
    struct Inputs {
        b_ih: Vec<f32>,
        b_hh: Vec<f32>,
        xp: Vec<f32>,
        hp: Vec<f32>,
        h_prev: Vec<f32>,
        dh_out: Vec<f32>,
    }

    impl Inputs {
        fn new(rng: &mut SplitMix) -> Self {
            Self {
                b_ih: values(GATES, 1.0, rng),
                b_hh: values(GATES, 1.0, rng),
                xp: values(ROWS * GATES, 60.0, rng),
                hp: values(ROWS * GATES, 4.0, rng),
                h_prev: values(ROWS * HIDDEN, 1.0, rng),
                dh_out: values(ROWS * HIDDEN, 1.0, rng),
            }
        }

        /// The forward loop's gates, hp and state.
        fn forward(&self, run: Forward) -> [Vec<f32>; 3] {
            let biases = Biases { ih: fixed_gates(&self.b_ih), hh: fixed_gates(&self.b_hh) };
            let (mut gates, mut hp, mut h) =
                (vec![0.0; ROWS * GATES], self.hp.clone(), vec![0.0; ROWS * HIDDEN]);
            run(&self.xp, &biases, &self.h_prev, StepOut { gates: &mut gates, hp: &mut hp, h: &mut h });
            [gates, hp, h]
        }

        /// The backward loop's dh_next, dxp and dhp on what `forward` kept.
        fn backward(&self, kept: &[Vec<f32>; 3], run: Backward) -> [Vec<f32>; 3] {
            let step = StepTape { gates: &kept[0], hp: &kept[1], h_prev: &self.h_prev };
            let (mut next, mut dxp, mut dhp) =
                (self.dh_out.clone(), vec![0.0; ROWS * GATES], vec![0.0; ROWS * GATES]);
            run(&self.dh_out, &mut next, &step, &mut dxp, &mut dhp);
            [next, dxp, dhp]
        }
    }

    /// Both gate loops on the AVX2 path (where the CPU has it) and on the baseline one.
    #[test]
    fn the_gate_loops_give_the_same_bits_at_every_vector_width() {
        let inputs = Inputs::new(&mut SplitMix(5));
        let (wide, portable) = (inputs.forward(gates_forward), inputs.forward(gates_forward_portable));
        assert_eq!(wide.each_ref().map(|v| bits(v)), portable.each_ref().map(|v| bits(v)), "forward");
        let wide_back = inputs.backward(&wide, gates_backward);
        let portable_back = inputs.backward(&wide, gates_backward_portable);
        assert_eq!(
            wide_back.each_ref().map(|v| bits(v)),
            portable_back.each_ref().map(|v| bits(v)),
            "backward"
        );
    }
}
