//! The bounded queue between zenoh's delivery threads and a subscriber. Pushing never blocks
//! (blocking zenoh's thread stalls the whole session); a queue full by count or by bytes drops
//! its oldest samples, which the subscriber then counts as a gap in the sequence numbers.

use crate::signal::Wake;
use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::Instant;

/// What arrived: a payload with its wire header bytes, or only the size of one too large to keep.
#[derive(Debug)]
pub(crate) enum Delivery {
    Sample { header: Option<Vec<u8>>, payload: Vec<u8> },
    Oversized { header: Option<Vec<u8>>, len: usize },
}

impl Delivery {
    fn bytes(&self) -> usize {
        match self {
            Self::Sample { header, payload } => payload.len() + header.as_ref().map_or(0, Vec::len),
            Self::Oversized { header, .. } => header.as_ref().map_or(0, Vec::len),
        }
    }
}

#[derive(Debug, Default)]
struct Queue {
    deliveries: VecDeque<Delivery>,
    bytes: usize,
}

impl Queue {
    fn pop(&mut self) -> Option<Delivery> {
        let delivery = self.deliveries.pop_front()?;
        self.bytes -= delivery.bytes();
        Some(delivery)
    }
}

#[derive(Debug)]
pub(crate) struct Inbox {
    queue: Mutex<Queue>,
    ready: Condvar,
    depth: usize,
    max_bytes: usize,
    /// Waits over several subscribers ([`crate::InputWait`]) that this one's arrivals end.
    wakes: Mutex<Vec<Arc<Wake>>>,
}

impl Inbox {
    pub fn new(depth: usize, max_bytes: usize) -> Self {
        Self { queue: Mutex::default(), ready: Condvar::new(), depth, max_bytes, wakes: Mutex::default() }
    }

    pub fn push(&self, delivery: Delivery) {
        let mut queue = self.queue.lock().unwrap_or_else(PoisonError::into_inner);
        let bytes = delivery.bytes();
        while !queue.deliveries.is_empty()
            && (queue.deliveries.len() >= self.depth || queue.bytes + bytes > self.max_bytes)
        {
            queue.pop();
        }
        queue.bytes += bytes;
        queue.deliveries.push_back(delivery);
        drop(queue);
        self.arrived();
    }

    pub fn wake_with(&self, wake: &Arc<Wake>) {
        self.wakes.lock().unwrap_or_else(PoisonError::into_inner).push(Arc::clone(wake));
    }

    fn arrived(&self) {
        self.ready.notify_one();
        for wake in self.wakes.lock().unwrap_or_else(PoisonError::into_inner).iter() {
            wake.notify();
        }
    }

    /// Queues `delivery` only if nothing is queued (a latched sample yields to a live one).
    pub fn push_if_empty(&self, delivery: Delivery) -> bool {
        let mut queue = self.queue.lock().unwrap_or_else(PoisonError::into_inner);
        if !queue.deliveries.is_empty() {
            return false;
        }
        queue.bytes += delivery.bytes();
        queue.deliveries.push_back(delivery);
        drop(queue);
        self.arrived();
        true
    }

    /// The oldest delivery, waiting until `deadline` for one to arrive.
    pub fn pop_until(&self, deadline: Instant) -> Option<Delivery> {
        let mut queue = self.queue.lock().unwrap_or_else(PoisonError::into_inner);
        loop {
            if let Some(delivery) = queue.pop() {
                return Some(delivery);
            }
            let timeout = deadline.checked_duration_since(Instant::now())?;
            queue = self.ready.wait_timeout(queue, timeout).unwrap_or_else(PoisonError::into_inner).0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(len: usize) -> Delivery {
        Delivery::Sample { header: None, payload: vec![0; len] }
    }

    #[test]
    fn the_queue_keeps_to_its_bytes_whatever_its_depth() {
        let inbox = Inbox::new(64, 1000);
        for _ in 0..10 {
            inbox.push(sample(300));
        }
        let held = std::iter::from_fn(|| inbox.pop_until(Instant::now())).count();
        assert_eq!(held, 3, "three 300-byte samples fit in 1000 bytes");
        inbox.push(sample(5000));
        assert!(
            inbox.pop_until(Instant::now()).is_some(),
            "one sample larger than the cap still passes alone"
        );
    }
}
