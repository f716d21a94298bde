//! `graspflow run`, `validate` and `graph`: the pipeline commands.

use crate::args::seconds;
use crate::builtin::load;
use crate::record_cmds::record_tap;
use anyhow::{bail, Result};
use graspflow_launch::taps::View;
use graspflow_launch::trace::{StageTable, DEFAULT_END_TOPIC, MOTION_END_TOPIC};
use graspflow_launch::{Graph, GraphBuilder, LaunchPlan, Links, RunSettings, StopReason};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Check a pipeline file: exit 0 with a summary, or 1 with every error as file:line:column.
#[derive(clap::Args, Debug)]
pub struct ValidateArgs {
    /// A pipeline file, or the name of a built-in pipeline.
    pipeline: PathBuf,
    /// Override a parameter: `node.param=value`.
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    overrides: Vec<String>,
}

impl ValidateArgs {
    pub fn run(self) -> Result<()> {
        let graph = load(&self.pipeline, &self.overrides)?;
        let external = graph.topics.values().filter(|t| t.publisher.is_none()).count();
        println!(
            "{}: ok: pipeline {:?}, {} nodes, {} topics ({external} external)",
            graph.file.display(),
            graph.name,
            graph.nodes.len(),
            graph.topics.len()
        );
        Ok(())
    }
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum GraphFormat {
    Mermaid,
    Dot,
}

/// Print the graph of a pipeline with its topics and types.
#[derive(clap::Args, Debug)]
pub struct GraphArgs {
    /// A pipeline file, or the name of a built-in pipeline.
    pipeline: PathBuf,
    #[arg(long, value_enum, default_value_t = GraphFormat::Mermaid)]
    format: GraphFormat,
}

impl GraphArgs {
    pub fn run(self) -> Result<()> {
        let graph = load(&self.pipeline, &[])?;
        match self.format {
            GraphFormat::Mermaid => print!("{}", mermaid(&graph)),
            GraphFormat::Dot => print!("{}", dot(&graph)),
        }
        Ok(())
    }
}

pub fn mermaid(graph: &Graph) -> String {
    let mut out = String::from("flowchart LR\n");
    for node in &graph.nodes {
        let _ = writeln!(out, "  {}[\"{} ({})\"]", node.id, node.id, node.executable);
    }
    for (i, topic) in graph.topics.values().enumerate() {
        let from = topic.publisher.clone().unwrap_or_else(|| format!("external{i}"));
        if topic.publisher.is_none() {
            let _ = writeln!(out, "  {from}((\"outside\"))");
        }
        for to in &topic.subscribers {
            let _ = writeln!(
                out,
                "  {from} -- \"{}<br/>{} ({})\" --> {to}",
                topic.name, topic.msg_type, topic.backend
            );
        }
    }
    out
}

pub fn dot(graph: &Graph) -> String {
    let mut out = format!("digraph \"{}\" {{\n  rankdir=LR;\n", graph.name);
    for node in &graph.nodes {
        let _ =
            writeln!(out, "  \"{}\" [shape=box, label=\"{}\\n({})\"];", node.id, node.id, node.executable);
    }
    for topic in graph.topics.values() {
        let from = topic.publisher.clone().unwrap_or_else(|| format!("outside:{}", topic.name));
        for to in &topic.subscribers {
            let _ = writeln!(
                out,
                "  \"{from}\" -> \"{to}\" [label=\"{}\\n{} ({})\"];",
                topic.name, topic.msg_type, topic.backend
            );
        }
    }
    out.push_str("}\n");
    out
}

/// Run a pipeline: every node its own process, supervised.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// A pipeline file, or the name of a built-in pipeline (`graspflow pipelines` lists them).
    pipeline: PathBuf,
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    overrides: Vec<String>,
    /// Stop after this many seconds.
    #[arg(long = "for", value_name = "SECONDS")]
    duration_secs: Option<f64>,
    /// Start only the nodes assigned to this host.
    #[arg(long)]
    host: Option<String>,
    /// Where the rendezvous listens, instead of `bus.zenoh.listen` (default: a free loopback port).
    #[arg(long, value_name = "ENDPOINT")]
    listen: Option<String>,
    /// Where another host's launcher listens (its `--listen`), instead of `bus.zenoh.connect`;
    /// repeat for several.
    #[arg(long, value_name = "ENDPOINT")]
    connect: Vec<String>,
    /// Mutual TLS between the hosts with the certificates in DIR (`graspflow certs init`), instead
    /// of `bus.zenoh.tls`; access control is derived from the graph (`graspflow acl`).
    #[arg(long, value_name = "DIR")]
    certs: Option<PathBuf>,
    /// Folder under which each run keeps its node specs and logs.
    #[arg(long, default_value = "runs")]
    run_dir: PathBuf,
    /// Seconds between SIGTERM and SIGKILL when stopping nodes.
    #[arg(long, default_value_t = 5.0)]
    grace: f64,
    /// Seconds the nodes with `start: after-ready` wait for the others to say they are ready.
    #[arg(long, default_value_t = 60.0)]
    ready_timeout: f64,
    /// End with the nodes' reports as one JSON object on the last line of standard output.
    #[arg(long)]
    json: bool,
    /// Record the graph's topics to this MCAP file (a `recorder` node is added).
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
    /// With --record: only these topics.
    #[arg(long, value_delimiter = ',', requires = "record")]
    record_topics: Vec<String>,
    /// Serve the graph live to Foxglove (a `foxglove_bridge` node is added, subscribed to every
    /// topic) on ADDR, by default Foxglove's usual 127.0.0.1:8765.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = graspflow_foxglove_bridge::node::DEFAULT_ADDRESS)]
    view: Option<String>,
}

impl RunArgs {
    pub fn run(self) -> Result<()> {
        graspflow_sdk::logging::init(Some("launch"));
        let plan = self.plan()?;
        let summary = plan.run(&self.settings()?)?;
        print_summary(&plan.graph, &summary);
        let stages = StageTable::from_batches(&summary.trace, DEFAULT_END_TOPIC);
        if stages.frames > 0 {
            print!("hop trace: {}", stages.render());
        }
        let motion = StageTable::from_batches(&summary.trace, MOTION_END_TOPIC);
        if let Some(total) = motion.total() {
            println!(
                "frame to first motion command ({MOTION_END_TOPIC}): p50 {:.3} ms, p99 {:.3} ms over {} trajectories",
                total.quantile_ms(0.5),
                total.quantile_ms(0.99),
                total.samples_ms.len()
            );
        }
        print_reports(&summary, &stages, &motion, self.json);
        match summary.reason {
            StopReason::NodeFailed { id, status } => bail!(
                "node {id} failed ({status}) and may not be restarted again; see {}",
                summary.run_dir.join(format!("{id}.log")).display()
            ),
            StopReason::NotReady { nodes, waited_millis } => bail!(
                "{} did not say ready within {:.1} s (--ready-timeout), so the nodes that wait for them were not started; see their logs in {}",
                nodes.join(", "),
                waited_millis as f64 / 1e3,
                summary.run_dir.display()
            ),
            _ => {}
        }
        Ok(())
    }

    /// The graph that runs: launch's, from the pipeline and what the flags ask of it.
    fn plan(&self) -> Result<LaunchPlan> {
        let links =
            Links { listen: self.listen.clone(), connect: self.connect.clone(), certs: self.certs.clone() };
        let record = self.record.clone().map(|file| record_tap(file, self.record_topics.clone()));
        let view = self.view.as_deref().map(viewer).transpose()?;
        Ok(builder(&self.pipeline, &self.overrides)?
            .links(links)
            .record(record)
            .view(view)
            .host(self.host.clone())
            .build()?)
    }

    fn settings(&self) -> Result<RunSettings> {
        let mut settings = RunSettings::new(std::env::current_exe()?, self.run_dir.clone());
        settings.duration = self.duration_secs.map(|secs| seconds("--for", secs)).transpose()?;
        settings.grace = seconds("--grace", self.grace)?;
        settings.ready_timeout = seconds("--ready-timeout", self.ready_timeout)?;
        Ok(settings)
    }
}

/// `--view ADDR`: the Foxglove bridge, serving on that address.
fn viewer(address: &str) -> Result<View> {
    graspflow_foxglove_bridge::parse_address(address).map_err(|err| anyhow::anyhow!("--view: {err}"))?;
    Ok(View { program: graspflow_foxglove_bridge::PROGRAM.name.to_string(), address: address.to_string() })
}

/// Launch's builder of the pipeline `file` names: a file, or one built into the binary.
pub fn builder(file: &Path, overrides: &[String]) -> Result<GraphBuilder> {
    let catalog = crate::programs::catalog();
    Ok(match crate::builtin::instead_of(file)? {
        Some(builtin) => GraphBuilder::from_text(&builtin.label(), builtin.text, overrides, &catalog)?,
        None => GraphBuilder::from_file(file, overrides, &catalog)?,
    })
}

fn print_summary(graph: &Graph, summary: &graspflow_launch::RunSummary) {
    println!("run {:?} ended: {}", graph.name, summary.reason);
    println!("  {:<16} {:>6}  last exit", "node", "starts");
    for node in &summary.nodes {
        println!("  {:<16} {:>6}  {}", node.id, node.starts, node.last_exit.as_deref().unwrap_or("-"));
    }
    for host in &summary.hosts {
        let ended = host.ended.as_deref().map_or(String::new(), |why| format!(", ended: {why}"));
        println!(
            "  host {}: clock offset {:+.2} ms, went away {} times{ended}",
            host.host, host.clock_offset_ms, host.went_away
        );
    }
    if let Some(denials) = &summary.access_denials {
        println!("  access control refused {} message(s): {}", denials.total(), denials.describe());
    }
    println!("  logs and specs: {}", summary.run_dir.display());
}

/// Each node's report as `key: value` lines; with `json`, then one JSON line: the report itself
/// when one node wrote one, else an object of reports by node id, with the hop trace's stages
/// as `latency_stages_ms` when frames were traced (and the chains on to the first motion command
/// as `motion_stages_ms`, with `motion_latency_p50_ms` and `_p99_ms`), the other hosts as `hosts`, what the access
/// control refused as `access_denials`, and the nodes that were restarted, with how often, as
/// `restarts`.
fn print_reports(
    summary: &graspflow_launch::RunSummary,
    stages: &StageTable,
    motion: &StageTable,
    json: bool,
) {
    for (id, report) in &summary.reports {
        println!("report of node {id}:");
        match report.as_object() {
            Some(fields) => fields.iter().for_each(|(key, value)| println!("  {key:<24} {}", show(value))),
            None => println!("  {report}"),
        }
    }
    if json {
        let line = match summary.reports.as_slice() {
            [(_, report)] => report.clone(),
            reports => serde_json::Value::Object(reports.iter().cloned().collect()),
        };
        println!("{}", with_run_facts(with_motion(with_stages(line, stages), motion), summary));
    }
}

/// The JSON report line with the other hosts, the refusals and the restarts, where there were any.
fn with_run_facts(mut line: serde_json::Value, summary: &graspflow_launch::RunSummary) -> serde_json::Value {
    let Some(fields) = line.as_object_mut() else { return line };
    if !summary.hosts.is_empty() {
        fields.insert("hosts".into(), serde_json::json!(summary.hosts));
    }
    if let Some(denials) = &summary.access_denials {
        fields.insert("access_denials".into(), serde_json::json!(denials));
    }
    let restarts: serde_json::Map<String, serde_json::Value> = summary
        .nodes
        .iter()
        .filter(|node| node.starts > 1)
        .map(|node| (node.id.clone(), serde_json::json!(node.starts - 1)))
        .collect();
    if !restarts.is_empty() {
        fields.insert("restarts".into(), restarts.into());
    }
    line
}

fn with_stages(mut line: serde_json::Value, stages: &StageTable) -> serde_json::Value {
    if let (Some(fields), true) = (line.as_object_mut(), stages.frames > 0) {
        fields.insert("latency_stages_ms".into(), stages.to_json());
    }
    line
}

fn with_motion(mut line: serde_json::Value, motion: &StageTable) -> serde_json::Value {
    if let (Some(fields), Some(total)) = (line.as_object_mut(), motion.total()) {
        fields.insert("motion_stages_ms".into(), motion.to_json());
        fields.insert("motion_latency_p50_ms".into(), total.quantile_ms(0.5).into());
        fields.insert("motion_latency_p99_ms".into(), total.quantile_ms(0.99).into());
    }
    line
}

fn show(value: &serde_json::Value) -> String {
    match value {
        serde_json::Value::Number(n) if n.is_f64() => format!("{:.3}", n.as_f64().unwrap_or_default()),
        serde_json::Value::String(text) => text.clone(),
        other => other.to_string(),
    }
}
