//! What a recording's `graspflow` metadata says produced it: the pipeline, the version, the git
//! revision of the pipeline's folder, and the exact model (a hash of its files) each node loads.

use crate::graph::{Executable, Graph};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What the metadata takes from the program running the graph rather than from the graph.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Provenance {
    /// The version of the executable that hosts the built-in programs.
    pub version: String,
    pub default_model: Option<DefaultModel>,
}

/// The model folder built-in programs load when a node gives no `model` parameter.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DefaultModel {
    pub dir: PathBuf,
    /// The programs that load it.
    pub programs: Vec<String>,
}

impl Provenance {
    /// The metadata entries for a recording of `graph`.
    pub fn metadata(&self, graph: &Graph) -> BTreeMap<String, String> {
        let mut entries = BTreeMap::from([
            ("pipeline".to_string(), graph.file.display().to_string()),
            ("pipeline_name".to_string(), graph.name.clone()),
            ("graspflow_version".to_string(), self.version.clone()),
            ("git_revision".to_string(), git_revision(&graph.file)),
        ]);
        for node in &graph.nodes {
            if let Some(model) = self.model_of(&node.executable, &node.params) {
                entries.insert(format!("model.{}", node.id), describe_model(&model));
            }
        }
        entries
    }

    /// The model folder a node loads: its `model` parameter, or the default its program loads.
    fn model_of(
        &self,
        executable: &Executable,
        params: &serde_json::Map<String, serde_json::Value>,
    ) -> Option<PathBuf> {
        if let Some(model) = params.get("model").and_then(|v| v.as_str()) {
            return Some(PathBuf::from(model));
        }
        let Executable::Builtin(program) = executable else { return None };
        let default = self.default_model.as_ref()?;
        default.programs.contains(program).then(|| default.dir.clone())
    }
}

fn git_revision(file: &Path) -> String {
    let dir = file.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let git = |args: &[&str]| {
        let out = std::process::Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
        out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
    };
    match (git(&["rev-parse", "HEAD"]), git(&["status", "--porcelain", "--untracked-files=no"])) {
        (Some(rev), Some(changes)) if !changes.is_empty() => format!("{rev} (with uncommitted changes)"),
        (Some(rev), _) => rev,
        _ => "unknown (not in a git checkout)".into(),
    }
}

/// The model folder and a hash of its weight files, so a recording names the exact model.
fn describe_model(dir: &Path) -> String {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| entries.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| p.extension().is_some_and(|e| e == "safetensors" || e == "json"));
    files.sort();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for file in &files {
        for byte in std::fs::read(file).unwrap_or_default() {
            hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{} (fnv64 {hash:016x} over {} files)", dir.display(), files.len())
}
