//! `graspflow record`, `replay`, `mcap info` and `mcap recover`, and the recorder that
//! `graspflow run --record` adds to a graph.

use anyhow::{bail, Context as _, Result};
use graspflow_launch::{Executable, Graph, GraphNode, OnExit, Restart, RestartPolicy, RunOptions};
use graspflow_recording::{Info, Recording, RecordingWriter, ReplayTopic};
use graspflow_sdk::PortSpec;
use graspflow_transport::{Backend, Bus, BusConfig, QueuePolicy, TopicConfig, ZenohMode};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// A client of a running graph's bus (its prefix, iceoryx2 settings and zenoh rendezvous).
pub fn client_bus(graph: &Graph, name: &str) -> Bus {
    let mut config = BusConfig { prefix: graph.bus.prefix.clone(), ..Default::default() };
    config.iceoryx2 = graph.bus.iceoryx2.clone();
    config.zenoh.mode = ZenohMode::Client;
    config.zenoh.connect = if graph.bus.zenoh.listen.is_empty() {
        vec![graspflow_launch::DEFAULT_RENDEZVOUS.to_string()]
    } else {
        graph.bus.zenoh.listen.clone()
    };
    config.zenoh.multicast_scouting = false;
    Bus::new(format!("{name}-{}", std::process::id()), config)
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
        if let Some(model) = model.or_else(|| uses_default.then(graspflow_learn::store::default_model_dir)) {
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

fn queue_for(backend: Backend, graph: &Graph) -> QueuePolicy {
    match backend {
        Backend::Zenoh => QueuePolicy::Queue(1024),
        Backend::Iceoryx2 => QueuePolicy::Queue(graph.bus.iceoryx2.max_queue_depth),
    }
}

/// The largest payload each topic's publisher accepts, as its port declares.
fn max_payloads(graph: &Graph) -> BTreeMap<String, usize> {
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
pub fn with_recorder(mut graph: Graph, file: &Path, topics: &[String]) -> Result<Graph> {
    let file = std::path::absolute(file).with_context(|| format!("--record {}", file.display()))?;
    let chosen = chosen_topics(&graph, topics)?;
    let mut inputs = BTreeMap::new();
    for name in &chosen {
        let topic = &graph.topics[name];
        let mut port = PortSpec::new(name.clone(), topic.msg_type.clone(), topic.backend);
        port.queue = queue_for(topic.backend, &graph);
        if let Some(config) = topic_config(&graph, name) {
            port.max_payload_bytes = config.max_payload_bytes;
        }
        inputs.insert(port_name(name), port);
    }
    let id = (1..)
        .map(|n| if n == 1 { "recorder".to_string() } else { format!("recorder_{n}") })
        .find(|id| graph.nodes.iter().all(|node| &node.id != id))
        .unwrap_or_default();
    let params = serde_json::json!({"output": file, "metadata": metadata(&graph)});
    let node = GraphNode {
        id: id.clone(),
        executable: Executable::Builtin("recorder".into()),
        params: params.as_object().cloned().unwrap_or_default(),
        inputs,
        outputs: BTreeMap::new(),
        restart: Restart { policy: RestartPolicy::Never, max_restarts: 0, backoff: Duration::from_secs(1) },
        host: None,
        on_exit: OnExit::Continue,
    };
    for name in &chosen {
        if let Some(topic) = graph.topics.get_mut(name) {
            topic.subscribers.push(id.clone());
        }
    }
    // First, so that it is subscribed before the sources start.
    graph.nodes.insert(0, node);
    Ok(graph)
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
pub fn record(graph: &Graph, out: &Path, topics: &[String], duration_secs: Option<f64>) -> Result<()> {
    let chosen = chosen_topics(graph, topics)?;
    let bus = client_bus(graph, "record");
    let stop = graspflow_sdk::stop_on_signals()?;
    wait_for_rendezvous(&bus, &stop);
    let mut subscribers = Vec::new();
    for name in &chosen {
        let config = topic_config(graph, name).with_context(|| format!("topic {name}"))?;
        subscribers.push(bus.raw_subscriber(&config, queue_for(config.backend, graph))?);
    }
    let mut writer =
        RecordingWriter::create(out, &metadata(graph), graspflow_recording::DEFAULT_FLUSH_EVERY)?;
    if let Some(secs) = duration_secs {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs_f64(secs));
            stop.store(true, Ordering::Relaxed);
        });
    }
    eprintln!("recording {} topics of {:?} to {} (Ctrl-C to stop)", chosen.len(), graph.name, out.display());
    graspflow_recording::record(&mut subscribers, &mut writer, &stop)?;
    let messages = writer.finish()?;
    println!("{}: {messages} messages", out.display());
    Ok(())
}

pub fn info(file: &Path, json: bool) -> Result<()> {
    let recording = Recording::open(file)?;
    let info = Info::of(&recording);
    if json {
        println!("{}", serde_json::to_string(&info)?);
    } else {
        print!("{info}");
    }
    Ok(())
}

pub fn recover(input: &Path, output: &Path) -> Result<()> {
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

/// What `graspflow replay` does.
#[derive(Debug)]
pub struct ReplayArgs {
    pub recording: PathBuf,
    pub pipeline: PathBuf,
    pub overrides: Vec<String>,
    pub replace: Vec<String>,
    pub keep: Vec<String>,
    pub topics: Vec<String>,
    pub pace: graspflow_recording::Pace,
    pub check: bool,
    pub against: Option<PathBuf>,
    pub output: Option<PathBuf>,
    pub tolerance: f64,
    pub run_root: PathBuf,
    pub json: bool,
}

/// Which nodes run and which topics the recording feeds and the replay collects.
struct Plan {
    graph: Graph,
    inputs: Vec<ReplayTopic>,
    outputs: Vec<ReplayTopic>,
}

fn plan(args: &ReplayArgs, recording: &Recording) -> Result<Plan> {
    let mut graph = crate::pipeline_cmds::load(&args.pipeline, &args.overrides)?;
    let ids: BTreeSet<String> = graph.nodes.iter().map(|n| n.id.clone()).collect();
    for id in args.replace.iter().chain(&args.keep) {
        if !ids.contains(id) {
            bail!("node {id:?} is not in pipeline {}; its nodes: {ids:?}", args.pipeline.display());
        }
    }
    let replaced: BTreeSet<String> = match (args.replace.is_empty(), args.keep.is_empty()) {
        (false, true) => args.replace.iter().cloned().collect(),
        (true, false) => ids.iter().filter(|id| !args.keep.contains(id)).cloned().collect(),
        (true, true) => {
            bail!("say which nodes the recording stands in for: --replace NODE,... or --keep NODE,...")
        }
        (false, false) => bail!("--replace and --keep exclude each other"),
    };
    graph.nodes.retain(|n| !replaced.contains(&n.id));
    let (mut inputs, mut outputs) = (Vec::new(), Vec::new());
    let payloads = max_payloads(&graph);
    for (name, topic) in &mut graph.topics {
        topic.subscribers.retain(|s| !replaced.contains(s));
        let fed = topic.publisher.as_ref().is_none_or(|p| replaced.contains(p));
        let wanted = args.topics.is_empty() || args.topics.contains(name);
        let info = graspflow_schemas::type_info(&topic.msg_type)
            .with_context(|| format!("topic {name}: unknown type {}", topic.msg_type))?;
        let mut config = TopicConfig::new(name.clone(), topic.backend);
        if let Some(max) = payloads.get(name) {
            config.max_payload_bytes = *max;
        }
        let entry = ReplayTopic { topic: config, info };
        if fed && wanted && !topic.subscribers.is_empty() && recording.channel_of(name).is_some() {
            topic.publisher = None;
            inputs.push(entry);
        } else if !fed {
            outputs.push(entry);
        }
    }
    if inputs.is_empty() {
        bail!(
            "the recording holds none of the topics the kept nodes subscribe to (its topics: {:?})",
            recording.channels.values().map(|c| &c.topic).collect::<Vec<_>>()
        );
    }
    Ok(Plan { graph, inputs, outputs })
}

pub fn replay(args: &ReplayArgs) -> Result<()> {
    graspflow_sdk::logging::init(Some("replay"));
    let recording = Recording::open(&args.recording)?;
    for damage in &recording.damage {
        eprintln!("warning: {}: {damage}", args.recording.display());
    }
    let plan = plan(args, &recording)?;
    let names = |topics: &[ReplayTopic]| topics.iter().map(|t| t.topic.name.clone()).collect::<Vec<_>>();
    eprintln!(
        "replaying {} into {:?} (nodes {:?}); inputs {:?}, outputs {:?}",
        args.recording.display(),
        plan.graph.name,
        plan.graph.nodes.iter().map(|n| &n.id).collect::<Vec<_>>(),
        names(&plan.inputs),
        names(&plan.outputs)
    );
    let stop = Arc::new(AtomicBool::new(false));
    let options = RunOptions {
        graspflow: std::env::current_exe()?,
        run_dir: args.run_root.join(format!("{}-replay-{}", plan.graph.name, std::process::id())),
        duration: None,
        host: None,
        grace: Duration::from_secs(5),
        linger: Duration::from_secs(1),
    };
    let graph = plan.graph.clone();
    let supervisor = {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            let summary = graspflow_launch::run_until(&graph, &options, Arc::clone(&stop));
            // A graph that ended (or never started) ends the replay too.
            stop.store(true, Ordering::Relaxed);
            summary
        })
    };
    let bus = client_bus(&plan.graph, "replay");
    wait_for_rendezvous(&bus, &stop);
    let outcome = graspflow_recording::replay(
        &bus,
        &recording,
        &plan.inputs,
        &plan.outputs,
        args.pace,
        args.check,
        &stop,
    );
    stop.store(true, Ordering::Relaxed);
    drop(bus);
    let summary = supervisor.join().map_err(|_| anyhow::anyhow!("the supervisor thread panicked"))??;
    let outcome = outcome?;
    report(args, &recording, &plan, &outcome, &summary.run_dir)
}

/// Until the launcher's zenoh rendezvous accepts this client (it may still be starting).
fn wait_for_rendezvous(bus: &Bus, stop: &AtomicBool) {
    let deadline = std::time::Instant::now() + Duration::from_secs(20);
    while bus.list_topics(Duration::from_millis(100)).is_err()
        && !stop.load(Ordering::Relaxed)
        && std::time::Instant::now() < deadline
    {
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn report(
    args: &ReplayArgs,
    recording: &Recording,
    plan: &Plan,
    outcome: &graspflow_recording::ReplayOutcome,
    run_dir: &Path,
) -> Result<()> {
    println!(
        "sent {} recorded messages; {} outputs came back (node logs: {})",
        outcome.sent,
        outcome.outputs.len(),
        run_dir.display()
    );
    for timeout in &outcome.timeouts {
        println!("  no replayed output for recorded {timeout} within the lockstep timeout");
    }
    if let Some(out) = &args.output {
        let mut writer = RecordingWriter::create(out, &metadata(&plan.graph), Duration::MAX)?;
        for m in &outcome.outputs {
            writer.write(&m.topic, m.info, 0, m.log_time_nanos, &m.data)?;
        }
        println!("outputs written to {} ({} messages)", out.display(), writer.finish()?);
    }
    let mut summary = serde_json::json!({
        "sent": outcome.sent,
        "outputs": outcome.outputs.len(),
        "timeouts": outcome.timeouts.len(),
    });
    let differences = if args.check { check(args, recording, plan, outcome, &mut summary)? } else { 0 };
    if args.json {
        println!("{summary}");
    }
    if differences > 0 {
        bail!("{differences} differences between the replayed and the recorded outputs");
    }
    Ok(())
}

fn check(
    args: &ReplayArgs,
    recording: &Recording,
    plan: &Plan,
    outcome: &graspflow_recording::ReplayOutcome,
    summary: &mut serde_json::Value,
) -> Result<usize> {
    let expected = match &args.against {
        None => graspflow_recording::expected_outputs(recording, &plan.inputs, &plan.outputs, true),
        Some(other) => all_messages(&Recording::open(other)?, &plan.outputs),
    };
    let compared: BTreeSet<&str> = expected.iter().map(|m| m.topic.as_str()).collect();
    let actual: Vec<_> =
        outcome.outputs.iter().filter(|m| compared.contains(m.topic.as_str())).cloned().collect();
    let differences = graspflow_recording::compare(&expected, &actual, args.tolerance);
    let against = args.against.as_deref().unwrap_or(&args.recording).display().to_string();
    if differences.is_empty() {
        println!("check: {} outputs on {:?} identical to {against}", expected.len(), compared);
    } else {
        println!("check: {} differences from {against}; the first:", differences.len());
        for difference in differences.iter().take(10) {
            println!("  {difference}");
        }
    }
    summary["compared"] = expected.len().into();
    summary["differences"] = differences.len().into();
    summary["first_differences"] = differences.iter().take(10).map(ToString::to_string).collect();
    Ok(differences.len())
}

/// Every message of `recording` on the topics of `outputs`, in file order.
fn all_messages(recording: &Recording, outputs: &[ReplayTopic]) -> Vec<graspflow_recording::Replayed> {
    recording
        .messages
        .iter()
        .filter_map(|m| {
            let topic = recording.topic_of(m)?;
            let output = outputs.iter().find(|o| o.topic.name == topic)?;
            Some(graspflow_recording::Replayed {
                topic: topic.to_string(),
                info: output.info,
                log_time_nanos: m.log_time_nanos,
                data: m.data.clone(),
            })
        })
        .collect()
}
