//! [`Context`]: what a running node sees: its id, parameters, typed inputs and outputs, and
//! whether it has been asked to stop.

use crate::error::NodeError;
use crate::program::ProgramInfo;
use crate::spec::{NodeSpec, PortSpec};
use graspflow_schemas::{type_info, Message};
use graspflow_transport::{Bus, InputWait, Publisher, RawPublisher, RawSubscriber, Subscriber};
use serde::de::DeserializeOwned;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Debug)]
pub struct Context {
    spec: NodeSpec,
    bus: Bus,
    stop: Arc<AtomicBool>,
    /// Whether the ready mark is written (by [`Context::ready`], or the first
    /// [`Context::should_stop`]).
    said_ready: AtomicBool,
}

impl Context {
    pub fn new(spec: NodeSpec, stop: Arc<AtomicBool>) -> Self {
        let bus = Bus::new(iceoryx_node_name(&spec.id), spec.bus.clone());
        Self { spec, bus, stop, said_ready: AtomicBool::new(false) }
    }

    pub fn id(&self) -> &str {
        &self.spec.id
    }

    pub fn spec(&self) -> &NodeSpec {
        &self.spec
    }

    /// True once SIGINT or SIGTERM arrived: finish the current step and return. The first call
    /// also says the node is ready ([`Context::ready`]): a node asks it first in its loop, after
    /// it loaded what it needs and opened its ports.
    pub fn should_stop(&self) -> bool {
        if !self.said_ready.load(Ordering::Relaxed) {
            if let Err(err) = self.ready() {
                tracing::error!("{err}");
            }
        }
        self.stop.load(Ordering::Relaxed)
    }

    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    /// The parameter `name`, or `default` when the spec does not set it.
    pub fn param_or<T: DeserializeOwned>(&self, name: &str, default: T) -> Result<T, NodeError> {
        match self.spec.params.get(name) {
            None => Ok(default),
            Some(value) => serde_json::from_value(value.clone()).map_err(|source| NodeError::Param {
                node: self.spec.id.clone(),
                param: name.to_string(),
                source,
            }),
        }
    }

    /// The parameter `name`, or what `default` finds when the spec does not set it (a shipped
    /// file, say); only then is `default` called.
    pub fn param_or_else<T, E>(
        &self,
        name: &str,
        default: impl FnOnce() -> Result<T, E>,
    ) -> Result<T, NodeError>
    where
        T: DeserializeOwned,
        E: std::fmt::Display,
    {
        match self.param_or::<Option<T>>(name, None)? {
            Some(value) => Ok(value),
            None => default().map_err(|err| NodeError::Failed {
                node: self.spec.id.clone(),
                message: format!("parameter {name} (not set): {err}"),
            }),
        }
    }

    /// Fails on parameters the program does not declare, or values of the wrong kind, so a
    /// typo is never silently ignored (the launcher checks the same before starting).
    pub fn accept_params(&self, program: &ProgramInfo) -> Result<(), NodeError> {
        let node = || self.spec.id.clone();
        let unknown: Vec<String> =
            self.spec.params.keys().filter(|key| program.param(key).is_none()).cloned().collect();
        if !unknown.is_empty() {
            let known = program.param_names().join(", ");
            return Err(NodeError::UnknownParams { node: node(), unknown, known });
        }
        for (name, value) in &self.spec.params {
            match program.param(name) {
                Some(info) if !info.kind.accepts(value) => {
                    let expected = info.kind.describe();
                    return Err(NodeError::BadParam { node: node(), param: name.clone(), expected });
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Writes the node's end-of-run report (one JSON object) where the launcher will read and
    /// print it; without a launcher (no report path in the spec) it goes to standard output.
    pub fn write_report(&self, report: &serde_json::Value) -> Result<(), NodeError> {
        let text = serde_json::to_string(report).unwrap_or_default();
        match &self.spec.report {
            None => {
                println!("{text}");
                Ok(())
            }
            Some(path) => std::fs::write(path, text + "\n").map_err(|err| NodeError::Failed {
                node: self.spec.id.clone(),
                message: format!("cannot write the report {}: {err}", path.display()),
            }),
        }
    }

    /// Tells the launcher this node is ready: its ports are open and what it loads is loaded,
    /// so the launcher may start what waits for it (the rest of the graph after a recorder, a
    /// node with `start: after-ready`); a no-op without a launcher.
    pub fn ready(&self) -> Result<(), NodeError> {
        self.said_ready.store(true, Ordering::Relaxed);
        let Some(path) = &self.spec.ready else { return Ok(()) };
        std::fs::write(path, b"").map_err(|err| NodeError::Failed {
            node: self.spec.id.clone(),
            message: format!("cannot write the ready mark {}: {err}", path.display()),
        })
    }

    /// One wait over `inputs` ([`InputWait`]): a node with several inputs wakes on whichever
    /// has a sample first.
    pub fn input_wait(&self, inputs: &[&RawSubscriber]) -> Result<InputWait, NodeError> {
        let mut wait = InputWait::new()
            .map_err(|err| NodeError::Failed { node: self.spec.id.clone(), message: err.to_string() })?;
        inputs.iter().for_each(|input| wait.watch(input));
        Ok(wait)
    }

    /// Whether the pipeline wired the input `name`; nodes with optional inputs ask first.
    pub fn has_input(&self, name: &str) -> bool {
        self.spec.inputs.contains_key(name)
    }

    pub fn has_output(&self, name: &str) -> bool {
        self.spec.outputs.contains_key(name)
    }

    pub fn input<T: Message>(&self, name: &str) -> Result<Subscriber<T>, NodeError> {
        let port = self.port(&self.spec.inputs, "input", name, Some(T::TYPE_NAME))?;
        Ok(self.bus.subscriber::<T>(&port.topic_config(), port.queue)?)
    }

    pub fn output<T: Message>(&self, name: &str) -> Result<Publisher<T>, NodeError> {
        let port = self.port(&self.spec.outputs, "output", name, Some(T::TYPE_NAME))?;
        Ok(self.bus.publisher::<T>(&port.topic_config())?)
    }

    /// The input `name` if the pipeline wired it (nodes with optional inputs).
    pub fn optional_input<T: Message>(&self, name: &str) -> Result<Option<Subscriber<T>>, NodeError> {
        self.has_input(name).then(|| self.input(name)).transpose()
    }

    /// The output `name` if the pipeline wired it (nodes with optional outputs).
    pub fn optional_output<T: Message>(&self, name: &str) -> Result<Option<Publisher<T>>, NodeError> {
        self.has_output(name).then(|| self.output(name)).transpose()
    }

    /// An input of whatever type the spec declares, for nodes that handle any type.
    pub fn raw_input(&self, name: &str) -> Result<RawSubscriber, NodeError> {
        let port = self.port(&self.spec.inputs, "input", name, None)?;
        Ok(self.bus.raw_subscriber(&port.topic_config(), port.queue)?)
    }

    pub fn raw_output(&self, name: &str) -> Result<RawPublisher, NodeError> {
        let port = self.port(&self.spec.outputs, "output", name, None)?;
        let info = type_info(&port.msg_type).ok_or_else(|| NodeError::UnknownType {
            node: self.spec.id.clone(),
            port: name.to_string(),
            msg_type: port.msg_type.clone(),
        })?;
        Ok(self.bus.raw_publisher(&port.topic_config(), info.hash)?)
    }

    fn port<'a>(
        &self,
        ports: &'a std::collections::BTreeMap<String, PortSpec>,
        kind: &'static str,
        name: &str,
        expected_type: Option<&'static str>,
    ) -> Result<&'a PortSpec, NodeError> {
        let node = || self.spec.id.clone();
        let port = ports.get(name).ok_or_else(|| NodeError::MissingPort {
            node: node(),
            kind,
            port: name.to_string(),
        })?;
        match expected_type {
            Some(expected) if expected != port.msg_type => Err(NodeError::PortType {
                node: node(),
                kind,
                port: name.to_string(),
                declared: port.msg_type.clone(),
                expected,
            }),
            _ => Ok(port),
        }
    }
}

/// iceoryx2 node names allow a restricted alphabet; node ids are mapped onto it.
fn iceoryx_node_name(id: &str) -> String {
    id.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect()
}
