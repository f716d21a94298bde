//! What can go wrong turning a pipeline and the command line into a graph ([`BuildError`]), and
//! running it ([`LaunchError`]). Their own module, so that every part of the launcher can return
//! them without importing another part.

use crate::diagnostic::PipelineError;
use crate::registry::RegistryError;
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("starting node {id}: {source}")]
    Spawn { id: String, source: std::io::Error },
    #[error("node {id}: sched: {source}; or set `if_denied: warn` in its sched to run without it")]
    Sched { id: String, source: graspflow_sdk::SchedError },
    #[error("no node of this pipeline runs on host {0:?}")]
    NoNodes(String),
    #[error("under --host {host} every node must name its host, and {nodes} name none: give them `host:`, or run without --host to start every node on this machine")]
    Unassigned { host: String, nodes: String },
    #[error("cannot install the signal handlers: {0}")]
    Signals(std::io::Error),
    #[error("bus.zenoh.tls (certificates in {dir}): {reason}")]
    Tls { dir: String, reason: String },
    #[error("latched topic {topic}: its latch did not start: {reason}")]
    Latch { topic: String, reason: String },
    #[error("the pipeline's zenoh rendezvous: {0}")]
    Router(#[from] graspflow_transport::BackendStartError),
    #[error(transparent)]
    Registry(#[from] RegistryError),
}

/// Why a pipeline, with what the command line adds to it, is not a graph that can run. Each
/// names the file, node, topic or program it is about.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    #[error("topic {topic:?} is not in pipeline {file}; its topics: {known:?}")]
    UnknownTopic { file: PathBuf, topic: String, known: Vec<String> },
    #[error("node {node:?} is not in pipeline {file}; its nodes: {known:?}")]
    UnknownNode { file: PathBuf, node: String, known: Vec<String> },
    #[error("topic {topic} of pipeline {file}: unknown message type {msg_type}")]
    UnknownType { file: PathBuf, topic: String, msg_type: String },
    #[error("the {role} program {program:?} is not a program this launcher knows; it knows: {known:?}")]
    UnknownProgram { role: &'static str, program: String, known: Vec<String> },
    #[error("the {role} program {program} declares no parameter {param:?}, which the launcher gives it")]
    UndeclaredParam { role: &'static str, program: String, param: String },
    #[error("--record {}: {cause}", path.display())]
    RecordFile { path: PathBuf, cause: std::io::Error },
    #[error("a free port for the replay's rendezvous: {0}")]
    ReplayEndpoint(std::io::Error),
    /// A replay that names no node the recording stands in for, with the nodes it could.
    #[error("say which nodes the recording stands in for (pipeline {file})")]
    NoStandIn {
        file: PathBuf,
        /// Their every input is recorded and their outputs follow from their inputs alone: a
        /// lockstep replay reproduces them.
        reactive: Vec<String>,
        /// Their every input is recorded, but they also publish on their own clock.
        clocked: Vec<String>,
    },
    #[error("the recording holds none of the topics the kept nodes subscribe to (its topics: {recorded:?})")]
    NothingRecorded { recorded: Vec<String> },
    #[error("--shadow {text:?}: expected NODE.PARAM=VALUE")]
    ShadowSyntax { text: String },
    #[error("--shadow {text:?}: node {node:?} is not kept, so it has no shadow; the kept nodes: {kept:?}")]
    ShadowNotKept { text: String, node: String, kept: Vec<String> },
    #[error("--shadow {text:?}: program {program} (node {node:?}) declares no parameter {param:?}; it takes: {takes:?}")]
    ShadowParam { text: String, program: String, node: String, param: String, takes: Vec<&'static str> },
}
