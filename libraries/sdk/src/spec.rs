//! The wiring of one node process, as the launcher hands it over: id, parameters, inputs,
//! outputs and bus settings. It arrives as a JSON file named on the command line
//! (`--spec <file>`), never through environment variables, so a node can be run by hand.

use graspflow_transport::{
    default_max_payload_bytes, default_max_queued_bytes, Backend, BusConfig, QueuePolicy, TopicConfig,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    pub id: String,
    #[serde(default)]
    pub params: serde_json::Map<String, serde_json::Value>,
    /// Input name (as the node's code knows it) to the topic it is wired to.
    #[serde(default)]
    pub inputs: BTreeMap<String, PortSpec>,
    #[serde(default)]
    pub outputs: BTreeMap<String, PortSpec>,
    #[serde(default)]
    pub bus: BusConfig,
    /// Set by the launcher, which prefixes every line with the node id itself.
    #[serde(default)]
    pub launched: bool,
    /// Where the node writes its end-of-run report (JSON), for the launcher to print; set by
    /// the launcher.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub report: Option<std::path::PathBuf>,
    /// Where the node marks that it is ready ([`crate::Context::ready`]); set by the launcher.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ready: Option<std::path::PathBuf>,
    /// When the launcher started the run (Unix nanoseconds), so a node can tell how long after
    /// the launch something first happened; set by the launcher.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub launched_unix_nanos: Option<u64>,
    /// How the OS schedules the process (`sched:` in the pipeline file), applied as it starts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sched: Option<crate::sched::Sched>,
}

/// One end of a topic: its name, message type, backend, and (for inputs) the queue policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PortSpec {
    pub topic: String,
    /// ROS 2 type name, e.g. `sensor_msgs/msg/Image`.
    #[serde(rename = "type")]
    pub msg_type: String,
    #[serde(default)]
    pub backend: Backend,
    #[serde(default)]
    pub queue: QueuePolicy,
    #[serde(default = "default_max_payload_bytes")]
    pub max_payload_bytes: usize,
    /// Inputs: the most their queue holds, bytes.
    #[serde(default = "default_max_queued_bytes")]
    pub max_queued_bytes: usize,
    /// The topic is latched: a starting subscriber takes its last sample (`graspflow_transport::Latch`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub latched: bool,
}

impl PortSpec {
    pub fn new(topic: impl Into<String>, msg_type: impl Into<String>, backend: Backend) -> Self {
        Self {
            topic: topic.into(),
            msg_type: msg_type.into(),
            backend,
            queue: QueuePolicy::default(),
            max_payload_bytes: default_max_payload_bytes(),
            max_queued_bytes: default_max_queued_bytes(),
            latched: false,
        }
    }

    pub fn topic_config(&self) -> TopicConfig {
        TopicConfig::new(self.topic.clone(), self.backend)
            .with_max_payload_bytes(self.max_payload_bytes)
            .with_max_queued_bytes(self.max_queued_bytes)
            .latched(self.latched)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("cannot read node spec {path}: {source}")]
    Read { path: String, source: std::io::Error },
    #[error("node spec {path}: {source}")]
    Parse { path: String, source: serde_json::Error },
}

impl NodeSpec {
    pub fn load(path: &Path) -> Result<Self, SpecError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|source| SpecError::Read { path: shown.clone(), source })?;
        serde_json::from_str(&text).map_err(|source| SpecError::Parse { path: shown, source })
    }
}
