//! The running pipelines of this user, so that taps, `record` and `ps` find a graph without flags
//! (as `ros2 topic list` and `dora list` do). Each launcher writes one file, `<pid>.json`, into the
//! registry folder when its rendezvous listens, rewrites it when a node starts or exits, and
//! removes it when the run ends. A file whose launcher is gone (killed by SIGKILL, say) is ignored
//! and removed by the next reader.
//!
//! The folder is `$GRASPFLOW_RUNTIME_DIR` when set, else `$XDG_RUNTIME_DIR/graspflow`, else
//! `<temp>/graspflow-<uid>`; a folder it creates is owner-only.

use nix::sys::signal::kill;
use nix::unistd::Pid;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One running pipeline, as its launcher registered it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunningPipeline {
    pub name: String,
    pub prefix: String,
    /// The pipeline file (or `<built-in>/NAME.yaml`), and the overrides it was started with.
    pub file: PathBuf,
    pub overrides: Vec<String>,
    /// `--host`, when the launcher runs one host's part of the graph.
    pub host: Option<String>,
    /// Where its zenoh rendezvous listens: what taps connect to.
    pub endpoints: Vec<String>,
    pub iceoryx2: graspflow_transport::Iceoryx2Config,
    /// The launcher's process.
    pub pid: u32,
    pub started_unix_nanos: u64,
    pub run_dir: PathBuf,
    pub nodes: Vec<RunningNode>,
}

/// One node of a running pipeline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunningNode {
    pub id: String,
    pub program: String,
    /// Its process now; `None` while it waits to be restarted or after it exited.
    pub pid: Option<u32>,
    pub starts: u32,
    /// When its current process started.
    pub started_unix_nanos: Option<u64>,
    /// `running`, `restarting`, `finished` or `failed`, with the last exit status when it exited.
    pub state: String,
}

impl RunningNode {
    pub fn restarts(&self) -> u32 {
        self.starts.saturating_sub(1)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RegistryError {
    #[error("the registry of running pipelines {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("prefix {prefix:?} is taken by pipeline {name:?} (launcher pid {pid}, registered in {file}): two graphs with one prefix would share their topics; stop it or give this run another `bus.prefix`")]
    PrefixInUse { prefix: String, name: String, pid: u32, file: PathBuf },
}

/// The folder of registered pipelines.
pub fn registry_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("GRASPFLOW_RUNTIME_DIR") {
        return PathBuf::from(dir);
    }
    if let Some(dir) = std::env::var_os("XDG_RUNTIME_DIR").filter(|d| Path::new(d).is_dir()) {
        return PathBuf::from(dir).join("graspflow");
    }
    std::env::temp_dir().join(format!("graspflow-{}", nix::unistd::getuid()))
}

/// Every pipeline whose launcher is alive, oldest first.
pub fn running() -> Vec<RunningPipeline> {
    running_in(&registry_dir())
}

pub fn running_in(dir: &Path) -> Vec<RunningPipeline> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut found: Vec<RunningPipeline> = entries
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|e| e == "json"))
        .filter_map(|path| read_live(&path))
        .collect();
    found.sort_by_key(|p| (p.started_unix_nanos, p.pid));
    found
}

/// The entry at `path` if its launcher still runs; a dead launcher's file is removed.
fn read_live(path: &Path) -> Option<RunningPipeline> {
    let pid: i32 = path.file_stem()?.to_str()?.parse().ok()?;
    if !alive(pid) {
        let _ = std::fs::remove_file(path);
        return None;
    }
    serde_json::from_slice(&std::fs::read(path).ok()?).ok()
}

fn alive(pid: i32) -> bool {
    // EPERM means the process exists but belongs to someone else: still alive.
    !matches!(kill(Pid::from_raw(pid), None), Err(nix::errno::Errno::ESRCH))
}

/// Fails if a live pipeline of the same host already uses `prefix`.
pub fn check_prefix_free(dir: &Path, prefix: &str, host: Option<&str>) -> Result<(), RegistryError> {
    match running_in(dir).into_iter().find(|o| o.prefix == prefix && o.host.as_deref() == host) {
        Some(other) => {
            let file = dir.join(format!("{}.json", other.pid));
            Err(RegistryError::PrefixInUse { prefix: other.prefix, name: other.name, pid: other.pid, file })
        }
        None => Ok(()),
    }
}

/// A launcher's own entry: written on creation and on every [`Registration::update`], removed
/// on drop.
#[derive(Debug)]
pub struct Registration {
    path: PathBuf,
    pub entry: RunningPipeline,
}

impl Registration {
    /// Registers `entry`, unless a live pipeline of the same host already uses its prefix.
    pub fn create(dir: &Path, entry: RunningPipeline) -> Result<Self, RegistryError> {
        let io = |source| RegistryError::Io { path: dir.to_path_buf(), source };
        create_private_dir(dir).map_err(io)?;
        check_prefix_free(dir, &entry.prefix, entry.host.as_deref())?;
        let registration = Self { path: dir.join(format!("{}.json", entry.pid)), entry };
        registration.update()?;
        Ok(registration)
    }

    /// Writes the entry (again, after its nodes changed), atomically.
    pub fn update(&self) -> Result<(), RegistryError> {
        let io = |source| RegistryError::Io { path: self.path.clone(), source };
        let text = serde_json::to_vec_pretty(&self.entry).map_err(|e| io(e.into()))?;
        let partial = self.path.with_extension("json.partial");
        std::fs::write(&partial, text).map_err(io)?;
        std::fs::rename(&partial, &self.path).map_err(io)
    }
}

impl Drop for Registration {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Makes the folder owner-only when it creates it; an existing folder is left as it is.
fn create_private_dir(dir: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::DirBuilderExt;
    std::fs::DirBuilder::new().recursive(true).mode(0o700).create(dir)
}

/// Nanoseconds since the Unix epoch, now.
pub fn now_unix_nanos() -> u64 {
    let since_epoch = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    u64::try_from(since_epoch.as_nanos()).unwrap_or(u64::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(prefix: &str, host: Option<&str>) -> RunningPipeline {
        RunningPipeline {
            name: "test".into(),
            prefix: prefix.into(),
            file: PathBuf::from("test.yaml"),
            overrides: Vec::new(),
            host: host.map(String::from),
            endpoints: vec!["tcp/127.0.0.1:1".into()],
            iceoryx2: Default::default(),
            pid: std::process::id(),
            started_unix_nanos: now_unix_nanos(),
            run_dir: PathBuf::from("runs"),
            nodes: Vec::new(),
        }
    }

    #[test]
    fn a_live_entry_takes_its_prefix_on_its_host_only_and_goes_on_drop() {
        let dir = std::env::temp_dir().join(format!("gf-test-registry-{}", std::process::id()));
        let registration = Registration::create(&dir, entry("taken", None)).expect("register");
        assert_eq!(running_in(&dir), vec![registration.entry.clone()]);
        let err = check_prefix_free(&dir, "taken", None).expect_err("taken");
        assert!(err.to_string().contains("is taken by pipeline \"test\""), "{err}");
        assert!(check_prefix_free(&dir, "taken", Some("robot")).is_ok(), "another host's part");
        assert!(check_prefix_free(&dir, "free", None).is_ok());
        drop(registration);
        assert!(running_in(&dir).is_empty(), "the entry goes with its registration");
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}
