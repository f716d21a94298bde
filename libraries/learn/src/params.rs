//! The network's variables as plain arrays, in candle's (and PyTorch's) names and layouts, for
//! the hand-written training loop: the same struct holds weights, gradients and Adam's moments.

use crate::dataset::INPUTS;
use crate::model::HIDDEN;
use crate::trajectory::JOINTS;
use candle_core::{Device, Tensor};
use candle_nn::VarMap;

/// The three gates' rows (r, z, n) of one layer.
pub const GATES: usize = 3 * HIDDEN;

/// One GRU layer: `w_ih` GATES x inputs, `w_hh` GATES x HIDDEN (row-major), the two biases.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerParams {
    pub w_ih: Vec<f32>,
    pub w_hh: Vec<f32>,
    pub b_ih: Vec<f32>,
    pub b_hh: Vec<f32>,
}

impl LayerParams {
    fn zeros(inputs: usize) -> Self {
        Self {
            w_ih: vec![0.0; GATES * inputs],
            w_hh: vec![0.0; GATES * HIDDEN],
            b_ih: vec![0.0; GATES],
            b_hh: vec![0.0; GATES],
        }
    }

    pub fn inputs(&self) -> usize {
        self.w_ih.len() / GATES
    }
}

/// Every variable of [`crate::model::GruNet`]; `head_w` is JOINTS x HIDDEN.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub layer1: LayerParams,
    pub layer2: LayerParams,
    pub head_w: Vec<f32>,
    pub head_b: Vec<f32>,
}

/// The variables' names in the order of [`Params::slices`], with their shapes.
pub const NAMES: [(&str, usize, usize); 10] = [
    ("layer1.weight_ih_l0", GATES, INPUTS),
    ("layer1.weight_hh_l0", GATES, HIDDEN),
    ("layer1.bias_ih_l0", GATES, 1),
    ("layer1.bias_hh_l0", GATES, 1),
    ("layer2.weight_ih_l0", GATES, HIDDEN),
    ("layer2.weight_hh_l0", GATES, HIDDEN),
    ("layer2.bias_ih_l0", GATES, 1),
    ("layer2.bias_hh_l0", GATES, 1),
    ("head.weight", JOINTS, HIDDEN),
    ("head.bias", JOINTS, 1),
];

impl Params {
    pub fn zeros() -> Self {
        Self {
            layer1: LayerParams::zeros(INPUTS),
            layer2: LayerParams::zeros(HIDDEN),
            head_w: vec![0.0; JOINTS * HIDDEN],
            head_b: vec![0.0; JOINTS],
        }
    }

    /// The variables in the order of [`NAMES`].
    pub fn slices(&self) -> [&[f32]; 10] {
        let (a, b) = (&self.layer1, &self.layer2);
        [&a.w_ih, &a.w_hh, &a.b_ih, &a.b_hh, &b.w_ih, &b.w_hh, &b.b_ih, &b.b_hh, &self.head_w, &self.head_b]
    }

    pub fn slices_mut(&mut self) -> [&mut [f32]; 10] {
        let (a, b) = (&mut self.layer1, &mut self.layer2);
        [
            &mut a.w_ih,
            &mut a.w_hh,
            &mut a.b_ih,
            &mut a.b_hh,
            &mut b.w_ih,
            &mut b.w_hh,
            &mut b.b_ih,
            &mut b.b_hh,
            &mut self.head_w,
            &mut self.head_b,
        ]
    }

    /// Sets every value to zero, keeping the allocations.
    pub fn clear(&mut self) {
        self.slices_mut().into_iter().for_each(|s| s.fill(0.0));
    }

    /// `self += other`, value by value.
    pub fn add(&mut self, other: &Params) {
        for (mine, theirs) in self.slices_mut().into_iter().zip(other.slices()) {
            mine.iter_mut().zip(theirs).for_each(|(a, b)| *a += b);
        }
    }

    /// The values of the variables of `vars` (a [`crate::model::GruNet`]'s).
    pub fn from_vars(vars: &VarMap) -> candle_core::Result<Self> {
        let data = vars.data().lock().map_err(|_| candle_core::Error::Msg("variable map poisoned".into()))?;
        let mut params = Self::zeros();
        for (slot, (name, _, _)) in params.slices_mut().into_iter().zip(NAMES) {
            let var = data.get(name).ok_or_else(|| candle_core::Error::Msg(format!("no variable {name}")))?;
            let values = var.as_tensor().flatten_all()?.to_vec1::<f32>()?;
            if values.len() != slot.len() {
                return Err(candle_core::Error::Msg(format!("{name} has {} values", values.len())));
            }
            slot.copy_from_slice(&values);
        }
        Ok(params)
    }

    /// Writes these values into the variables of `vars`.
    pub fn write_to(&self, vars: &mut VarMap) -> candle_core::Result<()> {
        for (values, (name, rows, columns)) in self.slices().into_iter().zip(NAMES) {
            let shape: Vec<usize> = if columns == 1 { vec![rows] } else { vec![rows, columns] };
            vars.set_one(name, Tensor::from_slice(values, shape, &Device::Cpu)?)?;
        }
        Ok(())
    }
}
