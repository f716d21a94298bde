//! Which transport each topic takes. A topic is `zenoh`, `iceoryx2`, or `auto` (the default):
//! iceoryx2 when shared memory can carry it, zenoh otherwise. Shared memory can when the topic's
//! publisher is a node of the graph (not fed from outside: replay, another host, `topic pub`),
//! every subscriber runs on the publisher's host, the iceoryx2 service keeps room for
//! [`TAP_ROOM`] taps (a recorder, a viewer, `topic echo`) beside the graph's own subscribers, and
//! the topic is not latched (the latch is zenoh's).

use crate::choices::TopicBackend;
use crate::graph::{GraphNode, GraphTopic};
use crate::raw::RawPipeline;
use graspflow_transport::Backend;
use std::collections::BTreeMap;

/// Subscribers an auto topic's iceoryx2 service keeps free for taps.
pub const TAP_ROOM: usize = 3;

/// Settles every `auto` topic and gives each port its topic's backend.
pub(crate) fn resolve(raw: &RawPipeline, nodes: &mut [GraphNode], topics: &mut BTreeMap<String, GraphTopic>) {
    for topic in topics.values_mut() {
        if written(raw, &topic.name) == TopicBackend::Auto {
            topic.backend = auto(raw, topic);
        }
    }
    for node in nodes {
        for port in node.inputs.values_mut().chain(node.outputs.values_mut()) {
            if let Some(topic) = topics.get(&port.topic) {
                port.backend = topic.backend;
            }
        }
    }
}

/// The backend the file gives `topic` (its `topics:` entry), `auto` when it gives none.
pub(crate) fn written(raw: &RawPipeline, topic: &str) -> TopicBackend {
    raw.topics.get(topic).map(|t| t.backend).unwrap_or_default()
}

fn auto(raw: &RawPipeline, topic: &GraphTopic) -> Backend {
    if topic.latched {
        return Backend::Zenoh;
    }
    let host = |id: &str| raw.nodes.iter().find(|n| n.id.value == id).and_then(|n| n.host.clone());
    let Some(publisher) = topic.publisher.as_deref() else { return Backend::Zenoh };
    let one_host = topic.subscribers.iter().all(|subscriber| host(subscriber) == host(publisher));
    let room = topic.subscribers.len() + TAP_ROOM <= raw.bus.iceoryx2.max_subscribers;
    if one_host && room {
        Backend::Iceoryx2
    } else {
        Backend::Zenoh
    }
}
