//! `graspflow validate`, `graph`, `schema` and `run`: the pipeline commands.

use crate::programs;
use anyhow::{bail, Result};
use graspflow_launch::{Executable, Graph, RunOptions, StopReason};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

pub fn load(file: &Path, overrides: &[String]) -> Result<Graph> {
    Ok(graspflow_launch::load(file, overrides, &programs::catalog())?)
}

pub fn validate(file: &Path, overrides: &[String]) -> Result<()> {
    let graph = load(file, overrides)?;
    let external = graph.topics.values().filter(|t| t.publisher.is_none()).count();
    println!(
        "{}: ok: pipeline {:?}, {} nodes, {} topics ({external} external)",
        file.display(),
        graph.name,
        graph.nodes.len(),
        graph.topics.len()
    );
    Ok(())
}

fn program_of(exec: &Executable) -> String {
    match exec {
        Executable::Builtin(program) => program.clone(),
        Executable::Path(path) => path.display().to_string(),
    }
}

pub fn mermaid(graph: &Graph) -> String {
    let mut out = String::from("flowchart LR\n");
    for node in &graph.nodes {
        let _ = writeln!(out, "  {}[\"{} ({})\"]", node.id, node.id, program_of(&node.executable));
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
        let _ = writeln!(
            out,
            "  \"{}\" [shape=box, label=\"{}\\n({})\"];",
            node.id,
            node.id,
            program_of(&node.executable)
        );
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

#[derive(Debug)]
pub struct RunArgs {
    pub file: PathBuf,
    pub overrides: Vec<String>,
    pub duration_secs: Option<f64>,
    pub host: Option<String>,
    pub run_root: PathBuf,
    pub grace_secs: f64,
    /// Print the nodes' reports as one JSON object on the last line of standard output.
    pub json: bool,
    /// Record to this file: these topics, or all when none are named.
    pub record: Option<(PathBuf, Vec<String>)>,
}

pub fn run(args: RunArgs) -> Result<()> {
    graspflow_sdk::logging::init(Some("launch"));
    let mut graph = load(&args.file, &args.overrides)?;
    if let Some((file, topics)) = &args.record {
        graph = crate::record_cmds::with_recorder(graph, file, topics)?;
    }
    let stamp =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default().as_secs();
    let options = RunOptions {
        graspflow: std::env::current_exe()?,
        run_dir: args.run_root.join(format!("{}-{stamp}", graph.name)),
        duration: args.duration_secs.map(Duration::from_secs_f64),
        host: args.host,
        grace: Duration::from_secs_f64(args.grace_secs),
        linger: Duration::from_secs(1),
    };
    let summary = graspflow_launch::run(&graph, &options)?;
    println!("run {:?} ended: {}", graph.name, describe(&summary.reason));
    println!("  {:<16} {:>6}  last exit", "node", "starts");
    for node in &summary.nodes {
        println!("  {:<16} {:>6}  {}", node.id, node.starts, node.last_exit.as_deref().unwrap_or("-"));
    }
    println!("  logs and specs: {}", summary.run_dir.display());
    print_reports(&summary.reports, args.json);
    if let StopReason::NodeFailed { id, status } = summary.reason {
        bail!(
            "node {id} failed ({status}) and may not be restarted again; see {}",
            summary.run_dir.join(format!("{id}.log")).display()
        );
    }
    Ok(())
}

/// Each node's report as `key: value` lines; with `json`, then one JSON line: the report itself
/// when one node wrote one, else an object of reports by node id.
fn print_reports(reports: &[(String, serde_json::Value)], json: bool) {
    for (id, report) in reports {
        println!("report of node {id}:");
        match report.as_object() {
            Some(fields) => fields.iter().for_each(|(key, value)| println!("  {key:<24} {}", show(value))),
            None => println!("  {report}"),
        }
    }
    if json {
        let line = match reports {
            [(_, report)] => report.clone(),
            _ => serde_json::Value::Object(reports.iter().cloned().collect()),
        };
        println!("{line}");
    }
}

fn show(value: &serde_json::Value) -> String {
    match value {
        serde_json::Value::Number(n) if n.is_f64() => format!("{:.3}", n.as_f64().unwrap_or_default()),
        serde_json::Value::String(text) => text.clone(),
        other => other.to_string(),
    }
}

fn describe(reason: &StopReason) -> String {
    match reason {
        StopReason::Shutdown { id } => format!("node {id} finished (on_exit: shutdown)"),
        StopReason::SourcesFinished => "every source node finished".into(),
        StopReason::AllExited => "every node exited".into(),
        StopReason::Duration => "the --for duration passed".into(),
        StopReason::Signal => "stopped by a signal".into(),
        StopReason::NodeFailed { id, .. } => format!("node {id} failed"),
    }
}
