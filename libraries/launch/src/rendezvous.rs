//! The launcher's zenoh router, the rendezvous its nodes (and taps) connect to.

use crate::supervise::LaunchError;
use graspflow_transport::{BusConfig, NodeLinks, ZenohConfig, ZenohMode, ZenohRouter};

/// Where a node peer listens for the other nodes of its host: loopback, a port of the system's
/// choosing.
const DIRECT_LISTEN: &str = "tcp/127.0.0.1:0";

/// Free ports tried for the rendezvous before giving up (another process may take one between
/// the probe and the router's bind).
const PORT_ATTEMPTS: usize = 5;

/// The launcher's router, listening where the pipeline's `bus.zenoh.listen` says, or on a free
/// loopback port (taps find it through the registry), so that several graphs run side by side.
pub(crate) fn start_router(zenoh: &ZenohConfig) -> Result<ZenohRouter, LaunchError> {
    if !zenoh.listen.is_empty() {
        return Ok(ZenohRouter::start(zenoh)?);
    }
    let mut attempt = 1;
    loop {
        let config = ZenohConfig {
            listen: vec![free_local_endpoint()
                .map_err(|source| LaunchError::Io { path: "127.0.0.1:0".into(), source })?],
            ..zenoh.clone()
        };
        match ZenohRouter::start(&config) {
            Err(err) if attempt < PORT_ATTEMPTS => {
                tracing::debug!("rendezvous {:?}: {err}; trying another port", config.listen);
                attempt += 1;
            }
            result => return Ok(result?),
        }
    }
}

/// A TCP endpoint on loopback whose port was free a moment ago.
pub fn free_local_endpoint() -> std::io::Result<String> {
    let port = std::net::TcpListener::bind(("127.0.0.1", 0))?.local_addr()?.port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}

/// Nodes connect to their launcher's router, as peers that then link to each other directly
/// (`node_links: direct`) or as its clients (`router`); the routers reach each other (another
/// host's launcher) through the pipeline's `connect` endpoints.
pub(crate) fn node_bus(bus: &BusConfig, rendezvous: &[String]) -> BusConfig {
    let mut bus = bus.clone();
    (bus.zenoh.mode, bus.zenoh.listen) = match bus.zenoh.node_links {
        NodeLinks::Direct => (ZenohMode::Peer, vec![DIRECT_LISTEN.to_string()]),
        NodeLinks::Router => (ZenohMode::Client, vec![]),
    };
    bus.zenoh.connect = rendezvous.to_vec();
    bus
}
