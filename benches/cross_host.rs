//! The frame hop between two hosts, as `grasp_sim_two_hosts.yaml` makes it: a node on `robot` (a
//! client of the robot's router) sends to a node on `workstation` (a client of its router), the
//! two routers linked by plain TCP (`--listen tcp/...`) or by QUIC with mutual TLS (`--certs`,
//! certificates from `graspflow certs init`), in one run. Both routers run on this machine, so
//! the figures are the link's own cost (encryption, QUIC, one more router hop) without a
//! network's. See benches/README.md.
//!
//! `cargo bench --bench cross_host [-- --count 1000 --rate 30]`

mod common;
#[path = "common/hop.rs"]
mod hop;

use anyhow::{bail, Context, Result};
use common::arg;
use graspflow_transport::{
    Backend, Bus, BusConfig, QueuePolicy, TopicConfig, ZenohConfig, ZenohMode, ZenohRouter, ZenohTls,
};
use hop::WARMUP;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};

const SIZES: [usize; 2] = [1024, 320 * 240 * 3];
const GRASPFLOW: &str = env!("CARGO_BIN_EXE_graspflow");

#[derive(Clone, Copy, Debug, PartialEq)]
enum Link {
    Tcp,
    QuicMutualTls,
}

impl Link {
    fn name(self) -> &'static str {
        match self {
            Link::Tcp => "plain TCP",
            Link::QuicMutualTls => "QUIC, mutual TLS 1.3",
        }
    }
}

fn topic() -> TopicConfig {
    TopicConfig::new("/cross_host", Backend::Zenoh)
}

/// A node's session: a client of the router at `router`.
fn client(router: &str) -> Bus {
    let zenoh = ZenohConfig {
        mode: ZenohMode::Client,
        connect: vec![router.to_string()],
        multicast_scouting: false,
        ..ZenohConfig::default()
    };
    Bus::new(
        format!("cross-host-{}", std::process::id()),
        BusConfig { prefix: "gf-cross-host".into(), zenoh, ..Default::default() },
    )
}

/// A host's router: its nodes reach it on `local`; `listen` or `connect` link it to the other.
fn router(
    local: &str,
    listen: Option<&str>,
    connect: Option<&str>,
    tls: Option<ZenohTls>,
) -> Result<ZenohRouter> {
    let config = ZenohConfig {
        listen: [Some(local), listen].into_iter().flatten().map(String::from).collect(),
        connect: connect.into_iter().map(String::from).collect(),
        multicast_scouting: false,
        tls,
        ..ZenohConfig::default()
    };
    Ok(ZenohRouter::start(&config)?)
}

/// The two hosts' routers, linked by `link`; where the robot's and the workstation's nodes connect.
fn hosts(link: Link, certs: &Path) -> Result<([ZenohRouter; 2], String, String)> {
    let (robot, workstation) =
        (graspflow_launch::free_local_endpoint()?, graspflow_launch::free_local_endpoint()?);
    let between = match link {
        Link::Tcp => graspflow_launch::free_local_endpoint()?,
        Link::QuicMutualTls => {
            format!("quic/127.0.0.1:{}", std::net::UdpSocket::bind("127.0.0.1:0")?.local_addr()?.port())
        }
    };
    let tls = |identity: &str| {
        (link == Link::QuicMutualTls)
            .then(|| ZenohTls { dir: certs.to_path_buf(), identity: Some(identity.into()) })
    };
    let robot_router = router(&robot, Some(&between), None, tls("robot"))?;
    let workstation_router = router(&workstation, None, Some(&between), tls("workstation"))?;
    Ok(([robot_router, workstation_router], robot, workstation))
}

/// The child, on the robot: sends WARMUP + `count` payloads at `rate_hz` once the receiver is there.
fn sender(router: &str, size: usize, count: usize, rate_hz: f64) -> Result<()> {
    hop::send(&client(router).raw_publisher(&topic(), 0)?, size, count, rate_hz)
}

/// The parent, on the workstation: latencies in microseconds and how many messages were lost.
fn receive(link: Link, certs: &Path, size: usize, count: usize, rate_hz: f64) -> Result<(Vec<f64>, u64)> {
    let (_routers, robot, workstation) = hosts(link, certs)?;
    let bus = client(&workstation);
    let mut subscriber = bus.raw_subscriber(&topic(), QueuePolicy::Queue(64))?;
    let mut child = spawn_sender(&robot, size, count, rate_hz)?;
    let result = hop::collect(&mut subscriber, size, count, rate_hz);
    child.wait()?;
    result
}

fn spawn_sender(router: &str, size: usize, count: usize, rate_hz: f64) -> Result<Child> {
    let args = [router.to_string(), size.to_string(), count.to_string(), rate_hz.to_string()];
    Ok(Command::new(std::env::current_exe()?).arg("--sender").args(args).spawn()?)
}

/// The two hosts' certificates, made as a user makes them.
fn certificates() -> Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("gf-cross-host-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let made = Command::new(GRASPFLOW)
        .args(["certs", "init", "--hosts", "robot,workstation", "--out"])
        .arg(&dir)
        .output()?;
    if !made.status.success() {
        bail!("graspflow certs init: {}", String::from_utf8_lossy(&made.stderr));
    }
    Ok(dir)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if let Some(at) = args.iter().position(|a| a == "--sender") {
        let get = |i: usize| args.get(at + i).context("--sender <router> <size> <count> <rate>");
        return sender(get(1)?, get(2)?.parse()?, get(3)?.parse()?, get(4)?.parse()?);
    }
    let (count, rate_hz) = (arg("--count", 1000usize), arg("--rate", 30.0f64));
    let certs = certificates()?;
    println!(
        "robot node -> robot router -> link -> workstation router -> workstation node, at {rate_hz} Hz,"
    );
    println!("{count} messages after {WARMUP} warm-up, both routers on this machine");
    println!("| link between the routers |   bytes | p50 us    | p99 us    | max us    | lost |");
    println!("|--------------------------|--------:|----------:|----------:|----------:|-----:|");
    for size in SIZES {
        for link in [Link::Tcp, Link::QuicMutualTls] {
            let (latencies_us, lost) = receive(link, &certs, size, count, rate_hz)
                .with_context(|| format!("{} {size}", link.name()))?;
            println!("{}", hop::row(link.name(), 24, size, latencies_us, lost));
        }
    }
    let _ = std::fs::remove_dir_all(&certs);
    Ok(())
}
