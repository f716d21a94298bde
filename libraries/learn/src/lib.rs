//! Learning from demonstration, after the paper's sections 3 to 5.
//!
//! - [`trajectory`]: the cubic polynomial of equations 1 to 3, 21 points uniformly in time.
//! - [`augment`]: 243 initial states around each demonstrated one ({-0.2, 0, +0.2} rad on the five
//!   arm joints), or seeded uniform ones.
//! - [`dataset`]: samples {Cx, Cy, Hp, Hy} with their demonstrated arm and states; GRU training
//!   pairs; splits by image and by table position.
//! - [`normalise`]: min-max to [0, 1], saved with the model.
//! - [`model`]: 2 GRU layers of 40 and a linear layer of 6 (candle's `GruNet`, the reference),
//!   one-to-many or sequence-to-sequence; [`fused`]: the same forward pass on plain arrays for the
//!   online node.
//! - [`train`]: Adam on MSE with a cosine schedule, validation, early stopping and model selection,
//!   run by the hand-written loop: [`params`], [`matmul`] (the `gemm` crate), [`bptt`] (forward and
//!   backward through time), [`trainer`] (a batch over threads) and [`adam`].
//! - [`svm`]: the arm selector, an RBF SVM (linfa-svm, C = 100, gamma = 0.1).
//! - [`store`]: safetensors weights plus a JSON card per arm.

pub mod adam;
pub mod augment;
pub mod bptt;
pub mod dataset;
pub mod fused;
pub mod matmul;
pub mod model;
pub mod normalise;
pub mod params;
pub mod store;
pub mod svm;
pub mod train;
pub mod trainer;
pub mod trajectory;
