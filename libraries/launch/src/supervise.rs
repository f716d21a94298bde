//! `graspflow run`: starts every node of a graph as its own process, restarts crashed nodes per
//! their policy, and stops everything cleanly: SIGTERM to each node, SIGKILL after a grace
//! period, then removal of the shared memory of any node that died without cleaning up.

use crate::choices::{OnExit, RestartPolicy, Start};
use crate::denials::DenialWatch;
use crate::error::LaunchError;
use crate::graph::{Graph, GraphNode};
use crate::hosts::{HostSummary, Hosts};
use crate::latches::Latches;
use crate::process::{spawn, NodeProcess};
use crate::readiness::{ready_path, Gate, ReadyGate, Waited};
use crate::registry::{check_prefix_free, now_unix_nanos, Registration, RunningNode, RunningPipeline};
use crate::rendezvous::{node_bus, start_router, Rendezvous};
use crate::session::{launcher_session_id, session_id, LAUNCHER_ID};
use crate::trace::TraceCollector;
use graspflow_schemas::graspflow_msgs::TraceEvents;
use graspflow_sdk::IfDenied;
use graspflow_sdk::NodeSpec;
use graspflow_transport::AccessDenials;
use nix::sys::signal::Signal;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::ExitStatus;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const TICK: Duration = Duration::from_millis(20);

/// How long the launcher waits for a `starts_first` node to say it is subscribed.
pub const READY_PATIENCE: Duration = Duration::from_secs(10);

/// After the nodes stopped, how long the launcher waits for a last trace batch that is late.
const TRACE_QUIET: Duration = Duration::from_millis(300);

/// How [`run_until`] runs a graph: the caller's run settings, with the plan's host and overrides.
#[derive(Clone, Debug)]
pub(crate) struct RunOptions {
    /// The executable that hosts the built-in programs (`graspflow node <program>`).
    pub graspflow: PathBuf,
    /// Where this run's specs and per-node logs go.
    pub run_dir: PathBuf,
    /// Stop after this long (`--for`).
    pub duration: Option<Duration>,
    /// Start only the nodes of this host (`--host`).
    pub host: Option<String>,
    /// Between SIGTERM and SIGKILL.
    pub grace: Duration,
    /// How long the other nodes keep running after the sources finished, so that what the
    /// sources sent last gets through.
    pub linger: Duration,
    /// The overrides the graph was loaded with, kept in the registry so that `record` can load
    /// the same graph.
    pub overrides: Vec<String>,
    /// The registry folder this run registers in ([`crate::registry::registry_dir`]).
    pub registry: PathBuf,
    /// How long the nodes with `start: after-ready` wait for the others.
    pub ready_timeout: Duration,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// Every source node finished by itself.
    SourcesFinished,
    /// Every node exited by itself.
    AllExited,
    /// A node with `on_exit: shutdown` finished.
    Shutdown {
        id: String,
    },
    Duration,
    Signal,
    /// A node failed and may not be restarted again.
    NodeFailed {
        id: String,
        status: String,
    },
    /// The launcher of another host of the pipeline ended ([`crate::hosts`]).
    HostEnded {
        host: String,
        reason: String,
    },
    /// Nodes with `start: after-ready` waited in vain: these did not say they were ready.
    NotReady {
        nodes: Vec<String>,
        waited_millis: u64,
    },
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Shutdown { id } => write!(f, "node {id} finished (on_exit: shutdown)"),
            Self::SourcesFinished => f.write_str("every source node finished"),
            Self::AllExited => f.write_str("every node exited"),
            Self::Duration => f.write_str("the --for duration passed"),
            Self::Signal => f.write_str("stopped by a signal"),
            Self::NodeFailed { id, .. } => write!(f, "node {id} failed"),
            Self::HostEnded { host, reason } => write!(f, "host {host} ended: {reason}"),
            Self::NotReady { nodes, waited_millis } => {
                write!(f, "not ready after {:.1} s: {}", *waited_millis as f64 / 1e3, nodes.join(", "))
            }
        }
    }
}

#[derive(Clone, Debug)]
pub struct NodeSummary {
    pub id: String,
    pub starts: u32,
    pub last_exit: Option<String>,
}

#[derive(Clone, Debug)]
pub struct RunSummary {
    pub reason: StopReason,
    pub nodes: Vec<NodeSummary>,
    /// The end-of-run reports nodes wrote, by node id, in pipeline order.
    pub reports: Vec<(String, serde_json::Value)>,
    pub run_dir: PathBuf,
    pub stale_iceoryx2_nodes_removed: u64,
    /// The nodes' hop-trace batches ([`crate::trace`]), empty when `bus.trace` is off.
    pub trace: Vec<TraceEvents>,
    /// The other hosts of the pipeline this launcher heard of (with `--host`).
    pub hosts: Vec<HostSummary>,
    /// What the router's access control refused, when it enforced one ([`crate::denials`]).
    pub access_denials: Option<AccessDenials>,
}

struct Supervised<'g> {
    node: &'g GraphNode,
    spec: PathBuf,
    /// What the spec file says; written again before each start (the session id changes).
    spec_text: NodeSpec,
    /// Whether the router enforces access control, which names each start's session id.
    access_controlled: bool,
    log: Arc<Mutex<File>>,
    process: Option<NodeProcess>,
    starts: u32,
    started_unix_nanos: u64,
    restart_at: Option<Instant>,
    finished: bool,
    last_exit: Option<ExitStatus>,
}

/// Runs `graph` until its sources finish, the duration ends, a signal arrives, a node fails, or
/// `stop` is set (by the caller, or by SIGINT/SIGTERM).
pub(crate) fn run_until(
    graph: &Graph,
    options: &RunOptions,
    stop: Arc<AtomicBool>,
) -> Result<RunSummary, LaunchError> {
    register_signals(&stop)?;
    check_prefix_free(&options.registry, &graph.bus.prefix, options.host.as_deref())?;
    let rendezvous = start_router(graph, options.host.as_deref())?;
    tracing::info!(endpoints = ?rendezvous.router.endpoints(), "zenoh rendezvous listening");
    let mut nodes = prepare(graph, options, &rendezvous.local)?;
    let mut beside = Beside::open(graph, options, rendezvous)?;
    let width = nodes.iter().map(|s| s.node.id.len()).max().unwrap_or(0);
    let mut gate = ReadyGate::new(options.ready_timeout);
    for supervised in nodes.iter_mut().filter(|s| s.node.start == Start::Now) {
        start(supervised, options, width)?;
        if supervised.node.starts_first {
            wait_ready(supervised, &options.run_dir);
        }
    }
    let reason = supervise(&mut nodes, &mut beside, &mut gate, options, width, &stop)?;
    if reason == StopReason::SourcesFinished {
        linger(&mut nodes, options, width, &stop)?;
    }
    if let Some(hosts) = beside.hosts.as_mut() {
        hosts.say_ended(&reason.to_string());
    }
    shutdown(&mut nodes, options.grace);
    Ok(beside.close(reason, &nodes, options))
}

/// Restarts and reaps the nodes, and keeps up what runs beside them, until the run is over.
fn supervise(
    nodes: &mut [Supervised],
    beside: &mut Beside,
    gate: &mut ReadyGate,
    options: &RunOptions,
    width: usize,
    stop: &AtomicBool,
) -> Result<StopReason, LaunchError> {
    let deadline = options.duration.map(|d| Instant::now() + d);
    loop {
        if let Some(reason) = tick(nodes, options, width, stop, deadline)? {
            return Ok(reason);
        }
        if let Some(reason) = start_held(nodes, gate, options, width)? {
            return Ok(reason);
        }
        if let Some(reason) = beside.poll(nodes) {
            return Ok(reason);
        }
        std::thread::sleep(TICK);
    }
}

/// What the launcher keeps up beside the nodes while the run lasts: its router, its registry
/// entry, the trace collector, its word with the other hosts, the latches, the refusals' watch.
struct Beside {
    rendezvous: Rendezvous,
    registration: Registration,
    trace: Option<TraceCollector>,
    hosts: Option<Hosts>,
    latches: Option<Latches>,
    denials: Option<DenialWatch>,
}

impl Beside {
    /// Registers the run and starts what listens beside the nodes, before any node starts.
    fn open(graph: &Graph, options: &RunOptions, rendezvous: Rendezvous) -> Result<Self, LaunchError> {
        let local = &rendezvous.local;
        let registration = Registration::create(&options.registry, entry(graph, options, local))?;
        let launcher_bus = node_bus(&graph.bus, local);
        let trace = graph.bus.trace.then(|| TraceCollector::start(&launcher_bus, local)).flatten();
        let hosts = options.host.as_deref().and_then(|host| {
            let mut bus = launcher_bus.clone();
            bus.zenoh.session_id = launcher_session_id(graph, Some(host), LAUNCHER_ID);
            Hosts::start(&bus, local, host, &graph.name)
        });
        let latches = crate::latches::hold(graph, options.host.as_deref(), &launcher_bus, local)?;
        let denials = DenialWatch::new(graph.bus.zenoh.tls.is_some());
        Ok(Self { rendezvous, registration, trace, hosts, latches, denials })
    }

    /// One pass: another host that ended ends this run too.
    fn poll(&mut self, nodes: &[Supervised]) -> Option<StopReason> {
        if let Some((host, reason)) = self.hosts.as_mut().and_then(Hosts::poll) {
            tracing::info!(%host, "ended ({reason}); ending this host's nodes");
            return Some(StopReason::HostEnded { host, reason });
        }
        refresh(&mut self.registration, nodes);
        if let Some(denials) = self.denials.as_mut() {
            denials.poll(&self.rendezvous.router);
        }
        if let Some(trace) = self.trace.as_mut() {
            trace.take_waiting();
        }
        None
    }

    /// After the nodes stopped: the last trace batches, the registry entry gone, and the summary.
    fn close(self, reason: StopReason, nodes: &[Supervised], options: &RunOptions) -> RunSummary {
        let Self { rendezvous, registration, mut trace, hosts, latches: _latches, denials } = self;
        if let Some(trace) = trace.as_mut() {
            trace.drain(TRACE_QUIET);
        }
        drop(registration);
        RunSummary {
            reason,
            nodes: summaries(nodes),
            reports: reports(nodes, &options.run_dir),
            run_dir: options.run_dir.clone(),
            stale_iceoryx2_nodes_removed: graspflow_transport::cleanup_dead_nodes(),
            trace: trace.map(TraceCollector::into_batches).unwrap_or_default(),
            hosts: hosts.as_ref().map(Hosts::summaries).unwrap_or_default(),
            access_denials: denials.map(|watch| watch.finish(&rendezvous.router)),
        }
    }
}

fn register_signals(stop: &Arc<AtomicBool>) -> Result<(), LaunchError> {
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, Arc::clone(stop)).map_err(LaunchError::Signals)?;
    }
    Ok(())
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> LaunchError + '_ {
    move |source| LaunchError::Io { path: path.display().to_string(), source }
}

/// What the registry says of this run before its nodes start.
fn entry(graph: &Graph, options: &RunOptions, endpoints: &[String]) -> RunningPipeline {
    RunningPipeline {
        name: graph.name.clone(),
        prefix: graph.bus.prefix.clone(),
        file: graph.file.clone(),
        overrides: options.overrides.clone(),
        host: options.host.clone(),
        endpoints: endpoints.to_vec(),
        iceoryx2: graph.bus.iceoryx2.clone(),
        pid: std::process::id(),
        started_unix_nanos: now_unix_nanos(),
        run_dir: options.run_dir.clone(),
        nodes: Vec::new(),
    }
}

/// Rewrites the registry entry when a node started, restarted or exited since the last write.
fn refresh(registration: &mut Registration, nodes: &[Supervised]) {
    let now: Vec<RunningNode> = nodes.iter().map(running_node).collect();
    let changed = now.len() != registration.entry.nodes.len()
        || now.iter().zip(&registration.entry.nodes).any(|(a, b)| a.pid != b.pid || a.state != b.state);
    if changed {
        registration.entry.nodes = now;
        if let Err(err) = registration.update() {
            tracing::warn!("{err}");
        }
    }
}

fn running_node(s: &Supervised) -> RunningNode {
    let state = match (&s.process, s.restart_at, s.last_exit) {
        (Some(_), _, _) => "running".to_string(),
        (None, Some(_), Some(status)) => format!("restarting (last: {status})"),
        (None, _, Some(status)) if s.finished => format!("finished ({status})"),
        (None, _, Some(status)) => format!("failed ({status})"),
        (None, _, None) => "starting".to_string(),
    };
    RunningNode {
        id: s.node.id.clone(),
        program: s.node.executable.to_string(),
        pid: s.process.as_ref().map(NodeProcess::pid),
        starts: s.starts,
        started_unix_nanos: s.process.as_ref().map(|_| s.started_unix_nanos),
        state,
    }
}

/// Writes each node's spec and opens its log file.
fn prepare<'g>(
    graph: &'g Graph,
    options: &'g RunOptions,
    rendezvous: &[String],
) -> Result<Vec<Supervised<'g>>, LaunchError> {
    let bus = node_bus(&graph.bus, rendezvous);
    let dir = &options.run_dir;
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let launched_unix_nanos = now_unix_nanos();
    check_assigned(graph, options.host.as_deref())?;
    let nodes: Vec<&GraphNode> = graph.nodes_on(options.host.as_deref()).collect();
    if nodes.is_empty() {
        return Err(LaunchError::NoNodes(options.host.clone().unwrap_or_default()));
    }
    nodes.iter().try_for_each(|node| probe_sched(node))?;
    nodes
        .into_iter()
        .map(|node| {
            let spec_path = dir.join(format!("{}.spec.json", node.id));
            let mut spec = node.spec(&bus);
            spec.launched = true;
            spec.report = Some(report_path(dir, &node.id));
            spec.ready = Some(ready_path(dir, &node.id));
            spec.launched_unix_nanos = Some(launched_unix_nanos);
            let log_path = dir.join(format!("{}.log", node.id));
            let log = File::create(&log_path).map_err(io_error(&log_path))?;
            Ok(Supervised {
                node,
                spec: spec_path,
                spec_text: spec,
                access_controlled: graph.bus.zenoh.tls.is_some(),
                log: Arc::new(Mutex::new(log)),
                process: None,
                starts: 0,
                started_unix_nanos: 0,
                restart_at: None,
                finished: false,
                last_exit: None,
            })
        })
        .collect()
}

/// Under `--host`, a node that names no host would run nowhere: refused, naming them.
fn check_assigned(graph: &Graph, host: Option<&str>) -> Result<(), LaunchError> {
    let Some(host) = host else { return Ok(()) };
    let unassigned: Vec<&str> =
        graph.nodes.iter().filter(|n| n.host.is_none()).map(|n| n.id.as_str()).collect();
    if unassigned.is_empty() {
        return Ok(());
    }
    Err(LaunchError::Unassigned { host: host.to_string(), nodes: unassigned.join(", ") })
}

fn start(s: &mut Supervised, options: &RunOptions, width: usize) -> Result<(), LaunchError> {
    write_spec(s, options)?;
    let process = spawn(s.node, &options.graspflow, &s.spec, &s.log, width)
        .map_err(|source| LaunchError::Spawn { id: s.node.id.clone(), source })?;
    tracing::info!(node = %s.node.id, pid = process.pid(), "started");
    s.process = Some(process);
    s.started_unix_nanos = now_unix_nanos();
    s.starts += 1;
    s.restart_at = None;
    Ok(())
}

/// Writes the node's spec for its next start: with access control, the session id the rules
/// grant this start ([`session_id`]).
fn write_spec(s: &mut Supervised, options: &RunOptions) -> Result<(), LaunchError> {
    if let (Some(host), true) = (options.host.as_deref(), s.access_controlled) {
        let id = session_id(&s.spec_text.bus.prefix, host, &s.node.id, s.starts);
        s.spec_text.bus.zenoh.session_id = Some(id);
    }
    let text = serde_json::to_vec_pretty(&s.spec_text).unwrap_or_default();
    std::fs::write(&s.spec, text).map_err(io_error(&s.spec))
}

/// One pass of the supervision loop; `Some` when the run is over.
fn tick(
    nodes: &mut [Supervised],
    options: &RunOptions,
    width: usize,
    stop: &AtomicBool,
    deadline: Option<Instant>,
) -> Result<Option<StopReason>, LaunchError> {
    if stop.load(Ordering::Relaxed) {
        return Ok(Some(StopReason::Signal));
    }
    if deadline.is_some_and(|d| Instant::now() >= d) {
        return Ok(Some(StopReason::Duration));
    }
    for s in nodes.iter_mut() {
        if let Some(reason) = reap(s) {
            return Ok(Some(reason));
        }
        if s.restart_at.is_some_and(|at| Instant::now() >= at) {
            start(s, options, width)?;
        }
    }
    Ok(finished(nodes))
}

/// Starts the nodes with `start: after-ready` once every other node said it is ready (or
/// finished); `Some` when the timeout passed first. Without such nodes only logs when the graph
/// was ready.
fn start_held(
    nodes: &mut [Supervised],
    gate: &mut ReadyGate,
    options: &RunOptions,
    width: usize,
) -> Result<Option<StopReason>, LaunchError> {
    if gate.is_open() {
        return Ok(None);
    }
    let marks: Vec<PathBuf> = nodes.iter().map(|s| ready_path(&options.run_dir, &s.node.id)).collect();
    let waited: Vec<Waited> = nodes
        .iter()
        .zip(&marks)
        .filter(|(s, _)| s.node.start == Start::Now)
        .map(|(s, mark)| Waited { id: &s.node.id, mark, finished: s.finished })
        .collect();
    let held = nodes.iter().any(|s| s.node.start == Start::AfterReady);
    match gate.check(&waited) {
        Gate::Waiting | Gate::Done => Ok(None),
        Gate::TimedOut { not_ready, after } if held => {
            tracing::error!(nodes = ?not_ready, "not ready after {after:?}: the nodes with start: after-ready were not started");
            Ok(Some(StopReason::NotReady { nodes: not_ready, waited_millis: after.as_millis() as u64 }))
        }
        Gate::TimedOut { .. } => Ok(None),
        Gate::Open { after } => {
            let slowest =
                gate.slowest().map(|(id, at)| format!(" (last: {id} at {:.2} s)", at.as_secs_f64()));
            tracing::info!("graph ready in {:.2} s{}", after.as_secs_f64(), slowest.unwrap_or_default());
            for s in nodes.iter_mut().filter(|s| s.node.start == Start::AfterReady) {
                start(s, options, width)?;
            }
            Ok(None)
        }
    }
}

/// Keeps supervising for `options.linger` after the sources finished (or until a signal).
fn linger(
    nodes: &mut [Supervised],
    options: &RunOptions,
    width: usize,
    stop: &AtomicBool,
) -> Result<(), LaunchError> {
    let until = Instant::now() + options.linger;
    while Instant::now() < until {
        match tick(nodes, options, width, stop, Some(until))? {
            None | Some(StopReason::SourcesFinished | StopReason::AllExited) => std::thread::sleep(TICK),
            Some(_) => break,
        }
    }
    Ok(())
}

/// Handles the exit of a node's process, if it exited: restart it later, or record it.
fn reap(s: &mut Supervised) -> Option<StopReason> {
    let status = s.process.as_mut()?.try_wait()?;
    s.process = None;
    s.last_exit = Some(status);
    let restart = &s.node.restart;
    let wants_restart = match restart.policy {
        RestartPolicy::Always => true,
        RestartPolicy::OnFailure => !status.success(),
        RestartPolicy::Never => false,
    };
    let restarts = s.starts.saturating_sub(1);
    if wants_restart && restarts < restart.max_restarts {
        let backoff = restart.backoff * 2u32.saturating_pow(restarts);
        tracing::warn!(node = %s.node.id, %status, "exited; restarting in {backoff:?} ({} of {})", restarts + 1, restart.max_restarts);
        s.restart_at = Some(Instant::now() + backoff);
        return None;
    }
    if status.success() && !wants_restart {
        tracing::info!(node = %s.node.id, "finished");
        s.finished = true;
        let shutdown = s.node.on_exit == OnExit::Shutdown;
        return shutdown.then(|| StopReason::Shutdown { id: s.node.id.clone() });
    }
    let status = status.to_string();
    tracing::error!(node = %s.node.id, %status, "failed, and may not be restarted again");
    Some(StopReason::NodeFailed { id: s.node.id.clone(), status })
}

fn finished(nodes: &[Supervised]) -> Option<StopReason> {
    let mut sources = nodes.iter().filter(|s| s.node.is_source()).peekable();
    if sources.peek().is_some() && sources.all(|s| s.finished) {
        return Some(StopReason::SourcesFinished);
    }
    nodes.iter().all(|s| s.finished).then_some(StopReason::AllExited)
}

/// SIGTERM to every running node, SIGKILL to those still running after `grace`.
fn shutdown(nodes: &mut [Supervised], grace: Duration) {
    for process in nodes.iter().filter_map(|s| s.process.as_ref()) {
        process.signal(Signal::SIGTERM);
    }
    let deadline = Instant::now() + grace;
    while Instant::now() < deadline && nodes.iter_mut().any(|s| still_running(s)) {
        std::thread::sleep(TICK);
    }
    for s in nodes.iter_mut() {
        if let Some(mut process) = s.process.take() {
            tracing::warn!(node = %s.node.id, "did not stop within {grace:?}; SIGKILL");
            process.signal(Signal::SIGKILL);
            s.last_exit = process.wait();
        }
    }
}

fn still_running(s: &mut Supervised) -> bool {
    let Some(process) = s.process.as_mut() else { return false };
    match process.try_wait() {
        Some(status) => {
            s.last_exit = Some(status);
            s.process = None;
            false
        }
        None => true,
    }
}

/// Whether this machine allows the node's `sched:` (tried on a thread of the launcher's, whose
/// limits the node inherits): an error naming the node, or a warning under `if_denied: warn`.
fn probe_sched(node: &GraphNode) -> Result<(), LaunchError> {
    let Some(sched) = &node.sched else { return Ok(()) };
    match (sched.probe(), sched.if_denied) {
        (Ok(()), _) => Ok(()),
        (Err(err), IfDenied::Warn) => {
            tracing::warn!(node = %node.id, "sched: {err}; the node runs without it (if_denied: warn)");
            Ok(())
        }
        (Err(source), IfDenied::Fail) => Err(LaunchError::Sched { id: node.id.clone(), source }),
    }
}

/// Waits until the node marked itself ready, exited, or [`READY_PATIENCE`] passed.
fn wait_ready(s: &mut Supervised, run_dir: &Path) {
    let (mark, deadline) = (ready_path(run_dir, &s.node.id), Instant::now() + READY_PATIENCE);
    while !mark.exists() {
        let exited = s.process.as_mut().is_some_and(|p| p.try_wait().is_some());
        if exited || Instant::now() >= deadline {
            tracing::warn!(node = %s.node.id, "starting the others before it said it was subscribed");
            return;
        }
        std::thread::sleep(TICK);
    }
}

fn report_path(run_dir: &Path, id: &str) -> PathBuf {
    run_dir.join(format!("{id}.report.json"))
}

/// The reports that nodes wrote; one that does not parse is logged and left out.
fn reports(nodes: &[Supervised], run_dir: &Path) -> Vec<(String, serde_json::Value)> {
    let mut found = Vec::new();
    for s in nodes {
        let path = report_path(run_dir, &s.node.id);
        let Ok(text) = std::fs::read_to_string(&path) else { continue };
        match serde_json::from_str(&text) {
            Ok(value) => found.push((s.node.id.clone(), value)),
            Err(err) => tracing::warn!(node = %s.node.id, "report {}: {err}", path.display()),
        }
    }
    found
}

fn summaries(nodes: &[Supervised]) -> Vec<NodeSummary> {
    nodes
        .iter()
        .map(|s| NodeSummary {
            id: s.node.id.clone(),
            starts: s.starts,
            last_exit: s.last_exit.map(|status| status.to_string()),
        })
        .collect()
}
