//! The launcher holds the last sample of every latched topic a node of its host reads
//! ([`graspflow_transport::Latch`]), from before its nodes start until the run ends, so a node
//! that starts or restarts later (an executor after a crash) takes the state it must obey (an
//! e-stop engaged while it was down).

use crate::error::LaunchError;
use crate::graph::Graph;
use crate::session::{launcher_client, launcher_session_id, LATCH_ID};
use graspflow_transport::{Backend, Bus, BusConfig, Latch, TopicConfig};

/// The latches of one launcher, on a session of their own.
pub(crate) struct Latches {
    _latches: Vec<Latch>,
    _bus: Bus,
}

/// The topics `host`'s launcher latches: latched ones that a node it runs reads.
pub fn latched_here<'g>(graph: &'g Graph, host: Option<&str>) -> Vec<&'g str> {
    let here = |id: &String| {
        graph.nodes.iter().any(|n| &n.id == id && (host.is_none() || n.host.as_deref() == host))
    };
    let topics = graph.topics.values().filter(|t| t.latched && t.backend == Backend::Zenoh);
    topics.filter(|t| t.subscribers.iter().any(here)).map(|t| t.name.as_str()).collect()
}

/// Holds `graph`'s latched topics for `host`; `None` when there are none. A latch that cannot
/// start stops the run: the state it holds is what keeps an arm still.
pub(crate) fn hold(
    graph: &Graph,
    host: Option<&str>,
    bus: &BusConfig,
    rendezvous: &[String],
) -> Result<Option<Latches>, LaunchError> {
    let topics = latched_here(graph, host);
    if topics.is_empty() {
        return Ok(None);
    }
    let mut config = launcher_client(bus, rendezvous);
    config.zenoh.session_id = launcher_session_id(graph, host, LATCH_ID);
    let bus = Bus::new("graspflow-latch", config);
    let latches = topics
        .iter()
        .map(|name| {
            bus.latch(&TopicConfig::new(*name, Backend::Zenoh))
                .map_err(|err| LaunchError::Latch { topic: name.to_string(), reason: err.to_string() })
        })
        .collect::<Result<Vec<_>, _>>()?;
    tracing::info!(?topics, "holding the last sample of the latched topics");
    Ok(Some(Latches { _latches: latches, _bus: bus }))
}
