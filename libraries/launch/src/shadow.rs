//! `replay --shadow NODE.PARAM=VALUE[,...]`: a second copy of the kept nodes, with the overrides,
//! on the same recorded inputs beside the first. The copies publish under [`SHADOW_PREFIX`] and
//! read each other's outputs where the kept nodes read theirs, so a shadow generator follows the
//! shadow selector's choices; both copies take the same recorded inputs.

use crate::error::BuildError;
use crate::graph::{Executable, Graph};
use graspflow_sdk::ProgramInfo;
use std::collections::{BTreeMap, BTreeSet};

/// The shadow copies' topics: `/trajectory` becomes `/shadow/trajectory`.
pub const SHADOW_PREFIX: &str = "/shadow";

fn shadow_topic(topic: &str) -> String {
    format!("{SHADOW_PREFIX}{topic}")
}

fn shadow_id(id: &str) -> String {
    format!("{id}-shadow")
}

/// One `NODE.PARAM=VALUE` of a shadow.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Override {
    node: String,
    param: String,
    value: serde_json::Value,
}

/// Reads each override against the graph of kept nodes: the node must be kept, and a built-in
/// program must declare the parameter.
pub(crate) fn parse(
    texts: &[String],
    kept: &Graph,
    catalog: &[ProgramInfo],
) -> Result<Vec<Override>, BuildError> {
    texts.iter().map(|text| parse_one(text, kept, catalog)).collect()
}

fn parse_one(text: &str, kept: &Graph, catalog: &[ProgramInfo]) -> Result<Override, BuildError> {
    let (node, param, value) =
        crate::overrides::parse(text).ok_or_else(|| BuildError::ShadowSyntax { text: text.into() })?;
    let Some(graph_node) = kept.nodes.iter().find(|n| n.id == node) else {
        let kept = kept.nodes.iter().map(|n| n.id.clone()).collect();
        return Err(BuildError::ShadowNotKept { text: text.into(), node: node.into(), kept });
    };
    if let Executable::Builtin(program) = &graph_node.executable {
        let info = catalog.iter().find(|p| p.name == program);
        if let Some(info) = info.filter(|info| info.param(param).is_none()) {
            return Err(BuildError::ShadowParam {
                text: text.into(),
                program: program.clone(),
                node: node.into(),
                param: param.into(),
                takes: info.param_names(),
            });
        }
    }
    Ok(Override { node: node.into(), param: param.into(), value })
}

/// Adds a copy of every node of `graph` (the kept ones) with `overrides` applied; returns each
/// kept output topic with its shadow's.
pub(crate) fn add_copies(graph: &mut Graph, overrides: &[Override]) -> Vec<(String, String)> {
    let outputs: BTreeSet<String> =
        graph.nodes.iter().flat_map(|n| n.outputs.values().map(|p| p.topic.clone())).collect();
    let renamed = |topic: &str| if outputs.contains(topic) { shadow_topic(topic) } else { topic.to_string() };
    let mut copies = Vec::new();
    for node in &graph.nodes {
        let mut copy = node.clone();
        copy.id = shadow_id(&node.id);
        copy.inputs.values_mut().chain(copy.outputs.values_mut()).for_each(|p| p.topic = renamed(&p.topic));
        for o in overrides.iter().filter(|o| o.node == node.id) {
            copy.params.insert(o.param.clone(), o.value.clone());
        }
        copies.push(copy);
    }
    add_shadow_topics(graph, &outputs);
    graph.nodes.extend(copies);
    outputs.into_iter().map(|t| (t.clone(), shadow_topic(&t))).collect()
}

/// The copies' topics: a shadow of each kept output, and the copies among the readers of the rest.
fn add_shadow_topics(graph: &mut Graph, outputs: &BTreeSet<String>) {
    let mut added = BTreeMap::new();
    for (name, topic) in &mut graph.topics {
        let shadows: Vec<String> = topic.subscribers.iter().map(|s| shadow_id(s)).collect();
        if outputs.contains(name) {
            let mut copy = topic.clone();
            copy.name = shadow_topic(name);
            copy.publisher = topic.publisher.as_deref().map(shadow_id);
            copy.subscribers = shadows;
            added.insert(copy.name.clone(), copy);
        } else {
            topic.subscribers.extend(shadows);
        }
    }
    graph.topics.extend(added);
}
