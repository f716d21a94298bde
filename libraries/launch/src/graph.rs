//! Stage two: the validated graph. Everything in it has been checked; the launcher and the
//! `graph` command work from this, never from the raw file.

use crate::choices::{OnExit, RestartPolicy, Start};
use graspflow_sdk::{NodeSpec, PortSpec};
use graspflow_transport::{Backend, BusConfig};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    pub name: String,
    pub file: PathBuf,
    pub bus: BusConfig,
    pub nodes: Vec<GraphNode>,
    pub topics: BTreeMap<String, GraphTopic>,
}

/// How a node's process is started.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Executable {
    /// `graspflow node <program>`.
    Builtin(String),
    /// An executable of the user's, given `--spec <file>` like the built-in ones.
    Path(PathBuf),
}

impl std::fmt::Display for Executable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Builtin(program) => f.write_str(program),
            Self::Path(path) => write!(f, "{}", path.display()),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct GraphNode {
    pub id: String,
    pub executable: Executable,
    pub params: serde_json::Map<String, serde_json::Value>,
    pub inputs: BTreeMap<String, PortSpec>,
    pub outputs: BTreeMap<String, PortSpec>,
    pub restart: Restart,
    pub host: Option<String>,
    pub on_exit: OnExit,
    pub start: Start,
    pub sched: Option<graspflow_sdk::Sched>,
    /// Started before the others, which wait until it says it is subscribed (`Context::ready`)
    /// or the launcher's patience (`READY_PATIENCE`) ran out: the taps a launch adds (a recorder,
    /// a viewer).
    pub starts_first: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Restart {
    pub policy: RestartPolicy,
    pub max_restarts: u32,
    pub backoff: Duration,
}

#[derive(Clone, Debug, PartialEq)]
pub struct GraphTopic {
    pub name: String,
    pub msg_type: String,
    pub backend: Backend,
    /// The node publishing it; `None` for a topic fed from outside the pipeline.
    pub publisher: Option<String>,
    pub subscribers: Vec<String>,
    /// Its last sample is held for late subscribers (`topics: {NAME: {latched: true}}`).
    pub latched: bool,
}

impl GraphTopic {
    /// The topic one port names, with its publisher and subscribers so far.
    pub fn of_port(port: &PortSpec, publisher: Option<String>, subscribers: Vec<String>) -> Self {
        Self {
            name: port.topic.clone(),
            msg_type: port.msg_type.clone(),
            backend: port.backend,
            publisher,
            subscribers,
            latched: port.latched,
        }
    }
}

impl GraphNode {
    /// The wiring file handed to this node's process.
    pub fn spec(&self, bus: &BusConfig) -> NodeSpec {
        NodeSpec {
            id: self.id.clone(),
            params: self.params.clone(),
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
            bus: bus.clone(),
            launched: false,
            report: None,
            ready: None,
            launched_unix_nanos: None,
            sched: self.sched.clone(),
        }
    }

    /// A source has no inputs; when every source has finished, the run ends.
    pub fn is_source(&self) -> bool {
        self.inputs.is_empty()
    }
}

impl Graph {
    /// The nodes to start: all of them, or with `--host NAME` those assigned to that host.
    pub fn nodes_on<'a>(&'a self, host: Option<&'a str>) -> impl Iterator<Item = &'a GraphNode> + 'a {
        self.nodes.iter().filter(move |node| host.is_none() || node.host.as_deref() == host)
    }
}
