//! Publishers: typed ([`Publisher`]) over untyped ([`RawPublisher`], for replay and relays).

use crate::config::{Backend, TopicConfig};
use crate::error::{PublishError, SendError};
use crate::iceoryx_link::IoxPublisher;
use crate::trace::{monotonic_nanos, Tracer};
use crate::wire::WireHeader;
use crate::zenoh_link::{self, ZenohPublisher};
use graspflow_schemas::graspflow_msgs::TRACE_PUBLISHED;
use graspflow_schemas::{EncodeError, Message};
use std::io::Write;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

#[derive(Debug)]
pub(crate) enum PubLink {
    /// The token announces the publisher to `graspflow topic list` for as long as it lives.
    Zenoh { publisher: ZenohPublisher, _token: zenoh::liveliness::LivelinessToken },
    /// The token (when zenoh is reachable) names the type for listings.
    Iceoryx2 { publisher: Box<IoxPublisher>, _token: Option<zenoh::liveliness::LivelinessToken> },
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
    pub(crate) fn new(topic: TopicConfig, type_hash: u64, publisher_id: u64, link: PubLink) -> Self {
        Self { topic, type_hash, publisher_id, next_seq: AtomicU64::new(0), link }
    }

    pub fn topic(&self) -> &str {
        &self.topic.name
    }

    pub fn backend(&self) -> Backend {
        self.topic.backend
    }

    /// Sends one CDR payload, stamped with this publisher's type hash and next sequence number.
    pub fn publish_bytes(&self, payload: Vec<u8>) -> Result<(), PublishError> {
        let header = self.next_header(payload.len())?;
        let sent = match &self.link {
            PubLink::Zenoh { publisher, .. } => zenoh_link::put(publisher, payload, &header.to_bytes()),
            PubLink::Iceoryx2 { publisher, .. } => publisher.send(header, &payload),
        };
        sent.map_err(|cause| self.send_error(cause))
    }

    /// Sends a borrowed payload: on iceoryx2 one copy into shared memory, on zenoh into a buffer.
    pub fn publish_slice(&self, payload: &[u8]) -> Result<(), PublishError> {
        match &self.link {
            PubLink::Zenoh { .. } => self.publish_bytes(payload.to_vec()),
            PubLink::Iceoryx2 { publisher, .. } => {
                let header = self.next_header(payload.len())?;
                publisher.send(header, payload).map_err(|cause| self.send_error(cause))
            }
        }
    }

    /// Sends `len` bytes that `encode` writes: on iceoryx2 straight into shared memory, with no
    /// copy in between. Sent only when `encode` wrote all `len` bytes.
    pub fn publish_with(
        &self,
        len: usize,
        encode: &mut dyn FnMut(&mut dyn Write) -> Result<(), EncodeError>,
    ) -> Result<(), PublishError> {
        let header = self.next_header(len)?;
        let send_error = |cause| self.send_error(cause);
        match &self.link {
            PubLink::Iceoryx2 { publisher, .. } => {
                let mut loan = publisher.loan(header, len).map_err(send_error)?;
                encode(&mut loan).map_err(|cause| self.encode_error(cause))?;
                loan.send().map_err(send_error)
            }
            PubLink::Zenoh { publisher, .. } => {
                let mut payload = Vec::with_capacity(len);
                encode(&mut payload).map_err(|cause| self.encode_error(cause))?;
                zenoh_link::put(publisher, payload, &header.to_bytes()).map_err(send_error)
            }
        }
    }

    fn next_header(&self, len: usize) -> Result<WireHeader, PublishError> {
        let max = self.topic.max_payload_bytes;
        if len > max {
            return Err(PublishError::Oversized {
                topic: self.topic.name.clone(),
                backend: self.backend(),
                len,
                max,
            });
        }
        let seq = self.next_seq.fetch_add(1, Ordering::Relaxed);
        Ok(WireHeader { type_hash: self.type_hash, publisher_id: self.publisher_id, seq })
    }

    fn send_error(&self, cause: SendError) -> PublishError {
        PublishError::Send { topic: self.topic.name.clone(), backend: self.backend(), cause }
    }

    fn encode_error(&self, cause: EncodeError) -> PublishError {
        PublishError::Encode { topic: self.topic.name.clone(), backend: self.backend(), cause }
    }

    /// Whether any subscriber is connected now (discovery takes a moment after a subscriber starts).
    pub fn has_subscribers(&self) -> bool {
        match &self.link {
            PubLink::Zenoh { publisher, .. } => zenoh_link::has_subscribers(publisher),
            PubLink::Iceoryx2 { publisher, .. } => publisher.has_subscribers(),
        }
    }

    /// How many subscribers are connected now, where the transport can tell: iceoryx2 counts
    /// them in shared memory; zenoh only says whether any matches ([`Self::has_subscribers`]).
    pub fn subscriber_count(&self) -> Option<usize> {
        match &self.link {
            PubLink::Zenoh { .. } => None,
            PubLink::Iceoryx2 { publisher, .. } => Some(publisher.subscriber_count()),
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
    tracer: Option<Arc<Tracer>>,
    _type: PhantomData<fn(&T)>,
}

impl<T: Message> Publisher<T> {
    pub(crate) fn new(raw: RawPublisher, tracer: Option<Arc<Tracer>>) -> Self {
        Self { raw, tracer, _type: PhantomData }
    }

    /// Encodes `message`; on iceoryx2 straight into shared memory. Noted in the hop trace, at
    /// the moment it was handed to the transport, once it is sent.
    pub fn publish(&self, message: &T) -> Result<(), PublishError> {
        let Some(tracer) = &self.tracer else { return self.send(message) };
        let handed_nanos = monotonic_nanos();
        self.send(message)?;
        tracer.note(&self.raw.topic.name, message, TRACE_PUBLISHED, handed_nanos);
        Ok(())
    }

    /// Publishes `message`, noted in the hop trace as coming from the frame stamped
    /// `frame_stamp_nanos`: for a message whose own stamp is not the frame's, such as the first
    /// set-point the executor sends for a trajectory (the trace's "frame to first motion").
    pub fn publish_for_frame(&self, message: &T, frame_stamp_nanos: i64) -> Result<(), PublishError> {
        let Some(tracer) = &self.tracer else { return self.send(message) };
        let handed_nanos = monotonic_nanos();
        self.send(message)?;
        tracer.note_stamp(&self.raw.topic.name, frame_stamp_nanos, TRACE_PUBLISHED, handed_nanos);
        Ok(())
    }

    fn send(&self, message: &T) -> Result<(), PublishError> {
        let encode_error = |cause| self.raw.encode_error(cause);
        if let PubLink::Zenoh { .. } = self.raw.link {
            return self.raw.publish_bytes(message.encode().map_err(encode_error)?);
        }
        let len = message.encoded_len().map_err(encode_error)?;
        self.raw.publish_with(len, &mut |out| message.encode_to(out))
    }

    pub fn raw(&self) -> &RawPublisher {
        &self.raw
    }
}
