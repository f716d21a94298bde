//! [`InputWait`]: one wait over several subscribers, for a node with more than one input. It ends
//! as soon as any of them has a new sample, or at the deadline: a node that also runs a clock (the
//! executor's control period) then handles a trajectory the moment it arrives, not at the next
//! tick. zenoh subscribers signal an eventfd from their delivery threads; iceoryx2 subscribers
//! signal their own listener's socket; the wait polls them all at once (`ppoll`).

use crate::error::InputWaitCreateError;
use crate::signal::Wake;
use crate::subscriber::RawSubscriber;
use nix::poll::{ppoll, PollFd, PollFlags};
use nix::sys::time::TimeSpec;
use std::os::fd::{AsFd, BorrowedFd, RawFd};
use std::sync::Arc;
use std::time::Instant;

/// A wait over the subscribers given to [`InputWait::watch`]. A node takes every input that is
/// queued, then waits: a sample that arrived since the previous wait returned ends this one at
/// once, so none is left for the deadline. The subscribers must outlive the wait (it holds the
/// iceoryx2 listeners' descriptors, not the subscribers).
#[derive(Debug)]
pub struct InputWait {
    wake: Arc<Wake>,
    listeners: Vec<RawFd>,
}

impl InputWait {
    pub fn new() -> Result<Self, InputWaitCreateError> {
        Ok(Self { wake: Arc::new(Wake::new()?), listeners: Vec::new() })
    }

    /// Adds `subscriber`: its next samples end a wait.
    pub fn watch(&mut self, subscriber: &RawSubscriber) {
        if let Some(fd) = subscriber.wake_with(&self.wake) {
            self.listeners.push(fd);
        }
    }

    /// Until a watched subscriber has a sample that came after the previous wait, or `deadline`.
    pub fn wait(&self, deadline: Instant) {
        let left = deadline.saturating_duration_since(Instant::now());
        // SAFETY: the listeners' descriptors stay open while their subscribers live, which the
        // caller keeps for as long as this wait (see the type's docs).
        #[allow(unsafe_code)]
        let listeners = self.listeners.iter().map(|fd| unsafe { BorrowedFd::borrow_raw(*fd) });
        let mut fds: Vec<PollFd> = std::iter::once(self.wake.as_fd())
            .chain(listeners)
            .map(|fd| PollFd::new(fd, PollFlags::POLLIN))
            .collect();
        // An interrupted wait (SIGTERM) returns early, as a wait on one input does.
        let _ = ppoll(&mut fds, Some(TimeSpec::from_duration(left)), None);
        self.wake.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn an_arrival_before_the_wait_ends_it_at_once() {
        let wait = InputWait::new().expect("an input wait");
        wait.wake.notify();
        let far = Instant::now() + Duration::from_secs(600);
        wait.wait(far);
        assert!(Instant::now() < far);
    }

    #[test]
    fn an_arrival_from_another_thread_wakes_a_waiter() {
        let wait = InputWait::new().expect("an input wait");
        let wake = Arc::clone(&wait.wake);
        let notifier = std::thread::spawn(move || wake.notify());
        let far = Instant::now() + Duration::from_secs(600);
        wait.wait(far);
        notifier.join().expect("the notifier thread");
        assert!(Instant::now() < far);
    }

    #[test]
    fn without_arrivals_the_wait_ends_at_its_deadline() {
        let wait = InputWait::new().expect("an input wait");
        let deadline = Instant::now() + Duration::from_millis(5);
        wait.wait(deadline);
        assert!(Instant::now() >= deadline);
    }
}
