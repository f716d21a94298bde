//! What can go wrong while a node starts or runs; each names the node.

use graspflow_transport::{PublishError, PublisherCreateError, ReceiveError, SubscriberCreateError};

#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error(transparent)]
    Spec(#[from] crate::spec::SpecError),
    #[error("node {node}: parameter {param}: {source}")]
    Param { node: String, param: String, source: serde_json::Error },
    #[error("node {node}: unknown parameter(s) {unknown:?}; this node takes: {known}")]
    UnknownParams { node: String, unknown: Vec<String>, known: String },
    #[error("node {node}: parameter {param} must be {expected}")]
    BadParam { node: String, param: String, expected: String },
    #[error("node {node}: no {kind} named {port:?} is wired")]
    MissingPort { node: String, kind: &'static str, port: String },
    #[error("node {node}: {kind} {port:?} is declared as {declared}, but the node handles {expected}")]
    PortType { node: String, kind: &'static str, port: String, declared: String, expected: &'static str },
    #[error("node {node}: port {port:?} has unknown message type {msg_type:?}")]
    UnknownType { node: String, port: String, msg_type: String },
    #[error(transparent)]
    PublisherCreate(#[from] PublisherCreateError),
    #[error(transparent)]
    SubscriberCreate(#[from] SubscriberCreateError),
    #[error(transparent)]
    Publish(#[from] PublishError),
    #[error(transparent)]
    Receive(#[from] ReceiveError),
    #[error("node {node}: {message}")]
    Failed { node: String, message: String },
    #[error("usage: {0}")]
    Usage(String),
}
