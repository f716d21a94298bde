//! Under access control, the launcher watches what its router refuses (zenoh's own counts,
//! [`graspflow_transport::AccessDenials`]): a rise is warned about within [`CHECK_EVERY`], and
//! the run's summary carries the totals. Who was refused, and on which key, is in the router's
//! own log (`RUST_LOG=zenoh::net::routing::interceptor::access_control=trace`).

use graspflow_transport::{AccessDenials, ZenohRouter};
use std::time::{Duration, Instant};

/// How often the router's counts are read.
pub const CHECK_EVERY: Duration = Duration::from_secs(1);

pub(crate) struct DenialWatch {
    last: AccessDenials,
    checked_at: Option<Instant>,
}

impl DenialWatch {
    /// A watch when the router enforces access control, `None` when it does not (nothing is refused).
    pub(crate) fn new(access_controlled: bool) -> Option<Self> {
        access_controlled.then(|| Self { last: AccessDenials::default(), checked_at: None })
    }

    /// Reads the counts when due and warns of what is new since the last reading.
    pub(crate) fn poll(&mut self, router: &ZenohRouter) {
        if self.checked_at.is_some_and(|at| at.elapsed() < CHECK_EVERY) {
            return;
        }
        self.checked_at = Some(Instant::now());
        self.read(router);
    }

    /// The counts at the end of the run.
    pub(crate) fn finish(mut self, router: &ZenohRouter) -> AccessDenials {
        self.read(router);
        self.last
    }

    fn read(&mut self, router: &ZenohRouter) {
        match router.access_denials() {
            Ok(now) => {
                let new = now.total().saturating_sub(self.last.total());
                if new > 0 {
                    tracing::warn!(
                        "access control refused {new} more message(s), {} in all ({}); the router's log says who",
                        now.total(),
                        now.describe()
                    );
                }
                self.last = now;
            }
            Err(err) => tracing::debug!("{err}"),
        }
    }
}
