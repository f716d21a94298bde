//! Subscribers: typed ([`Subscriber`]) over untyped ([`RawSubscriber`], for taps and recorders).

use crate::config::{Backend, QueuePolicy, TopicConfig};
use crate::error::{ReceiveError, TakeError};
use crate::iceoryx_link::{IoxSample, IoxSubscriber};
use crate::inbox::{Delivery, Inbox};
use crate::sequences::Sequences;
use crate::stats::{Counters, SubscriberStats};
use crate::trace::{monotonic_nanos, Tracer};
use crate::wire::WireHeader;
use crate::zenoh_link::ZenohSubscriber;
use graspflow_schemas::graspflow_msgs::TRACE_RECEIVED;
use graspflow_schemas::Message;
use std::marker::PhantomData;
use std::sync::Arc;
use std::time::{Duration, Instant};

pub(crate) enum SubLink {
    Zenoh { inbox: Arc<Inbox>, _subscriber: ZenohSubscriber },
    Iceoryx2(Box<IoxSubscriber>),
}

/// One sample as it came off the wire.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawSample {
    pub header: WireHeader,
    pub payload: Vec<u8>,
}

/// Receives the samples of one topic with their wire headers, whatever their type.
pub struct RawSubscriber {
    topic: TopicConfig,
    policy: QueuePolicy,
    link: SubLink,
    counters: Arc<Counters>,
    sequences: Sequences,
}

impl std::fmt::Debug for RawSubscriber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RawSubscriber")
            .field("topic", &self.topic)
            .field("policy", &self.policy)
            .finish_non_exhaustive()
    }
}

impl RawSubscriber {
    pub(crate) fn new(topic: TopicConfig, policy: QueuePolicy, link: SubLink) -> Self {
        Self { topic, policy, link, counters: Arc::default(), sequences: Sequences::default() }
    }

    pub fn topic(&self) -> &str {
        &self.topic.name
    }

    pub fn backend(&self) -> Backend {
        self.topic.backend
    }

    /// Has `wake` told of every zenoh sample from now on; for iceoryx2, whose listener signals
    /// by itself, the listener's descriptor to poll instead.
    pub(crate) fn wake_with(&self, wake: &Arc<crate::signal::Wake>) -> Option<std::os::fd::RawFd> {
        match &self.link {
            SubLink::Zenoh { inbox, .. } => {
                inbox.wake_with(wake);
                None
            }
            SubLink::Iceoryx2(subscriber) => Some(subscriber.listener_fd()),
        }
    }

    pub fn stats(&self) -> SubscriberStats {
        self.counters.snapshot()
    }

    /// The next sample, waiting up to `timeout`; `Ok(None)` when none came.
    pub fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<RawSample>, ReceiveError> {
        self.recv_until(Instant::now() + timeout)
    }

    /// The next sample if one is waiting.
    pub fn try_recv(&mut self) -> Result<Option<RawSample>, ReceiveError> {
        self.recv_until(Instant::now())
    }

    fn recv_until(&mut self, deadline: Instant) -> Result<Option<RawSample>, ReceiveError> {
        let Some(arrival) = self.take(deadline)? else { return Ok(None) };
        let header = self.admit(&arrival)?;
        Ok(Some(RawSample { header, payload: arrival.into_payload() }))
    }

    /// Hands the next sample's payload to `read` where it lies: on iceoryx2, in shared memory,
    /// so nothing is copied. Waits up to `timeout`; `Ok(None)` when none came.
    pub fn recv_with<R>(
        &mut self,
        timeout: Duration,
        read: impl FnOnce(&WireHeader, &[u8]) -> R,
    ) -> Result<Option<R>, ReceiveError> {
        let Some(arrival) = self.take(Instant::now() + timeout)? else { return Ok(None) };
        let header = self.admit(&arrival)?;
        Ok(Some(read(&header, arrival.payload())))
    }

    /// The next arrival; under [`QueuePolicy::KeepLatest`], the newest of those waiting.
    fn take(&self, deadline: Instant) -> Result<Option<Arrival>, ReceiveError> {
        let Some(mut arrival) = self.next_arrival(deadline)? else { return Ok(None) };
        if self.policy == QueuePolicy::KeepLatest {
            while let Some(newer) = self.next_arrival(Instant::now())? {
                arrival = newer;
            }
        }
        Ok(Some(arrival))
    }

    fn next_arrival(&self, deadline: Instant) -> Result<Option<Arrival>, ReceiveError> {
        match &self.link {
            SubLink::Zenoh { inbox, .. } => Ok(inbox.pop_until(deadline).map(Arrival::Owned)),
            SubLink::Iceoryx2(subscriber) => next_iceoryx(subscriber, deadline).map_err(|cause| {
                ReceiveError::Backend { topic: self.topic.name.clone(), backend: self.backend(), cause }
            }),
        }
    }

    /// Checks an arrival's header and size, counting what it is; the header if it may pass.
    fn admit(&mut self, arrival: &Arrival) -> Result<WireHeader, ReceiveError> {
        let Some(header) = arrival.header() else {
            Counters::add(&self.counters.wrong_type, 1);
            return Err(ReceiveError::MissingHeader {
                topic: self.topic.name.clone(),
                backend: self.backend(),
            });
        };
        self.count_gap(&header);
        let (len, max) = (arrival.len(), self.topic.max_payload_bytes);
        if len > max || arrival.is_dropped() {
            Counters::add(&self.counters.oversized, 1);
            return Err(ReceiveError::Oversized {
                topic: self.topic.name.clone(),
                backend: self.backend(),
                len,
                max,
            });
        }
        Counters::add(&self.counters.received, 1);
        Ok(header)
    }

    fn count_gap(&mut self, header: &WireHeader) {
        let lost = self.sequences.gap(header.publisher_id, header.seq);
        if lost > 0 {
            Counters::add(&self.counters.dropped, lost);
        }
    }

    pub(crate) fn count_malformed(&self) {
        Counters::add(&self.counters.malformed, 1);
    }

    pub(crate) fn count_wrong_type(&self) {
        Counters::add(&self.counters.wrong_type, 1);
    }
}

fn next_iceoryx(subscriber: &IoxSubscriber, deadline: Instant) -> Result<Option<Arrival>, TakeError> {
    // Signals of samples about to be taken are spent first, so that only a later sample wakes
    // a wait (this one's, or an [`crate::InputWait`]'s).
    subscriber.spend_signals()?;
    loop {
        if let Some(sample) = subscriber.try_borrow()? {
            return Ok(Some(Arrival::Shared(sample)));
        }
        match deadline.checked_duration_since(Instant::now()) {
            Some(remaining) if !remaining.is_zero() => subscriber.wait(remaining)?,
            _ => return Ok(None),
        }
    }
}

/// A sample as it arrived: copied out of zenoh, or still in iceoryx2's shared memory.
enum Arrival {
    Owned(Delivery),
    Shared(IoxSample),
}

impl Arrival {
    fn header(&self) -> Option<WireHeader> {
        match self {
            Arrival::Owned(Delivery::Sample { header, .. } | Delivery::Oversized { header, .. }) => {
                header.as_deref().and_then(WireHeader::from_bytes)
            }
            Arrival::Shared(sample) => Some(*sample.user_header()),
        }
    }

    fn len(&self) -> usize {
        match self {
            Arrival::Owned(Delivery::Sample { payload, .. }) => payload.len(),
            Arrival::Owned(Delivery::Oversized { len, .. }) => *len,
            Arrival::Shared(sample) => sample.payload().len(),
        }
    }

    /// True when the payload was too large to keep and only its size is known.
    fn is_dropped(&self) -> bool {
        matches!(self, Arrival::Owned(Delivery::Oversized { .. }))
    }

    fn payload(&self) -> &[u8] {
        match self {
            Arrival::Owned(Delivery::Sample { payload, .. }) => payload,
            Arrival::Owned(Delivery::Oversized { .. }) => &[],
            Arrival::Shared(sample) => sample.payload(),
        }
    }

    fn into_payload(self) -> Vec<u8> {
        match self {
            Arrival::Owned(Delivery::Sample { payload, .. }) => payload,
            other => other.payload().to_vec(),
        }
    }
}

enum Decoded<T> {
    Message(T),
    WrongType(u64),
    Malformed(graspflow_schemas::DecodeError),
}

fn decode<T: Message>(header: &WireHeader, payload: &[u8]) -> Decoded<T> {
    if header.type_hash != T::type_hash() {
        return Decoded::WrongType(header.type_hash);
    }
    match T::decode(payload) {
        Ok(message) => Decoded::Message(message),
        Err(source) => Decoded::Malformed(source),
    }
}

/// Receives messages of type `T` on one topic.
#[derive(Debug)]
pub struct Subscriber<T> {
    raw: RawSubscriber,
    tracer: Option<Arc<Tracer>>,
    _type: PhantomData<fn() -> T>,
}

impl<T: Message> Subscriber<T> {
    pub(crate) fn new(raw: RawSubscriber, tracer: Option<Arc<Tracer>>) -> Self {
        Self { raw, tracer, _type: PhantomData }
    }

    /// The next message, waiting up to `timeout`; `Ok(None)` when none came. A bad sample is
    /// an error for this call only: the next call goes on with the next sample. On iceoryx2
    /// the message is decoded straight from shared memory.
    pub fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<T>, ReceiveError> {
        let decoded = self.raw.recv_with(timeout, decode::<T>)?;
        decoded.map(|outcome| self.admit(outcome)).transpose()
    }

    pub fn try_recv(&mut self) -> Result<Option<T>, ReceiveError> {
        self.recv_timeout(Duration::ZERO)
    }

    fn admit(&self, outcome: Decoded<T>) -> Result<T, ReceiveError> {
        let (topic, backend) = (self.raw.topic.name.clone(), self.raw.backend());
        match outcome {
            Decoded::Message(message) => {
                if let Some(tracer) = &self.tracer {
                    tracer.note(&self.raw.topic.name, &message, TRACE_RECEIVED, monotonic_nanos());
                }
                Ok(message)
            }
            Decoded::WrongType(got) => {
                self.raw.count_wrong_type();
                Err(ReceiveError::WrongType { topic, backend, expected: T::TYPE_NAME, got })
            }
            Decoded::Malformed(cause) => {
                self.raw.count_malformed();
                Err(ReceiveError::Malformed { topic, backend, cause })
            }
        }
    }

    pub fn stats(&self) -> SubscriberStats {
        self.raw.stats()
    }

    pub fn raw(&self) -> &RawSubscriber {
        &self.raw
    }

    pub fn topic(&self) -> &str {
        self.raw.topic()
    }
}
