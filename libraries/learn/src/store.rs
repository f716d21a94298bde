//! Trained models on disk: per arm, `gru_<arm>.safetensors` (the weights) beside `gru_<arm>.json`
//! (architecture, normalisation statistics, training settings and report), and `svm.json`.

use crate::augment::Perturbation;
use crate::dataset::{GENERATED, INPUTS};
use crate::fused::{FusedGru, WeightsError};
use crate::model::{Mode, HIDDEN};
use crate::normalise::MinMax;
use crate::train::{Trained, TrainingReport};
use crate::trajectory::{Point, JOINTS, POINTS};
use graspflow_robot::Arm;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Architecture {
    pub inputs: usize,
    pub gru_layers: usize,
    pub hidden: usize,
    pub outputs: usize,
    pub generated_points: usize,
    /// `one_to_many` (the first point's input at every step) or `sequence_to_sequence`.
    pub mode: Mode,
}

impl Architecture {
    pub fn with_mode(mode: Mode) -> Self {
        Self { mode, ..Self::default() }
    }
}

impl Default for Architecture {
    fn default() -> Self {
        let mode = Mode::OneToMany;
        Self {
            inputs: INPUTS,
            gru_layers: 2,
            hidden: HIDDEN,
            outputs: JOINTS,
            generated_points: GENERATED,
            mode,
        }
    }
}

/// The card format this version writes and reads: 2 added the validation, the schedule and
/// early stopping to `training`.
pub const CARD_FORMAT: u32 = 2;

/// Everything but the weights.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelCard {
    /// [`CARD_FORMAT`] when written.
    pub format: u32,
    pub arm: Arm,
    pub architecture: Architecture,
    pub joint_names: Vec<String>,
    pub input_norm: MinMax,
    pub output_norm: MinMax,
    pub perturbation: Perturbation,
    pub training: TrainingReport,
}

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {message}")]
    Io { path: PathBuf, message: String },
    #[error("{path}: {source}")]
    Weights { path: PathBuf, source: WeightsError },
    #[error("{path}: the model is a {found}; graspflow runs {expected}")]
    Architecture { path: PathBuf, found: String, expected: String },
    #[error(
        "{path}: field \"format\" is {found}, graspflow reads model format {expected}: train the model again \
         (`graspflow train --out {}`)",
        path.parent().map_or_else(|| ".".into(), |dir| dir.display().to_string())
    )]
    Format { path: PathBuf, found: String, expected: u32 },
}

fn arm_name(arm: Arm) -> &'static str {
    if arm == Arm::Left {
        "left"
    } else {
        "right"
    }
}

/// The shipped default model for the simulated Pepper (`models/pepper-sim`), found as
/// `graspflow-assets` says.
pub fn default_model_dir() -> Result<PathBuf, graspflow_assets::AssetError> {
    graspflow_assets::pepper_sim_model()
}

/// The arm selector's file in a model folder.
pub fn svm_path(dir: &Path) -> PathBuf {
    dir.join("svm.json")
}

pub fn weights_path(dir: &Path, arm: Arm) -> PathBuf {
    dir.join(format!("gru_{}.safetensors", arm_name(arm)))
}

pub fn card_path(dir: &Path, arm: Arm) -> PathBuf {
    dir.join(format!("gru_{}.json", arm_name(arm)))
}

fn io(path: &Path) -> impl Fn(String) -> StoreError + '_ {
    move |message| StoreError::Io { path: path.to_path_buf(), message }
}

/// Writes a trained network and its card.
pub fn save(dir: &Path, trained: &Trained, card: &ModelCard) -> Result<(), StoreError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir)(e.to_string()))?;
    let weights = weights_path(dir, card.arm);
    trained.vars.save(&weights).map_err(|e| io(&weights)(e.to_string()))?;
    let card_file = card_path(dir, card.arm);
    let text = serde_json::to_string_pretty(card).map_err(|e| io(&card_file)(e.to_string()))?;
    std::fs::write(&card_file, text + "\n").map_err(|e| io(&card_file)(e.to_string()))
}

/// A trajectory generator ready for inference.
#[derive(Clone, Debug)]
pub struct TrajectoryModel {
    pub card: ModelCard,
    fused: FusedGru,
}

/// A card's JSON, its `format` checked first so that an older model is refused for what it is,
/// not for the first field this version added.
fn parse_card(path: &Path, text: &str) -> Result<ModelCard, StoreError> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| io(path)(e.to_string()))?;
    let format = value.get("format");
    if format.and_then(serde_json::Value::as_u64) != Some(u64::from(CARD_FORMAT)) {
        let found = format.map_or_else(|| "missing (format 1)".to_string(), |f| f.to_string());
        return Err(StoreError::Format { path: path.to_path_buf(), found, expected: CARD_FORMAT });
    }
    serde_json::from_value(value).map_err(|e| io(path)(e.to_string()))
}

impl TrajectoryModel {
    pub fn load(dir: &Path, arm: Arm) -> Result<Self, StoreError> {
        let card_file = card_path(dir, arm);
        let text = std::fs::read_to_string(&card_file).map_err(|e| io(&card_file)(e.to_string()))?;
        let card = parse_card(&card_file, &text)?;
        let expected = Architecture::with_mode(card.architecture.mode);
        if card.architecture != expected {
            let found = format!("{:?}", card.architecture);
            let expected = format!("{expected:?}");
            return Err(StoreError::Architecture { path: card_file, found, expected });
        }
        let weights = weights_path(dir, arm);
        let tensors = candle_core::safetensors::load(&weights, &candle_core::Device::Cpu)
            .map_err(|e| io(&weights)(e.to_string()))?;
        let fused = FusedGru::from_tensors(&tensors)
            .map_err(|source| StoreError::Weights { path: weights, source })?;
        Ok(Self { card, fused })
    }

    pub fn from_trained(trained: &Trained, card: ModelCard) -> Result<Self, WeightsError> {
        let data =
            trained.vars.data().lock().map_err(|_| WeightsError::Missing("variable map poisoned".into()))?;
        let tensors = data.iter().map(|(name, var)| (name.clone(), var.as_tensor().clone())).collect();
        Ok(Self { card, fused: FusedGru::from_tensors(&tensors)? })
    }

    /// The 21-point trajectory from `start` for a mark seen at `features` {Cx, Cy, Hp, Hy}: `start`
    /// itself, then the 20 generated points, de-normalised as the network gave them (nothing is
    /// bounded here: whoever moves an arm checks them).
    pub fn generate(&self, features: &[f64; 4], start: &Point) -> [Point; POINTS] {
        self.generate_flagged(features, start).0
    }

    /// [`Self::generate`], and how many generated joint values fell outside the range the network
    /// was trained on: a model that does that often is extrapolating, which callers report.
    pub fn generate_flagged(&self, features: &[f64; 4], start: &Point) -> ([Point; POINTS], usize) {
        let (input_norm, output_norm) = (&self.card.input_norm, &self.card.output_norm);
        let normalised = |point: &Point| -> [f32; INPUTS] {
            let raw = |i: usize| if i < features.len() { features[i] } else { point[i - features.len()] };
            std::array::from_fn(|i| input_norm.apply(i, raw(i)) as f32)
        };
        let denormalised = |output: &[f32; JOINTS]| -> Point {
            std::array::from_fn(|j| output_norm.invert(j, f64::from(output[j])))
        };
        // The sequence-to-sequence network feeds its output back in: kept inside the trained range
        // there, as it was trained.
        let fed_back = |output: &[f32; JOINTS]| -> Point {
            std::array::from_fn(|j| output_norm.invert_within(j, f64::from(output[j])))
        };
        let first = normalised(start);
        let generated = match self.card.architecture.mode {
            Mode::OneToMany => self.fused.forward(&first),
            Mode::SequenceToSequence => self.fused.run(&first, |output| normalised(&fed_back(output))),
        };
        let clamped = generated
            .iter()
            .flat_map(|output| output.iter().enumerate())
            .filter(|(j, v)| {
                let raw = output_norm.invert(*j, f64::from(**v));
                raw != output_norm.invert_within(*j, f64::from(**v))
            })
            .count();
        let points = std::array::from_fn(|k| if k == 0 { *start } else { denormalised(&generated[k - 1]) });
        (points, clamped)
    }
}
