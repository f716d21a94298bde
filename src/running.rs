//! Which running graph a tap (`topic`, `record`) talks to. With no flag it is the one pipeline
//! running on this machine, found in the launchers' registry (`graspflow ps` lists it); with
//! several, the command names them and asks for `--pipeline NAME` or `--prefix P`. `--connect`
//! skips the registry: a graph whose rendezvous is on another host.

use anyhow::{bail, Result};
use graspflow_launch::RunningPipeline;
use graspflow_transport::{Bus, BusConfig, Iceoryx2Config, ZenohMode, ZenohTls};
use std::fmt::Write as _;
use std::path::Path;

#[derive(clap::Args, Debug, Clone, Default)]
pub struct Target {
    /// The running pipeline of this name (`graspflow ps`), or a pipeline file (its prefix).
    #[arg(long, value_name = "NAME|FILE")]
    pipeline: Option<String>,
    /// The running pipeline with this key prefix (its `bus.prefix`).
    #[arg(long)]
    prefix: Option<String>,
    /// Connect to this rendezvous instead of asking the registry (another host's launcher).
    #[arg(long, value_name = "ENDPOINT", requires = "prefix")]
    connect: Option<String>,
    /// With --connect to a `quic/` endpoint: the certificates folder (`graspflow certs init`).
    #[arg(long, value_name = "DIR", requires_all = ["connect", "identity"])]
    certs: Option<std::path::PathBuf>,
    /// With --certs: the certificate to present (the operator's, to publish).
    #[arg(long, requires = "certs")]
    identity: Option<String>,
}

/// A graph to connect to: its prefix, rendezvous and iceoryx2 capacities.
#[derive(Debug, Clone)]
pub struct Found {
    pub prefix: String,
    pub endpoints: Vec<String>,
    pub iceoryx2: Iceoryx2Config,
    /// The registry's entry, when the graph was found there.
    pub running: Option<RunningPipeline>,
    /// The certificate to present, reaching another host over mutual TLS.
    pub tls: Option<ZenohTls>,
}

impl Found {
    pub fn of(running: RunningPipeline) -> Self {
        Self {
            prefix: running.prefix.clone(),
            endpoints: running.endpoints.clone(),
            iceoryx2: running.iceoryx2.clone(),
            running: Some(running),
            tls: None,
        }
    }

    /// A graph this process launches itself (a replay's).
    pub fn of_graph(graph: &graspflow_launch::Graph) -> Self {
        Self {
            prefix: graph.bus.prefix.clone(),
            endpoints: graph.bus.zenoh.listen.clone(),
            iceoryx2: graph.bus.iceoryx2.clone(),
            running: None,
            tls: None,
        }
    }

    /// A zenoh client of the graph's rendezvous (and its host's iceoryx2 services).
    pub fn bus(&self, name: &str) -> Bus {
        let mut config = BusConfig { prefix: self.prefix.clone(), ..Default::default() };
        config.iceoryx2 = self.iceoryx2.clone();
        config.zenoh.mode = ZenohMode::Client;
        config.zenoh.connect = self.endpoints.clone();
        config.zenoh.multicast_scouting = false;
        config.zenoh.tls.clone_from(&self.tls);
        Bus::new(format!("{name}-{}", std::process::id()), config)
    }
}

impl Target {
    /// The one graph this target names.
    pub fn resolve(&self) -> Result<Found> {
        if let (Some(connect), Some(prefix)) = (&self.connect, &self.prefix) {
            let iceoryx2 = Iceoryx2Config::default();
            return Ok(Found {
                prefix: prefix.clone(),
                endpoints: vec![connect.clone()],
                iceoryx2,
                running: None,
                tls: self.certs.clone().map(|dir| ZenohTls { dir, identity: self.identity.clone() }),
            });
        }
        self.pick(self.candidates()?)
    }

    /// [`Self::resolve`], waiting up to `patience` for a graph that is still starting (a
    /// `record` started together with `run`) when the target names one.
    pub fn resolve_waiting(&self, patience: std::time::Duration) -> Result<Found> {
        let deadline = std::time::Instant::now() + patience;
        let names_one = self.pipeline.is_some() || self.prefix.is_some();
        if self.connects() {
            return self.resolve();
        }
        loop {
            let candidates = self.candidates()?;
            if !(candidates.is_empty() && names_one && std::time::Instant::now() < deadline) {
                return self.pick(candidates);
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
    }

    /// The one of `candidates`, or an error that lists what runs.
    pub fn pick(&self, mut candidates: Vec<RunningPipeline>) -> Result<Found> {
        match candidates.len() {
            1 => Ok(Found::of(candidates.remove(0))),
            0 => bail!("{}", self.none_running()),
            _ => bail!("{}", several(&candidates)),
        }
    }

    /// Every running graph this target may mean (all of them when it names none).
    pub fn candidates(&self) -> Result<Vec<RunningPipeline>> {
        let mut running = graspflow_launch::registry::running();
        if let Some(prefix) = self.prefix_wanted(&running)? {
            running.retain(|p| p.prefix == prefix);
        } else if let Some(name) = &self.pipeline {
            running.retain(|p| &p.name == name);
        }
        Ok(running)
    }

    /// Whether the target names a rendezvous itself (`--connect`), skipping the registry.
    pub fn connects(&self) -> bool {
        self.connect.is_some()
    }

    /// The pipeline file (or built-in pipeline) `--pipeline` names, if it names one.
    pub fn pipeline_file(&self) -> Option<&Path> {
        let path = Path::new(self.pipeline.as_deref()?);
        (path.exists() || crate::builtin::find(path).is_some()).then_some(path)
    }

    /// The prefix asked for: `--prefix`, or the prefix of the file `--pipeline` names.
    fn prefix_wanted(&self, running: &[RunningPipeline]) -> Result<Option<String>> {
        if self.prefix.is_some() {
            return Ok(self.prefix.clone());
        }
        let Some(name) = &self.pipeline else { return Ok(None) };
        let is_running_name = running.iter().any(|p| &p.name == name);
        match self.pipeline_file() {
            Some(file) if !is_running_name => Ok(Some(crate::builtin::load(file, &[])?.bus.prefix)),
            _ => Ok(None),
        }
    }

    fn none_running(&self) -> String {
        let all = graspflow_launch::registry::running();
        let dir = graspflow_launch::registry_dir();
        if all.is_empty() {
            return format!(
                "no pipeline is running on this machine (none registered in {}): start one with \
                 `graspflow run`, or reach another host's with --connect ENDPOINT --prefix P",
                dir.display()
            );
        }
        let asked = match (&self.prefix, &self.pipeline) {
            (Some(prefix), _) => format!("with prefix {prefix:?}"),
            (None, Some(name)) => format!("{name:?}"),
            (None, None) => String::new(),
        };
        format!("no running pipeline {asked}; {}", several(&all))
    }
}

/// The message for more than one candidate: each with what selects it.
fn several(pipelines: &[RunningPipeline]) -> String {
    let mut text =
        format!("running now ({}); choose one with --pipeline NAME or --prefix P:", pipelines.len());
    for p in pipelines {
        let _ = write!(text, "\n  {:<20} prefix {:<20} {}", p.name, p.prefix, p.endpoints.join(" "));
    }
    text
}
