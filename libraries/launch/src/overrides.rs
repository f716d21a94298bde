//! `--set node.param=value`: parameters changed from the command line, before validation.

use crate::diagnostic::Diagnostic;
use crate::raw::RawPipeline;
use serde_saphyr::Spanned;

fn usage(message: String) -> Diagnostic {
    Diagnostic { line: 0, column: 0, message }
}

/// Applies each `node.param=value`; the value is read as YAML (`3`, `true`, `grid`).
pub fn apply(raw: &mut RawPipeline, overrides: &[String]) -> Result<(), Vec<Diagnostic>> {
    let errors: Vec<Diagnostic> = overrides.iter().filter_map(|o| apply_one(raw, o).err()).collect();
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

/// `node.param=value` split into its node, parameter and value, the value read as YAML (`3`,
/// `true`, `grid`: text that is not YAML stays text); `None` without the `.` and the `=`.
pub fn parse(text: &str) -> Option<(&str, &str, serde_json::Value)> {
    let (target, value) = text.split_once('=')?;
    let (node_id, param) = target.split_once('.')?;
    let value = serde_saphyr::from_str(value).unwrap_or_else(|_| serde_json::Value::String(value.into()));
    Some((node_id, param, value))
}

fn apply_one(raw: &mut RawPipeline, text: &str) -> Result<(), Diagnostic> {
    let (node_id, param, value) =
        parse(text).ok_or_else(|| usage(format!("--set {text:?}: expected node.param=value")))?;
    let node = raw
        .nodes
        .iter_mut()
        .find(|n| n.id.value == node_id)
        .ok_or_else(|| usage(format!("--set {text:?}: the pipeline has no node {node_id:?}")))?;
    let at = node.params.get(param).map(|v| v.referenced).unwrap_or_else(|| node.id.referenced);
    node.params.insert(param.to_string(), Spanned::new(value, at, at));
    Ok(())
}
