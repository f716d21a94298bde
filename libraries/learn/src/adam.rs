//! Adam (Kingma and Ba), written out over [`Params`]: the same update as candle's `AdamW` with no
//! weight decay and PyTorch's `Adam`, with their defaults (beta1 0.9, beta2 0.999, eps 1e-8).

use crate::params::Params;

#[derive(Clone, Debug)]
pub struct Adam {
    m: Params,
    v: Params,
    step: i32,
}

const BETA1: f64 = 0.9;
const BETA2: f64 = 0.999;
const EPS: f32 = 1e-8;

impl Default for Adam {
    fn default() -> Self {
        Self { m: Params::zeros(), v: Params::zeros(), step: 0 }
    }
}

impl Adam {
    /// One update of `params` by `gradients` at `learning_rate`.
    pub fn step(&mut self, params: &mut Params, gradients: &Params, learning_rate: f64, weight_decay: f64) {
        self.step += 1;
        let scale_m = (1.0 / (1.0 - BETA1.powi(self.step))) as f32;
        let scale_v = (1.0 / (1.0 - BETA2.powi(self.step))) as f32;
        let (beta1, beta2, lr) = (BETA1 as f32, BETA2 as f32, learning_rate as f32);
        let keep = (1.0 - learning_rate * weight_decay) as f32;
        let tensors = params
            .slices_mut()
            .into_iter()
            .zip(gradients.slices())
            .zip(self.m.slices_mut())
            .zip(self.v.slices_mut());
        for (((theta, g), m), v) in tensors {
            for (((theta, g), m), v) in theta.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
                *m = *m * beta1 + g * (1.0 - beta1);
                *v = *v * beta2 + g * g * (1.0 - beta2);
                *theta = *theta * keep - lr * (*m * scale_m) / ((*v * scale_v).sqrt() + EPS);
            }
        }
    }
}
