//! One-way latency between two processes at a fixed rate (a camera's 30 Hz), the twin of the dora
//! `sender` / `receiver` nodes in `benches/peers/dora/`: the sender writes the time in nanoseconds
//! and a sequence number into the first 16 bytes of each payload, the receiver subtracts the time
//! on arrival. See benches/README.md.
//!
//! `cargo bench --bench oneway [-- --count 2000 --rate 30]`

mod common;

use anyhow::{bail, Context, Result};
use common::arg;
use graspflow_transport::{
    Backend, Bus, BusConfig, QueuePolicy, TopicConfig, ZenohConfig, ZenohMode, ZenohRouter,
};
use std::process::{Child, Command};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

const SIZES: [usize; 2] = [1024, 320 * 240 * 3];
const WARMUP: usize = 100;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    /// Peers that met at a router and linked directly (`node_links: direct`, the default).
    ZenohPeers,
    /// Clients of a router (`node_links: router`).
    ZenohClients,
    Iceoryx2Wait,
}

impl Kind {
    const ALL: [Kind; 3] = [Kind::ZenohPeers, Kind::ZenohClients, Kind::Iceoryx2Wait];

    fn name(self) -> &'static str {
        match self {
            Kind::ZenohPeers => "zenoh peers met at router",
            Kind::ZenohClients => "zenoh clients of a router",
            Kind::Iceoryx2Wait => "iceoryx2 (event wait)",
        }
    }

    fn parse(text: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|kind| format!("{kind:?}") == text)
    }
}

/// The system clock in nanoseconds: one clock for every process of the host.
fn now_nanos() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_nanos() as u64).unwrap_or(0)
}

fn bus(kind: Kind, place: &str) -> Bus {
    let connect = vec![place.to_string()];
    let zenoh = match kind {
        Kind::ZenohClients => ZenohConfig { mode: ZenohMode::Client, connect, ..ZenohConfig::default() },
        _ => ZenohConfig { listen: vec!["tcp/127.0.0.1:0".into()], connect, ..ZenohConfig::default() },
    };
    let zenoh = ZenohConfig { multicast_scouting: false, ..zenoh };
    let prefix = if kind == Kind::Iceoryx2Wait { place.to_string() } else { "gf-oneway".to_string() };
    Bus::new(format!("oneway-{}", std::process::id()), BusConfig { prefix, zenoh, ..Default::default() })
}

fn topic(kind: Kind) -> TopicConfig {
    TopicConfig::new("/oneway", if kind == Kind::Iceoryx2Wait { Backend::Iceoryx2 } else { Backend::Zenoh })
}

/// The child: sends WARMUP + `count` payloads at `rate_hz` once the receiver is there.
fn sender(kind: Kind, place: &str, size: usize, count: usize, rate_hz: f64) -> Result<()> {
    let bus = bus(kind, place);
    let publisher = bus.raw_publisher(&topic(kind), 0)?;
    let deadline = Instant::now() + Duration::from_secs(20);
    while !publisher.has_subscribers() {
        if Instant::now() > deadline {
            bail!("no subscriber showed up");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    // Time for the peers to link directly before the first sample.
    std::thread::sleep(Duration::from_millis(500));
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let mut payload = vec![0x5a_u8; size];
    let mut next = Instant::now();
    for seq in 0..(WARMUP + count) as u64 {
        next += period;
        if let Some(wait) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        payload[8..16].copy_from_slice(&seq.to_le_bytes());
        payload[..8].copy_from_slice(&now_nanos().to_le_bytes());
        publisher.publish_slice(&payload)?;
    }
    std::thread::sleep(Duration::from_millis(500));
    Ok(())
}

/// The parent: the router (for zenoh), the receiver, the sender spawned; latencies in
/// microseconds and how many messages were lost.
fn receive(kind: Kind, size: usize, count: usize, rate_hz: f64) -> Result<(Vec<f64>, u64)> {
    let (place, _router) = match kind {
        Kind::Iceoryx2Wait => (format!("gf-oneway-{}-{size}", std::process::id()), None),
        _ => {
            let endpoint = graspflow_launch::free_local_endpoint()?;
            let config = ZenohConfig {
                listen: vec![endpoint.clone()],
                multicast_scouting: false,
                ..ZenohConfig::default()
            };
            (endpoint, Some(ZenohRouter::start(&config)?))
        }
    };
    let bus = bus(kind, &place);
    let mut subscriber = bus.raw_subscriber(&topic(kind), QueuePolicy::Queue(64))?;
    let mut child = spawn_sender(kind, &place, size, count, rate_hz)?;
    let result = collect(&mut subscriber, size, count, rate_hz);
    child.wait()?;
    result
}

fn collect(
    subscriber: &mut graspflow_transport::RawSubscriber,
    size: usize,
    count: usize,
    rate_hz: f64,
) -> Result<(Vec<f64>, u64)> {
    let (mut latencies_us, mut last_seq, mut lost) = (Vec::with_capacity(count), None, 0);
    let give_up = Instant::now() + Duration::from_secs_f64(30.0 + (WARMUP + count) as f64 / rate_hz * 1.5);
    while latencies_us.len() < count {
        if Instant::now() > give_up {
            bail!("only {} of {count} messages arrived", latencies_us.len());
        }
        let got = subscriber.recv_with(Duration::from_millis(200), |_, payload| {
            let now = now_nanos();
            let word = |i: usize| u64::from_le_bytes(payload[i..i + 8].try_into().unwrap_or_default());
            (now.saturating_sub(word(0)), word(8), payload.len())
        })?;
        let Some((nanos, seq, len)) = got else { continue };
        if len != size {
            bail!("got {len} bytes, sent {size}");
        }
        lost += last_seq.map_or(0, |prev: u64| seq.saturating_sub(prev + 1));
        last_seq = Some(seq);
        if seq >= WARMUP as u64 {
            latencies_us.push(nanos as f64 / 1000.0);
        }
    }
    Ok((latencies_us, lost))
}

fn spawn_sender(kind: Kind, place: &str, size: usize, count: usize, rate_hz: f64) -> Result<Child> {
    let args = [format!("{kind:?}"), place.into(), size.to_string(), count.to_string(), rate_hz.to_string()];
    Ok(Command::new(std::env::current_exe()?).arg("--sender").args(args).spawn()?)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if let Some(at) = args.iter().position(|a| a == "--sender") {
        let get = |i: usize| args.get(at + i).context("--sender <kind> <place> <size> <count> <rate>");
        let kind = Kind::parse(get(1)?).context("kind")?;
        return sender(kind, get(2)?, get(3)?.parse()?, get(4)?.parse()?, get(5)?.parse()?);
    }
    let (count, rate_hz) = (arg("--count", 2000usize), arg("--rate", 30.0f64));
    println!("one-way latency at {rate_hz} Hz, {count} messages after {WARMUP} warm-up");
    println!("| transport                 |   bytes | p50 us    | p99 us    | max us    | lost |");
    println!("|---------------------------|--------:|----------:|----------:|----------:|-----:|");
    for size in SIZES {
        for kind in Kind::ALL {
            let (mut latencies_us, lost) =
                receive(kind, size, count, rate_hz).with_context(|| format!("{} {size}", kind.name()))?;
            latencies_us.sort_by(f64::total_cmp);
            let (p50, p99) = (percentile(&latencies_us, 0.5), percentile(&latencies_us, 0.99));
            let max = latencies_us[latencies_us.len() - 1];
            println!(
                "| {:<25} | {size:>7} | {p50:>9.1} | {p99:>9.1} | {max:>9.1} | {lost:>4} |",
                kind.name()
            );
        }
    }
    Ok(())
}
