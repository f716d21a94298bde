//! One node's OS process: started in its own process group (so a terminal's Ctrl-C reaches
//! only the launcher, which stops the nodes in order), its output prefixed with its id on
//! standard output and copied to its log file.

use crate::graph::{Executable, GraphNode};
use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;
use std::fs::File;
use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex, PoisonError};

#[derive(Debug)]
pub(crate) struct NodeProcess {
    child: Child,
}

/// Starts `node` with its spec file; `graspflow` is the executable hosting built-in programs.
pub(crate) fn spawn(
    node: &GraphNode,
    graspflow: &Path,
    spec: &Path,
    log: &Arc<Mutex<File>>,
    width: usize,
) -> std::io::Result<NodeProcess> {
    let mut command = match &node.executable {
        Executable::Builtin(program) => {
            let mut command = Command::new(graspflow);
            command.args(["node", program]);
            command
        }
        Executable::Path(path) => Command::new(path),
    };
    command.arg("--spec").arg(spec).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    command.process_group(0);
    let mut child = command.spawn()?;
    let prefix = format!("{:>width$} | ", node.id);
    if let Some(out) = child.stdout.take() {
        copy_lines(out, prefix.clone(), Arc::clone(log));
    }
    if let Some(err) = child.stderr.take() {
        copy_lines(err, prefix, Arc::clone(log));
    }
    Ok(NodeProcess { child })
}

fn copy_lines(stream: impl Read + Send + 'static, prefix: String, log: Arc<Mutex<File>>) {
    std::thread::spawn(move || {
        for line in BufReader::new(stream).lines().map_while(Result::ok) {
            println!("{prefix}{line}");
            let mut file = log.lock().unwrap_or_else(PoisonError::into_inner);
            let _ = writeln!(file, "{line}");
        }
    });
}

impl NodeProcess {
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    pub fn try_wait(&mut self) -> Option<ExitStatus> {
        self.child.try_wait().ok().flatten()
    }

    pub fn signal(&self, signal: Signal) {
        if let Ok(pid) = i32::try_from(self.child.id()) {
            let _ = kill(Pid::from_raw(pid), signal);
        }
    }

    pub fn wait(&mut self) -> Option<ExitStatus> {
        self.child.wait().ok()
    }
}
