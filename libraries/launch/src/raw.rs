//! Stage one: the pipeline file as written. Every name a validation error may point at keeps
//! its line and column (`Spanned`); unknown keys are rejected by the parser itself.

use crate::choices::{OnExit, RestartPolicy, Start, TopicBackend};
use graspflow_transport::BusConfig;
use schemars::JsonSchema;
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::collections::BTreeMap;

/// A pipeline: the nodes of one graph, how they are wired, and how they reach each other.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPipeline {
    /// A name for logs and run folders; the file name when absent.
    pub name: Option<String>,
    /// zenoh settings (mode, endpoints, scouting), the key prefix, iceoryx2 capacities.
    #[serde(default)]
    pub bus: BusConfig,
    /// Per-topic transport settings; topics not listed are `backend: auto`.
    #[serde(default)]
    pub topics: BTreeMap<String, RawTopic>,
    pub nodes: Vec<RawNode>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawTopic {
    /// zenoh, iceoryx2, or auto (the default): iceoryx2 when the publisher is a node of the
    /// graph and every subscriber runs on its host, zenoh otherwise.
    #[serde(default)]
    pub backend: TopicBackend,
    /// Largest payload accepted on this topic, bytes.
    pub max_payload_bytes: Option<usize>,
    /// The most each zenoh subscriber of this topic holds in its queue, bytes (default 64 MiB);
    /// the oldest samples go past it. All subscribers' together must fit in the host's memory.
    pub max_queued_bytes: Option<usize>,
    /// Keep the last sample for subscribers that start later (state that must hold, such as an
    /// e-stop): each host's launcher holds it and a starting subscriber asks for it. zenoh only.
    #[serde(default)]
    pub latched: bool,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawNode {
    /// Unique within the pipeline: letters, digits, `_` and `-`.
    #[schemars(with = "String")]
    pub id: Spanned<String>,
    /// A built-in node program (`graspflow nodes` lists them).
    #[schemars(with = "Option<String>")]
    pub program: Option<Spanned<String>>,
    /// Or an executable of your own, built on the node SDK; relative to the pipeline file.
    #[schemars(with = "Option<String>")]
    pub path: Option<Spanned<String>>,
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, serde_json::Value>")]
    pub params: BTreeMap<String, Spanned<serde_json::Value>>,
    /// Input name to the topic it subscribes to.
    #[serde(default)]
    pub inputs: BTreeMap<String, RawPort>,
    /// Output name to the topic it publishes.
    #[serde(default)]
    pub outputs: BTreeMap<String, RawPort>,
    #[serde(default)]
    pub restart: RawRestart,
    /// The host that runs this node: `graspflow run --host NAME` starts the nodes of host NAME and
    /// refuses a pipeline with a node that names none; a run without `--host` starts every node.
    pub host: Option<String>,
    /// What its clean exit does to the run: `continue` (default) or `shutdown`, which ends the
    /// whole run (as `on_exit=Shutdown()` does in `ros2 launch`); e.g. an experiment driver.
    #[serde(default)]
    pub on_exit: OnExit,
    /// `now` (default) or `after-ready`: started once every other node of its host said it is
    /// ready, within `graspflow run --ready-timeout` (60 s).
    #[serde(default)]
    pub start: Start,
    /// How the OS schedules the node's process: a real-time policy, CPUs, locked memory.
    pub sched: Option<RawSched>,
}

/// `sched: {policy: fifo, priority: 50, cpus: [1], lock_memory: true, if_denied: warn}`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSched {
    /// `other` (default), `fifo` or `rr`.
    #[schemars(with = "Option<String>")]
    pub policy: Option<Spanned<String>>,
    /// 1..99 under `fifo` and `rr` (higher runs first); none under `other`.
    #[schemars(with = "Option<i64>")]
    pub priority: Option<Spanned<i64>>,
    /// The CPUs the process may run on (default: any).
    #[schemars(with = "Option<Vec<u32>>")]
    pub cpus: Option<Spanned<Vec<i64>>>,
    /// Lock the process's memory in RAM (no page faults to disk on the control path).
    #[serde(default)]
    pub lock_memory: bool,
    /// `fail` (default): a machine that does not allow it fails the launch, naming the node;
    /// `warn`: a warning, and the node runs without it.
    #[schemars(with = "Option<String>")]
    pub if_denied: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPort {
    #[schemars(with = "String")]
    pub topic: Spanned<String>,
    /// ROS 2 message type, e.g. `sensor_msgs/msg/Image`. Required on outputs whose program does
    /// not fix it; on inputs it is checked against the publisher's.
    #[serde(rename = "type")]
    #[schemars(with = "Option<String>")]
    pub msg_type: Option<Spanned<String>>,
    /// Inputs only: `keep_latest`, or the depth of the queue (default 64).
    pub queue: Option<RawQueue>,
    /// Inputs only: fed from outside this pipeline (replay, another host); no publisher needed.
    #[serde(default)]
    pub external: bool,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum RawQueue {
    Depth(#[schemars(with = "u32")] Spanned<i64>),
    Named(#[schemars(with = "String")] Spanned<String>),
}

#[derive(Debug, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRestart {
    #[serde(default)]
    pub policy: RestartPolicy,
    /// Restarts allowed before the run gives up on the node (default 3).
    pub max_restarts: Option<u32>,
    /// Wait before the first restart, doubled for each further one (default 0.5 s).
    #[schemars(with = "Option<f64>")]
    pub backoff_secs: Option<Spanned<f64>>,
}
