//! `graspflow doctor`: proves the bus works on this machine. For each backend it starts an
//! `echo` node as a separate process, sends it one message of every type, checks that each
//! comes back byte for byte, measures round trips, and stops the node with SIGTERM.

use crate::child::{spawn_node, Child};
use crate::examples::examples;
use anyhow::{bail, Context as _, Result};
use graspflow_sdk::{NodeSpec, PortSpec};
use graspflow_transport::{
    Backend, Bus, BusConfig, QueuePolicy, RawPublisher, RawSubscriber, ZenohConfig, ZenohMode,
};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const DISCOVERY_DEADLINE: Duration = Duration::from_secs(20);
const REPLY_DEADLINE: Duration = Duration::from_secs(5);

/// The round trips of one message type over one backend.
#[derive(Debug, serde::Serialize)]
pub struct TypeReport {
    pub backend: Backend,
    pub msg_type: &'static str,
    pub payload_bytes: usize,
    pub round_trip_p50_us: f64,
    pub round_trip_max_us: f64,
}

/// Check the bus on this machine: every message type through a node process, both backends.
#[derive(clap::Args, Debug)]
pub struct DoctorArgs {
    /// Round trips timed per message type and backend.
    #[arg(long, default_value_t = 200)]
    rounds: usize,
    /// Print one JSON array instead of a table.
    #[arg(long)]
    json: bool,
}

impl DoctorArgs {
    pub fn run(self) -> Result<()> {
        run(self.rounds, self.json)
    }
}

fn run(rounds: usize, json: bool) -> Result<()> {
    let dir = std::env::temp_dir().join(format!("graspflow-doctor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let outcome = [Backend::Zenoh, Backend::Iceoryx2]
        .into_iter()
        .map(|backend| check_backend(backend, &dir, rounds.max(1)))
        .collect::<Result<Vec<_>>>();
    let _ = std::fs::remove_dir_all(&dir);
    let reports: Vec<TypeReport> = outcome?.into_iter().flatten().collect();
    if json {
        println!("{}", serde_json::to_string(&reports)?);
    } else {
        print_table(&reports);
    }
    Ok(())
}

fn print_table(reports: &[TypeReport]) {
    println!("{:<9} {:<38} {:>9} {:>12} {:>12}", "backend", "type", "bytes", "rtt p50 us", "rtt max us");
    for r in reports {
        println!(
            "{:<9} {:<38} {:>9} {:>12.1} {:>12.1}",
            r.backend.to_string(),
            r.msg_type,
            r.payload_bytes,
            r.round_trip_p50_us,
            r.round_trip_max_us
        );
    }
    println!("all {} message types crossed both backends between two processes", reports.len() / 2);
}

fn bus_config(prefix: &str, listen: Vec<String>, connect: Vec<String>) -> BusConfig {
    let zenoh = ZenohConfig {
        mode: ZenohMode::Peer,
        listen,
        connect,
        multicast_scouting: false,
        ..ZenohConfig::default()
    };
    BusConfig { prefix: prefix.to_string(), zenoh, ..Default::default() }
}

fn echo_spec(backend: Backend, bus: BusConfig, types: &[&'static str]) -> NodeSpec {
    let mut spec = NodeSpec { id: format!("doctor-echo-{backend}"), bus, ..Default::default() };
    for (i, msg_type) in types.iter().enumerate() {
        let port = format!("t{i}");
        spec.inputs.insert(port.clone(), PortSpec::new(format!("/doctor/in/{i}"), *msg_type, backend));
        spec.outputs.insert(port, PortSpec::new(format!("/doctor/out/{i}"), *msg_type, backend));
    }
    spec
}

fn check_backend(backend: Backend, dir: &Path, rounds: usize) -> Result<Vec<TypeReport>> {
    let examples = examples()?;
    let prefix = format!("graspflow-doctor-{}-{backend}", std::process::id());
    let endpoint = format!("unixsock-stream/{}", dir.join(format!("{backend}.sock")).display());
    let bus = Bus::new(format!("doctor-{backend}"), bus_config(&prefix, vec![endpoint.clone()], vec![]));
    let types: Vec<&'static str> = examples.iter().map(|(name, _)| *name).collect();
    let spec = echo_spec(backend, bus_config(&prefix, vec![], vec![endpoint]), &types);
    let mut ports = Vec::new();
    for (i, (msg_type, _)) in examples.iter().enumerate() {
        let hash = graspflow_schemas::type_info(msg_type).map(|info| info.hash).unwrap_or_default();
        let publisher = bus.raw_publisher(&spec.inputs[&format!("t{i}")].topic_config(), hash)?;
        let subscriber =
            bus.raw_subscriber(&spec.outputs[&format!("t{i}")].topic_config(), QueuePolicy::Queue(8))?;
        ports.push((publisher, subscriber));
    }
    let spec_path = write_spec(dir, &spec)?;
    let mut child = spawn_node("echo", &spec_path)?;
    let reports = examples
        .iter()
        .zip(ports.iter_mut())
        .map(|((msg_type, payload), (publisher, subscriber))| {
            let rtts = round_trips(publisher, subscriber, payload, rounds)
                .with_context(|| format!("{msg_type} over {backend}"))?;
            Ok(report(backend, msg_type, payload.len(), rtts))
        })
        .collect::<Result<Vec<_>>>();
    stop_cleanly(&mut child)?;
    reports
}

fn write_spec(dir: &Path, spec: &NodeSpec) -> Result<PathBuf> {
    let path = dir.join(format!("{}.json", spec.id));
    std::fs::write(&path, serde_json::to_vec_pretty(spec)?)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// Waits until the node answers, then times `rounds` round trips, checking every reply.
fn round_trips(
    publisher: &RawPublisher,
    subscriber: &mut RawSubscriber,
    payload: &[u8],
    rounds: usize,
) -> Result<Vec<Duration>> {
    let deadline = Instant::now() + DISCOVERY_DEADLINE;
    loop {
        if Instant::now() > deadline {
            bail!("the echo node did not answer on {} within {DISCOVERY_DEADLINE:?}", publisher.topic());
        }
        publisher.publish_bytes(payload.to_vec())?;
        if subscriber.recv_timeout(Duration::from_millis(100))?.is_some() {
            break;
        }
    }
    while subscriber.recv_timeout(Duration::from_millis(100))?.is_some() {}
    (0..rounds).map(|_| one_round_trip(publisher, subscriber, payload)).collect()
}

fn one_round_trip(
    publisher: &RawPublisher,
    subscriber: &mut RawSubscriber,
    payload: &[u8],
) -> Result<Duration> {
    let start = Instant::now();
    publisher.publish_bytes(payload.to_vec())?;
    let Some(reply) = subscriber.recv_timeout(REPLY_DEADLINE)? else {
        bail!("no reply on {} within {REPLY_DEADLINE:?}", subscriber.topic());
    };
    let elapsed = start.elapsed();
    if reply.payload != payload {
        bail!(
            "the reply on {} differs from what was sent ({} vs {} bytes)",
            subscriber.topic(),
            reply.payload.len(),
            payload.len()
        );
    }
    Ok(elapsed)
}

fn report(
    backend: Backend,
    msg_type: &'static str,
    payload_bytes: usize,
    mut rtts: Vec<Duration>,
) -> TypeReport {
    rtts.sort();
    let micros = |d: Duration| d.as_secs_f64() * 1e6;
    TypeReport {
        backend,
        msg_type,
        payload_bytes,
        round_trip_p50_us: micros(rtts[rtts.len() / 2]),
        round_trip_max_us: micros(rtts[rtts.len() - 1]),
    }
}

fn stop_cleanly(child: &mut Child) -> Result<()> {
    let status = child.terminate(Duration::from_secs(10))?;
    if !status.success() {
        bail!("node {} did not exit cleanly on SIGTERM: {status}", child.program());
    }
    Ok(())
}
