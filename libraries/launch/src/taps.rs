//! Programs a launch adds beside the pipeline's nodes, subscribed to its topics with queues of
//! their own: the recorder of `run --record` and the viewer of `run --view`. They are added
//! first and start first (`starts_first`), so that they are subscribed before the sources
//! publish, and they run on the host the launch was asked to run (`--host`). Which program plays
//! each part comes from the caller, and the catalogue must declare the parameters the launcher
//! gives it.

use crate::choices::{OnExit, RestartPolicy, Start};
use crate::error::BuildError;
use crate::graph::{Executable, Graph, GraphNode, GraphTopic, Restart};
use crate::provenance::Provenance;
use graspflow_schemas::graspflow_msgs::TraceEvents;
use graspflow_schemas::Message;
use graspflow_sdk::{PortSpec, ProgramInfo};
use graspflow_transport::trace::TRACE_TOPIC;
use graspflow_transport::{Backend, QueuePolicy, TopicConfig};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

/// Messages a tap's zenoh subscriber holds per topic.
const ZENOH_TAP_QUEUE: usize = 1024;

/// Record the graph's topics to an MCAP file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Record {
    /// The recorder program: it takes `output` (the file) and `metadata` (string pairs).
    pub program: String,
    pub file: PathBuf,
    /// Only these topics; every topic of the graph when empty.
    pub topics: Vec<String>,
    pub provenance: Provenance,
}

/// Serve every topic of the graph live to a viewer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct View {
    /// The viewer program: it takes `address`.
    pub program: String,
    /// `HOST:PORT`, as the viewer program reads it.
    pub address: String,
}

/// One tap to add: which program, with what, reading which topics, on which host.
struct Tap<'a> {
    role: &'static str,
    program: &'a str,
    params: serde_json::Value,
    topics: &'a [String],
    host: Option<&'a str>,
}

/// Adds the recorder `record` asks for; with the hop trace's topic when the bus traces, so that
/// a recording of every topic holds it.
pub(crate) fn add_recorder(
    graph: &mut Graph,
    record: &Record,
    catalog: &[ProgramInfo],
    host: Option<&str>,
) -> Result<(), BuildError> {
    let file = std::path::absolute(&record.file)
        .map_err(|cause| BuildError::RecordFile { path: record.file.clone(), cause })?;
    add_trace_topic(graph);
    let topics = chosen_topics(graph, &record.topics)?;
    let params = serde_json::json!({"output": file, "metadata": record.provenance.metadata(graph)});
    add_tap(graph, Tap { role: "recorder", program: &record.program, params, topics: &topics, host }, catalog)
}

/// Adds the viewer `view` asks for, reading every topic.
pub(crate) fn add_viewer(
    graph: &mut Graph,
    view: &View,
    catalog: &[ProgramInfo],
    host: Option<&str>,
) -> Result<(), BuildError> {
    let topics: Vec<String> = graph.topics.keys().cloned().collect();
    let params = serde_json::json!({"address": view.address});
    add_tap(graph, Tap { role: "viewer", program: &view.program, params, topics: &topics, host }, catalog)
}

/// The hop trace's topic among the graph's topics, fed from outside (every node sends on it),
/// when the bus traces.
fn add_trace_topic(graph: &mut Graph) {
    if graph.bus.trace {
        let name = TRACE_TOPIC.to_string();
        graph.topics.entry(name.clone()).or_insert_with(|| GraphTopic {
            name,
            msg_type: TraceEvents::TYPE_NAME.into(),
            backend: Backend::Zenoh,
            publisher: None,
            subscribers: Vec::new(),
            latched: false,
        });
    }
}

/// Adds `tap` as the graph's first node, its id the program's name (numbered if taken).
fn add_tap(graph: &mut Graph, tap: Tap, catalog: &[ProgramInfo]) -> Result<(), BuildError> {
    check_program(&tap, catalog)?;
    let id = (1..)
        .map(|n| if n == 1 { tap.program.to_string() } else { format!("{}_{n}", tap.program) })
        .find(|id| graph.nodes.iter().all(|node| &node.id != id))
        .unwrap_or_default();
    let node = GraphNode {
        id: id.clone(),
        executable: Executable::Builtin(tap.program.into()),
        params: tap.params.as_object().cloned().unwrap_or_default(),
        inputs: tap_inputs(graph, tap.topics),
        outputs: BTreeMap::new(),
        restart: Restart { policy: RestartPolicy::Never, max_restarts: 0, backoff: Duration::from_secs(1) },
        host: tap.host.map(String::from),
        on_exit: OnExit::Continue,
        start: Start::Now,
        sched: None,
        starts_first: true,
    };
    for name in tap.topics {
        if let Some(topic) = graph.topics.get_mut(name) {
            topic.subscribers.push(id.clone());
        }
    }
    graph.nodes.insert(0, node);
    Ok(())
}

/// The tap's program is in the catalogue and takes every parameter it is given.
fn check_program(tap: &Tap, catalog: &[ProgramInfo]) -> Result<(), BuildError> {
    let Some(info) = catalog.iter().find(|p| p.name == tap.program) else {
        let known = catalog.iter().map(|p| p.name.to_string()).collect();
        return Err(BuildError::UnknownProgram { role: tap.role, program: tap.program.into(), known });
    };
    let params = tap.params.as_object().into_iter().flat_map(|fields| fields.keys());
    match params.into_iter().find(|param| info.param(param).is_none()) {
        Some(param) => Err(BuildError::UndeclaredParam {
            role: tap.role,
            program: tap.program.into(),
            param: param.clone(),
        }),
        None => Ok(()),
    }
}

/// One input per topic, named after it, with the queue and payload room a tap needs.
fn tap_inputs(graph: &Graph, topics: &[String]) -> BTreeMap<String, PortSpec> {
    let mut inputs = BTreeMap::new();
    for name in topics {
        let Some(topic) = graph.topics.get(name) else { continue };
        let mut port = PortSpec::new(name.clone(), topic.msg_type.clone(), topic.backend);
        port.queue = queue_for(topic.backend, graph);
        if let Some(config) = topic_config(graph, name) {
            port.max_payload_bytes = config.max_payload_bytes;
        }
        inputs.insert(port_name(name), port);
    }
    inputs
}

fn port_name(topic: &str) -> String {
    let name: String = topic.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    name.trim_matches('_').to_string()
}

/// The topics a tap asked for `topics` reads: those, if the graph has each, or all of them.
pub fn chosen_topics(graph: &Graph, topics: &[String]) -> Result<Vec<String>, BuildError> {
    if topics.is_empty() {
        return Ok(graph.topics.keys().cloned().collect());
    }
    match topics.iter().find(|topic| !graph.topics.contains_key(*topic)) {
        Some(topic) => Err(BuildError::UnknownTopic {
            file: graph.file.clone(),
            topic: topic.clone(),
            known: graph.topics.keys().cloned().collect(),
        }),
        None => Ok(topics.to_vec()),
    }
}

/// The queue a tap's subscriber to a topic of `backend` keeps.
pub fn queue_for(backend: Backend, graph: &Graph) -> QueuePolicy {
    match backend {
        Backend::Zenoh => QueuePolicy::Queue(ZENOH_TAP_QUEUE),
        Backend::Iceoryx2 => QueuePolicy::Queue(graph.bus.iceoryx2.max_queue_depth),
    }
}

/// The largest payload each topic's publisher accepts, as its port declares.
pub fn max_payloads(graph: &Graph) -> BTreeMap<String, usize> {
    graph
        .nodes
        .iter()
        .flat_map(|n| n.outputs.values())
        .map(|p| (p.topic.clone(), p.max_payload_bytes))
        .collect()
}

/// How a tap reaches `topic`: its backend and its publisher's largest payload.
pub fn topic_config(graph: &Graph, topic: &str) -> Option<TopicConfig> {
    let declared = graph.topics.get(topic)?;
    let mut config = TopicConfig::new(topic, declared.backend);
    if let Some(max) = max_payloads(graph).get(topic) {
        config.max_payload_bytes = *max;
    }
    Some(config)
}
