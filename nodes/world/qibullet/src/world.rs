//! The qiBullet world process (`libraries/qibullet/graspflow_qibullet.py`, run by the qiBullet
//! set-up's Python) and its world socket: one JSON line per request and reply.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How the set-up is run, named in every error about a missing qiBullet.
pub const SETUP_COMMAND: &str = "bash libraries/qibullet/setup.sh --accept-softbank-licence";
const REPLY_TIMEOUT: Duration = Duration::from_secs(10);

#[derive(Debug, thiserror::Error)]
pub enum WorldStartError {
    #[error("no qiBullet Python at {python}: run `{SETUP_COMMAND}` (it installs qibullet 1.4.6 and pybullet 3.2.7, and SoftBank's meshes once you accept their licence)")]
    NoPython { python: PathBuf },
    #[error("cannot start {python} {script}: {cause}")]
    Spawn { python: PathBuf, script: PathBuf, cause: String },
    #[error("the qiBullet world exited ({status}) before it listened: {stderr}")]
    Exited { status: String, stderr: String },
    #[error("the qiBullet world did not listen on {socket} within {secs} s")]
    NotListening { socket: PathBuf, secs: u64 },
}

#[derive(Debug, thiserror::Error)]
pub enum WorldRequestError {
    #[error("qiBullet world: {op}: {cause}")]
    Io { op: &'static str, cause: String },
    #[error("qiBullet world: {op} refused: {message}")]
    Refused { op: &'static str, message: String },
}

/// Where the world process is and how it is started.
#[derive(Clone, Debug)]
pub struct WorldLaunch {
    pub python: PathBuf,
    pub script: PathBuf,
    pub sidecar: PathBuf,
    pub world_socket: PathBuf,
    pub seed: u64,
    pub startup_secs: u64,
}

/// The running world process; killed when dropped.
#[derive(Debug)]
pub struct WorldProcess {
    child: Child,
}

impl Drop for WorldProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl WorldLaunch {
    /// Starts the process and waits until both its sockets take connections.
    pub fn start(&self) -> Result<(WorldProcess, WorldClient), WorldStartError> {
        if !self.python.is_file() {
            return Err(WorldStartError::NoPython { python: self.python.clone() });
        }
        let child = Command::new(&self.python)
            .arg(&self.script)
            .args(["--sidecar", &display(&self.sidecar), "--world", &display(&self.world_socket)])
            .args(["--seed", &self.seed.to_string()])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| WorldStartError::Spawn {
                python: self.python.clone(),
                script: self.script.clone(),
                cause: e.to_string(),
            })?;
        let mut process = WorldProcess { child };
        let client = self.wait_listening(&mut process)?;
        Ok((process, client))
    }

    fn wait_listening(&self, process: &mut WorldProcess) -> Result<WorldClient, WorldStartError> {
        let deadline = Instant::now() + Duration::from_secs(self.startup_secs);
        while Instant::now() < deadline {
            if let Ok(Some(status)) = process.child.try_wait() {
                let mut stderr = String::new();
                if let Some(mut pipe) = process.child.stderr.take() {
                    let _ = pipe.read_to_string(&mut stderr);
                }
                return Err(WorldStartError::Exited {
                    status: status.to_string(),
                    stderr: stderr.trim().into(),
                });
            }
            if UnixStream::connect(&self.sidecar).is_ok() {
                if let Ok(client) = WorldClient::connect(&self.world_socket) {
                    return Ok(client);
                }
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        Err(WorldStartError::NotListening { socket: self.world_socket.clone(), secs: self.startup_secs })
    }
}

fn display(path: &Path) -> String {
    path.display().to_string()
}

/// The world socket's client.
#[derive(Debug)]
pub struct WorldClient {
    writer: UnixStream,
    reader: BufReader<UnixStream>,
}

impl WorldClient {
    pub fn connect(path: &Path) -> std::io::Result<Self> {
        let stream = UnixStream::connect(path)?;
        stream.set_read_timeout(Some(REPLY_TIMEOUT))?;
        Ok(Self { reader: BufReader::new(stream.try_clone()?), writer: stream })
    }

    /// One request, its reply (`ok` true) or why not.
    pub fn request(&mut self, op: &'static str, mut request: Value) -> Result<Value, WorldRequestError> {
        request["op"] = json!(op);
        let io = |cause: String| WorldRequestError::Io { op, cause };
        self.writer.write_all((request.to_string() + "\n").as_bytes()).map_err(|e| io(e.to_string()))?;
        let mut line = String::new();
        match self.reader.read_line(&mut line) {
            Ok(0) => return Err(io("the world closed the connection".into())),
            Ok(_) => {}
            Err(e) => return Err(io(e.to_string())),
        }
        let reply: Value = serde_json::from_str(&line).map_err(|e| io(format!("bad reply: {e}")))?;
        if reply["ok"] == true {
            Ok(reply)
        } else {
            let message = reply["error"].as_str().unwrap_or("no reason given").to_string();
            Err(WorldRequestError::Refused { op, message })
        }
    }
}
