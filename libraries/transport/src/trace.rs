//! The hop trace: every typed publisher and subscriber of a [`crate::Bus`] notes, for messages
//! that carry a camera frame's stamp ([`Message::trace_stamp`]), when the node published them
//! and when it took them from its queue, on the host's monotonic clock. A thread sends the
//! notes in batches ([`TraceEvents`]) on [`TRACE_TOPIC`] every [`FLUSH_INTERVAL`], off the
//! nodes' own path, and once more when the bus closes.
//!
//! The notes and the clock live here; the thread that sends them over a publisher lives apart
//! (`trace_sender`), so that publishers can note without this module needing them back.

use graspflow_schemas::graspflow_msgs::TraceEvents;
use graspflow_schemas::Message;
use std::sync::{Mutex, PoisonError};
use std::time::Duration;

/// The topic the trace batches travel on (zenoh), under the bus prefix.
pub const TRACE_TOPIC: &str = "/graspflow/trace";

/// How often a node sends what it noted.
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(100);

/// One process's notes, shared by its publishers and subscribers.
#[derive(Debug)]
pub(crate) struct Tracer {
    pending: Mutex<TraceEvents>,
}

impl Tracer {
    /// Notes of the process `node`, on this boot's clock.
    pub(crate) fn new(node: &str) -> Self {
        let events = TraceEvents { node: node.to_owned(), clock_id: clock_id(), ..Default::default() };
        Self { pending: Mutex::new(events) }
    }

    /// Notes one event of `message` on `topic` at `monotonic` (nanoseconds), if the message
    /// carries a frame's stamp.
    pub(crate) fn note<T: Message>(&self, topic: &str, message: &T, kind: u8, monotonic: i64) {
        if let Some(stamp_nanos) = message.trace_stamp() {
            self.note_stamp(topic, stamp_nanos, kind, monotonic);
        }
    }

    /// Notes one event on `topic` of a message that came from the frame stamped `stamp_nanos`.
    pub(crate) fn note_stamp(&self, topic: &str, stamp_nanos: i64, kind: u8, monotonic: i64) {
        let mut pending = self.pending.lock().unwrap_or_else(PoisonError::into_inner);
        pending.topics.push(topic.to_owned());
        pending.stamp_nanos.push(stamp_nanos);
        pending.kinds.push(kind);
        pending.monotonic_nanos.push(monotonic);
    }

    /// What was noted since the last call, leaving the node and clock in place.
    pub(crate) fn take(&self) -> TraceEvents {
        let mut pending = self.pending.lock().unwrap_or_else(PoisonError::into_inner);
        let empty = TraceEvents {
            node: pending.node.clone(),
            clock_id: pending.clock_id.clone(),
            ..Default::default()
        };
        std::mem::replace(&mut *pending, empty)
    }
}

/// CLOCK_MONOTONIC in nanoseconds: one clock for every process of a host.
pub fn monotonic_nanos() -> i64 {
    nix::time::clock_gettime(nix::time::ClockId::CLOCK_MONOTONIC)
        .map(|t| t.tv_sec() * 1_000_000_000 + t.tv_nsec())
        .unwrap_or(0)
}

/// This boot's id (Linux): two events' monotonic times compare only when their ids are equal.
pub fn clock_id() -> String {
    std::fs::read_to_string("/proc/sys/kernel/random/boot_id")
        .map(|id| id.trim().to_owned())
        .unwrap_or_else(|_| format!("pid-{}", std::process::id()))
}
