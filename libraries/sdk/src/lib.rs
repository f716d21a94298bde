//! The node SDK: the one way a graspflow node process starts, wires itself and stops.
//!
//! A node program calls [`run`] with its logic. `run` reads the node's wiring from the file
//! named by `--spec <file>` (a [`NodeSpec`] in JSON, written by `graspflow run`, or by hand),
//! installs the logger (every line prefixed with the node id, unless the launcher does it),
//! stops the node when its launcher dies, turns SIGINT and SIGTERM into a
//! stop request that the logic polls with [`Context::should_stop`] (a second signal exits at
//! once), and maps the outcome onto the exit code: 0 for a clean stop, 1 for an error, which
//! is logged once, with its causes.
//!
//! Node logic lives in plain structs that tests drive without any transport; the closure given
//! to `run` only moves messages between the [`Context`]'s inputs and outputs and that logic.

mod context;
mod error;
pub mod logging;
mod program;
mod sched;
mod spec;

pub use context::Context;
pub use error::NodeError;
/// One wait over several inputs: a node with more than one wakes on whichever comes first.
pub use graspflow_transport::InputWait;
pub use program::{ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger};
pub use sched::{IfDenied, Sched, SchedError, SchedPolicy};
pub use spec::{NodeSpec, PortSpec, SpecError};

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// How long a node waits on an input before it looks at the stop flag again.
pub const POLL_INTERVAL: std::time::Duration = std::time::Duration::from_millis(50);

/// The spec file named by `--spec <file>` among `args`.
pub fn spec_path(args: &[String]) -> Result<PathBuf, NodeError> {
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        if arg == "--spec" {
            return iter
                .next()
                .map(PathBuf::from)
                .ok_or_else(|| NodeError::Usage("--spec needs a file".into()));
        }
        if let Some(path) = arg.strip_prefix("--spec=") {
            return Ok(PathBuf::from(path));
        }
    }
    Err(NodeError::Usage("a node program needs --spec <node-spec.json>".into()))
}

/// Publishes `message` on an optional output; nothing when the pipeline left it unwired.
pub fn publish_if_wired<T: graspflow_schemas::Message>(
    output: &Option<graspflow_transport::Publisher<T>>,
    message: &T,
) -> Result<(), NodeError> {
    match output {
        Some(publisher) => Ok(publisher.publish(message)?),
        None => Ok(()),
    }
}

/// The next message of `input`, waiting up to `timeout`; one that cannot be decoded is logged
/// and skipped (the subscriber counts it), so a bad sample never stops a node.
pub fn receive<T: graspflow_schemas::Message>(
    input: &mut graspflow_transport::Subscriber<T>,
    timeout: std::time::Duration,
) -> Option<T> {
    let deadline = std::time::Instant::now() + timeout;
    loop {
        match input.recv_timeout(deadline.saturating_duration_since(std::time::Instant::now())) {
            Ok(message) => return message,
            Err(err) => tracing::warn!("skipped a message: {err}"),
        }
    }
}

/// SIGINT and SIGTERM set the returned flag; a second one ends the process at once.
pub fn stop_on_signals() -> Result<Arc<AtomicBool>, NodeError> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        let registered = signal_hook::flag::register_conditional_shutdown(signal, 1, Arc::clone(&stop))
            .and_then(|_| signal_hook::flag::register(signal, Arc::clone(&stop)));
        registered.map_err(|err| NodeError::Usage(format!("cannot install signal handler: {err}")))?;
    }
    Ok(stop)
}

/// Runs one node process: spec, logging, signals, then `body`, then the exit code.
pub fn run<E, F>(args: &[String], body: F) -> ExitCode
where
    E: std::error::Error,
    F: FnOnce(&Context) -> Result<(), E>,
{
    let context = match start(args) {
        Ok(context) => context,
        Err(err) => {
            eprintln!("error: {err}");
            return ExitCode::FAILURE;
        }
    };
    tracing::info!("started");
    match body(&context) {
        Ok(()) => {
            tracing::info!("stopped");
            ExitCode::SUCCESS
        }
        Err(err) => {
            tracing::error!("{}", error_chain(&err));
            ExitCode::FAILURE
        }
    }
}

fn start(args: &[String]) -> Result<Context, NodeError> {
    let spec = NodeSpec::load(&spec_path(args)?)?;
    logging::init(if spec.launched { None } else { Some(&spec.id) });
    apply_sched(&spec)?;
    let stop = stop_on_signals()?;
    if spec.launched {
        stop_with_parent(Arc::clone(&stop));
    }
    Ok(Context::new(spec, stop))
}

/// The spec's scheduling, before any thread of the node starts (they inherit it); a refusal
/// fails the node, or is a warning under `if_denied: warn`.
fn apply_sched(spec: &NodeSpec) -> Result<(), NodeError> {
    let Some(sched) = &spec.sched else { return Ok(()) };
    match (sched.apply(), sched.if_denied) {
        (Ok(()), _) => Ok(()),
        (Err(err), IfDenied::Warn) => {
            tracing::warn!("sched: {err}; running without it (if_denied: warn)");
            Ok(())
        }
        (Err(err), IfDenied::Fail) => {
            Err(NodeError::Failed { node: spec.id.clone(), message: format!("sched: {err}") })
        }
    }
}

/// A launched node stops when its launcher is gone (even after SIGKILL), so no orphan stays.
fn stop_with_parent(stop: Arc<AtomicBool>) {
    let parent = std::os::unix::process::parent_id();
    std::thread::spawn(move || {
        while std::os::unix::process::parent_id() == parent {
            std::thread::sleep(std::time::Duration::from_millis(200));
        }
        tracing::warn!("launcher is gone; stopping");
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
    });
}

/// An error with its causes, `outer: inner: innermost`.
pub fn error_chain(err: &dyn std::error::Error) -> String {
    let mut text = err.to_string();
    let mut source = err.source();
    while let Some(cause) = source {
        text.push_str(&format!(": {cause}"));
        source = cause.source();
    }
    text
}
