//! The `foxglove_bridge` node program (ports and parameters in the crate docs).

use crate::bridge::BridgeConfig;
use crate::{parse_address, Bridge};
use graspflow_schemas::TypeInfo;
use graspflow_sdk::{Context, NodeError, ParamInfo, ParamKind, Ports, ProgramInfo, Trigger};
use graspflow_transport::RawSubscriber;
use std::collections::BTreeSet;
use std::time::Duration;

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "foxglove_bridge",
    summary: "every input, live, to Foxglove over its WebSocket protocol (ros2msg schemas, cdr)",
    params: &[
        ParamInfo::new("address", ParamKind::String, "HOST:PORT to listen on (127.0.0.1:8765)"),
        ParamInfo::new("latched", ParamKind::Any, "topics whose last message a new client gets"),
        ParamInfo::new(
            "backlog",
            ParamKind::Count,
            "messages queued per client before its oldest drop (128)",
        ),
        ParamInfo::new("name", ParamKind::String, "server name shown in Foxglove (the node id)"),
    ],
    inputs: Ports::Any,
    outputs: Ports::Fixed(&[]),
    trigger: Trigger::Inputs,
};

pub const DEFAULT_ADDRESS: &str = "127.0.0.1:8765";
const DEFAULT_LATCHED: [&str; 3] = ["/robot_description", "/tf_static", "/camera/camera_info"];

/// Sleep between rounds over the subscribers when none had a sample.
const IDLE: Duration = Duration::from_micros(300);

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let failed = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let config = config(ctx)?;
    let mut inputs = Vec::new();
    for (name, port) in &ctx.spec().inputs {
        let info = graspflow_schemas::type_info(&port.msg_type)
            .ok_or_else(|| failed(format!("input {name}: unknown message type {}", port.msg_type)))?;
        inputs.push((port.topic.clone(), info, ctx.raw_input(name)?));
    }
    ctx.ready()?;
    let topics: Vec<(String, &'static TypeInfo)> =
        inputs.iter().map(|(t, info, _)| (t.clone(), *info)).collect();
    let bridge = Bridge::start(&topics, &config).map_err(|err| failed(err.to_string()))?;
    tracing::info!(
        "Foxglove WebSocket server on ws://{}:{} ({} topics): open it in Foxglove with Open connection > Foxglove WebSocket",
        config.host,
        bridge.port(),
        topics.len()
    );
    let mut subscribers: Vec<RawSubscriber> = inputs.into_iter().map(|(_, _, s)| s).collect();
    let relayed = relay_until_stopped(&bridge, &mut subscribers, ctx);
    tracing::info!(relayed, clients = bridge.clients(), "foxglove_bridge done");
    bridge.stop();
    Ok(())
}

fn config(ctx: &Context) -> Result<BridgeConfig, NodeError> {
    let address: String = ctx.param_or("address", DEFAULT_ADDRESS.to_string())?;
    let (host, port) = parse_address(&address)
        .map_err(|err| NodeError::Failed { node: ctx.id().to_string(), message: err.to_string() })?;
    let latched: BTreeSet<String> = ctx.param_or("latched", DEFAULT_LATCHED.map(String::from).into())?;
    Ok(BridgeConfig {
        name: ctx.param_or("name", ctx.id().to_string())?,
        host,
        port,
        backlog: ctx.param_or("backlog", 128usize)?.max(1),
        latched,
    })
}

/// Relays every sample until the node is told to stop; returns how many were relayed.
fn relay_until_stopped(bridge: &Bridge, subscribers: &mut [RawSubscriber], ctx: &Context) -> u64 {
    let mut relayed = 0u64;
    while !ctx.should_stop() {
        let mut busy = false;
        for (index, subscriber) in subscribers.iter_mut().enumerate() {
            loop {
                match subscriber.try_recv() {
                    Ok(Some(sample)) => {
                        bridge.relay(index, &sample.payload);
                        relayed += 1;
                        busy = true;
                    }
                    Ok(None) => break,
                    Err(err) => tracing::warn!("{}: {err}", subscriber.topic()),
                }
            }
        }
        if !busy {
            std::thread::sleep(IDLE);
        }
    }
    relayed
}
