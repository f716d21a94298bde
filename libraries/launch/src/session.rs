//! The launcher's own zenoh sessions (its word to the other hosts, the trace collector, the
//! latches) and the ids sessions take under access control. Apart from the modules that open
//! the sessions and the one that writes the rules, so that each imports these and none the other.

use crate::graph::Graph;
use graspflow_transport::{BusConfig, ZenohMode};

/// The id the launcher's own sessions (its word to other hosts, the trace collector) take.
pub const LAUNCHER_ID: &str = "graspflow-launch";

/// The launcher's session id under access control for its latches.
pub const LATCH_ID: &str = "graspflow-latch";

/// The topic the launchers of one pipeline on several hosts talk on.
pub const HOSTS_TOPIC: &str = "/launch/hosts";

/// The zenoh id (hex, 16 digits) of `node`'s `start`-th process on `host`: a hash, so the rules
/// can name it before the process exists, and another on each restart (a killed process's session
/// lingers in the router until its lease ends).
pub fn session_id(prefix: &str, host: &str, node: &str, start: u32) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in format!("{prefix}\u{0}{host}\u{0}{node}\u{0}{start}").bytes() {
        hash = (hash ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{:016x}", hash | 1 << 63)
}

/// The zenoh id of the launcher's own session `id` ([`LAUNCHER_ID`], [`LATCH_ID`]) on `host`,
/// when the graph runs under access control, which names it; `None` otherwise (any id will do).
pub fn launcher_session_id(graph: &Graph, host: Option<&str>, id: &str) -> Option<String> {
    let host = host.filter(|_| graph.bus.zenoh.tls.is_some())?;
    Some(session_id(&graph.bus.prefix, host, id, 0))
}

/// A launcher's own session (its word to other hosts, the trace collector): a client of its
/// router that sends no hop trace.
pub(crate) fn launcher_client(bus: &BusConfig, rendezvous: &[String]) -> BusConfig {
    let mut config = bus.clone();
    (config.zenoh.mode, config.zenoh.listen, config.zenoh.connect) =
        (ZenohMode::Client, vec![], rendezvous.to_vec());
    config.trace = false;
    config
}
