//! Publishers: typed ([`Publisher`]) over untyped ([`RawPublisher`], for replay and relays).

use crate::config::{Backend, TopicConfig};
use crate::error::PublishError;
use crate::iceoryx_link::IoxPublisher;
use crate::wire::{new_publisher_id, WireHeader};
use crate::zenoh_link::{self, ZenohPublisher};
use graspflow_schemas::Message;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};

#[derive(Debug)]
pub(crate) enum PubLink {
    Zenoh(ZenohPublisher),
    Iceoryx2(Box<IoxPublisher>),
}

/// Publishes already encoded payloads of one message type on one topic.
#[derive(Debug)]
pub struct RawPublisher {
    topic: TopicConfig,
    type_hash: u64,
    publisher_id: u64,
    next_seq: AtomicU64,
    link: PubLink,
}

impl RawPublisher {
    pub(crate) fn new(topic: TopicConfig, type_hash: u64, link: PubLink) -> Self {
        Self {
            topic,
            type_hash,
            publisher_id: new_publisher_id(),
            next_seq: AtomicU64::new(0),
            link,
        }
    }

    pub fn topic(&self) -> &str {
        &self.topic.name
    }

    pub fn backend(&self) -> Backend {
        self.topic.backend
    }

    /// Sends one CDR payload, stamped with this publisher's type hash and next sequence number.
    pub fn publish_bytes(&self, payload: Vec<u8>) -> Result<(), PublishError> {
        let max = self.topic.max_payload_bytes;
        if payload.len() > max {
            return Err(PublishError::Oversized {
                topic: self.topic.name.clone(),
                backend: self.backend(),
                len: payload.len(),
                max,
            });
        }
        let seq = self.next_seq.fetch_add(1, Ordering::Relaxed);
        let header = WireHeader {
            type_hash: self.type_hash,
            publisher_id: self.publisher_id,
            seq,
        };
        let sent = match &self.link {
            PubLink::Zenoh(publisher) => zenoh_link::put(publisher, payload, &header.to_bytes()),
            PubLink::Iceoryx2(publisher) => publisher.send(header, &payload),
        };
        sent.map_err(|reason| PublishError::Send {
            topic: self.topic.name.clone(),
            backend: self.backend(),
            reason,
        })
    }

    /// Whether any subscriber is connected now (discovery takes a moment after a subscriber starts).
    pub fn has_subscribers(&self) -> bool {
        match &self.link {
            PubLink::Zenoh(publisher) => zenoh_link::has_subscribers(publisher),
            PubLink::Iceoryx2(publisher) => publisher.has_subscribers(),
        }
    }

    /// How many samples this publisher has sent.
    pub fn sent(&self) -> u64 {
        self.next_seq.load(Ordering::Relaxed)
    }
}

/// Publishes messages of type `T` on one topic.
#[derive(Debug)]
pub struct Publisher<T> {
    raw: RawPublisher,
    _type: PhantomData<fn(&T)>,
}

impl<T: Message> Publisher<T> {
    pub(crate) fn new(raw: RawPublisher) -> Self {
        Self {
            raw,
            _type: PhantomData,
        }
    }

    pub fn publish(&self, message: &T) -> Result<(), PublishError> {
        let payload = message.encode().map_err(|source| PublishError::Encode {
            topic: self.raw.topic.name.clone(),
            backend: self.raw.backend(),
            source,
        })?;
        self.raw.publish_bytes(payload)
    }

    pub fn raw(&self) -> &RawPublisher {
        &self.raw
    }
}
