//! A model folder's demonstrations file (`dataset.json`), the names of its comparison
//! sub-folders, and the JSON files in it.

use graspflow_learn::dataset::Sample;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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

#[derive(Debug, thiserror::Error)]
pub enum JsonError {
    #[error("reading {}: {cause}", path.display())]
    Read { path: PathBuf, cause: std::io::Error },
    #[error("parsing {}: {cause}", path.display())]
    Parse { path: PathBuf, cause: serde_json::Error },
    #[error("encoding {}: {cause}", path.display())]
    Encode { path: PathBuf, cause: serde_json::Error },
    #[error("writing {}: {cause}", path.display())]
    Write { path: PathBuf, cause: std::io::Error },
}

pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), JsonError> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|cause| JsonError::Encode { path: path.to_path_buf(), cause })?;
    std::fs::write(path, text + "\n").map_err(|cause| JsonError::Write { path: path.to_path_buf(), cause })
}

pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, JsonError> {
    let text =
        std::fs::read_to_string(path).map_err(|cause| JsonError::Read { path: path.to_path_buf(), cause })?;
    serde_json::from_str(&text).map_err(|cause| JsonError::Parse { path: path.to_path_buf(), cause })
}
