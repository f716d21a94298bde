//! Subscribers: typed ([`Subscriber`]) over untyped ([`RawSubscriber`], for taps and recorders).

use crate::config::{Backend, QueuePolicy, TopicConfig};
use crate::error::ReceiveError;
use crate::iceoryx_link::IoxSubscriber;
use crate::inbox::{Delivery, Inbox};
use crate::stats::{Counters, SubscriberStats};
use crate::wire::WireHeader;
use crate::zenoh_link::ZenohSubscriber;
use graspflow_schemas::Message;
use std::collections::HashMap;
use std::marker::PhantomData;
use std::sync::Arc;
use std::time::{Duration, Instant};

pub(crate) enum SubLink {
    Zenoh {
        inbox: Arc<Inbox>,
        _subscriber: ZenohSubscriber,
    },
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
    last_seq: HashMap<u64, u64>,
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
        Self {
            topic,
            policy,
            link,
            counters: Arc::default(),
            last_seq: HashMap::new(),
        }
    }

    pub fn topic(&self) -> &str {
        &self.topic.name
    }

    pub fn backend(&self) -> Backend {
        self.topic.backend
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
        let Some(mut delivery) = self.next_delivery(deadline)? else {
            return Ok(None);
        };
        if self.policy == QueuePolicy::KeepLatest {
            while let Some(newer) = self.next_delivery(Instant::now())? {
                delivery = newer;
            }
        }
        self.check(delivery).map(Some)
    }

    fn next_delivery(&self, deadline: Instant) -> Result<Option<Delivery>, ReceiveError> {
        match &self.link {
            SubLink::Zenoh { inbox, .. } => Ok(inbox.pop_until(deadline)),
            SubLink::Iceoryx2(subscriber) => {
                next_iceoryx(subscriber, deadline).map_err(|reason| ReceiveError::Backend {
                    topic: self.topic.name.clone(),
                    backend: self.backend(),
                    reason,
                })
            }
        }
    }

    /// Turns a delivery into a sample, or into the error it is, counting either way.
    fn check(&mut self, delivery: Delivery) -> Result<RawSample, ReceiveError> {
        let (header_bytes, payload, len) = match delivery {
            Delivery::Sample { header, payload } => {
                let len = payload.len();
                (header, Some(payload), len)
            }
            Delivery::Oversized { header, len } => (header, None, len),
        };
        let Some(header) = header_bytes.as_deref().and_then(WireHeader::from_bytes) else {
            Counters::add(&self.counters.wrong_type, 1);
            return Err(ReceiveError::MissingHeader {
                topic: self.topic.name.clone(),
                backend: self.backend(),
            });
        };
        self.count_gap(&header);
        let max = self.topic.max_payload_bytes;
        match payload {
            Some(payload) if len <= max => {
                Counters::add(&self.counters.received, 1);
                Ok(RawSample { header, payload })
            }
            _ => {
                Counters::add(&self.counters.oversized, 1);
                Err(ReceiveError::Oversized {
                    topic: self.topic.name.clone(),
                    backend: self.backend(),
                    len,
                    max,
                })
            }
        }
    }

    fn count_gap(&mut self, header: &WireHeader) {
        let previous = self.last_seq.insert(header.publisher_id, header.seq);
        if let Some(previous) = previous {
            if header.seq > previous + 1 {
                Counters::add(&self.counters.dropped, header.seq - previous - 1);
            }
        }
    }

    pub(crate) fn count_malformed(&self) {
        Counters::add(&self.counters.malformed, 1);
    }

    pub(crate) fn count_wrong_type(&self) {
        Counters::add(&self.counters.wrong_type, 1);
    }
}

fn next_iceoryx(subscriber: &IoxSubscriber, deadline: Instant) -> Result<Option<Delivery>, String> {
    loop {
        if let Some((header, payload)) = subscriber.try_take()? {
            let header = Some(header.to_bytes().to_vec());
            return Ok(Some(Delivery::Sample { header, payload }));
        }
        match deadline.checked_duration_since(Instant::now()) {
            Some(remaining) if !remaining.is_zero() => subscriber.wait(remaining)?,
            _ => return Ok(None),
        }
    }
}

/// Receives messages of type `T` on one topic.
#[derive(Debug)]
pub struct Subscriber<T> {
    raw: RawSubscriber,
    _type: PhantomData<fn() -> T>,
}

impl<T: Message> Subscriber<T> {
    pub(crate) fn new(raw: RawSubscriber) -> Self {
        Self {
            raw,
            _type: PhantomData,
        }
    }

    /// The next message, waiting up to `timeout`; `Ok(None)` when none came. A bad sample is
    /// an error for this call only: the next call goes on with the next sample.
    pub fn recv_timeout(&mut self, timeout: Duration) -> Result<Option<T>, ReceiveError> {
        let sample = self.raw.recv_timeout(timeout)?;
        sample.map(|sample| self.decode(sample)).transpose()
    }

    pub fn try_recv(&mut self) -> Result<Option<T>, ReceiveError> {
        let sample = self.raw.try_recv()?;
        sample.map(|sample| self.decode(sample)).transpose()
    }

    fn decode(&self, sample: RawSample) -> Result<T, ReceiveError> {
        let topic = || self.raw.topic.name.clone();
        if sample.header.type_hash != T::type_hash() {
            self.raw.count_wrong_type();
            return Err(ReceiveError::WrongType {
                topic: topic(),
                backend: self.raw.backend(),
                expected: T::TYPE_NAME,
                got: sample.header.type_hash,
            });
        }
        T::decode(&sample.payload).map_err(|source| {
            self.raw.count_malformed();
            ReceiveError::Malformed {
                topic: topic(),
                backend: self.raw.backend(),
                source,
            }
        })
    }

    pub fn stats(&self) -> SubscriberStats {
        self.raw.stats()
    }

    pub fn topic(&self) -> &str {
        self.raw.topic()
    }
}
