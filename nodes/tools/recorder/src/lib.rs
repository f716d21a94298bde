//! The `recorder` node program: every input into one MCAP file (`graspflow run --record` adds
//! one to the graph; a pipeline can also declare it). It subscribes to every input it is given, of
//! any type and on either backend, and publishes nothing. Parameters: `output` (the file, required),
//! `flush_secs` (end a zstd chunk at least this often, 1.0) and `metadata` (string pairs written to
//! the file's `graspflow` metadata record). The file format, reading and replay live in
//! `graspflow-recording`; this crate only wires a node's ports into its writer.

use graspflow_recording::{record, RecordingWriter};
use graspflow_sdk::{Context, NodeError, ParamInfo, ParamKind, Ports, ProgramInfo, Trigger};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "recorder",
    summary: "record every input into an MCAP file (ros2msg schemas, cdr, zstd chunks)",
    params: &[
        ParamInfo::new("output", ParamKind::String, "the MCAP file to write (required)"),
        ParamInfo::new("flush_secs", ParamKind::PositiveNumber, "end a chunk at least this often (1.0)"),
        ParamInfo::new("metadata", ParamKind::Any, "string pairs for the file's `graspflow` metadata record"),
    ],
    inputs: Ports::Any,
    outputs: Ports::Fixed(&[]),
    trigger: Trigger::Inputs,
};

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let failed = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let output: Option<PathBuf> = ctx.param_or("output", None)?;
    let output =
        output.ok_or_else(|| failed("parameter output: the file to record to is required".into()))?;
    let flush_secs: f64 = ctx.param_or("flush_secs", 1.0)?;
    let metadata: BTreeMap<String, String> = ctx.param_or("metadata", BTreeMap::new())?;
    let mut subscribers =
        ctx.spec().inputs.keys().map(|name| ctx.raw_input(name)).collect::<Result<Vec<_>, _>>()?;
    let mut writer = RecordingWriter::create(&output, &metadata, Duration::from_secs_f64(flush_secs))
        .map_err(|err| failed(err.to_string()))?;
    tracing::info!(file = %output.display(), topics = subscribers.len(), "recording");
    ctx.ready()?;
    let stop = ctx.stop_flag();
    record(&mut subscribers, &mut writer, &stop).map_err(|err| failed(err.to_string()))?;
    let messages = writer.finish().map_err(|err| failed(err.to_string()))?;
    tracing::info!(messages, file = %output.display(), "recording closed");
    Ok(())
}
