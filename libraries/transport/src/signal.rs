//! The signal behind [`crate::InputWait`]: an eventfd that every zenoh arrival of a watched
//! subscriber bumps (from zenoh's delivery thread, never blocking) and a wait resets.

use crate::error::InputWaitCreateError;
use nix::sys::eventfd::{EfdFlags, EventFd};
use std::os::fd::{AsFd, BorrowedFd};

/// The zenoh side's signal: an eventfd that every arrival bumps and a wait resets.
#[derive(Debug)]
pub(crate) struct Wake {
    fd: EventFd,
}

impl Wake {
    pub(crate) fn new() -> Result<Self, InputWaitCreateError> {
        let flags = EfdFlags::EFD_NONBLOCK | EfdFlags::EFD_CLOEXEC;
        Ok(Self { fd: EventFd::from_value_and_flags(0, flags).map_err(InputWaitCreateError)? })
    }

    /// Never blocks: a full counter already says "something came".
    pub(crate) fn notify(&self) {
        let _ = self.fd.write(1);
    }

    pub(crate) fn reset(&self) {
        let _ = self.fd.read();
    }
}

impl AsFd for Wake {
    fn as_fd(&self) -> BorrowedFd<'_> {
        self.fd.as_fd()
    }
}
