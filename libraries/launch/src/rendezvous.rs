//! The launcher's zenoh router, the rendezvous its nodes (and taps) connect to. With mutual TLS
//! (`bus.zenoh.tls`), the router listens for its nodes and taps on a loopback TCP port and for
//! the other hosts on the pipeline's `quic/` endpoints, presents the host's certificate, and
//! enforces the access control [`crate::acl`] derives from the graph.

use crate::error::LaunchError;
use crate::graph::Graph;
use graspflow_transport::{BusConfig, NodeLinks, ZenohConfig, ZenohMode, ZenohRouter, ZenohTls};

/// Where a node peer listens for the other nodes of its host: loopback, a port of the system's
/// choosing.
const DIRECT_LISTEN: &str = "tcp/127.0.0.1:0";

/// The link between hosts under mutual TLS: QUIC (TLS 1.3 inside), whose send and receive streams
/// are separate objects.
pub const SECURE_LINK: &str = "quic/";

/// Free ports tried for the rendezvous before giving up (another process may take one between
/// the probe and the router's bind).
const PORT_ATTEMPTS: usize = 5;

/// The launcher's router and where its own nodes and taps reach it.
pub(crate) struct Rendezvous {
    pub router: ZenohRouter,
    pub local: Vec<String>,
}

/// The launcher's router, listening where the pipeline's `bus.zenoh.listen` says, or on a free
/// loopback port (taps find it through the registry), so that several graphs run side by side.
pub(crate) fn start_router(graph: &Graph, host: Option<&str>) -> Result<Rendezvous, LaunchError> {
    let zenoh = &graph.bus.zenoh;
    if let Some(tls) = &zenoh.tls {
        return start_tls_router(graph, tls, host);
    }
    if !zenoh.listen.is_empty() {
        return Ok(Rendezvous { router: ZenohRouter::start(zenoh)?, local: zenoh.listen.clone() });
    }
    on_free_port(zenoh, &[])
}

/// A router on a free loopback port, beside the endpoints `beside` (for other hosts).
fn on_free_port(zenoh: &ZenohConfig, beside: &[String]) -> Result<Rendezvous, LaunchError> {
    let mut attempt = 1;
    loop {
        let local =
            free_local_endpoint().map_err(|source| LaunchError::Io { path: "127.0.0.1:0".into(), source })?;
        let config = ZenohConfig { listen: [vec![local.clone()], beside.to_vec()].concat(), ..zenoh.clone() };
        match ZenohRouter::start(&config) {
            Err(err) if attempt < PORT_ATTEMPTS => {
                tracing::debug!("rendezvous {:?}: {err}; trying another port", config.listen);
                attempt += 1;
            }
            result => return Ok(Rendezvous { router: result?, local: vec![local] }),
        }
    }
}

fn start_tls_router(graph: &Graph, tls: &ZenohTls, host: Option<&str>) -> Result<Rendezvous, LaunchError> {
    let tls_error = |reason: String| LaunchError::Tls { dir: tls.dir.display().to_string(), reason };
    let host = host.ok_or_else(|| {
        tls_error("mutual TLS needs --host NAME: the launcher presents the host's certificate".into())
    })?;
    let zenoh = &graph.bus.zenoh;
    if let Some(other) = zenoh.listen.iter().chain(&zenoh.connect).find(|e| !e.starts_with(SECURE_LINK)) {
        return Err(tls_error(format!("endpoint {other}: {}", secure_link_reason(other))));
    }
    let identities = crate::certs::Identities::read(&tls.dir).map_err(|err| tls_error(err.to_string()))?;
    if !identities.hosts.iter().any(|h| h == host) {
        return Err(tls_error(format!(
            "no certificate for host {host} (it has {})",
            identities.hosts.join(", ")
        )));
    }
    let config = ZenohConfig {
        tls: Some(ZenohTls { identity: Some(host.to_string()), ..tls.clone() }),
        access_control: Some(crate::acl::rules(graph, host, identities.operator.as_deref())),
        ..zenoh.clone()
    };
    on_free_port(&config, &zenoh.listen)
}

/// Why `endpoint` may not link hosts under mutual TLS.
fn secure_link_reason(endpoint: &str) -> String {
    let why = if endpoint.starts_with("tls/") {
        "zenoh's tls/ link reads and writes one rustls stream from two tasks at once \
         (eclipse-zenoh/zenoh#2557), which loses samples and once aborted a launcher here"
    } else {
        "it is not encrypted"
    };
    format!("with bus.zenoh.tls the links between hosts are {SECURE_LINK}HOST:PORT (QUIC with mutual TLS 1.3): {why}")
}

/// A TCP endpoint on loopback whose port was free a moment ago.
pub fn free_local_endpoint() -> std::io::Result<String> {
    let port = std::net::TcpListener::bind(("127.0.0.1", 0))?.local_addr()?.port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}

/// Nodes connect to their launcher's router, as peers that then link to each other directly
/// (`node_links: direct`) or as its clients (`router`); the routers reach each other (another
/// host's launcher) through the pipeline's `connect` endpoints.
/// With access control, every node is a client (a direct link between two peers would bypass
/// the router's rules) and reaches the router over loopback, without TLS.
pub(crate) fn node_bus(bus: &BusConfig, rendezvous: &[String]) -> BusConfig {
    let mut bus = bus.clone();
    let links = if bus.zenoh.tls.is_some() { NodeLinks::Router } else { bus.zenoh.node_links };
    (bus.zenoh.mode, bus.zenoh.listen) = match links {
        NodeLinks::Direct => (ZenohMode::Peer, vec![DIRECT_LISTEN.to_string()]),
        NodeLinks::Router => (ZenohMode::Client, vec![]),
    };
    bus.zenoh.connect = rendezvous.to_vec();
    bus.zenoh.tls = None;
    bus
}
