//! `graspflow replay`: a recording into a pipeline, in place of some of its nodes. Without
//! `--keep` or `--replace` it says which nodes the recording can stand in for and proposes the
//! command. The replay runs under a prefix of its own, so it can run beside the live graph.

use crate::record_cmds::{max_payloads, metadata, wait_for_rendezvous};
use crate::running::Found;
use anyhow::{bail, Context as _, Result};
use graspflow_launch::{Executable, Graph, GraphNode, RunOptions};
use graspflow_recording::{Pace, Recording, RecordingWriter, ReplayTopic};
use graspflow_sdk::Trigger;
use graspflow_transport::TopicConfig;
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Replay a recording into a pipeline in place of some of its nodes.
///
/// The recording stands in for the nodes that do not run: their recorded outputs are published
/// in their place, and the nodes that run get them as inputs. Choose them with --keep (the nodes
/// to run) or --replace (the nodes the recording stands in for); with neither, the command lists
/// the nodes whose every input the recording holds and proposes the command.
#[derive(clap::Args, Debug)]
pub struct ReplayArgs {
    recording: PathBuf,
    /// The pipeline the recording is replayed into (a file, or a built-in pipeline's name).
    #[arg(long)]
    pipeline: PathBuf,
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    overrides: Vec<String>,
    /// Nodes the recording stands in for (not started; their recorded outputs are replayed).
    #[arg(long, value_delimiter = ',')]
    replace: Vec<String>,
    /// Or: the only nodes to start; the recording stands in for all the others.
    #[arg(long, value_delimiter = ',')]
    keep: Vec<String>,
    /// Also run a copy of the kept nodes with these parameters changed, on the same inputs, and
    /// report how its outputs differ (an A/B of a new model on recorded data).
    #[arg(long, value_delimiter = ',', value_name = "NODE.PARAM=VALUE")]
    shadow: Vec<String>,
    /// Replay only these recorded topics.
    #[arg(long, value_delimiter = ',')]
    topics: Vec<String>,
    /// Scale the recorded clock (2 = twice as fast).
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    #[arg(long, conflicts_with = "lockstep")]
    as_fast_as_possible: bool,
    /// Each input only after the outputs recorded before it came back: deterministic.
    #[arg(long)]
    lockstep: bool,
    /// How long lockstep waits for one output.
    #[arg(long, default_value_t = 2.0)]
    timeout_secs: f64,
    /// Compare the replayed outputs with the recorded ones; exit 1 on a difference.
    #[arg(long)]
    check: bool,
    /// Compare against this recording's messages instead (e.g. an earlier replay's --output).
    #[arg(long, requires = "check")]
    against: Option<PathBuf>,
    /// Write the replayed outputs to this MCAP file.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Numbers closer than this are equal in --check.
    #[arg(long, default_value_t = 1e-9)]
    tolerance: f64,
    #[arg(long, default_value = "runs")]
    run_dir: PathBuf,
    /// End with a JSON summary on the last line.
    #[arg(long)]
    json: bool,
}

impl ReplayArgs {
    pub fn run(self) -> Result<()> {
        let pace = self.pace()?;
        replay(&self, pace)
    }

    fn pace(&self) -> Result<Pace> {
        if !(self.speed.is_finite() && self.speed > 0.0) {
            bail!("--speed must be a number above 0, not {}", self.speed);
        }
        if !(self.timeout_secs.is_finite() && self.timeout_secs > 0.0) {
            bail!("--timeout-secs must be a number of seconds above 0, not {}", self.timeout_secs);
        }
        Ok(match (self.lockstep, self.as_fast_as_possible) {
            (true, _) => Pace::Lockstep { output_timeout: Duration::from_secs_f64(self.timeout_secs) },
            (false, true) => Pace::AsFastAsPossible,
            (false, false) => Pace::Recorded { speed: self.speed },
        })
    }
}

/// The nodes of `graph` that can run on `recording` alone (every input they subscribe to is
/// recorded; inputs declared `external` may be missing, nothing in the graph publishes them),
/// split into those whose outputs follow from their inputs (a lockstep replay reproduces them)
/// and those that also publish on their own clock.
fn replayable(graph: &Graph, recording: &Recording) -> (Vec<String>, Vec<String>) {
    let recorded = |topic: &str| recording.channel_of(topic).is_some();
    let external = |topic: &str| graph.topics.get(topic).is_some_and(|t| t.publisher.is_none());
    let by_inputs = |node: &GraphNode| match &node.executable {
        Executable::Builtin(name) => {
            crate::programs::find(name).is_some_and(|p| p.info.trigger == Trigger::Inputs)
        }
        Executable::Path(_) => false,
    };
    let fed = |node: &&GraphNode| {
        !node.inputs.is_empty()
            && node.inputs.values().all(|port| recorded(&port.topic) || external(&port.topic))
    };
    let (reactive, clocked): (Vec<&GraphNode>, Vec<&GraphNode>) =
        graph.nodes.iter().filter(fed).partition(|n| by_inputs(n));
    let ids = |nodes: Vec<&GraphNode>| nodes.into_iter().map(|n| n.id.clone()).collect();
    (ids(reactive), ids(clocked))
}

/// What to say when the command names neither `--keep` nor `--replace`.
fn proposal(args: &ReplayArgs, graph: &Graph, recording: &Recording) -> String {
    let (reactive, clocked) = replayable(graph, recording);
    let mut text =
        String::from("say which nodes the recording stands in for: --keep NODE,... or --replace NODE,...");
    let file = args.recording.display();
    if reactive.is_empty() {
        let _ = write!(
            text,
            "\nno node of {} that reacts to its inputs only has every input in {file}",
            graph.file.display()
        );
    } else {
        let _ = write!(
            text,
            "\nnodes whose every input {file} holds and whose outputs follow from their inputs: {}\n  \
             graspflow replay {file} --pipeline {} --keep {} --lockstep --check",
            reactive.join(", "),
            args.pipeline.display(),
            reactive.join(",")
        );
    }
    if !clocked.is_empty() {
        let _ = write!(
            text,
            "\nalso fed by it, but publishing on their own clock too (a replay runs them; --check cannot expect \
             the recorded outputs): {}",
            clocked.join(", ")
        );
    }
    text
}

/// Which nodes run and which topics the recording feeds and the replay collects.
struct Plan {
    graph: Graph,
    inputs: Vec<ReplayTopic>,
    outputs: Vec<ReplayTopic>,
    /// With `--shadow`: each kept output topic and its shadow's.
    shadow_pairs: Vec<(String, String)>,
}

/// The replay's graph runs apart from any live one: its own name, prefix and rendezvous, and no
/// link to other hosts.
fn apart(mut graph: Graph) -> Result<Graph> {
    graph.name = format!("{}-replay", graph.name);
    graph.bus.prefix = format!("{}-replay-{}", graph.bus.prefix, std::process::id());
    graph.bus.zenoh.listen = vec![graspflow_launch::free_local_endpoint()?];
    graph.bus.zenoh.connect.clear();
    Ok(graph)
}

fn plan(args: &ReplayArgs, recording: &Recording) -> Result<Plan> {
    let mut graph = apart(crate::builtin::load(&args.pipeline, &args.overrides)?)?;
    let ids: BTreeSet<String> = graph.nodes.iter().map(|n| n.id.clone()).collect();
    for id in args.replace.iter().chain(&args.keep) {
        if !ids.contains(id) {
            bail!("node {id:?} is not in pipeline {}; its nodes: {ids:?}", args.pipeline.display());
        }
    }
    let replaced: BTreeSet<String> = match (args.replace.is_empty(), args.keep.is_empty()) {
        (false, true) => args.replace.iter().cloned().collect(),
        (true, false) => ids.iter().filter(|id| !args.keep.contains(id)).cloned().collect(),
        (true, true) => bail!("{}", proposal(args, &graph, recording)),
        (false, false) => bail!("--replace and --keep exclude each other"),
    };
    graph.nodes.retain(|n| !replaced.contains(&n.id));
    for topic in graph.topics.values_mut() {
        topic.subscribers.retain(|s| !replaced.contains(s));
    }
    let overrides = crate::shadow::parse(&args.shadow, &graph)?;
    let shadow_pairs =
        if args.shadow.is_empty() { Vec::new() } else { crate::shadow::add_copies(&mut graph, &overrides) };
    let (mut inputs, mut outputs) = (Vec::new(), Vec::new());
    let payloads = max_payloads(&graph);
    for (name, topic) in &mut graph.topics {
        let fed = topic.publisher.as_ref().is_none_or(|p| replaced.contains(p));
        let wanted = args.topics.is_empty() || args.topics.contains(name);
        let info = graspflow_schemas::type_info(&topic.msg_type)
            .with_context(|| format!("topic {name}: unknown type {}", topic.msg_type))?;
        let mut config = TopicConfig::new(name.clone(), topic.backend);
        if let Some(max) = payloads.get(name) {
            config.max_payload_bytes = *max;
        }
        let mut entry = ReplayTopic::new(config, info);
        entry.beside = shadow_pairs.iter().find(|(_, shadow)| shadow == name).map(|(kept, _)| kept.clone());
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
    Ok(Plan { graph, inputs, outputs, shadow_pairs })
}

fn replay(args: &ReplayArgs, pace: Pace) -> Result<()> {
    graspflow_sdk::logging::init(Some("replay"));
    let recording = Recording::open(&args.recording)?;
    for damage in &recording.damage {
        eprintln!("warning: {}: {damage}", args.recording.display());
    }
    let plan = plan(args, &recording)?;
    let found = Found::of_graph(&plan.graph);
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
        run_dir: args.run_dir.join(format!("{}-{}", plan.graph.name, std::process::id())),
        duration: None,
        host: None,
        grace: Duration::from_secs(5),
        linger: Duration::from_secs(1),
        overrides: args.overrides.clone(),
        registry: graspflow_launch::registry_dir(),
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
    let bus = found.bus("replay");
    wait_for_rendezvous(&bus, &stop);
    let outcome =
        graspflow_recording::replay(&bus, &recording, &plan.inputs, &plan.outputs, pace, args.check, &stop);
    stop.store(true, Ordering::Relaxed);
    drop(bus);
    let summary = supervisor.join().map_err(|_| anyhow::anyhow!("the supervisor thread panicked"))??;
    let outcome = outcome?;
    report(args, &recording, &plan, &outcome, &summary.run_dir)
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
        write_outputs(out, plan, outcome)?;
    }
    let mut summary = serde_json::json!({
        "sent": outcome.sent,
        "outputs": outcome.outputs.len(),
        "timeouts": outcome.timeouts.len(),
    });
    if !plan.shadow_pairs.is_empty() {
        let diffs = crate::shadow::compare(
            &outcome.outputs,
            &plan.shadow_pairs,
            &graspflow_robot::Pepper::load_default()?,
        );
        print!("{}", crate::shadow::render(&diffs, &args.shadow));
        summary["shadow"] = crate::shadow::to_json(&diffs);
    }
    let differences = if args.check { check(args, recording, plan, outcome, &mut summary)? } else { 0 };
    if args.json {
        println!("{summary}");
    }
    if differences > 0 {
        bail!("{differences} differences between the replayed and the recorded outputs");
    }
    Ok(())
}

/// The replayed outputs into an MCAP file; beside a shadow, the kept nodes' under
/// [`crate::shadow::KEPT_PREFIX`], so the two sets open side by side.
fn write_outputs(out: &Path, plan: &Plan, outcome: &graspflow_recording::ReplayOutcome) -> Result<()> {
    let mut writer = RecordingWriter::create(out, &metadata(&plan.graph), Duration::MAX)?;
    let kept: BTreeSet<&str> = plan.shadow_pairs.iter().map(|(kept, _)| kept.as_str()).collect();
    for m in &outcome.outputs {
        let topic = if kept.contains(m.topic.as_str()) {
            format!("{}{}", crate::shadow::KEPT_PREFIX, m.topic)
        } else {
            m.topic.clone()
        };
        writer.write(&topic, m.info, 0, m.log_time_nanos, &m.data)?;
    }
    println!("outputs written to {} ({} messages)", out.display(), writer.finish()?);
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
