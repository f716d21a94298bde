//! Latched topics (`TopicConfig::latched`, zenoh only): state that must hold for a subscriber that
//! starts after it was published, such as an e-stop. A [`Latch`] (the launcher holds one per
//! latched topic its host reads) keeps the topic's last sample, wire header included, and answers
//! queries on `KEY/@latch`; a latched subscriber asks once as it starts, and takes the answer only
//! if nothing arrived live meanwhile (a live sample is at least as new).

use crate::error::SubscriberPortError;
use crate::inbox::{Delivery, Inbox};
use crate::zenoh_link::Session;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;
use zenoh::Wait;

/// How long a starting subscriber waits for a latch to answer (none may run: a node started on
/// its own).
pub const LATCH_WAIT: Duration = Duration::from_secs(1);

/// The key a latch answers on, beside the topic's own.
pub fn latch_key(address: &str) -> String {
    format!("{address}/@latch")
}

/// One topic's last sample: its wire header (the attachment) and payload.
type Held = Arc<Mutex<Option<(Option<Vec<u8>>, Vec<u8>)>>>;

/// Holds one latched topic's last sample and answers for it.
pub struct Latch {
    held: Held,
    _subscriber: zenoh::pubsub::Subscriber<()>,
    _queryable: zenoh::query::Queryable<()>,
}

impl std::fmt::Debug for Latch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Latch").field("holds", &self.holds()).finish_non_exhaustive()
    }
}

impl Latch {
    pub(crate) fn declare(session: &Session, address: &str) -> Result<Self, SubscriberPortError> {
        let held: Held = Arc::default();
        let keep = Arc::clone(&held);
        let subscriber = session
            .declare_subscriber(address.to_string())
            .callback(move |sample| {
                let header = sample.attachment().map(|bytes| bytes.to_bytes().into_owned());
                let last = (header, sample.payload().to_bytes().into_owned());
                *keep.lock().unwrap_or_else(PoisonError::into_inner) = Some(last);
            })
            .wait()
            .map_err(SubscriberPortError::LatchSubscriber)?;
        let answer = Arc::clone(&held);
        let queryable = session
            .declare_queryable(latch_key(address))
            .callback(move |query| reply(&query, &answer))
            .wait()
            .map_err(SubscriberPortError::LatchQueryable)?;
        Ok(Self { held, _subscriber: subscriber, _queryable: queryable })
    }

    /// Whether a sample has been published since the latch started.
    pub fn holds(&self) -> bool {
        self.held.lock().unwrap_or_else(PoisonError::into_inner).is_some()
    }
}

fn reply(query: &zenoh::query::Query, held: &Held) {
    let Some((header, payload)) = held.lock().unwrap_or_else(PoisonError::into_inner).clone() else {
        return;
    };
    let mut reply = query.reply(query.key_expr().clone(), payload);
    if let Some(header) = header {
        reply = reply.attachment(header);
    }
    if let Err(err) = reply.wait() {
        tracing::warn!("latch {}: the answer was not sent: {err}", query.key_expr());
    }
}

/// Asks the latch of `address` for its sample and queues it in `inbox`, unless a live sample came
/// first. Returns whether one was taken.
pub(crate) fn fetch(session: &Session, address: &str, inbox: &Inbox, max_payload_bytes: usize) -> bool {
    let replies = match session.get(latch_key(address)).timeout(LATCH_WAIT).wait() {
        Ok(replies) => replies,
        Err(err) => {
            tracing::warn!("latched topic {address}: could not ask its latch: {err}");
            return false;
        }
    };
    let Some(sample) = replies.recv().ok().and_then(|reply| reply.into_result().ok()) else {
        return false;
    };
    let header = sample.attachment().map(|bytes| bytes.to_bytes().into_owned());
    let len = sample.payload().len();
    let delivery = match len > max_payload_bytes {
        true => Delivery::Oversized { header, len },
        false => Delivery::Sample { header, payload: sample.payload().to_bytes().into_owned() },
    };
    let taken = inbox.push_if_empty(delivery);
    if taken {
        tracing::info!("latched topic {address}: took its last sample from the latch");
    }
    taken
}
