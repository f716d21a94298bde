//! Counters every subscriber keeps, so that loss and bad input are never silent.

use std::sync::atomic::{AtomicU64, Ordering};

/// A snapshot of one subscriber's counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SubscriberStats {
    /// Samples handed to the caller.
    pub received: u64,
    /// Samples lost: queue overflow, or gaps in a publisher's sequence numbers.
    pub dropped: u64,
    /// Samples whose payload did not decode.
    pub malformed: u64,
    /// Samples of another message type, or without a wire header.
    pub wrong_type: u64,
    /// Samples larger than the topic's limit.
    pub oversized: u64,
}

#[derive(Debug, Default)]
pub(crate) struct Counters {
    pub received: AtomicU64,
    pub dropped: AtomicU64,
    pub malformed: AtomicU64,
    pub wrong_type: AtomicU64,
    pub oversized: AtomicU64,
}

impl Counters {
    pub fn add(counter: &AtomicU64, n: u64) {
        counter.fetch_add(n, Ordering::Relaxed);
    }

    pub fn snapshot(&self) -> SubscriberStats {
        let get = |c: &AtomicU64| c.load(Ordering::Relaxed);
        SubscriberStats {
            received: get(&self.received),
            dropped: get(&self.dropped),
            malformed: get(&self.malformed),
            wrong_type: get(&self.wrong_type),
            oversized: get(&self.oversized),
        }
    }
}
