//! The data files every graspflow binary ships with: Pepper's robot description
//! (`models/pepper/pepper.urdf`) and the default model of the simulated Pepper
//! (`models/pepper-sim`: the arm selector and the two arms' trajectory generators), and the
//! qiBullet world program (`libraries/qibullet/`, which the `qibullet` node runs). They are
//! embedded in the binary, so a `graspflow` from `cargo install --path .` or copied anywhere runs
//! the main job without the checkout.
//!
//! A program that is not told a path (a node's `urdf` or `model` parameter) asks for the default,
//! which is looked for in this order:
//! 1. `$GRASPFLOW_DATA/<relative path>`, when `GRASPFLOW_DATA` is set (an error if it is set and the
//!    file is not there: the user asked for that folder);
//! 2. the installed data folder, `<folder of the executable>/../share/graspflow/<relative path>`
//!    (where a package manager would put them);
//! 3. the embedded copy, written once into `$XDG_CACHE_HOME/graspflow/data-<version>-<hash>/`
//!    (else `~/.cache/graspflow/...`), a folder named by the content's hash, so binaries of
//!    different builds never share a stale copy.

use std::path::{Path, PathBuf};

/// One embedded file: its path relative to a data folder, and its bytes.
type Embedded = (&'static str, &'static [u8]);

const URDF: Embedded = ("models/pepper/pepper.urdf", include_bytes!("../../../models/pepper/pepper.urdf"));

/// The files of `models/pepper-sim` that running the graph needs (not the comparison networks,
/// the dataset or the report, which `graspflow eval` reads from a model folder on disk).
const MODEL: &[Embedded] = &[
    ("models/pepper-sim/svm.json", include_bytes!("../../../models/pepper-sim/svm.json")),
    ("models/pepper-sim/gru_left.json", include_bytes!("../../../models/pepper-sim/gru_left.json")),
    (
        "models/pepper-sim/gru_left.safetensors",
        include_bytes!("../../../models/pepper-sim/gru_left.safetensors"),
    ),
    ("models/pepper-sim/gru_right.json", include_bytes!("../../../models/pepper-sim/gru_right.json")),
    (
        "models/pepper-sim/gru_right.safetensors",
        include_bytes!("../../../models/pepper-sim/gru_right.safetensors"),
    ),
];

const MODEL_DIR: &str = "models/pepper-sim";

/// qiBullet's world program with what it imports (its recipe, the NAOqi sidecar's checks) and the
/// URDF whose joint limits it enforces, laid out as in the checkout.
const QIBULLET_WORLD: &str = "libraries/qibullet/graspflow_qibullet.py";
const QIBULLET: &[Embedded] = &[
    (QIBULLET_WORLD, include_bytes!("../../qibullet/graspflow_qibullet.py")),
    ("libraries/qibullet/grasp_recipe.py", include_bytes!("../../qibullet/grasp_recipe.py")),
    ("libraries/naoqi/naoqi/graspflow_naoqi.py", include_bytes!("../../naoqi/naoqi/graspflow_naoqi.py")),
    URDF,
];

/// DejaVu Sans (its licence beside it in `libraries/assets/fonts/`), for the figures programs draw.
pub const DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The environment variable naming a data folder that overrides the shipped defaults.
pub const DATA_ENV: &str = "GRASPFLOW_DATA";

#[derive(Debug, thiserror::Error)]
pub enum AssetError {
    #[error("{DATA_ENV}={dir}: {path} is not there (unset {DATA_ENV} to use the shipped default)")]
    MissingInDataDir { dir: PathBuf, path: PathBuf },
    #[error("writing the shipped default {path}: {source}")]
    Extract { path: PathBuf, source: std::io::Error },
}

/// Pepper's robot description (URDF).
pub fn pepper_urdf() -> Result<PathBuf, AssetError> {
    locate(URDF.0, &[URDF])
}

/// The default model folder of the simulated Pepper.
pub fn pepper_sim_model() -> Result<PathBuf, AssetError> {
    locate(MODEL_DIR, MODEL)
}

/// qiBullet's world program (`graspflow_qibullet.py`), run by the qibullet node.
pub fn qibullet_world() -> Result<PathBuf, AssetError> {
    locate(QIBULLET_WORLD, QIBULLET)
}

fn locate(relative: &str, files: &[Embedded]) -> Result<PathBuf, AssetError> {
    if let Some(dir) = std::env::var_os(DATA_ENV).map(PathBuf::from) {
        let path = dir.join(relative);
        return if path.exists() { Ok(path) } else { Err(AssetError::MissingInDataDir { dir, path }) };
    }
    if let Some(path) = installed_dir().map(|dir| dir.join(relative)).filter(|p| p.exists()) {
        return Ok(path);
    }
    let root = cache_dir().join(format!("data-{}-{:016x}", env!("CARGO_PKG_VERSION"), content_hash()));
    for (path, bytes) in files {
        extract(&root.join(path), bytes)?;
    }
    Ok(root.join(relative))
}

fn installed_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    Some(exe.parent()?.parent()?.join("share/graspflow"))
}

fn cache_dir() -> PathBuf {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".cache")));
    match base {
        Some(base) => base.join("graspflow"),
        None => std::env::temp_dir().join(format!("graspflow-cache-{}", uid())),
    }
}

fn uid() -> u32 {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata("/proc/self").map(|m| m.uid()).unwrap_or(0)
}

/// FNV-1a over every embedded file's path and bytes.
fn content_hash() -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for (path, bytes) in std::iter::once(&URDF).chain(MODEL).chain(QIBULLET) {
        for byte in path.as_bytes().iter().chain(bytes.iter()) {
            hash = (hash ^ u64::from(*byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    hash
}

/// Writes `bytes` to `path` unless it already holds them; through a temporary file and a
/// rename, so processes starting at once never read a half-written file.
fn extract(path: &Path, bytes: &[u8]) -> Result<(), AssetError> {
    if std::fs::read(path).is_ok_and(|on_disk| on_disk == bytes) {
        return Ok(());
    }
    let fail = |source| AssetError::Extract { path: path.to_path_buf(), source };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    let partial = path.with_extension(format!("partial-{}", std::process::id()));
    std::fs::write(&partial, bytes).map_err(fail)?;
    std::fs::rename(&partial, path).map_err(fail)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extraction_writes_each_file_once_and_mends_a_damaged_one() {
        let dir = std::env::temp_dir().join(format!("gf-test-assets-{}", std::process::id()));
        let path = dir.join("models/pepper/pepper.urdf");
        extract(&path, URDF.1).expect("first extraction");
        std::fs::write(&path, b"damaged").expect("damage it");
        extract(&path, URDF.1).expect("second extraction");
        assert_eq!(std::fs::read(&path).expect("read back"), URDF.1);
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}
