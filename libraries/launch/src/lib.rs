//! Pipeline files, in two stages: [`raw::RawPipeline`] is the YAML file as written (every name
//! keeps its line and column), [`Graph`] the validated graph that the launcher runs. Loading
//! reports every error at once, each as `file:line:column: message`.
//!
//! Validation rejects unknown keys, duplicate node ids, unknown programs or executables,
//! parameters a program does not take or values of the wrong kind, ports a program does not
//! have, unknown message types, two publishers of one topic, inputs nobody publishes (unless
//! `external`), type mismatches between publisher and subscriber, and bad values (negative
//! backoff, unknown backend, a queue of 0).

pub mod acl;
pub mod backend;
pub mod certs;
mod denials;
mod diagnostic;
mod graph;
pub mod hosts;
pub mod latches;
mod overrides;
mod process;
pub mod raw;
pub mod registry;
mod rendezvous;
mod supervise;
pub mod trace;
mod validate;

pub use diagnostic::{Diagnostic, PipelineError};
pub use graph::{Executable, Graph, GraphNode, GraphTopic, Restart};
pub use overrides::parse as parse_override;
pub use raw::{OnExit, RestartPolicy};
pub use registry::{registry_dir, RunningNode, RunningPipeline};
pub use rendezvous::free_local_endpoint;
pub use supervise::{run, run_until, LaunchError, NodeSummary, RunOptions, RunSummary, StopReason};

use graspflow_sdk::ProgramInfo;

/// How long the launcher waits for a `starts_first` node to say it is subscribed.
pub const READY_PATIENCE: std::time::Duration = std::time::Duration::from_secs(10);
use std::path::Path;

/// Reads and validates a pipeline file, with `overrides` (`node.param=value`) applied.
pub fn load(path: &Path, overrides: &[String], catalog: &[ProgramInfo]) -> Result<Graph, PipelineError> {
    let text = std::fs::read_to_string(path).map_err(|err| PipelineError {
        file: path.display().to_string(),
        diagnostics: vec![Diagnostic { line: 0, column: 0, message: format!("cannot read: {err}") }],
    })?;
    load_text(path, &text, overrides, catalog)
}

/// Validates a pipeline given as text (one built into a binary, say); `path` names it in errors
/// and its folder is where relative `path:` executables are looked for.
pub fn load_text(
    path: &Path,
    text: &str,
    overrides: &[String],
    catalog: &[ProgramInfo],
) -> Result<Graph, PipelineError> {
    let file = path.display().to_string();
    let fail = |diagnostics| PipelineError { file: file.clone(), diagnostics };
    let mut raw = parse(text).map_err(|d| fail(vec![d]))?;
    overrides::apply(&mut raw, overrides).map_err(fail)?;
    validate::validate(&raw, path, catalog).map_err(fail)
}

/// Stage one alone: the file as written.
pub fn parse(text: &str) -> Result<raw::RawPipeline, Diagnostic> {
    serde_saphyr::from_str(text).map_err(|err| {
        let (line, column) = err.location().map(|l| (l.line(), l.column())).unwrap_or((0, 0));
        Diagnostic { line, column, message: err.without_snippet().to_string() }
    })
}

/// The JSON schema of pipeline files, for editors.
pub fn json_schema() -> String {
    let schema = schemars::schema_for!(raw::RawPipeline);
    serde_json::to_string_pretty(&schema).unwrap_or_default() + "\n"
}
