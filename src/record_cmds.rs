//! `graspflow record`, `mcap info` and `mcap recover`, and the recorder that `graspflow run
//! --record` adds to a graph.

use crate::running::Target;
use anyhow::{bail, Context as _, Result};
use graspflow_launch::{Executable, Graph, GraphNode, OnExit, Restart, RestartPolicy};
use graspflow_recording::{Info, Recording, RecordingWriter};
use graspflow_schemas::graspflow_msgs::TraceEvents;
use graspflow_schemas::Message;
use graspflow_sdk::PortSpec;
use graspflow_transport::{Backend, Bus, QueuePolicy, TopicConfig};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Record the topics of a running pipeline to an MCAP file (all unless some are named).
#[derive(clap::Args, Debug)]
pub struct RecordArgs {
    #[command(flatten)]
    target: Target,
    #[arg(short, long, value_name = "FILE.mcap")]
    output: PathBuf,
    topics: Vec<String>,
    /// Stop after this many seconds (else at Ctrl-C).
    #[arg(long = "for", value_name = "SECONDS")]
    duration_secs: Option<f64>,
}

impl RecordArgs {
    pub fn run(self) -> Result<()> {
        let found = self.target.resolve_waiting(Duration::from_secs(20))?;
        let graph = match &found.running {
            Some(running) => crate::builtin::load(&running.file, &running.overrides)
                .with_context(|| format!("loading the running pipeline {:?} again", running.name))?,
            None => match self.target.pipeline_file() {
                Some(file) => crate::builtin::load(file, &[])?,
                None => bail!(
                    "with --connect, name the pipeline's file with --pipeline FILE: its topics and types"
                ),
            },
        };
        let duration = self.duration_secs.map(|secs| crate::args::seconds("--for", secs)).transpose()?;
        record(&graph, &found.bus("record"), &self.output, &self.topics, duration)
    }
}

/// Look into MCAP recordings.
#[derive(clap::Subcommand, Debug)]
pub enum McapCommand {
    /// Topics, types, message counts, time range, metadata, and whether the file is complete.
    Info {
        file: PathBuf,
        /// One JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Write what can be read of a damaged recording to a new, complete file.
    Recover { input: PathBuf, output: PathBuf },
    /// Draw one moment as a picture: the camera frame with the detection, and the arm, the
    /// planned hand path and the scene from the side and from above.
    Render(crate::render::RenderArgs),
}

impl McapCommand {
    pub fn run(self) -> Result<()> {
        match self {
            Self::Info { file, json } => info(&file, json),
            Self::Recover { input, output } => recover(&input, &output),
            Self::Render(args) => args.run(),
        }
    }
}

/// The file's `graspflow` metadata: what produced the recording.
pub fn metadata(graph: &Graph) -> BTreeMap<String, String> {
    let mut entries = BTreeMap::from([
        ("pipeline".to_string(), graph.file.display().to_string()),
        ("pipeline_name".to_string(), graph.name.clone()),
        ("graspflow_version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
        ("git_revision".to_string(), git_revision(&graph.file)),
    ]);
    for node in &graph.nodes {
        let model = node.params.get("model").and_then(|v| v.as_str()).map(PathBuf::from);
        let uses_default = matches!(&node.executable, Executable::Builtin(p) if p == "arm_selector" || p == "trajectory_generator");
        if let Some(model) = model
            .or_else(|| uses_default.then(graspflow_learn::store::default_model_dir).and_then(Result::ok))
        {
            entries.insert(format!("model.{}", node.id), describe_model(&model));
        }
    }
    entries
}

fn git_revision(file: &Path) -> String {
    let dir = file.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let git = |args: &[&str]| {
        let out = std::process::Command::new("git").arg("-C").arg(dir).args(args).output().ok()?;
        out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
    };
    match (git(&["rev-parse", "HEAD"]), git(&["status", "--porcelain", "--untracked-files=no"])) {
        (Some(rev), Some(changes)) if !changes.is_empty() => format!("{rev} (with uncommitted changes)"),
        (Some(rev), _) => rev,
        _ => "unknown (not in a git checkout)".into(),
    }
}

/// The model folder and a hash of its weight files, so a recording names the exact model.
fn describe_model(dir: &Path) -> String {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| entries.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| p.extension().is_some_and(|e| e == "safetensors" || e == "json"));
    files.sort();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for file in &files {
        for byte in std::fs::read(file).unwrap_or_default() {
            hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{} (fnv64 {hash:016x} over {} files)", dir.display(), files.len())
}

fn port_name(topic: &str) -> String {
    let name: String = topic.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    name.trim_matches('_').to_string()
}

pub fn queue_for(backend: Backend, graph: &Graph) -> QueuePolicy {
    match backend {
        Backend::Zenoh => QueuePolicy::Queue(1024),
        Backend::Iceoryx2 => QueuePolicy::Queue(graph.bus.iceoryx2.max_queue_depth),
    }
}

/// The largest payload each topic's publisher accepts, as its port declares.
pub fn max_payloads(graph: &Graph) -> BTreeMap<String, usize> {
    graph
        .nodes
        .iter()
        .flat_map(|n| n.outputs.values())
        .map(|p| (p.topic.clone(), p.max_payload_bytes))
        .collect()
}

fn topic_config(graph: &Graph, topic: &str) -> Option<TopicConfig> {
    let declared = graph.topics.get(topic)?;
    let mut config = TopicConfig::new(topic, declared.backend);
    if let Some(max) = max_payloads(graph).get(topic) {
        config.max_payload_bytes = *max;
    }
    Some(config)
}

/// `graph` with a `recorder` node that records `topics` (all when empty) to `file`.
pub fn with_recorder(graph: Graph, file: &Path, topics: &[String]) -> Result<Graph> {
    let file = std::path::absolute(file).with_context(|| format!("--record {}", file.display()))?;
    let graph = with_trace_topic(graph);
    let chosen = chosen_topics(&graph, topics)?;
    let params = serde_json::json!({"output": file, "metadata": metadata(&graph)});
    Ok(with_tap_node(graph, "recorder", params, &chosen))
}

/// `graph` with the hop trace's topic among its topics (fed from outside: every node sends on
/// it), when the bus traces, so that a recording of all topics holds it.
fn with_trace_topic(mut graph: Graph) -> Graph {
    if graph.bus.trace {
        let name = graspflow_transport::trace::TRACE_TOPIC.to_string();
        graph.topics.entry(name.clone()).or_insert_with(|| graspflow_launch::GraphTopic {
            name,
            msg_type: TraceEvents::TYPE_NAME.into(),
            backend: Backend::Zenoh,
            publisher: None,
            subscribers: Vec::new(),
            latched: false,
        });
    }
    graph
}

/// `graph` with a node of the built-in `program` (its id the program's name, numbered if
/// taken) subscribed to `topics` with its own queues, added first so that it is subscribed
/// before the sources start. Recording and viewing are such nodes.
pub fn with_tap_node(mut graph: Graph, program: &str, params: serde_json::Value, topics: &[String]) -> Graph {
    let mut inputs = BTreeMap::new();
    for name in topics {
        let topic = &graph.topics[name];
        let mut port = PortSpec::new(name.clone(), topic.msg_type.clone(), topic.backend);
        port.queue = queue_for(topic.backend, &graph);
        if let Some(config) = topic_config(&graph, name) {
            port.max_payload_bytes = config.max_payload_bytes;
        }
        inputs.insert(port_name(name), port);
    }
    let id = (1..)
        .map(|n| if n == 1 { program.to_string() } else { format!("{program}_{n}") })
        .find(|id| graph.nodes.iter().all(|node| &node.id != id))
        .unwrap_or_default();
    let node = GraphNode {
        id: id.clone(),
        executable: Executable::Builtin(program.into()),
        params: params.as_object().cloned().unwrap_or_default(),
        inputs,
        outputs: BTreeMap::new(),
        restart: Restart { policy: RestartPolicy::Never, max_restarts: 0, backoff: Duration::from_secs(1) },
        host: None,
        on_exit: OnExit::Continue,
        starts_first: true,
    };
    for name in topics {
        if let Some(topic) = graph.topics.get_mut(name) {
            topic.subscribers.push(id.clone());
        }
    }
    graph.nodes.insert(0, node);
    graph
}

fn chosen_topics(graph: &Graph, topics: &[String]) -> Result<Vec<String>> {
    if topics.is_empty() {
        return Ok(graph.topics.keys().cloned().collect());
    }
    for topic in topics {
        if !graph.topics.contains_key(topic) {
            let known: Vec<&String> = graph.topics.keys().collect();
            bail!("topic {topic:?} is not in pipeline {}; its topics: {known:?}", graph.file.display());
        }
    }
    Ok(topics.to_vec())
}

/// `graspflow record`: taps the topics of a running pipeline into `out` until Ctrl-C or `duration`.
fn record(graph: &Graph, bus: &Bus, out: &Path, topics: &[String], duration: Option<Duration>) -> Result<()> {
    let chosen = chosen_topics(graph, topics)?;
    let stop = graspflow_sdk::stop_on_signals()?;
    wait_for_rendezvous(bus, &stop);
    let mut subscribers = Vec::new();
    for name in &chosen {
        let config = topic_config(graph, name).with_context(|| format!("topic {name}"))?;
        subscribers.push(bus.raw_subscriber(&config, queue_for(config.backend, graph))?);
    }
    let mut writer =
        RecordingWriter::create(out, &metadata(graph), graspflow_recording::DEFAULT_FLUSH_EVERY)?;
    if let Some(duration) = duration {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            std::thread::sleep(duration);
            stop.store(true, Ordering::Relaxed);
        });
    }
    eprintln!("recording {} topics of {:?} to {} (Ctrl-C to stop)", chosen.len(), graph.name, out.display());
    graspflow_recording::record(&mut subscribers, &mut writer, &stop)?;
    let messages = writer.finish()?;
    println!("{}: {messages} messages", out.display());
    Ok(())
}

fn info(file: &Path, json: bool) -> Result<()> {
    let recording = Recording::open(file)?;
    let info = Info::of(&recording);
    if json {
        println!("{}", serde_json::to_string(&info)?);
    } else {
        print!("{info}");
    }
    Ok(())
}

fn recover(input: &Path, output: &Path) -> Result<()> {
    let recording = Recording::open(input)?;
    for damage in &recording.damage {
        println!("{}: {damage}", input.display());
    }
    let (kept, dropped) = graspflow_recording::recover(&recording, output)?;
    for reason in dropped {
        println!("dropped: {reason}");
    }
    println!("{}: {kept} messages written (a complete file)", output.display());
    Ok(())
}

/// Until the launcher's zenoh rendezvous accepts this client (it may still be starting).
pub fn wait_for_rendezvous(bus: &Bus, stop: &AtomicBool) {
    let deadline = std::time::Instant::now() + Duration::from_secs(20);
    while bus.list_topics(Duration::from_millis(100)).is_err()
        && !stop.load(Ordering::Relaxed)
        && std::time::Instant::now() < deadline
    {
        std::thread::sleep(Duration::from_millis(50));
    }
}
