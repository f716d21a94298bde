//! Ping-pong latency between two processes over every transport graspflow offers, with a raw
//! unix socket and a plain memcpy as baselines. See benches/README.md for the method.
//!
//! `cargo bench --bench pingpong [-- --rounds N]`

use anyhow::{bail, Context, Result};
use graspflow_transport::{
    Backend, Bus, BusConfig, QueuePolicy, RawPublisher, RawSubscriber, TopicConfig, ZenohConfig, ZenohMode,
    ZenohRouter,
};
use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

const SIZES: [usize; 2] = [1024, 320 * 240 * 3];
const WARMUP: usize = 200;
const DEADLINE: Duration = Duration::from_secs(20);

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Iceoryx2Poll,
    Iceoryx2Wait,
    ZenohTcp,
    /// Two zenoh sessions used directly, without graspflow's layer: the baseline for `ZenohTcp`.
    ZenohBare,
    ZenohUnix,
    /// Both ends clients of a router, as a graph's nodes with `node_links: router`.
    ZenohClientsOfRouter,
    /// Both ends peers that meet at a router and link directly, as with `node_links: direct`.
    ZenohPeersViaRouter,
    UnixSocket,
}

impl Kind {
    const ALL: [Kind; 8] = [
        Kind::Iceoryx2Poll,
        Kind::Iceoryx2Wait,
        Kind::ZenohTcp,
        Kind::ZenohBare,
        Kind::ZenohUnix,
        Kind::ZenohClientsOfRouter,
        Kind::ZenohPeersViaRouter,
        Kind::UnixSocket,
    ];

    fn name(self) -> &'static str {
        match self {
            Kind::Iceoryx2Poll => "iceoryx2 (busy poll)",
            Kind::Iceoryx2Wait => "iceoryx2 (event wait)",
            Kind::ZenohTcp => "zenoh tcp loopback",
            Kind::ZenohBare => "bare zenoh tcp (baseline)",
            Kind::ZenohUnix => "zenoh unix socket",
            Kind::ZenohClientsOfRouter => "zenoh clients of a router",
            Kind::ZenohPeersViaRouter => "zenoh peers met at router",
            Kind::UnixSocket => "raw unix socket",
        }
    }

    fn parse(text: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|kind| format!("{kind:?}") == text)
    }
}

/// Where the two processes meet: a zenoh endpoint, a socket path, or an iceoryx2 prefix.
fn rendezvous(kind: Kind, size: usize) -> String {
    let pid = std::process::id();
    match kind {
        Kind::ZenohTcp | Kind::ZenohBare | Kind::ZenohClientsOfRouter | Kind::ZenohPeersViaRouter => {
            let port = std::net::TcpListener::bind("127.0.0.1:0")
                .and_then(|l| l.local_addr())
                .map(|a| a.port())
                .unwrap_or(17447);
            format!("tcp/127.0.0.1:{port}")
        }
        Kind::ZenohUnix => format!("unixsock-stream//tmp/gf-bench-{pid}-{size}.sock"),
        Kind::UnixSocket => format!("/tmp/gf-bench-raw-{pid}-{size}.sock"),
        Kind::Iceoryx2Poll | Kind::Iceoryx2Wait => format!("gf-bench-{pid}-{size}-{kind:?}"),
    }
}

fn bus(kind: Kind, place: &str, listen: bool) -> Bus {
    let endpoints = vec![place.to_string()];
    let (mode, listen, connect) = match kind {
        Kind::ZenohClientsOfRouter => (ZenohMode::Client, vec![], endpoints),
        Kind::ZenohPeersViaRouter => (ZenohMode::Peer, vec!["tcp/127.0.0.1:0".to_string()], endpoints),
        _ if listen => (ZenohMode::Peer, endpoints, vec![]),
        _ => (ZenohMode::Peer, vec![], endpoints),
    };
    let zenoh = ZenohConfig { mode, listen, connect, multicast_scouting: false, ..ZenohConfig::default() };
    // zenoh sessions here only reach each other (no scouting), so a fixed prefix is private.
    let prefix = if matches!(kind, Kind::Iceoryx2Poll | Kind::Iceoryx2Wait) {
        place.to_string()
    } else {
        "gf-bench".to_string()
    };
    Bus::new(format!("bench-{}", std::process::id()), BusConfig { prefix, zenoh, ..Default::default() })
}

fn topic(kind: Kind, name: &str) -> TopicConfig {
    let backend = if matches!(kind, Kind::Iceoryx2Poll | Kind::Iceoryx2Wait) {
        Backend::Iceoryx2
    } else {
        Backend::Zenoh
    };
    TopicConfig::new(name, backend)
}

/// Ports of one side: publish on `out`, receive on `inp`.
struct Ports {
    kind: Kind,
    publisher: RawPublisher,
    subscriber: RawSubscriber,
}

impl Ports {
    fn open(kind: Kind, place: &str, listen: bool, out: &str, inp: &str) -> Result<(Bus, Ports)> {
        let bus = bus(kind, place, listen);
        let publisher = bus.raw_publisher(&topic(kind, out), 0)?;
        let subscriber = bus.raw_subscriber(&topic(kind, inp), QueuePolicy::Queue(8))?;
        Ok((bus, Ports { kind, publisher, subscriber }))
    }

    fn send(&self, payload: &[u8]) -> Result<()> {
        send(&self.publisher, payload)
    }

    /// Receives one sample and hands its payload to `read` where it lies (in shared memory on
    /// iceoryx2); busy-polls for [`Kind::Iceoryx2Poll`].
    fn recv_with<R>(&mut self, timeout: Duration, read: &mut dyn FnMut(&[u8]) -> R) -> Result<Option<R>> {
        let deadline = Instant::now() + timeout;
        let wait = if self.kind == Kind::Iceoryx2Poll { Duration::ZERO } else { timeout };
        loop {
            if let Some(result) = self.subscriber.recv_with(wait, |_, payload| read(payload))? {
                return Ok(Some(result));
            }
            if Instant::now() >= deadline {
                return Ok(None);
            }
            std::hint::spin_loop();
        }
    }

    fn recv_len(&mut self, timeout: Duration) -> Result<Option<usize>> {
        self.recv_with(timeout, &mut |payload| payload.len())
    }
}

/// Sends `payload`: on iceoryx2 one copy into a loaned shared-memory sample.
fn send(publisher: &RawPublisher, payload: &[u8]) -> Result<()> {
    Ok(publisher.publish_slice(payload)?)
}

fn pong(kind: Kind, place: &str) -> Result<()> {
    if kind == Kind::ZenohBare {
        return bare::pong(place);
    }
    if kind == Kind::UnixSocket {
        let mut stream = UnixStream::connect(place)?;
        let mut buf = Vec::new();
        while read_frame(&mut stream, &mut buf).is_ok() {
            write_frame(&mut stream, &buf)?;
        }
        return Ok(());
    }
    let (_bus, ports) = Ports::open(kind, place, false, "pong", "ping")?;
    let Ports { publisher, mut subscriber, .. } = ports;
    let wait = if kind == Kind::Iceoryx2Poll { Duration::ZERO } else { Duration::from_millis(100) };
    let mut last = Instant::now();
    while last.elapsed() < Duration::from_secs(5) {
        // The reply is written from the received sample where it lies: one copy per hop.
        if let Some(sent) = subscriber.recv_with(wait, |_, payload| send(&publisher, payload))? {
            sent?;
            last = Instant::now();
        }
    }
    Ok(())
}

fn read_frame(stream: &mut UnixStream, buf: &mut Vec<u8>) -> std::io::Result<()> {
    let mut len = [0u8; 4];
    stream.read_exact(&mut len)?;
    buf.resize(u32::from_le_bytes(len) as usize, 0);
    stream.read_exact(buf)
}

fn write_frame(stream: &mut UnixStream, payload: &[u8]) -> std::io::Result<()> {
    stream.write_all(&(payload.len() as u32).to_le_bytes())?;
    stream.write_all(payload)
}

fn spawn_pong(kind: Kind, place: &str) -> Result<Child> {
    let exe = std::env::current_exe()?;
    Ok(Command::new(exe).args(["--pong", &format!("{kind:?}"), place]).spawn()?)
}

/// Round-trip times of `rounds` pings after a warm-up.
fn ping(kind: Kind, size: usize, rounds: usize) -> Result<(Vec<Duration>, Duration)> {
    let place = rendezvous(kind, size);
    let payload = vec![0x5a_u8; size];
    if kind == Kind::ZenohBare {
        let (session, publisher, subscriber) = bare::open(&place, true, "ping", "pong")?;
        let mut child = spawn_pong(kind, &place)?;
        bare::wait_for_pong(&publisher, &subscriber, &payload)?;
        let mut once = || bare::round_trip(&publisher, &subscriber, &payload);
        let result = time_rounds(rounds, &mut once);
        child.kill().ok();
        child.wait()?;
        drop(session);
        return result;
    }
    if kind == Kind::UnixSocket {
        let _ = std::fs::remove_file(&place);
        let listener = UnixListener::bind(&place)?;
        let mut child = spawn_pong(kind, &place)?;
        let (mut stream, _) = listener.accept()?;
        let mut buf = Vec::new();
        let mut once = || -> Result<()> {
            write_frame(&mut stream, &payload)?;
            read_frame(&mut stream, &mut buf)?;
            Ok(())
        };
        let result = time_rounds(rounds, &mut once);
        drop(stream);
        child.wait()?;
        let _ = std::fs::remove_file(&place);
        return result;
    }
    let _router = match kind {
        Kind::ZenohClientsOfRouter | Kind::ZenohPeersViaRouter => Some(router(&place)?),
        _ => None,
    };
    let (_bus, mut ports) = Ports::open(kind, &place, true, "ping", "pong")?;
    let mut child = spawn_pong(kind, &place)?;
    wait_for_pong(&mut ports, &payload)?;
    let mut once = || -> Result<()> {
        ports.send(&payload)?;
        match ports.recv_len(DEADLINE)? {
            Some(len) if len == size => Ok(()),
            Some(len) => bail!("reply of {len} bytes, sent {size}"),
            None => bail!("no reply within {DEADLINE:?}"),
        }
    };
    let result = time_rounds(rounds, &mut once);
    child.kill().ok();
    child.wait()?;
    result
}

/// The rendezvous of the two router rows, in the ping process as in a launcher.
fn router(place: &str) -> Result<ZenohRouter> {
    let config =
        ZenohConfig { listen: vec![place.to_string()], multicast_scouting: false, ..ZenohConfig::default() };
    Ok(ZenohRouter::start(&config)?)
}

fn wait_for_pong(ports: &mut Ports, payload: &[u8]) -> Result<()> {
    let deadline = Instant::now() + DEADLINE;
    while Instant::now() < deadline {
        ports.send(payload)?;
        if ports.recv_len(Duration::from_millis(100))?.is_some() {
            while ports.recv_len(Duration::from_millis(100))?.is_some() {}
            return Ok(());
        }
    }
    bail!("the pong process never answered")
}

fn time_rounds(rounds: usize, once: &mut dyn FnMut() -> Result<()>) -> Result<(Vec<Duration>, Duration)> {
    for _ in 0..WARMUP {
        once()?;
    }
    let start = Instant::now();
    let mut rtts = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let t0 = Instant::now();
        once()?;
        rtts.push(t0.elapsed());
    }
    Ok((rtts, start.elapsed()))
}

fn memcpy(size: usize, rounds: usize) -> (Vec<Duration>, Duration) {
    let source = vec![0x5a_u8; size];
    let mut target = vec![0u8; size];
    let start = Instant::now();
    let copies = (0..rounds)
        .map(|_| {
            let t0 = Instant::now();
            target.copy_from_slice(std::hint::black_box(&source));
            std::hint::black_box(&mut target);
            // One ping-pong is two one-way trips; report a copy as a "round trip" of two copies.
            t0.elapsed() * 2
        })
        .collect();
    (copies, start.elapsed())
}

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
}

fn print_row(name: &str, size: usize, mut rtts: Vec<Duration>, total: Duration) {
    rtts.sort();
    let one_way_us = |d: Duration| d.as_secs_f64() * 1e6 / 2.0;
    let messages_per_sec = 2.0 * rtts.len() as f64 / total.as_secs_f64();
    println!(
        "| {name:<25} | {size:>7} | {:>9.1} | {:>9.1} | {messages_per_sec:>11.0} |",
        one_way_us(percentile(&rtts, 0.5)),
        one_way_us(percentile(&rtts, 0.99)),
    );
}

fn rounds_arg(args: &[String]) -> usize {
    args.windows(2).find(|w| w[0] == "--rounds").and_then(|w| w[1].parse().ok()).unwrap_or(2000)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if let Some(at) = args.iter().position(|a| a == "--pong") {
        let kind = args.get(at + 1).and_then(|k| Kind::parse(k)).context("--pong <kind> <place>")?;
        return pong(kind, args.get(at + 2).context("--pong <kind> <place>")?);
    }
    let rounds = rounds_arg(&args);
    println!("ping-pong between two processes, {rounds} round trips after {WARMUP} warm-up; one-way = round trip / 2");
    println!("| transport                 |   bytes | p50 us    | p99 us    | messages/s  |");
    println!("|---------------------------|--------:|----------:|----------:|------------:|");
    for size in SIZES {
        let (rtts, total) = memcpy(size, rounds);
        print_row("memcpy (baseline)", size, rtts, total);
        for kind in Kind::ALL {
            let (rtts, total) =
                ping(kind, size, rounds).with_context(|| format!("{} with {size} bytes", kind.name()))?;
            print_row(kind.name(), size, rtts, total);
        }
    }
    Ok(())
}

/// Two zenoh sessions as zenoh's own examples use them: a publisher with
/// `CongestionControl::Block` (as graspflow's), a subscriber with its default FIFO channel, no
/// attachment, no checks.
mod bare {
    use anyhow::{bail, Result};
    use std::time::{Duration, Instant};
    use zenoh::handlers::FifoChannelHandler;
    use zenoh::pubsub::{Publisher, Subscriber};
    use zenoh::sample::Sample;
    use zenoh::Wait;

    type Ports = (zenoh::Session, Publisher<'static>, Subscriber<FifoChannelHandler<Sample>>);

    pub fn open(place: &str, listen: bool, out: &str, inp: &str) -> Result<Ports> {
        let mut config = zenoh::Config::default();
        let endpoints = serde_json::to_string(&[place]).unwrap_or_default();
        let key = if listen { "listen/endpoints" } else { "connect/endpoints" };
        for (key, value) in [
            ("mode", "\"peer\"".to_string()),
            (key, endpoints),
            ("scouting/multicast/enabled", "false".into()),
        ] {
            config.insert_json5(key, &value).map_err(|err| anyhow::anyhow!("{key}: {err}"))?;
        }
        let session = zenoh::open(config).wait().map_err(|err| anyhow::anyhow!("{err}"))?;
        let publisher = session
            .declare_publisher(format!("gf-bench-bare/{out}"))
            .congestion_control(zenoh::qos::CongestionControl::Block)
            .wait()
            .map_err(|err| anyhow::anyhow!("{err}"))?;
        let subscriber = session
            .declare_subscriber(format!("gf-bench-bare/{inp}"))
            .wait()
            .map_err(|err| anyhow::anyhow!("{err}"))?;
        Ok((session, publisher, subscriber))
    }

    pub fn round_trip(
        publisher: &Publisher<'static>,
        subscriber: &Subscriber<FifoChannelHandler<Sample>>,
        payload: &[u8],
    ) -> Result<()> {
        publisher.put(payload.to_vec()).wait().map_err(|err| anyhow::anyhow!("{err}"))?;
        match subscriber.recv_timeout(super::DEADLINE) {
            Ok(Some(sample)) if sample.payload().len() == payload.len() => Ok(()),
            Ok(Some(sample)) => bail!("reply of {} bytes, sent {}", sample.payload().len(), payload.len()),
            _ => bail!("no reply within {:?}", super::DEADLINE),
        }
    }

    pub fn wait_for_pong(
        publisher: &Publisher<'static>,
        subscriber: &Subscriber<FifoChannelHandler<Sample>>,
        payload: &[u8],
    ) -> Result<()> {
        let deadline = Instant::now() + super::DEADLINE;
        while Instant::now() < deadline {
            publisher.put(payload.to_vec()).wait().map_err(|err| anyhow::anyhow!("{err}"))?;
            if let Ok(Some(_)) = subscriber.recv_timeout(Duration::from_millis(100)) {
                while let Ok(Some(_)) = subscriber.recv_timeout(Duration::from_millis(100)) {}
                return Ok(());
            }
        }
        bail!("the pong process never answered")
    }

    /// Echoes every sample until none came for 5 s.
    pub fn pong(place: &str) -> Result<()> {
        let (_session, publisher, subscriber) = open(place, false, "pong", "ping")?;
        while let Ok(Some(sample)) = subscriber.recv_timeout(Duration::from_secs(5)) {
            publisher
                .put(sample.payload().to_bytes().into_owned())
                .wait()
                .map_err(|err| anyhow::anyhow!("{err}"))?;
        }
        Ok(())
    }
}
