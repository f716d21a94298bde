//! [`Bus`]: a process's way onto the graph. Backends start on the first topic that needs them.

use crate::config::{Backend, BusConfig, QueuePolicy, TopicConfig};
use crate::discovery::{self, TopicListing};
use crate::error::{BackendStartError, ListTopicsError, PublisherCreateError, SubscriberCreateError};
use crate::iceoryx_link::{self, IoxNode, IoxPublisher, IoxSubscriber};
use crate::inbox::Inbox;
use crate::latch::Latch;
use crate::publisher::{PubLink, Publisher, RawPublisher};
use crate::subscriber::{RawSubscriber, SubLink, Subscriber};
use crate::trace::{Tracer, TRACE_TOPIC};
use crate::trace_sender::TraceSender;
use crate::wire::new_publisher_id;
use crate::zenoh_link::{self, Session};
use graspflow_schemas::graspflow_msgs::TraceEvents;
use graspflow_schemas::Message;
use std::sync::{Arc, Mutex, OnceLock, PoisonError};
use std::time::Duration;

/// The publishers and subscribers of one process, over zenoh and iceoryx2.
pub struct Bus {
    node_name: String,
    config: BusConfig,
    zenoh: Mutex<Option<Session>>,
    iceoryx2: Mutex<Option<Arc<IoxNode>>>,
    /// Started with the first typed port, unless `config.trace` is off.
    trace: OnceLock<Option<TraceSender>>,
}

impl std::fmt::Debug for Bus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bus")
            .field("node_name", &self.node_name)
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl Bus {
    /// `node_name` names this process on iceoryx2 (letters, digits, `_` and `-`).
    pub fn new(node_name: impl Into<String>, config: BusConfig) -> Self {
        let (zenoh, iceoryx2, trace) = (Mutex::new(None), Mutex::new(None), OnceLock::new());
        Self { node_name: node_name.into(), config, zenoh, iceoryx2, trace }
    }

    pub fn config(&self) -> &BusConfig {
        &self.config
    }

    fn zenoh(&self) -> Result<Session, BackendStartError> {
        let mut slot = self.zenoh.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(session) = slot.as_ref() {
            return Ok(session.clone());
        }
        let session = zenoh_link::open(&self.config.zenoh)?;
        *slot = Some(session.clone());
        Ok(session)
    }

    fn iceoryx2(&self) -> Result<Arc<IoxNode>, BackendStartError> {
        let mut slot = self.iceoryx2.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(node) = slot.as_ref() {
            return Ok(Arc::clone(node));
        }
        let node = Arc::new(iceoryx_link::open_node(&self.node_name)?);
        *slot = Some(Arc::clone(&node));
        Ok(node)
    }

    pub fn publisher<T: Message>(&self, topic: &TopicConfig) -> Result<Publisher<T>, PublisherCreateError> {
        let raw = self.raw_publisher(topic, T::type_hash())?;
        Ok(Publisher::new(raw, self.tracer()))
    }

    /// The hop trace of this process's typed ports ([`crate::trace`]), started on first use;
    /// `None` when the configuration turns it off or its topic cannot be opened (logged once).
    fn tracer(&self) -> Option<Arc<Tracer>> {
        if !self.config.trace {
            return None;
        }
        self.trace.get_or_init(|| self.start_trace()).as_ref().map(TraceSender::tracer)
    }

    fn start_trace(&self) -> Option<TraceSender> {
        let topic = TopicConfig::new(TRACE_TOPIC, Backend::Zenoh);
        let no_trace = |err: &dyn std::fmt::Display| tracing::warn!("no hop trace from this process: {err}");
        let raw = self.raw_publisher(&topic, TraceEvents::type_hash()).map_err(|err| no_trace(&err)).ok()?;
        TraceSender::start(&self.node_name, Publisher::new(raw, None)).map_err(|err| no_trace(&err)).ok()
    }

    /// A publisher of payloads already encoded as the type whose hash is `type_hash`.
    pub fn raw_publisher(
        &self,
        topic: &TopicConfig,
        type_hash: u64,
    ) -> Result<RawPublisher, PublisherCreateError> {
        let address = topic.address(&self.config.prefix);
        let start =
            |cause| PublisherCreateError::Start { topic: topic.name.clone(), backend: topic.backend, cause };
        let port =
            |cause| PublisherCreateError::Port { topic: topic.name.clone(), backend: topic.backend, cause };
        let publisher_id = new_publisher_id();
        let key =
            discovery::token_key(&self.config.prefix, &topic.name, type_hash, topic.backend, publisher_id);
        let link = match topic.backend {
            Backend::Zenoh => {
                let session = self.zenoh().map_err(start)?;
                let publisher = zenoh_link::publisher(&session, &address).map_err(port)?;
                PubLink::Zenoh { publisher, _token: discovery::declare(&session, key).map_err(port)? }
            }
            Backend::Iceoryx2 => {
                let node = self.iceoryx2().map_err(start)?;
                let publisher = IoxPublisher::create(&node, &address, &self.config.iceoryx2).map_err(port)?;
                PubLink::Iceoryx2 { publisher: Box::new(publisher), _token: self.announce(key) }
            }
        };
        Ok(RawPublisher::new(topic.clone(), type_hash, publisher_id, link))
    }

    /// Holds `topic`'s last sample for the subscribers that start later ([`Latch`]).
    pub fn latch(&self, topic: &TopicConfig) -> Result<Latch, SubscriberCreateError> {
        let backend = Backend::Zenoh;
        let start = |cause| SubscriberCreateError::Start { topic: topic.name.clone(), backend, cause };
        let session = self.zenoh().map_err(start)?;
        Latch::declare(&session, &topic.address(&self.config.prefix))
            .map_err(|cause| SubscriberCreateError::Port { topic: topic.name.clone(), backend, cause })
    }

    pub fn subscriber<T: Message>(
        &self,
        topic: &TopicConfig,
        policy: QueuePolicy,
    ) -> Result<Subscriber<T>, SubscriberCreateError> {
        let raw = self.raw_subscriber(topic, policy)?;
        Ok(Subscriber::new(raw, self.tracer()))
    }

    /// A subscriber that hands out samples with their wire headers, whatever their type.
    pub fn raw_subscriber(
        &self,
        topic: &TopicConfig,
        policy: QueuePolicy,
    ) -> Result<RawSubscriber, SubscriberCreateError> {
        let address = topic.address(&self.config.prefix);
        let start =
            |cause| SubscriberCreateError::Start { topic: topic.name.clone(), backend: topic.backend, cause };
        let port =
            |cause| SubscriberCreateError::Port { topic: topic.name.clone(), backend: topic.backend, cause };
        let link = match topic.backend {
            Backend::Zenoh => {
                let session = self.zenoh().map_err(start)?;
                let inbox = Arc::new(Inbox::new(policy.depth(), topic.max_queued_bytes));
                let subscriber =
                    zenoh_link::subscriber(&session, &address, Arc::clone(&inbox), topic.max_payload_bytes)
                        .map_err(port)?;
                if topic.latched {
                    crate::latch::fetch(&session, &address, &inbox, topic.max_payload_bytes);
                }
                SubLink::Zenoh { inbox, _subscriber: subscriber }
            }
            Backend::Iceoryx2 => {
                let node = self.iceoryx2().map_err(start)?;
                let depth = match policy {
                    // A little slack, so the newest sample survives until the subscriber drains.
                    QueuePolicy::KeepLatest => 2,
                    QueuePolicy::Queue(depth) => depth,
                };
                let subscriber = IoxSubscriber::create(&node, &address, &self.config.iceoryx2, depth);
                SubLink::Iceoryx2(Box::new(subscriber.map_err(port)?))
            }
        };
        Ok(RawSubscriber::new(topic.clone(), policy, link))
    }

    /// An iceoryx2 publisher's token on zenoh, so that listings know its type. Best effort:
    /// shared memory works without zenoh, so a session that cannot open only costs the token.
    fn announce(&self, key: String) -> Option<zenoh::liveliness::LivelinessToken> {
        let no_token = |err: &dyn std::fmt::Display| tracing::debug!("no topic token: {err}");
        let session = self.zenoh().map_err(|err| no_token(&err)).ok()?;
        discovery::declare(&session, key).map_err(|err| no_token(&err)).ok()
    }

    /// The topics under this bus's prefix: those with a live publisher (their tokens, asked of
    /// the network for up to `timeout`), and this host's iceoryx2 services that no token names.
    pub fn list_topics(&self, timeout: Duration) -> Result<Vec<TopicListing>, ListTopicsError> {
        let session = self.zenoh().map_err(ListTopicsError::Start)?;
        let mut topics = discovery::zenoh_topics(&session, &self.config.prefix, timeout)?;
        let announced = |name: &str| topics.iter().any(|t| t.topic == name && t.backend == Backend::Iceoryx2);
        let unannounced: Vec<TopicListing> = discovery::iceoryx2_topics(&self.config.prefix)
            .into_iter()
            .filter(|t| !announced(&t.topic))
            .collect();
        topics.extend(unannounced);
        Ok(topics)
    }
}
