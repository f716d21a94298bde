//! One-way latency between two processes at a fixed rate (a camera's 30 Hz), the twin of the dora
//! `sender` / `receiver` nodes in `benches/peers/dora/`: the sender writes the time in nanoseconds
//! and a sequence number into the first 16 bytes of each payload, the receiver subtracts the time
//! on arrival. See benches/README.md.
//!
//! `cargo bench --bench oneway [-- --count 2000 --rate 30]`

mod common;
#[path = "common/hop.rs"]
mod hop;

use anyhow::{Context, Result};
use common::arg;
use graspflow_transport::{
    Backend, Bus, BusConfig, QueuePolicy, TopicConfig, ZenohConfig, ZenohMode, ZenohRouter,
};
use hop::WARMUP;
use std::process::{Child, Command};

const SIZES: [usize; 2] = [1024, 320 * 240 * 3];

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
    hop::send(&bus.raw_publisher(&topic(kind), 0)?, size, count, rate_hz)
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
    let result = hop::collect(&mut subscriber, size, count, rate_hz);
    child.wait()?;
    result
}

fn spawn_sender(kind: Kind, place: &str, size: usize, count: usize, rate_hz: f64) -> Result<Child> {
    let args = [format!("{kind:?}"), place.into(), size.to_string(), count.to_string(), rate_hz.to_string()];
    Ok(Command::new(std::env::current_exe()?).arg("--sender").args(args).spawn()?)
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
            let (latencies_us, lost) =
                receive(kind, size, count, rate_hz).with_context(|| format!("{} {size}", kind.name()))?;
            println!("{}", hop::row(kind.name(), 25, size, latencies_us, lost));
        }
    }
    Ok(())
}
