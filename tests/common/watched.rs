//! A `graspflow run` whose output lines a test reads as they come, interrupted (SIGINT, then
//! waited for) when the test ends, also when it fails.

use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

pub struct Watched {
    child: Child,
    lines: Receiver<String>,
    deadline: Duration,
}

impl Watched {
    /// Starts `command` with its stdout and stderr read line by line.
    pub fn spawn(mut command: Command, deadline: Duration) -> Watched {
        let mut child =
            command.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("start graspflow run");
        let (tx, rx) = channel();
        let streams: [Box<dyn Read + Send>; 2] =
            [Box::new(child.stdout.take().expect("stdout")), Box::new(child.stderr.take().expect("stderr"))];
        for stream in streams {
            let tx = tx.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stream).lines().map_while(Result::ok) {
                    let _ = tx.send(line);
                }
            });
        }
        Watched { child, lines: rx, deadline }
    }

    /// The next line that holds `needle`, passing over the others; `None` past the deadline.
    pub fn next_line(&self, needle: &str) -> Option<String> {
        let until = Instant::now() + self.deadline;
        while let Some(left) = until.checked_duration_since(Instant::now()) {
            let line = self.lines.recv_timeout(left).ok()?;
            if line.contains(needle) {
                return Some(line);
            }
        }
        None
    }

    /// Waits for the process to end by itself, then hands back its exit and the lines not read yet.
    pub fn wait(&mut self) -> (ExitStatus, Vec<String>) {
        let until = Instant::now() + self.deadline;
        let status = loop {
            if let Some(status) = self.child.try_wait().expect("wait") {
                break status;
            }
            assert!(Instant::now() < until, "graspflow run did not end within {:?}", self.deadline);
            std::thread::sleep(Duration::from_millis(100));
        };
        // The readers finish once the pipes close.
        let rest = std::iter::from_fn(|| self.lines.recv_timeout(Duration::from_secs(5)).ok()).collect();
        (status, rest)
    }
}

impl Drop for Watched {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_some() {
            return;
        }
        let _ = Command::new("kill").args(["-INT", &self.child.id().to_string()]).status();
        let until = Instant::now() + self.deadline;
        while self.child.try_wait().ok().flatten().is_none() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

/// The pid a launcher line names ("started node=camera pid=4520").
pub fn pid_in(line: &str) -> Option<i32> {
    line.rsplit("pid=").next().and_then(|pid| pid.trim().parse().ok())
}
