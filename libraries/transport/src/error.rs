//! One error type per operation on the transport; each names the topic and the backend. A cause is
//! part of the message (not a `source`), so that printing the error with its chain says it once.

use crate::config::Backend;

/// The backend of a topic could not be started (port taken, shared memory exhausted, bad
/// endpoint). Reported through [`PublisherCreateError`] and [`SubscriberCreateError`], because a
/// backend is started on the first topic that needs it.
#[derive(Debug, thiserror::Error)]
#[error("cannot start {backend}: {reason}")]
pub struct BackendStartError {
    pub backend: Backend,
    pub reason: String,
}

#[derive(Debug, thiserror::Error)]
pub enum PublisherCreateError {
    #[error("publisher of topic {topic} ({backend}): {cause}")]
    Start { topic: String, backend: Backend, cause: BackendStartError },
    #[error("publisher of topic {topic} ({backend}): {reason}")]
    Port { topic: String, backend: Backend, reason: String },
}

#[derive(Debug, thiserror::Error)]
pub enum SubscriberCreateError {
    #[error("subscriber of topic {topic} ({backend}): {cause}")]
    Start { topic: String, backend: Backend, cause: BackendStartError },
    #[error("subscriber of topic {topic} ({backend}): {reason}")]
    Port { topic: String, backend: Backend, reason: String },
}

#[derive(Debug, thiserror::Error)]
pub enum PublishError {
    #[error("topic {topic} ({backend}): {cause}")]
    Encode { topic: String, backend: Backend, cause: graspflow_schemas::EncodeError },
    #[error("topic {topic} ({backend}): payload of {len} bytes exceeds the topic's limit of {max} bytes")]
    Oversized { topic: String, backend: Backend, len: usize, max: usize },
    #[error("topic {topic} ({backend}): send failed: {reason}")]
    Send { topic: String, backend: Backend, reason: String },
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
    #[error("topic {topic} ({backend}): receive failed: {reason}")]
    Backend { topic: String, backend: Backend, reason: String },
}
