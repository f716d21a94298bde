//! `graspflow collect`, `train` and `eval`: the paper's learning and its evaluation on
//! demonstrations collected from the simulated Pepper (the scripted demonstrator, the rendered
//! camera and the detector: (Cx, Cy) are detected, not taken from ground truth), either straight
//! from the simulator or from a demonstrations recording (`demos`).
//!
//! A model folder holds the arm selector (`svm.json`), the two arms' generators (`gru_*`), the
//! demonstrations with their splits (`dataset.json`) and, for the paper's comparisons, the same
//! networks trained on the un-augmented data (`original/`), sequence-to-sequence (`seq2seq/`) and
//! without the held-out table positions (`heldout_positions/`). `eval` writes `metrics.json` and,
//! with `--report`, the figures and `report.md`.

mod collect;
mod demos;
mod eval;
mod plots;
mod report;
mod train;

pub use collect::collect_cmd;
pub use eval::eval_cmd;
pub use train::{add_comparisons_cmd, train_cmd, TrainArgs};

use anyhow::{Context as _, Result};
use graspflow_learn::dataset::Sample;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The demonstrations a model was trained on, and which were held out.
#[derive(Debug, Serialize, Deserialize)]
pub struct DatasetFile {
    pub source: String,
    pub images: usize,
    pub missed_detections: usize,
    pub seed: u64,
    pub samples: Vec<Sample>,
    pub train: Vec<usize>,
    pub test: Vec<usize>,
    /// The split of `heldout_positions/`: every image of these table positions held out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heldout_positions: Option<PositionSplit>,
}

#[derive(Debug, Serialize, Deserialize)]
pub struct PositionSplit {
    pub positions: Vec<usize>,
    pub train: Vec<usize>,
    pub test: Vec<usize>,
}

/// Sub-folders of a model folder with the comparison networks.
pub const ORIGINAL_DIR: &str = "original";
pub const SEQ2SEQ_DIR: &str = "seq2seq";
pub const HELDOUT_DIR: &str = "heldout_positions";

/// A bar on standard error for a long step; it draws only on a terminal, so logs stay clean.
fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let style = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, eta {eta})",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    indicatif::ProgressBar::new(len).with_style(style).with_prefix(what.to_string())
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}
