//! `graspflow replay`: a recording into a pipeline, in place of some of its nodes. Without
//! `--keep` or `--replace` it says which nodes the recording can stand in for and proposes the
//! command. The replay runs under a prefix of its own, so it can run beside the live graph.

use crate::record_cmds::{provenance, wait_for_rendezvous};
use crate::running::Found;
use anyhow::{bail, Result};
use graspflow_launch::replay::{Replay, StandIn};
use graspflow_launch::{BuildError, LaunchError, LaunchPlan, RunSettings, RunSummary};
use graspflow_recording::{Pace, Recording, RecordingWriter, ReplayOutcome, ReplayTopic};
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
        graspflow_sdk::logging::init(Some("replay"));
        let recording = Recording::open(&self.recording)?;
        for damage in &recording.damage {
            eprintln!("warning: {}: {damage}", self.recording.display());
        }
        let plan = self.plan(&recording)?;
        let (outcome, run_dir) = self.send(&plan, &recording, pace)?;
        report(&self, &recording, &plan, &outcome, &run_dir)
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

    fn stand_in(&self) -> Result<StandIn> {
        Ok(match (self.replace.is_empty(), self.keep.is_empty()) {
            (false, true) => StandIn::Replace(self.replace.clone()),
            (true, false) => StandIn::Keep(self.keep.clone()),
            (true, true) => StandIn::Unsaid,
            (false, false) => bail!("--replace and --keep exclude each other"),
        })
    }

    /// The replay's graph, from launch; without --keep or --replace, the proposal instead.
    fn plan(&self, recording: &Recording) -> Result<Plan> {
        let replay = Replay {
            recorded: recording.channels.values().map(|c| c.topic.clone()).collect(),
            stand_in: self.stand_in()?,
            shadow: self.shadow.clone(),
            topics: self.topics.clone(),
        };
        let built = crate::pipeline_cmds::builder(&self.pipeline, &self.overrides)?.replay(replay).build();
        let mut launch = match built {
            Err(BuildError::NoStandIn { file, reactive, clocked }) => {
                bail!("{}", self.proposal(&file, &reactive, &clocked))
            }
            built => built?,
        };
        let topics = launch.replay.take().unwrap_or_default();
        Ok(Plan { inputs: topics.inputs, outputs: topics.outputs, shadow_pairs: topics.shadow_pairs, launch })
    }

    /// What to say when the command names neither `--keep` nor `--replace`.
    fn proposal(&self, file: &Path, reactive: &[String], clocked: &[String]) -> String {
        let mut text = String::from(
            "say which nodes the recording stands in for: --keep NODE,... or --replace NODE,...",
        );
        let recording = self.recording.display();
        if reactive.is_empty() {
            let _ = write!(
                text,
                "\nno node of {} that reacts to its inputs only has every input in {recording}",
                file.display()
            );
        } else {
            let _ = write!(
                text,
                "\nnodes whose every input {recording} holds and whose outputs follow from their inputs: {}\n  \
                 graspflow replay {recording} --pipeline {} --keep {} --lockstep --check",
                reactive.join(", "),
                self.pipeline.display(),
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

    /// Runs the replay's graph while the recording is sent into it; what came back, and where
    /// the node logs are.
    fn send(&self, plan: &Plan, recording: &Recording, pace: Pace) -> Result<(ReplayOutcome, PathBuf)> {
        let graph = &plan.launch.graph;
        let names = |topics: &[ReplayTopic]| topics.iter().map(|t| t.topic.name.clone()).collect::<Vec<_>>();
        eprintln!(
            "replaying {} into {:?} (nodes {:?}); inputs {:?}, outputs {:?}",
            self.recording.display(),
            graph.name,
            graph.nodes.iter().map(|n| &n.id).collect::<Vec<_>>(),
            names(&plan.inputs),
            names(&plan.outputs)
        );
        let stop = Arc::new(AtomicBool::new(false));
        let settings = RunSettings::new(std::env::current_exe()?, self.run_dir.clone());
        let supervisor = supervise(plan.launch.clone(), settings, Arc::clone(&stop));
        let bus = Found::of_graph(graph).bus("replay");
        wait_for_rendezvous(&bus, &stop);
        let outcome = graspflow_recording::replay(
            &bus,
            recording,
            &plan.inputs,
            &plan.outputs,
            pace,
            self.check,
            &stop,
        );
        stop.store(true, Ordering::Relaxed);
        drop(bus);
        let summary = supervisor.join().map_err(|_| anyhow::anyhow!("the supervisor thread panicked"))??;
        Ok((outcome?, summary.run_dir))
    }
}

/// The replay's graph and what the recording feeds it and it gives back.
struct Plan {
    launch: LaunchPlan,
    inputs: Vec<ReplayTopic>,
    outputs: Vec<ReplayTopic>,
    /// With `--shadow`: each kept output topic and its shadow's.
    shadow_pairs: Vec<(String, String)>,
}

/// The graph's run, on a thread of its own; a graph that ended (or never started) ends the
/// replay too.
fn supervise(
    launch: LaunchPlan,
    settings: RunSettings,
    stop: Arc<AtomicBool>,
) -> std::thread::JoinHandle<Result<RunSummary, LaunchError>> {
    std::thread::spawn(move || {
        let summary = launch.run_until(&settings, Arc::clone(&stop));
        stop.store(true, Ordering::Relaxed);
        summary
    })
}

fn report(
    args: &ReplayArgs,
    recording: &Recording,
    plan: &Plan,
    outcome: &ReplayOutcome,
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
    compare_shadow(args, plan, outcome, &mut summary)?;
    let differences = if args.check { check(args, recording, plan, outcome, &mut summary)? } else { 0 };
    if args.json {
        println!("{summary}");
    }
    if differences > 0 {
        bail!("{differences} differences between the replayed and the recorded outputs");
    }
    Ok(())
}

/// With `--shadow`: how the shadow's outputs differ from the kept nodes', printed and into the
/// summary.
fn compare_shadow(
    args: &ReplayArgs,
    plan: &Plan,
    outcome: &ReplayOutcome,
    summary: &mut serde_json::Value,
) -> Result<()> {
    if plan.shadow_pairs.is_empty() {
        return Ok(());
    }
    let pepper = graspflow_robot::Pepper::load_default()?;
    let diffs = graspflow_training::shadow::compare(&outcome.outputs, &plan.shadow_pairs, &pepper);
    print!("{}", crate::shadow::render(&diffs, &args.shadow));
    summary["shadow"] = crate::shadow::to_json(&diffs);
    Ok(())
}

/// The replayed outputs into an MCAP file; beside a shadow, the kept nodes' under
/// [`crate::shadow::KEPT_PREFIX`], so the two sets open side by side.
fn write_outputs(out: &Path, plan: &Plan, outcome: &ReplayOutcome) -> Result<()> {
    let metadata = provenance().metadata(&plan.launch.graph);
    let mut writer = RecordingWriter::create(out, &metadata, Duration::MAX)?;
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
    outcome: &ReplayOutcome,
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
