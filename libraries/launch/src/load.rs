//! Reading a pipeline: the file as written, with `--set` overrides applied, validated into the
//! graph.

use crate::diagnostic::{Diagnostic, PipelineError};
use crate::graph::Graph;
use crate::raw::RawPipeline;
use graspflow_sdk::ProgramInfo;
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
    crate::overrides::apply(&mut raw, overrides).map_err(fail)?;
    crate::validate::validate(&raw, path, catalog).map_err(fail)
}

/// Stage one alone: the file as written.
pub fn parse(text: &str) -> Result<RawPipeline, Diagnostic> {
    serde_saphyr::from_str(text).map_err(|err| {
        let (line, column) = err.location().map(|l| (l.line(), l.column())).unwrap_or((0, 0));
        Diagnostic { line, column, message: err.without_snippet().to_string() }
    })
}
