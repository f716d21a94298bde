//! What a certificates folder (`graspflow certs init`) holds besides the files themselves: which of
//! its identities are hosts and which is the operator, so that the launcher can derive the access
//! control without being told again.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file, in the certificates folder, that names its identities.
pub const IDENTITIES_FILE: &str = "identities.json";

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Identities {
    pub hosts: Vec<String>,
    pub operator: Option<String>,
}

/// The identities file could not be read; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum IdentitiesReadError {
    #[error("{path}: {cause} (make the folder with `graspflow certs init`)")]
    Read { path: PathBuf, cause: std::io::Error },
    #[error("{path}: {cause}")]
    Parse { path: PathBuf, cause: serde_json::Error },
}

impl Identities {
    /// Reads `dir/identities.json`.
    pub fn read(dir: &Path) -> Result<Self, IdentitiesReadError> {
        let path = dir.join(IDENTITIES_FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|cause| IdentitiesReadError::Read { path: path.clone(), cause })?;
        serde_json::from_str(&text).map_err(|cause| IdentitiesReadError::Parse { path, cause })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_identities_file_names_it_and_the_command_that_makes_it() {
        let dir = std::env::temp_dir().join("graspflow-test-no-such-certs-folder");
        let err = Identities::read(&dir).expect_err("no folder");
        let text = err.to_string();
        assert!(matches!(err, IdentitiesReadError::Read { .. }), "{text}");
        assert!(text.contains(IDENTITIES_FILE) && text.contains("graspflow certs init"), "{text}");
    }
}
