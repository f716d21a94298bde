//! `replay`: a recording into a pipeline, in place of some of its nodes. The nodes it stands in
//! for do not run; the topics they published (and those fed from outside) come from the
//! recording, and what the kept nodes publish is collected. The replay's graph runs apart from
//! any live one: its own name, prefix and rendezvous, and no link to other hosts.

use crate::error::BuildError;
use crate::graph::{Executable, Graph, GraphNode};
use graspflow_recording::ReplayTopic;
use graspflow_sdk::{ProgramInfo, Trigger};
use graspflow_transport::TopicConfig;
use std::collections::BTreeSet;

/// Replay a recording into the pipeline.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Replay {
    /// The topics the recording holds.
    pub recorded: BTreeSet<String>,
    pub stand_in: StandIn,
    /// `NODE.PARAM=VALUE`s of a shadow copy of the kept nodes; none: no shadow.
    pub shadow: Vec<String>,
    /// Replay only these recorded topics; all when empty.
    pub topics: Vec<String>,
}

/// Which nodes the recording stands in for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StandIn {
    /// These; the others run.
    Replace(Vec<String>),
    /// All but these, which run.
    Keep(Vec<String>),
    /// Not said: the build fails with the nodes it could stand in for
    /// ([`BuildError::NoStandIn`]).
    Unsaid,
}

/// What a replay sends and collects.
#[derive(Clone, Debug, Default)]
pub struct ReplayTopics {
    /// What the recording feeds: topics the kept nodes read that a node it stands in for (or the
    /// world outside) published.
    pub inputs: Vec<ReplayTopic>,
    /// What the kept nodes publish.
    pub outputs: Vec<ReplayTopic>,
    /// With a shadow: each kept output topic and its shadow's.
    pub shadow_pairs: Vec<(String, String)>,
}

/// Turns `graph` into the replay's: the nodes `replay` keeps (and their shadows), fed by the
/// recording.
pub(crate) fn apply(
    graph: &mut Graph,
    replay: &Replay,
    catalog: &[ProgramInfo],
) -> Result<ReplayTopics, BuildError> {
    apart(graph)?;
    let replaced = replaced(graph, replay, catalog)?;
    graph.nodes.retain(|n| !replaced.contains(&n.id));
    for topic in graph.topics.values_mut() {
        topic.subscribers.retain(|s| !replaced.contains(s));
    }
    let overrides = crate::shadow::parse(&replay.shadow, graph, catalog)?;
    let shadow_pairs =
        if replay.shadow.is_empty() { Vec::new() } else { crate::shadow::add_copies(graph, &overrides) };
    let (inputs, outputs) = split(graph, replay, &replaced, &shadow_pairs)?;
    if inputs.is_empty() {
        return Err(BuildError::NothingRecorded { recorded: replay.recorded.iter().cloned().collect() });
    }
    Ok(ReplayTopics { inputs, outputs, shadow_pairs })
}

fn apart(graph: &mut Graph) -> Result<(), BuildError> {
    graph.name = format!("{}-replay", graph.name);
    graph.bus.prefix = format!("{}-replay-{}", graph.bus.prefix, std::process::id());
    graph.bus.zenoh.listen =
        vec![crate::rendezvous::free_local_endpoint().map_err(BuildError::ReplayEndpoint)?];
    graph.bus.zenoh.connect.clear();
    Ok(())
}

/// The ids of the nodes the recording stands in for.
fn replaced(graph: &Graph, replay: &Replay, catalog: &[ProgramInfo]) -> Result<BTreeSet<String>, BuildError> {
    let ids: Vec<String> = graph.nodes.iter().map(|n| n.id.clone()).collect();
    let named = match &replay.stand_in {
        StandIn::Replace(named) | StandIn::Keep(named) => named,
        StandIn::Unsaid => {
            let (reactive, clocked) = replayable(graph, &replay.recorded, catalog);
            return Err(BuildError::NoStandIn { file: graph.file.clone(), reactive, clocked });
        }
    };
    if let Some(node) = named.iter().find(|id| !ids.contains(id)) {
        return Err(BuildError::UnknownNode { file: graph.file.clone(), node: node.clone(), known: ids });
    }
    Ok(match &replay.stand_in {
        StandIn::Keep(kept) => ids.into_iter().filter(|id| !kept.contains(id)).collect(),
        _ => named.iter().cloned().collect(),
    })
}

/// The nodes of `graph` that can run on the `recorded` topics alone (every input they subscribe
/// to is recorded; inputs fed from outside may be missing, nothing in the graph publishes them),
/// split into those whose outputs follow from their inputs (a lockstep replay reproduces them)
/// and those that also publish on their own clock.
fn replayable(
    graph: &Graph,
    recorded: &BTreeSet<String>,
    catalog: &[ProgramInfo],
) -> (Vec<String>, Vec<String>) {
    let external = |topic: &str| graph.topics.get(topic).is_some_and(|t| t.publisher.is_none());
    let by_inputs = |node: &GraphNode| match &node.executable {
        Executable::Builtin(name) => catalog.iter().any(|p| p.name == name && p.trigger == Trigger::Inputs),
        Executable::Path(_) => false,
    };
    let fed = |node: &&GraphNode| {
        !node.inputs.is_empty()
            && node.inputs.values().all(|port| recorded.contains(&port.topic) || external(&port.topic))
    };
    let (reactive, clocked): (Vec<&GraphNode>, Vec<&GraphNode>) =
        graph.nodes.iter().filter(fed).partition(|n| by_inputs(n));
    let ids = |nodes: Vec<&GraphNode>| nodes.into_iter().map(|n| n.id.clone()).collect();
    (ids(reactive), ids(clocked))
}

/// The recording's inputs (their topics lose their publisher: the replay publishes them) and
/// the kept nodes' outputs.
fn split(
    graph: &mut Graph,
    replay: &Replay,
    replaced: &BTreeSet<String>,
    shadow_pairs: &[(String, String)],
) -> Result<(Vec<ReplayTopic>, Vec<ReplayTopic>), BuildError> {
    let (mut inputs, mut outputs) = (Vec::new(), Vec::new());
    let (payloads, file) = (crate::taps::max_payloads(graph), graph.file.clone());
    for (name, topic) in &mut graph.topics {
        let fed = topic.publisher.as_ref().is_none_or(|p| replaced.contains(p));
        let wanted = replay.topics.is_empty() || replay.topics.contains(name);
        let info = graspflow_schemas::type_info(&topic.msg_type).ok_or_else(|| BuildError::UnknownType {
            file: file.clone(),
            topic: name.clone(),
            msg_type: topic.msg_type.clone(),
        })?;
        let mut config = TopicConfig::new(name.clone(), topic.backend);
        if let Some(max) = payloads.get(name) {
            config.max_payload_bytes = *max;
        }
        let beside = shadow_pairs.iter().find(|(_, shadow)| shadow == name).map(|(kept, _)| kept.clone());
        let entry = ReplayTopic { topic: config, info, beside, subscribers: topic.subscribers.len() };
        if fed && wanted && !topic.subscribers.is_empty() && replay.recorded.contains(name) {
            topic.publisher = None;
            inputs.push(entry);
        } else if !fed {
            outputs.push(entry);
        }
    }
    Ok((inputs, outputs))
}
