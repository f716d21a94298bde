//! One place turns a pipeline and what the command line asks of it into the graph that runs:
//! the file (with `--set` overrides) validated, the rendezvous' endpoints and certificates, the
//! recorder and viewer taps, the host to run, or a replay's cut of the graph.
//!
//! ```no_run
//! # use graspflow_launch::{GraphBuilder, RunSettings};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let catalog = Vec::new();
//! let plan = GraphBuilder::from_file("pipelines/counter_chain.yaml".as_ref(), &[], &catalog)?
//!     .host(Some("robot".into()))
//!     .build()?;
//! let summary = plan.run(&RunSettings::new("graspflow".into(), "runs".into()))?;
//! # Ok(()) }
//! ```

use crate::error::{BuildError, LaunchError};
use crate::graph::Graph;
use crate::replay::{Replay, ReplayTopics};
use crate::supervise::{run_until, RunOptions, RunSummary};
use crate::taps::{Record, View};
use graspflow_sdk::ProgramInfo;
use graspflow_transport::ZenohTls;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

/// Where the rendezvous listens and connects, and the hosts' certificates, given instead of the
/// file's `bus.zenoh`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Links {
    pub listen: Option<String>,
    /// Other hosts' launchers; none: the file's.
    pub connect: Vec<String>,
    /// Mutual TLS with the certificates in this folder.
    pub certs: Option<PathBuf>,
}

/// A validated pipeline and what is to be done to it; [`GraphBuilder::build`] does it.
#[derive(Clone, Debug)]
pub struct GraphBuilder {
    graph: Graph,
    catalog: Vec<ProgramInfo>,
    overrides: Vec<String>,
    links: Links,
    record: Option<Record>,
    view: Option<View>,
    host: Option<String>,
    replay: Option<Replay>,
}

impl GraphBuilder {
    /// The pipeline file at `path`, with `overrides` (`node.param=value`), checked against the
    /// programs of `catalog`.
    pub fn from_file(path: &Path, overrides: &[String], catalog: &[ProgramInfo]) -> Result<Self, BuildError> {
        let graph = crate::load::load(path, overrides, catalog)?;
        Ok(Self::of(graph, overrides, catalog))
    }

    /// A pipeline given as text (one built into a binary); `label` names it in errors and the
    /// registry.
    pub fn from_text(
        label: &Path,
        text: &str,
        overrides: &[String],
        catalog: &[ProgramInfo],
    ) -> Result<Self, BuildError> {
        let graph = crate::load::load_text(label, text, overrides, catalog)?;
        Ok(Self::of(graph, overrides, catalog))
    }

    fn of(graph: Graph, overrides: &[String], catalog: &[ProgramInfo]) -> Self {
        Self {
            graph,
            catalog: catalog.to_vec(),
            overrides: overrides.to_vec(),
            links: Links::default(),
            record: None,
            view: None,
            host: None,
            replay: None,
        }
    }

    pub fn links(mut self, links: Links) -> Self {
        self.links = links;
        self
    }

    /// Adds a recorder (`None`: none).
    pub fn record(mut self, record: Option<Record>) -> Self {
        self.record = record;
        self
    }

    /// Adds a viewer (`None`: none).
    pub fn view(mut self, view: Option<View>) -> Self {
        self.view = view;
        self
    }

    /// Runs only the nodes of this host, and the taps there (`None`: every node, here).
    pub fn host(mut self, host: Option<String>) -> Self {
        self.host = host;
        self
    }

    /// Replays a recording in place of some of the nodes.
    pub fn replay(mut self, replay: Replay) -> Self {
        self.replay = Some(replay);
        self
    }

    /// The graph that runs: the replay's cut first, then the links, then the taps.
    pub fn build(self) -> Result<LaunchPlan, BuildError> {
        let Self { mut graph, catalog, overrides, links, record, view, host, replay } = self;
        let replay = replay.map(|replay| crate::replay::apply(&mut graph, &replay, &catalog)).transpose()?;
        apply_links(&mut graph, links);
        if let Some(record) = &record {
            crate::taps::add_recorder(&mut graph, record, &catalog, host.as_deref())?;
        }
        if let Some(view) = &view {
            crate::taps::add_viewer(&mut graph, view, &catalog, host.as_deref())?;
        }
        let run_name = run_name(&graph, replay.is_some());
        Ok(LaunchPlan { graph, host, overrides, replay, run_name })
    }
}

fn apply_links(graph: &mut Graph, links: Links) {
    let zenoh = &mut graph.bus.zenoh;
    if let Some(listen) = links.listen {
        zenoh.listen = vec![listen];
    }
    if !links.connect.is_empty() {
        zenoh.connect = links.connect;
    }
    if let Some(dir) = links.certs {
        zenoh.tls = Some(ZenohTls { dir, identity: None });
    }
}

/// The name of the run's folder: the graph's and when it started, or for a replay the process
/// (which its prefix names too).
fn run_name(graph: &Graph, replay: bool) -> String {
    if replay {
        return format!("{}-{}", graph.name, std::process::id());
    }
    let since_epoch = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    format!("{}-{}", graph.name, since_epoch.as_secs())
}

/// The graph that runs, ready to.
#[derive(Clone, Debug)]
pub struct LaunchPlan {
    pub graph: Graph,
    /// Only this host's nodes start.
    pub host: Option<String>,
    /// The overrides the graph was loaded with, kept in the registry so that `record` can load
    /// the same graph.
    pub overrides: Vec<String>,
    /// What a replay sends and collects.
    pub replay: Option<ReplayTopics>,
    run_name: String,
}

/// How a run is supervised, apart from the graph.
#[derive(Clone, Debug)]
pub struct RunSettings {
    /// The executable that hosts the built-in programs (`graspflow node <program>`).
    pub graspflow: PathBuf,
    /// The folder under which each run keeps its node specs and logs, in a folder of its own.
    pub runs: PathBuf,
    /// Stop after this long.
    pub duration: Option<Duration>,
    /// Between SIGTERM and SIGKILL.
    pub grace: Duration,
    /// How long the other nodes keep running after the sources finished, so that what the
    /// sources sent last gets through.
    pub linger: Duration,
    /// The registry folder the run registers in.
    pub registry: PathBuf,
    /// How long the nodes with `start: after-ready` wait for the others to say they are ready.
    pub ready_timeout: Duration,
}

impl RunSettings {
    /// No time limit, 5 s of grace, 1 s of linger, this user's registry, 60 s for readiness.
    pub fn new(graspflow: PathBuf, runs: PathBuf) -> Self {
        Self {
            graspflow,
            runs,
            duration: None,
            grace: Duration::from_secs(5),
            linger: Duration::from_secs(1),
            registry: crate::registry::registry_dir(),
            ready_timeout: Duration::from_secs(60),
        }
    }
}

impl LaunchPlan {
    /// Where this run keeps its node specs and logs.
    pub fn run_dir(&self, settings: &RunSettings) -> PathBuf {
        settings.runs.join(&self.run_name)
    }

    /// Runs the graph until its sources finish, the duration ends, a signal arrives, or a node
    /// fails.
    pub fn run(&self, settings: &RunSettings) -> Result<RunSummary, LaunchError> {
        self.run_until(settings, Arc::new(AtomicBool::new(false)))
    }

    /// [`Self::run`], also stopping when `stop` is set (by the caller, or by SIGINT/SIGTERM).
    pub fn run_until(
        &self,
        settings: &RunSettings,
        stop: Arc<AtomicBool>,
    ) -> Result<RunSummary, LaunchError> {
        let options = RunOptions {
            graspflow: settings.graspflow.clone(),
            run_dir: self.run_dir(settings),
            duration: settings.duration,
            host: self.host.clone(),
            grace: settings.grace,
            linger: settings.linger,
            overrides: self.overrides.clone(),
            registry: settings.registry.clone(),
            ready_timeout: settings.ready_timeout,
        };
        run_until(&self.graph, &options, stop)
    }
}
