//! `echo`: decodes every message of each input and republishes it, re-encoded, on the output
//! of the same name. It proves that a second process understands every message type, and
//! serves as a relay between backends (an iceoryx2 input wired to a zenoh output).
//!
//! - Subscribes: every input `<name>`, of whatever type the spec declares.
//! - Publishes: output `<name>` for each input `<name>`, of the same type.
//! - Parameters: `count` (integer, default unlimited): stop after relaying this many messages
//!   in all, so a pipeline built on it ends by itself.
//!
//! A sample that does not decode is logged and skipped; it is never relayed.

use graspflow_schemas::{with_message_type, DecodeError, EncodeError, Message};
use graspflow_sdk::{
    Context, NodeError, NodeSpec, ParamInfo, ParamKind, Ports, ProgramInfo, Trigger, POLL_INTERVAL,
};
use graspflow_transport::{RawPublisher, RawSubscriber};
use std::sync::atomic::{AtomicU64, Ordering};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "echo",
    summary: "decode each input and republish it on the output of the same name",
    params: &[ParamInfo {
        name: "count",
        kind: ParamKind::Count,
        doc: "stop after relaying this many messages",
    }],
    inputs: Ports::Any,
    outputs: Ports::Any,
    trigger: Trigger::Inputs,
};

#[derive(Debug, thiserror::Error)]
pub enum EchoError {
    #[error(transparent)]
    Node(#[from] NodeError),
    #[error("node {node}: input {input:?} has no output of the same name to relay to")]
    Unpaired { node: String, input: String },
    #[error("node {node}: input {input:?} is {input_type} but its output is {output_type}")]
    TypeMismatch { node: String, input: String, input_type: String, output_type: String },
    #[error("unknown message type {0:?}")]
    UnknownType(String),
    #[error(transparent)]
    Decode(#[from] DecodeError),
    #[error(transparent)]
    Encode(#[from] EncodeError),
}

/// Decodes `payload` as `msg_type` and encodes it again.
pub fn reencode(msg_type: &str, payload: &[u8]) -> Result<Vec<u8>, EchoError> {
    with_message_type!(msg_type, T => Ok(T::decode(payload)?.encode()?), unknown => Err(EchoError::UnknownType(msg_type.to_string())))
}

/// The names of the inputs, each paired with an output of the same name and type.
pub fn paired_ports(spec: &NodeSpec) -> Result<Vec<(String, String)>, EchoError> {
    spec.inputs
        .iter()
        .map(|(name, input)| {
            let output = spec
                .outputs
                .get(name)
                .ok_or_else(|| EchoError::Unpaired { node: spec.id.clone(), input: name.clone() })?;
            if output.msg_type != input.msg_type {
                return Err(EchoError::TypeMismatch {
                    node: spec.id.clone(),
                    input: name.clone(),
                    input_type: input.msg_type.clone(),
                    output_type: output.msg_type.clone(),
                });
            }
            Ok((name.clone(), input.msg_type.clone()))
        })
        .collect()
}

/// Relays every paired input on its own thread until stopped or `count` is reached.
pub fn run(ctx: &Context) -> Result<(), EchoError> {
    ctx.accept_params(&PROGRAM)?;
    let limit: Option<u64> = ctx.param_or("count", None)?;
    let relayed = AtomicU64::new(0);
    let ports = paired_ports(ctx.spec())?;
    let relays = ports
        .iter()
        .map(|(name, msg_type)| Ok((ctx.raw_input(name)?, ctx.raw_output(name)?, msg_type.as_str())))
        .collect::<Result<Vec<_>, EchoError>>()?;
    std::thread::scope(|scope| {
        let handles: Vec<_> = relays
            .into_iter()
            .map(|(input, output, msg_type)| {
                scope.spawn(|| relay(ctx, input, output, msg_type, &relayed, limit))
            })
            .collect();
        handles
            .into_iter()
            .try_for_each(|handle| handle.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    })
}

fn relay(
    ctx: &Context,
    mut input: RawSubscriber,
    output: RawPublisher,
    msg_type: &str,
    relayed: &AtomicU64,
    limit: Option<u64>,
) -> Result<(), EchoError> {
    let done = || ctx.should_stop() || limit.is_some_and(|limit| relayed.load(Ordering::Relaxed) >= limit);
    while !done() {
        let sample = match input.recv_timeout(POLL_INTERVAL) {
            Ok(Some(sample)) => sample,
            Ok(None) => continue,
            Err(err) => {
                tracing::warn!("{err}");
                continue;
            }
        };
        match reencode(msg_type, &sample.payload) {
            Ok(payload) => output.publish_bytes(payload).map_err(NodeError::from)?,
            Err(err) => {
                tracing::warn!(topic = input.topic(), "not relayed: {err}");
                continue;
            }
        }
        relayed.fetch_add(1, Ordering::Relaxed);
    }
    Ok(())
}
