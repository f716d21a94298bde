//! When the nodes of a launch are ready: each writes a mark (`Context::ready`, at the latest its
//! first look at whether it should stop: its model loaded, its ports open), and the nodes with
//! `start: after-ready` start once every other node of the host has one.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Where node `id` of a run marks that it is ready.
pub(crate) fn ready_path(run_dir: &Path, id: &str) -> PathBuf {
    run_dir.join(format!("{id}.ready"))
}

/// One node the gate waits for.
pub(crate) struct Waited<'a> {
    pub id: &'a str,
    pub mark: &'a Path,
    /// It exited cleanly, so it will not say more.
    pub finished: bool,
}

/// What [`ReadyGate::check`] found.
#[derive(Debug, PartialEq)]
pub(crate) enum Gate {
    /// Still waiting, within the timeout.
    Waiting,
    /// Every waited node is ready (or finished): the held nodes may start.
    Open { after: Duration },
    /// The timeout passed with these nodes not ready.
    TimedOut { not_ready: Vec<String>, after: Duration },
    /// Opened before.
    Done,
}

pub(crate) struct ReadyGate {
    launched: Instant,
    timeout: Duration,
    opened: bool,
    /// When each node was first seen ready, after the launch.
    ready_after: Vec<(String, Duration)>,
}

impl ReadyGate {
    pub fn new(timeout: Duration) -> Self {
        Self { launched: Instant::now(), timeout, opened: false, ready_after: Vec::new() }
    }

    pub fn check(&mut self, waited: &[Waited]) -> Gate {
        if self.opened {
            return Gate::Done;
        }
        let after = self.launched.elapsed();
        for node in waited.iter().filter(|n| n.mark.exists()) {
            if self.ready_after.iter().all(|(id, _)| id != node.id) {
                self.ready_after.push((node.id.to_string(), after));
            }
        }
        let not_ready: Vec<String> = waited
            .iter()
            .filter(|n| !n.finished && self.ready_after.iter().all(|(id, _)| id != n.id))
            .map(|n| n.id.to_string())
            .collect();
        if not_ready.is_empty() {
            self.opened = true;
            return Gate::Open { after };
        }
        if after >= self.timeout {
            return Gate::TimedOut { not_ready, after };
        }
        Gate::Waiting
    }

    pub fn is_open(&self) -> bool {
        self.opened
    }

    /// The node that said it was ready last, and when.
    pub fn slowest(&self) -> Option<&(String, Duration)> {
        self.ready_after.iter().max_by_key(|(_, after)| *after)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gate_opens_when_every_node_is_ready_or_finished_and_names_the_late_ones() {
        let dir = std::env::temp_dir().join(format!("graspflow-ready-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch folder");
        let (a, b) = (ready_path(&dir, "a"), ready_path(&dir, "b"));
        let waited = |finished_b| {
            vec![
                Waited { id: "a", mark: &a, finished: false },
                Waited { id: "b", mark: &b, finished: finished_b },
            ]
        };
        let mut gate = ReadyGate::new(Duration::ZERO);
        std::fs::write(&a, b"").expect("mark");
        match gate.check(&waited(false)) {
            Gate::TimedOut { not_ready, .. } => assert_eq!(not_ready, ["b"]),
            other => panic!("expected a timeout naming b, got {other:?}"),
        }
        assert!(matches!(gate.check(&waited(true)), Gate::Open { .. }));
        assert_eq!(gate.check(&waited(true)), Gate::Done);
        assert_eq!(gate.slowest().map(|(id, _)| id.as_str()), Some("a"));
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}
