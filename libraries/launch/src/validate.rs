//! Raw file to validated graph. Collects every error it finds, not just the first.

use crate::diagnostic::Diagnostic;
use crate::graph::{Executable, Graph, GraphNode, GraphTopic, Restart};
use crate::raw::{RawNode, RawPipeline, RawPort, RawQueue, RawSched};
use graspflow_sdk::{IfDenied, PortSpec, Ports, ProgramInfo, Sched, SchedPolicy};
use graspflow_transport::{default_max_payload_bytes, default_max_queued_bytes, Backend, QueuePolicy};
use serde_saphyr::{Location, Spanned};
use std::collections::{BTreeMap, HashSet};
use std::path::Path;
use std::time::Duration;

const DEFAULT_MAX_RESTARTS: u32 = 3;
const DEFAULT_BACKOFF_SECS: f64 = 0.5;

struct Checker<'a> {
    catalog: &'a [ProgramInfo],
    dir: &'a Path,
    diagnostics: Vec<Diagnostic>,
}

/// Validates `raw`, read from `file`, against the programs of `catalog`.
pub fn validate(raw: &RawPipeline, file: &Path, catalog: &[ProgramInfo]) -> Result<Graph, Vec<Diagnostic>> {
    let dir = file.parent().unwrap_or(Path::new("."));
    let mut checker = Checker { catalog, dir, diagnostics: Vec::new() };
    checker.unique_ids(&raw.nodes);
    let mut nodes: Vec<GraphNode> = raw.nodes.iter().filter_map(|node| checker.node(node, raw)).collect();
    let mut topics = checker.topics(raw, &mut nodes);
    crate::backend::resolve(raw, &mut nodes, &mut topics);
    checker.queued_bytes(raw, &nodes);
    let bus = checker.bus(raw);
    if checker.diagnostics.is_empty() {
        let name = raw.name.clone().unwrap_or_else(|| file_stem(file));
        Ok(Graph { name, file: file.to_path_buf(), bus, nodes, topics })
    } else {
        Err(checker.diagnostics)
    }
}

fn file_stem(file: &Path) -> String {
    file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "pipeline".into())
}

impl Checker<'_> {
    /// Each topic's queue holds at least one of its payloads, and the zenoh subscribers of each
    /// host together may queue no more than this host's memory.
    fn queued_bytes(&mut self, raw: &RawPipeline, nodes: &[GraphNode]) {
        for (name, topic) in &raw.topics {
            let payload = topic.max_payload_bytes.unwrap_or_else(default_max_payload_bytes);
            let queued = topic.max_queued_bytes.unwrap_or_else(default_max_queued_bytes);
            if payload > queued {
                let message = format!("topic {name}: max_payload_bytes ({payload}) is more than max_queued_bytes ({queued}): a subscriber's queue could not hold one sample");
                self.error(&first_use(raw, name), message);
            }
        }
        let Some(memory) = host_memory_bytes() else { return };
        let mut by_host: BTreeMap<Option<&str>, u64> = BTreeMap::new();
        for node in nodes {
            let queued = node
                .inputs
                .values()
                .filter(|p| p.backend == Backend::Zenoh)
                .map(|p| p.max_queued_bytes as u64);
            *by_host.entry(node.host.as_deref()).or_default() += queued.sum::<u64>();
        }
        for (host, total) in by_host.into_iter().filter(|(_, total)| *total > memory) {
            let on = host.map_or(String::new(), |h| format!(" on host {h}"));
            let at = raw
                .nodes
                .iter()
                .find(|n| n.host.as_deref() == host)
                .map_or(Location::UNKNOWN, |n| n.id.referenced);
            let message = format!(
                "the zenoh subscribers{on} may queue {} MiB in all (max_queued_bytes of each topic, per subscriber), more than this host's {} MiB of memory: lower max_queued_bytes in the topics section",
                total >> 20,
                memory >> 20
            );
            self.error(&at, message);
        }
    }

    /// The bus section, its certificates folder taken relative to the file; the fields the
    /// launcher sets (a session's id, the router's rules, the certificate presented) may not come
    /// from a file.
    fn bus(&mut self, raw: &RawPipeline) -> graspflow_transport::BusConfig {
        let mut bus = raw.bus.clone();
        let zenoh = &mut bus.zenoh;
        let forged = [
            ("session_id", zenoh.session_id.is_some()),
            ("access_control", zenoh.access_control.is_some()),
            ("tls.identity", zenoh.tls.as_ref().is_some_and(|t| t.identity.is_some())),
        ];
        for (field, set) in forged {
            if set {
                self.diagnostics.push(Diagnostic {
                    line: 0,
                    column: 0,
                    message: format!("bus.zenoh.{field} is set by the launcher, not in a pipeline file (access control is derived from the graph: `graspflow acl`)"),
                });
            }
        }
        if let Some(tls) = zenoh.tls.as_mut() {
            tls.dir = self.dir.join(&tls.dir);
        }
        bus
    }

    fn error(&mut self, at: &Location, message: impl Into<String>) {
        self.diagnostics.push(Diagnostic::at(at, message));
    }

    fn unique_ids(&mut self, nodes: &[RawNode]) {
        let mut seen = HashSet::new();
        for node in nodes {
            let id = &node.id.value;
            if !seen.insert(id.as_str()) {
                self.error(&node.id.referenced, format!("duplicate node id {id:?}"));
            }
            let valid =
                !id.is_empty() && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if !valid {
                self.error(
                    &node.id.referenced,
                    format!("node id {id:?} may hold only letters, digits, '_' and '-'"),
                );
            }
        }
    }

    fn node(&mut self, node: &RawNode, raw: &RawPipeline) -> Option<GraphNode> {
        let (executable, program) = self.executable(node)?;
        if let Some(program) = &program {
            self.params(node, program);
        }
        let inputs = self.ports(node, &node.inputs, program.map(|p| p.inputs), "input", raw);
        let outputs = self.ports(node, &node.outputs, program.map(|p| p.outputs), "output", raw);
        let restart = self.restart(node);
        let sched = node.sched.as_ref().map(|raw| self.sched(node, raw));
        let params = node.params.iter().map(|(k, v)| (k.clone(), v.value.clone())).collect();
        let (inputs, outputs, restart) = (inputs?, outputs?, restart?);
        let sched = match sched {
            Some(parsed) => Some(parsed?),
            None => None,
        };
        Some(GraphNode {
            id: node.id.value.clone(),
            executable,
            params,
            inputs,
            outputs,
            restart,
            host: node.host.clone(),
            on_exit: node.on_exit,
            start: node.start,
            sched,
            starts_first: false,
        })
    }

    fn executable(&mut self, node: &RawNode) -> Option<(Executable, Option<ProgramInfo>)> {
        let id = &node.id.value;
        match (&node.program, &node.path) {
            (Some(program), None) => match self.catalog.iter().find(|p| p.name == program.value) {
                Some(info) => Some((Executable::Builtin(program.value.clone()), Some(*info))),
                None => {
                    let known: Vec<&str> = self.catalog.iter().map(|p| p.name).collect();
                    let message = format!(
                        "node {id}: no program {:?}; built-in programs: {}",
                        program.value,
                        known.join(", ")
                    );
                    self.error(&program.referenced, message);
                    None
                }
            },
            (None, Some(path)) => {
                let resolved = self.dir.join(&path.value);
                if resolved.is_file() {
                    Some((Executable::Path(resolved), None))
                } else {
                    self.error(
                        &path.referenced,
                        format!("node {id}: no executable at {}", resolved.display()),
                    );
                    None
                }
            }
            _ => {
                self.error(
                    &node.id.referenced,
                    format!("node {id}: give exactly one of `program` and `path`"),
                );
                None
            }
        }
    }

    fn params(&mut self, node: &RawNode, program: &ProgramInfo) {
        for (name, value) in &node.params {
            let id = &node.id.value;
            match program.param(name) {
                None => {
                    let known = program.param_names().join(", ");
                    let message = format!(
                        "node {id}: program {} takes no parameter {name:?} (it takes: {known})",
                        program.name
                    );
                    self.error(&value.referenced, message);
                }
                Some(info) if !info.kind.accepts(&value.value) => {
                    let message = format!(
                        "node {id}: parameter {name} must be {}, not {}",
                        info.kind.describe(),
                        value.value
                    );
                    self.error(&value.referenced, message);
                }
                Some(_) => {}
            }
        }
    }

    fn ports(
        &mut self,
        node: &RawNode,
        ports: &BTreeMap<String, RawPort>,
        declared: Option<Ports>,
        kind: &str,
        raw: &RawPipeline,
    ) -> Option<BTreeMap<String, PortSpec>> {
        let mut out = BTreeMap::new();
        let mut ok = true;
        for (name, port) in ports {
            match self.port(node, name, port, declared, kind, raw) {
                Some(spec) => {
                    out.insert(name.clone(), spec);
                }
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn port(
        &mut self,
        node: &RawNode,
        name: &str,
        port: &RawPort,
        declared: Option<Ports>,
        kind: &str,
        raw: &RawPipeline,
    ) -> Option<PortSpec> {
        let id = &node.id.value;
        let fixed_type = match declared.map(|ports| ports.msg_type(name)) {
            Some(None) => {
                let names = declared.map(|p| p.names()).unwrap_or_default();
                self.error(
                    &port.topic.referenced,
                    format!("node {id}: its program has no {kind} {name:?} (it has: {names})"),
                );
                return None;
            }
            Some(Some(fixed)) => fixed,
            None => None,
        };
        let msg_type = self.port_type(id, name, port, fixed_type)?;
        let topic = raw.topics.get(&port.topic.value);
        let backend = crate::backend::written(raw, &port.topic.value).provisional();
        let mut spec = PortSpec::new(port.topic.value.clone(), msg_type, backend);
        spec.max_payload_bytes =
            topic.and_then(|t| t.max_payload_bytes).unwrap_or_else(default_max_payload_bytes);
        spec.max_queued_bytes =
            topic.and_then(|t| t.max_queued_bytes).unwrap_or_else(default_max_queued_bytes);
        spec.queue = self.queue(id, name, port)?;
        spec.latched = topic.is_some_and(|t| t.latched);
        if !port.topic.value.starts_with('/') || port.topic.value.contains(['*', '$', '?', '#', ' ']) {
            let message = format!(
                "node {id}: topic {:?} must start with '/' and hold no '*', '$', '?', '#' or spaces",
                port.topic.value
            );
            self.error(&port.topic.referenced, message);
        }
        Some(spec)
    }

    /// The port's type: the program's, the file's, or (inputs) to be inferred from the publisher.
    fn port_type(&mut self, id: &str, name: &str, port: &RawPort, fixed: Option<&str>) -> Option<String> {
        match (&port.msg_type, fixed) {
            (Some(written), Some(fixed)) if written.value != fixed => {
                self.error(
                    &written.referenced,
                    format!("node {id}: port {name} carries {fixed}, not {}", written.value),
                );
                None
            }
            (Some(written), _) if graspflow_schemas::type_info(&written.value).is_none() => {
                let message = format!(
                    "node {id}: unknown message type {:?} (`graspflow types` lists them)",
                    written.value
                );
                self.error(&written.referenced, message);
                None
            }
            (Some(written), _) => Some(written.value.clone()),
            (None, Some(fixed)) => Some(fixed.to_string()),
            (None, None) => Some(String::new()),
        }
    }

    fn queue(&mut self, id: &str, name: &str, port: &RawPort) -> Option<QueuePolicy> {
        match &port.queue {
            None => Some(QueuePolicy::default()),
            Some(RawQueue::Named(named)) if named.value == "keep_latest" => Some(QueuePolicy::KeepLatest),
            Some(RawQueue::Depth(depth)) if depth.value > 0 => Some(QueuePolicy::Queue(depth.value as usize)),
            Some(
                RawQueue::Named(Spanned { referenced, .. }) | RawQueue::Depth(Spanned { referenced, .. }),
            ) => {
                self.error(
                    referenced,
                    format!("node {id}: input {name}: queue must be keep_latest or a depth of 1 or more"),
                );
                None
            }
        }
    }

    fn restart(&mut self, node: &RawNode) -> Option<Restart> {
        let raw = &node.restart;
        let backoff_secs = raw.backoff_secs.as_ref().map(|b| b.value).unwrap_or(DEFAULT_BACKOFF_SECS);
        if !(backoff_secs.is_finite() && backoff_secs >= 0.0) {
            let at = raw.backoff_secs.as_ref().map(|b| b.referenced).unwrap_or_else(|| node.id.referenced);
            self.error(
                &at,
                format!("node {}: restart backoff_secs must be 0 or more, not {backoff_secs}", node.id.value),
            );
            return None;
        }
        let max_restarts = raw.max_restarts.unwrap_or(DEFAULT_MAX_RESTARTS);
        Some(Restart { policy: raw.policy, max_restarts, backoff: Duration::from_secs_f64(backoff_secs) })
    }

    /// `sched:`: a known policy with a priority in its range, CPU numbers, a known `if_denied`.
    fn sched(&mut self, node: &RawNode, raw: &RawSched) -> Option<Sched> {
        let id = &node.id.value;
        let policy = match raw.policy.as_ref().map(|p| (p.value.as_str(), p.referenced)) {
            None | Some(("other", _)) => SchedPolicy::Other,
            Some(("fifo", _)) => SchedPolicy::Fifo,
            Some(("rr", _)) => SchedPolicy::Rr,
            Some((other, at)) => {
                self.error(&at, format!("node {id}: sched policy {other:?} is not one of other, fifo, rr"));
                return None;
            }
        };
        let policy_at = raw.policy.as_ref().map_or(node.id.referenced, |p| p.referenced);
        let priority = self.sched_priority(id, (policy, policy_at), raw.priority.as_ref())?;
        let cpus = raw.cpus.as_ref().map_or(Some(Vec::new()), |cpus| self.sched_cpus(id, cpus))?;
        let if_denied = match raw.if_denied.as_ref().map(|p| (p.value.as_str(), p.referenced)) {
            None | Some(("fail", _)) => IfDenied::Fail,
            Some(("warn", _)) => IfDenied::Warn,
            Some((other, at)) => {
                self.error(&at, format!("node {id}: sched if_denied {other:?} is not fail or warn"));
                return None;
            }
        };
        Some(Sched { policy, priority, cpus, lock_memory: raw.lock_memory, if_denied })
    }

    fn sched_priority(
        &mut self,
        id: &str,
        (policy, policy_at): (SchedPolicy, Location),
        raw: Option<&Spanned<i64>>,
    ) -> Option<i32> {
        let realtime = policy != SchedPolicy::Other;
        match (raw, realtime) {
            (None, false) => Some(0),
            (Some(p), true) if (1..=99).contains(&p.value) => i32::try_from(p.value).ok(),
            (Some(p), true) => {
                self.error(&p.referenced, format!("node {id}: sched priority {} is outside 1..99", p.value));
                None
            }
            (None, true) => {
                let name = if policy == SchedPolicy::Fifo { "fifo" } else { "rr" };
                self.error(&policy_at, format!("node {id}: sched policy {name} needs a priority (1..99)"));
                None
            }
            (Some(p), false) => {
                self.error(&p.referenced, format!("node {id}: sched priority needs policy fifo or rr"));
                None
            }
        }
    }

    fn sched_cpus(&mut self, id: &str, cpus: &Spanned<Vec<i64>>) -> Option<Vec<usize>> {
        let valid: Option<Vec<usize>> = cpus.value.iter().map(|cpu| usize::try_from(*cpu).ok()).collect();
        match valid {
            Some(valid) if !valid.is_empty() => Some(valid),
            _ => {
                let message =
                    format!("node {id}: sched cpus {:?} must list CPU numbers (0 and up)", cpus.value);
                self.error(&cpus.referenced, message);
                None
            }
        }
    }

    /// Wires outputs to inputs: one publisher per topic, matching types, no dangling inputs.
    fn topics(&mut self, raw: &RawPipeline, nodes: &mut [GraphNode]) -> BTreeMap<String, GraphTopic> {
        let mut topics = BTreeMap::new();
        for node in nodes.iter() {
            for (name, port) in &node.outputs {
                self.publisher(raw, &mut topics, node, name, port);
            }
        }
        for node in nodes.iter_mut() {
            let id = node.id.clone();
            for (name, port) in node.inputs.iter_mut() {
                self.subscriber(raw, &mut topics, &id, name, port);
            }
        }
        for (name, topic) in &raw.topics {
            if topic.latched && topic.backend == crate::choices::TopicBackend::Iceoryx2 {
                let message = format!(
                    "topic {name} is latched and iceoryx2: the latch that holds its last sample is zenoh's (make it zenoh or auto)"
                );
                self.error(&first_use(raw, name), message);
            }
            if !topics.contains_key(name) {
                let at = raw.nodes.first().map(|n| n.id.referenced).unwrap_or(Location::UNKNOWN);
                self.error(
                    &at,
                    format!("the topics section names {name:?} ({}), which no node uses", topic.backend),
                );
            }
        }
        topics
    }

    fn publisher(
        &mut self,
        raw: &RawPipeline,
        topics: &mut BTreeMap<String, GraphTopic>,
        node: &GraphNode,
        name: &str,
        port: &PortSpec,
    ) {
        let at = raw_port(raw, &node.id, Side::Output, name)
            .map(|p| p.topic.referenced)
            .unwrap_or(Location::UNKNOWN);
        if port.msg_type.is_empty() {
            self.error(&at, format!("node {}: output {name} needs a `type`", node.id));
            return;
        }
        if let Some(existing) = topics.get(&port.topic) {
            let other = existing.publisher.clone().unwrap_or_default();
            self.error(&at, format!("topic {} is published by both {other} and {}", port.topic, node.id));
            return;
        }
        topics.insert(port.topic.clone(), GraphTopic::of_port(port, Some(node.id.clone()), Vec::new()));
    }

    fn subscriber(
        &mut self,
        raw: &RawPipeline,
        topics: &mut BTreeMap<String, GraphTopic>,
        id: &str,
        name: &str,
        port: &mut PortSpec,
    ) {
        let Some(raw_input) = raw_port(raw, id, Side::Input, name) else { return };
        let at = raw_input.topic.referenced;
        if let Some(topic) = topics.get_mut(&port.topic) {
            if port.msg_type.is_empty() {
                port.msg_type = topic.msg_type.clone();
            } else if port.msg_type != topic.msg_type {
                let publisher = topic.publisher.clone().unwrap_or_else(|| "outside".into());
                let message = format!(
                    "type mismatch on {}: node {id} input {name} expects {}, but {publisher} publishes {}",
                    port.topic, port.msg_type, topic.msg_type
                );
                self.error(&at, message);
            }
            if let Some(message) = shared_memory_across_hosts(raw, topic, id) {
                self.error(&at, message);
            }
            topic.subscribers.push(id.to_string());
        } else if raw_input.external && !port.msg_type.is_empty() {
            topics.insert(port.topic.clone(), GraphTopic::of_port(port, None, vec![id.to_string()]));
        } else if raw_input.external {
            self.error(&at, format!("node {id}: external input {name} needs a `type`"));
        } else {
            let message = format!(
                "node {id}: no node publishes {} (mark input {name} `external: true` if replay or another host feeds it)",
                port.topic
            );
            self.error(&at, message);
        }
    }
}

/// An iceoryx2 topic is shared memory: its publisher and subscriber must run on one host. Nodes
/// that name no host are not judged here.
fn shared_memory_across_hosts(raw: &RawPipeline, topic: &GraphTopic, subscriber: &str) -> Option<String> {
    if topic.backend != Backend::Iceoryx2 {
        return None;
    }
    let host = |id: &str| raw.nodes.iter().find(|n| n.id.value == id).and_then(|n| n.host.clone());
    let publisher = topic.publisher.as_deref()?;
    let (from, to) = (host(publisher)?, host(subscriber)?);
    (from != to).then(|| {
        format!(
            "topic {} is iceoryx2 (shared memory, one host) but {publisher} publishes it on host {from} and {subscriber} reads it on host {to}: make it zenoh",
            topic.name
        )
    })
}

#[derive(Clone, Copy)]
enum Side {
    Input,
    Output,
}

/// This host's memory (`MemTotal` of /proc/meminfo), bytes; `None` where it cannot be read.
fn host_memory_bytes() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = meminfo.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Where the file first names `topic` in a node's port (or the first node, if none does).
fn first_use(raw: &RawPipeline, topic: &str) -> Location {
    let ports = raw.nodes.iter().flat_map(|n| n.inputs.values().chain(n.outputs.values()));
    ports
        .map(|p| &p.topic)
        .find(|t| t.value == topic)
        .or_else(|| raw.nodes.first().map(|n| &n.id))
        .map_or(Location::UNKNOWN, |spanned| spanned.referenced)
}

fn raw_port<'r>(raw: &'r RawPipeline, id: &str, side: Side, name: &str) -> Option<&'r RawPort> {
    let node = raw.nodes.iter().find(|n| n.id.value == id)?;
    match side {
        Side::Input => node.inputs.get(name),
        Side::Output => node.outputs.get(name),
    }
}
