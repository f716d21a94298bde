//! The arm selector: an RBF-kernel SVM (linfa-svm) on normalised {Cx, Cy, HeadPitch, HeadYaw},
//! true for the left arm. linfa's Gaussian kernel is exp(-|x - x'|^2 / eps), so eps = 1 / gamma.

use crate::normalise::MinMax;
use graspflow_robot::Arm;
use linfa::prelude::*;
use linfa_svm::Svm;
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SvmConfig {
    pub c: f64,
    pub gamma: f64,
}

impl Default for SvmConfig {
    fn default() -> Self {
        Self { c: 100.0, gamma: 0.1 }
    }
}

#[derive(Debug, thiserror::Error)]
#[error("training the SVM (C = {c}, gamma = {gamma}): {message}")]
pub struct SvmError {
    pub c: f64,
    pub gamma: f64,
    pub message: String,
}

#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct SvmLoadError {
    pub path: String,
    pub message: String,
}

#[derive(Debug, Serialize, Deserialize)]
pub struct ArmSelector {
    pub config: SvmConfig,
    pub norm: MinMax,
    svm: Svm<f64, bool>,
}

fn matrix(norm: &MinMax, features: &[[f64; 4]]) -> Array2<f64> {
    Array2::from_shape_fn((features.len(), 4), |(row, column)| norm.apply(column, features[row][column]))
}

impl ArmSelector {
    pub fn train(features: &[[f64; 4]], arms: &[Arm], config: SvmConfig) -> Result<Self, SvmError> {
        let fail = |message: String| SvmError { c: config.c, gamma: config.gamma, message };
        if features.is_empty() || features.len() != arms.len() {
            return Err(fail(format!("{} feature rows for {} labels", features.len(), arms.len())));
        }
        let norm = MinMax::fit(features.iter().map(|f| f.as_slice()));
        let labels: Array1<bool> = arms.iter().map(|arm| *arm == Arm::Left).collect();
        let dataset = Dataset::new(matrix(&norm, features), labels);
        let svm = Svm::<f64, bool>::params()
            .pos_neg_weights(config.c, config.c)
            .gaussian_kernel(1.0 / config.gamma)
            .fit(&dataset)
            .map_err(|err| fail(err.to_string()))?;
        Ok(Self { config, norm, svm })
    }

    pub fn choose(&self, features: &[f64; 4]) -> Arm {
        self.choose_all(std::slice::from_ref(features)).into_iter().next().unwrap_or(Arm::Left)
    }

    pub fn choose_all(&self, features: &[[f64; 4]]) -> Vec<Arm> {
        let predicted = self.svm.predict(&matrix(&self.norm, features));
        predicted.iter().map(|left| if *left { Arm::Left } else { Arm::Right }).collect()
    }

    /// Signed distance-like score to the decision boundary: positive for the right arm.
    pub fn decision_value(&self, features: &[f64; 4]) -> f64 {
        let row = Array1::from_iter((0..4).map(|column| self.norm.apply(column, features[column])));
        self.svm.rho - self.svm.weighted_sum(&row)
    }

    /// Reads `svm.json` as `graspflow train` writes it.
    pub fn load(path: &std::path::Path) -> Result<Self, SvmLoadError> {
        let fail = |message: String| SvmLoadError { path: path.display().to_string(), message };
        let text = std::fs::read_to_string(path).map_err(|err| fail(err.to_string()))?;
        serde_json::from_str(&text).map_err(|err| fail(err.to_string()))
    }

    /// The share of `arms` chosen right.
    pub fn accuracy(&self, features: &[[f64; 4]], arms: &[Arm]) -> f64 {
        let chosen = self.choose_all(features);
        let right = chosen.iter().zip(arms).filter(|(a, b)| a == b).count();
        right as f64 / arms.len().max(1) as f64
    }
}
