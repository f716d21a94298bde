//! What a certificates folder (`graspflow certs init`) holds besides the files themselves: which of
//! its identities are hosts and which is the operator, so that the launcher can derive the access
//! control without being told again.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file, in the certificates folder, that names its identities.
pub const IDENTITIES_FILE: &str = "identities.json";

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Identities {
    pub hosts: Vec<String>,
    pub operator: Option<String>,
}

impl Identities {
    /// Reads `dir/identities.json`; the error names the file.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let path = dir.join(IDENTITIES_FILE);
        let text = std::fs::read_to_string(&path).map_err(|err| {
            format!("{}: {err} (make the folder with `graspflow certs init`)", path.display())
        })?;
        serde_json::from_str(&text).map_err(|err| format!("{}: {err}", path.display()))
    }
}
