//! Node processes started from this binary, and how they are stopped.

use anyhow::{Context as _, Result};
use nix::sys::signal::{kill, Signal};
use nix::unistd::Pid;
use std::path::Path;
use std::process::{Command, ExitStatus};
use std::time::{Duration, Instant};

#[derive(Debug)]
pub struct Child {
    program: String,
    process: std::process::Child,
}

/// Starts `graspflow node <program> --spec <spec>` as its own process.
pub fn spawn_node(program: &str, spec: &Path) -> Result<Child> {
    let exe = std::env::current_exe().context("locating the graspflow executable")?;
    let process = Command::new(exe)
        .args(["node", program, "--spec"])
        .arg(spec)
        .stdin(std::process::Stdio::null())
        .spawn()
        .with_context(|| format!("starting node program {program}"))?;
    Ok(Child { program: program.to_string(), process })
}

impl Child {
    pub fn program(&self) -> &str {
        &self.program
    }

    /// SIGTERM, then SIGKILL if the process has not exited after `grace`.
    pub fn terminate(&mut self, grace: Duration) -> Result<ExitStatus> {
        let pid = Pid::from_raw(i32::try_from(self.process.id()).context("pid out of range")?);
        let _ = kill(pid, Signal::SIGTERM);
        let deadline = Instant::now() + grace;
        while Instant::now() < deadline {
            if let Some(status) = self.process.try_wait()? {
                return Ok(status);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        self.process.kill().ok();
        Ok(self.process.wait()?)
    }
}

impl Drop for Child {
    fn drop(&mut self) {
        if matches!(self.process.try_wait(), Ok(None)) {
            let _ = self.process.kill();
            let _ = self.process.wait();
        }
    }
}
