//! Pipeline files, in two stages: [`raw::RawPipeline`] is the YAML file as written (every name
//! keeps its line and column), [`Graph`] the validated graph that the launcher runs. Loading
//! reports every error at once, each as `file:line:column: message`.
//!
//! Validation rejects unknown keys, duplicate node ids, unknown programs or executables,
//! parameters a program does not take or values of the wrong kind, ports a program does not
//! have, unknown message types, two publishers of one topic, inputs nobody publishes (unless
//! `external`), type mismatches between publisher and subscriber, and bad values (negative
//! backoff, unknown backend, a queue of 0).
//!
//! [`GraphBuilder`] turns a pipeline and what a command asks of it (taps, a host, a replay) into
//! the [`LaunchPlan`] that runs.

pub mod acl;
pub mod backend;
mod builder;
pub mod certs;
mod choices;
mod denials;
mod diagnostic;
mod error;
mod graph;
pub mod hosts;
pub mod latches;
mod load;
mod overrides;
mod process;
pub mod provenance;
pub mod raw;
mod readiness;
pub mod registry;
mod rendezvous;
pub mod replay;
pub mod session;
mod shadow;
mod supervise;
pub mod taps;
pub mod trace;
mod validate;

pub use builder::{GraphBuilder, LaunchPlan, Links, RunSettings};
pub use choices::{OnExit, RestartPolicy, Start, TopicBackend};
pub use diagnostic::{Diagnostic, PipelineError};
pub use error::{BuildError, LaunchError};
pub use graph::{Executable, Graph, GraphNode, GraphTopic, Restart};
pub use load::{load, load_text, parse};
pub use registry::{registry_dir, RunningNode, RunningPipeline};
pub use rendezvous::free_local_endpoint;
pub use supervise::{NodeSummary, RunSummary, StopReason, READY_PATIENCE};

/// The JSON schema of pipeline files, for editors.
pub fn json_schema() -> String {
    let schema = schemars::schema_for!(raw::RawPipeline);
    serde_json::to_string_pretty(&schema).unwrap_or_default() + "\n"
}
