//! The bounded queue between zenoh's delivery threads and a subscriber. Pushing never blocks
//! (blocking zenoh's thread stalls the whole session); a full queue drops its oldest sample,
//! which the subscriber then counts as a gap in the sequence numbers.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::Instant;

/// What arrived: a payload with its wire header bytes, or only the size of one too large to keep.
#[derive(Debug)]
pub(crate) enum Delivery {
    Sample { header: Option<Vec<u8>>, payload: Vec<u8> },
    Oversized { header: Option<Vec<u8>>, len: usize },
}

#[derive(Debug)]
pub(crate) struct Inbox {
    queue: Mutex<VecDeque<Delivery>>,
    ready: Condvar,
    depth: usize,
}

impl Inbox {
    pub fn new(depth: usize) -> Self {
        Self { queue: Mutex::new(VecDeque::with_capacity(depth)), ready: Condvar::new(), depth }
    }

    pub fn push(&self, delivery: Delivery) {
        let mut queue = self.queue.lock().unwrap_or_else(PoisonError::into_inner);
        if queue.len() >= self.depth {
            queue.pop_front();
        }
        queue.push_back(delivery);
        drop(queue);
        self.ready.notify_one();
    }

    /// Queues `delivery` only if nothing is queued (a latched sample yields to a live one).
    pub fn push_if_empty(&self, delivery: Delivery) -> bool {
        let mut queue = self.queue.lock().unwrap_or_else(PoisonError::into_inner);
        if !queue.is_empty() {
            return false;
        }
        queue.push_back(delivery);
        drop(queue);
        self.ready.notify_one();
        true
    }

    /// The oldest delivery, waiting until `deadline` for one to arrive.
    pub fn pop_until(&self, deadline: Instant) -> Option<Delivery> {
        let mut queue = self.queue.lock().unwrap_or_else(PoisonError::into_inner);
        loop {
            if let Some(delivery) = queue.pop_front() {
                return Some(delivery);
            }
            let timeout = deadline.checked_duration_since(Instant::now())?;
            queue = self.ready.wait_timeout(queue, timeout).unwrap_or_else(PoisonError::into_inner).0;
        }
    }
}
