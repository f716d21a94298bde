//! How a process reaches the bus: backends, zenoh endpoints, iceoryx2 capacities, topic options.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which transport carries a topic.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// Works on one host and across hosts.
    #[default]
    Zenoh,
    /// Same-host shared memory, for large messages such as camera frames.
    Iceoryx2,
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Zenoh => "zenoh",
            Self::Iceoryx2 => "iceoryx2",
        })
    }
}

/// Settings shared by every topic of one process.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct BusConfig {
    /// Namespace of every zenoh key and iceoryx2 service name, so that graphs can share a host.
    pub prefix: String,
    pub zenoh: ZenohConfig,
    pub iceoryx2: Iceoryx2Config,
    /// Whether nodes send the hop trace (when each took and published a frame's messages) on
    /// `/graspflow/trace`, for `run --json`'s `latency_stages_ms` and `graspflow trace`.
    pub trace: bool,
}

impl Default for BusConfig {
    fn default() -> Self {
        Self {
            prefix: "graspflow".into(),
            zenoh: ZenohConfig::default(),
            iceoryx2: Iceoryx2Config::default(),
            trace: true,
        }
    }
}

/// The zenoh session: mode, where to listen and connect, and discovery.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ZenohConfig {
    pub mode: ZenohMode,
    /// Endpoints to listen on, e.g. `tcp/0.0.0.0:7447` or `unixsock-stream//tmp/graspflow.sock`.
    pub listen: Vec<String>,
    /// Endpoints of peers or routers to connect to, e.g. `tcp/192.168.1.20:7447`.
    pub connect: Vec<String>,
    /// Find peers on the local network by UDP multicast.
    pub multicast_scouting: bool,
    /// How the nodes that one launcher starts reach each other over zenoh.
    pub node_links: NodeLinks,
    /// Mutual TLS on the links between hosts, with access control generated from the graph.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tls: Option<ZenohTls>,
    /// Set by the launcher for each session it starts, never in a pipeline file: the session's
    /// zenoh id (hex), which the access-control rules name.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(skip)]
    pub session_id: Option<String>,
    /// Set by the launcher for its router, never in a pipeline file: zenoh's `access_control`
    /// section.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(skip)]
    pub access_control: Option<serde_json::Value>,
}

impl Default for ZenohConfig {
    fn default() -> Self {
        Self {
            mode: ZenohMode::Peer,
            listen: vec![],
            connect: vec![],
            multicast_scouting: true,
            node_links: NodeLinks::default(),
            tls: None,
            session_id: None,
            access_control: None,
        }
    }
}

/// Where a session finds its certificates: a folder made by `graspflow certs init`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ZenohTls {
    /// The folder with `ca.pem` and each identity's `NAME.pem` and `NAME.key` (relative to the
    /// pipeline file).
    pub dir: std::path::PathBuf,
    /// Set by the launcher (the host's name) or a tap's `--identity`, never in a pipeline file: the
    /// certificate this session presents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(skip)]
    pub identity: Option<String>,
}

impl ZenohTls {
    /// The CA certificate every peer's certificate is checked against.
    pub fn ca(&self) -> std::path::PathBuf {
        self.dir.join(CA_FILE)
    }

    /// `identity`'s certificate and private key.
    pub fn pair(&self, identity: &str) -> (std::path::PathBuf, std::path::PathBuf) {
        (self.dir.join(format!("{identity}.pem")), self.dir.join(format!("{identity}.key")))
    }
}

/// The CA certificate's file name in a certificates folder.
pub const CA_FILE: &str = "ca.pem";

/// How a launcher's nodes reach each other. Either way they meet at the launcher's router, which
/// also serves taps and the routers of other hosts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum NodeLinks {
    /// Each node is a zenoh peer listening on loopback; peers learn of each other from the
    /// router (gossip) and connect directly, so a sample between two nodes takes one TCP leg.
    #[default]
    Direct,
    /// Each node is a client of the router; every sample crosses it (two TCP legs).
    Router,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum ZenohMode {
    #[default]
    Peer,
    Client,
    Router,
}

impl ZenohMode {
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::Peer => "peer",
            Self::Client => "client",
            Self::Router => "router",
        }
    }
}

/// Capacities of the iceoryx2 services. Every process of a graph must use the same values:
/// iceoryx2 refuses to open a service whose capacities differ from its creator's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Iceoryx2Config {
    pub max_publishers: usize,
    pub max_subscribers: usize,
    /// The deepest queue a subscriber may ask for.
    pub max_queue_depth: usize,
    pub max_nodes: usize,
}

impl Default for Iceoryx2Config {
    fn default() -> Self {
        Self { max_publishers: 4, max_subscribers: 8, max_queue_depth: 32, max_nodes: 32 }
    }
}

/// What one topic is: its name, its backend and the largest payload it accepts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopicConfig {
    /// A slash-separated name such as `/camera/image`.
    pub name: String,
    #[serde(default)]
    pub backend: Backend,
    #[serde(default = "default_max_payload_bytes")]
    pub max_payload_bytes: usize,
    /// The most a zenoh subscriber of it holds in its queue, bytes: past it the oldest samples go
    /// (counted as lost), whatever the queue's depth.
    #[serde(default = "default_max_queued_bytes")]
    pub max_queued_bytes: usize,
    /// A starting subscriber asks the topic's latch for its last sample (zenoh; see [`crate::Latch`]).
    #[serde(default)]
    pub latched: bool,
}

impl TopicConfig {
    pub fn new(name: impl Into<String>, backend: Backend) -> Self {
        Self {
            name: name.into(),
            backend,
            max_payload_bytes: default_max_payload_bytes(),
            max_queued_bytes: default_max_queued_bytes(),
            latched: false,
        }
    }

    pub fn with_max_queued_bytes(mut self, max_queued_bytes: usize) -> Self {
        self.max_queued_bytes = max_queued_bytes;
        self
    }

    pub fn latched(mut self, latched: bool) -> Self {
        self.latched = latched;
        self
    }

    pub fn with_max_payload_bytes(mut self, max_payload_bytes: usize) -> Self {
        self.max_payload_bytes = max_payload_bytes;
        self
    }

    /// The key (zenoh) or service name (iceoryx2) of this topic under `prefix`.
    pub fn address(&self, prefix: &str) -> String {
        let name = self.name.trim_matches('/');
        let prefix = prefix.trim_matches('/');
        if prefix.is_empty() {
            name.to_string()
        } else {
            format!("{prefix}/{name}")
        }
    }
}

/// 16 MiB: room for uncompressed 1080p rgb8 frames, small enough to catch runaway sizes.
pub fn default_max_payload_bytes() -> usize {
    16 * 1024 * 1024
}

/// Four of the largest payloads, or 280 camera frames.
pub fn default_max_queued_bytes() -> usize {
    64 * 1024 * 1024
}

/// How a subscriber's queue behaves when messages arrive faster than it takes them.
/// Overflow drops the oldest message, never silently: drops are counted in the stats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QueuePolicy {
    /// Only the newest message is kept (camera frames).
    KeepLatest,
    /// Up to this many messages are kept.
    Queue(usize),
}

impl Default for QueuePolicy {
    fn default() -> Self {
        Self::Queue(64)
    }
}

impl QueuePolicy {
    pub fn depth(&self) -> usize {
        match self {
            Self::KeepLatest => 1,
            Self::Queue(depth) => (*depth).max(1),
        }
    }
}
