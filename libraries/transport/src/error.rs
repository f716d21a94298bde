//! One error type per operation on the transport; each names the topic and the backend. Under each
//! lies a typed cause: what failed, holding zenoh's or iceoryx2's own error. A cause is part of the
//! message (not a `source`), so that printing the error with its chain says it once.

use crate::config::Backend;
use iceoryx2::port::{listener, notifier, publisher, subscriber};
use iceoryx2::service::builder::{event, publish_subscribe};
use std::path::PathBuf;

/// The backend of a topic could not be started (port taken, shared memory exhausted, bad
/// endpoint). Reported through [`PublisherCreateError`] and [`SubscriberCreateError`], because a
/// backend is started on the first topic that needs it.
#[derive(Debug, thiserror::Error)]
pub enum BackendStartError {
    #[error("cannot start zenoh: {0}")]
    Zenoh(ZenohStartError),
    #[error("cannot start iceoryx2: {0}")]
    Iceoryx2(Iceoryx2StartError),
}

/// Why a zenoh session (or router) did not open.
#[derive(Debug, thiserror::Error)]
pub enum ZenohStartError {
    #[error("setting {key} = {value}: {cause}")]
    Setting { key: &'static str, value: String, cause: zenoh::Error },
    #[error("TLS without an identity to present")]
    NoIdentity,
    #[error("TLS identity {identity}: {file} is missing (make the folder with `graspflow certs init`)")]
    MissingFile { identity: String, file: PathBuf },
    #[error("opening a {mode} session (listen {listen:?}, connect {connect:?}): {cause}")]
    Open { mode: &'static str, listen: Vec<String>, connect: Vec<String>, cause: zenoh::Error },
}

/// Why this process's iceoryx2 node was not created.
#[derive(Debug, thiserror::Error)]
pub enum Iceoryx2StartError {
    #[error("node name {name:?}: {cause}")]
    NodeName { name: String, cause: iceoryx2::prelude::SemanticStringError },
    #[error("creating node {name:?}: {cause}")]
    Node { name: String, cause: iceoryx2::node::NodeCreationFailure },
}

/// An iceoryx2 service (the samples' or the wake-ups') that could not be opened or created.
#[derive(Debug, thiserror::Error)]
pub enum ServiceOpenError {
    #[error("service name {name:?}: {cause}")]
    Name { name: String, cause: iceoryx2::service::service_name::ServiceNameError },
    #[error("opening publish-subscribe service {name:?}: {cause}")]
    PublishSubscribe { name: String, cause: publish_subscribe::PublishSubscribeOpenOrCreateError },
    #[error("opening event service {name:?}: {cause}")]
    Event { name: String, cause: event::EventOpenOrCreateError },
}

#[derive(Debug, thiserror::Error)]
pub enum PublisherCreateError {
    #[error("publisher of topic {topic} ({backend}): {cause}")]
    Start { topic: String, backend: Backend, cause: BackendStartError },
    #[error("publisher of topic {topic} ({backend}): {cause}")]
    Port { topic: String, backend: Backend, cause: PublisherPortError },
}

/// The backend started, but the publisher's own port was refused.
#[derive(Debug, thiserror::Error)]
pub enum PublisherPortError {
    #[error("declaring the publisher: {0}")]
    Zenoh(zenoh::Error),
    #[error("liveliness token: {0}")]
    Token(zenoh::Error),
    #[error("{0}")]
    Service(ServiceOpenError),
    #[error("creating publisher: {0}")]
    Publisher(publisher::PublisherCreateError),
    #[error("creating notifier: {0}")]
    Notifier(notifier::NotifierCreateError),
}

#[derive(Debug, thiserror::Error)]
pub enum SubscriberCreateError {
    #[error("subscriber of topic {topic} ({backend}): {cause}")]
    Start { topic: String, backend: Backend, cause: BackendStartError },
    #[error("subscriber of topic {topic} ({backend}): {cause}")]
    Port { topic: String, backend: Backend, cause: SubscriberPortError },
}

/// The backend started, but the subscriber's own port (or a latch's) was refused.
#[derive(Debug, thiserror::Error)]
pub enum SubscriberPortError {
    #[error("declaring the subscriber: {0}")]
    Zenoh(zenoh::Error),
    #[error("declaring the latch's subscriber: {0}")]
    LatchSubscriber(zenoh::Error),
    #[error("declaring the latch's queryable: {0}")]
    LatchQueryable(zenoh::Error),
    #[error("{0}")]
    Service(ServiceOpenError),
    #[error("creating subscriber: {0}")]
    Subscriber(subscriber::SubscriberCreateError),
    #[error("creating listener: {0}")]
    Listener(listener::ListenerCreateError),
}

#[derive(Debug, thiserror::Error)]
pub enum PublishError {
    #[error("topic {topic} ({backend}): {cause}")]
    Encode { topic: String, backend: Backend, cause: graspflow_schemas::EncodeError },
    #[error("topic {topic} ({backend}): payload of {len} bytes exceeds the topic's limit of {max} bytes")]
    Oversized { topic: String, backend: Backend, len: usize, max: usize },
    #[error("topic {topic} ({backend}): send failed: {cause}")]
    Send { topic: String, backend: Backend, cause: SendError },
}

/// What the backend refused while a sample went out.
#[derive(Debug, thiserror::Error)]
pub enum SendError {
    #[error("{0}")]
    Zenoh(zenoh::Error),
    #[error("loan: {0}")]
    Loan(iceoryx2::port::LoanError),
    #[error("the encoder wrote {written} of the {len} bytes it announced")]
    ShortWrite { written: usize, len: usize },
    #[error("send: {0}")]
    Send(iceoryx2::port::SendError),
    #[error("notify: {0}")]
    Notify(notifier::NotifierNotifyError),
}

/// A sample that could not be taken. The subscriber stays usable: the next call goes on with
/// the next sample, and every error is also counted in [`crate::SubscriberStats`].
#[derive(Debug, thiserror::Error)]
pub enum ReceiveError {
    #[error(
        "topic {topic} ({backend}): expected {expected}, got a sample of another type (type hash {got:016x})"
    )]
    WrongType { topic: String, backend: Backend, expected: &'static str, got: u64 },
    #[error("topic {topic} ({backend}): {cause}")]
    Malformed { topic: String, backend: Backend, cause: graspflow_schemas::DecodeError },
    #[error("topic {topic} ({backend}): sample without a graspflow wire header (foreign publisher?)")]
    MissingHeader { topic: String, backend: Backend },
    #[error("topic {topic} ({backend}): payload of {len} bytes exceeds the topic's limit of {max} bytes")]
    Oversized { topic: String, backend: Backend, len: usize, max: usize },
    #[error("topic {topic} ({backend}): receive failed: {cause}")]
    Backend { topic: String, backend: Backend, cause: TakeError },
}

/// What iceoryx2 refused while a subscriber took or waited for a sample.
#[derive(Debug, thiserror::Error)]
pub enum TakeError {
    #[error("{0}")]
    Receive(iceoryx2::port::ReceiveError),
    #[error("wait: {0}")]
    Wait(listener::ListenerWaitError),
}

/// The topics on the bus could not be listed.
#[derive(Debug, thiserror::Error)]
pub enum ListTopicsError {
    #[error("{0}")]
    Start(BackendStartError),
    #[error("asking zenoh for the publishers' liveliness tokens: {0}")]
    Query(zenoh::Error),
}

/// The eventfd a node's [`crate::InputWait`] sleeps on could not be made (the process is out of
/// file descriptors).
#[derive(Debug, thiserror::Error)]
#[error("cannot make the eventfd a node waits on its inputs with: {0}")]
pub struct InputWaitCreateError(pub nix::Error);
