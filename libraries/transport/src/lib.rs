//! Typed publish/subscribe over two backends behind one API: **zenoh** (the default; one host
//! or many) and **iceoryx2** (same-host shared memory, for large messages such as camera
//! frames).
//!
//! A [`Bus`] is a process's way onto the graph; it starts a backend on the first topic that
//! needs it. Every sample carries a [`WireHeader`] (type hash, publisher id, sequence number)
//! beside its CDR payload, so that a subscriber tells a wrong type from a malformed payload
//! and counts lost samples from sequence gaps.
//!
//! Delivery semantics are the same on both backends: publishers never drop and never block on
//! a slow subscriber; each subscriber has a bounded queue ([`QueuePolicy`]) whose overflow
//! drops the oldest sample, counted in [`SubscriberStats::dropped`]. Bad samples (wrong type,
//! malformed, oversized, foreign) are errors for one receive call and counted; the subscriber
//! keeps running. A latched zenoh topic ([`TopicConfig::latched`]) also reaches subscribers that
//! start later: a [`Latch`] holds its last sample and a starting subscriber asks it once.

mod bus;
mod config;
mod denials;
mod discovery;
mod error;
mod iceoryx_link;
mod inbox;
mod latch;
mod publisher;
mod sequences;
mod signal;
mod stats;
mod subscriber;
pub mod trace;
mod trace_sender;
mod wake;
// The iceoryx2 derive for the shared-memory user header expands to an `unsafe impl`.
#[allow(unsafe_code)]
mod wire;
mod zenoh_link;

pub use bus::Bus;
pub use config::{
    default_max_payload_bytes, default_max_queued_bytes, Backend, BusConfig, Iceoryx2Config, NodeLinks,
    QueuePolicy, TopicConfig, ZenohConfig, ZenohMode, ZenohTls, CA_FILE,
};
pub use denials::{AccessDenials, DenialsReadError, MetricsQueryError};
pub use discovery::TopicListing;
pub use error::{
    BackendStartError, Iceoryx2StartError, InputWaitCreateError, ListTopicsError, PublishError,
    PublisherCreateError, PublisherPortError, ReceiveError, SendError, ServiceOpenError,
    SubscriberCreateError, SubscriberPortError, TakeError, ZenohStartError,
};
pub use iceoryx_link::cleanup_dead_nodes;
pub use latch::{latch_key, Latch, LATCH_WAIT};
pub use publisher::{Publisher, RawPublisher};
pub use sequences::MAX_TRACKED_PUBLISHERS;
pub use stats::SubscriberStats;
pub use subscriber::{RawSample, RawSubscriber, Subscriber};
pub use wake::InputWait;
pub use wire::{WireHeader, WIRE_HEADER_LEN};
pub use zenoh_link::ZenohRouter;
