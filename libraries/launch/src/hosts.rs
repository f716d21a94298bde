//! The launchers of one pipeline on several hosts (`graspflow run FILE --host NAME` on each) hear of
//! each other over the bus, through the zenoh link their routers share: each says it is running
//! every [`SAY_EVERY`] on [`HOSTS_TOPIC`] and says once more that it ended, and why. So one host's
//! end (its `trials` finished, or it was interrupted) ends the others; a host that falls silent
//! for [`SILENT_AFTER`] is reported gone, and back when it is heard again; and each host's clock
//! is compared with this one's over its first [`OFFSET_WORDS`] words, warning past
//! [`CLOCK_WARN_MS`].

use crate::registry::now_unix_nanos;
use crate::session::{launcher_client, HOSTS_TOPIC};
use graspflow_schemas::graspflow_msgs::{LauncherStatus, LAUNCHER_ENDED, LAUNCHER_RUNNING};
use graspflow_transport::{Backend, Bus, BusConfig, Publisher, QueuePolicy, Subscriber, TopicConfig};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// How often a launcher says it is running.
pub const SAY_EVERY: Duration = Duration::from_millis(250);

/// Silence after which a host is reported gone.
pub const SILENT_AFTER: Duration = Duration::from_secs(2);

/// Clock offsets past this (in either direction) are warned about: frame stamps cross hosts, and
/// the executor's and trials' ages of a message compare them with the local clock.
pub const CLOCK_WARN_MS: f64 = 20.0;

/// Words of a host heard before its clock offset is judged (the least of them: a word delayed by a
/// busy start-up must not count as a clock that is off).
pub const OFFSET_WORDS: u32 = 8;

/// How many times the last word is sent, [`SAY_EVERY`] / 5 apart (a lost sample must not leave the
/// other hosts running).
const LAST_WORDS: usize = 3;

/// Why this launcher could not join the other hosts' topic.
#[derive(Debug, thiserror::Error)]
enum JoinError {
    #[error(transparent)]
    Publisher(#[from] graspflow_transport::PublisherCreateError),
    #[error(transparent)]
    Subscriber(#[from] graspflow_transport::SubscriberCreateError),
}

/// What this launcher knows of another host.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HostSummary {
    pub host: String,
    /// The smallest (our clock at receipt - theirs at sending) seen: their clock's lag behind ours,
    /// plus the shortest one-way delay.
    pub clock_offset_ms: f64,
    /// Times it fell silent for [`SILENT_AFTER`].
    pub went_away: u32,
    /// Why it ended, when it said so.
    pub ended: Option<String>,
}

struct Peer {
    summary: HostSummary,
    last_heard: Instant,
    silent: bool,
    words: u32,
}

/// This launcher's side of the conversation.
pub struct Hosts {
    _bus: Bus,
    publisher: Publisher<LauncherStatus>,
    subscriber: Subscriber<LauncherStatus>,
    host: String,
    pipeline: String,
    last_said: Option<Instant>,
    peers: BTreeMap<String, Peer>,
}

impl std::fmt::Debug for Hosts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Hosts").field("host", &self.host).finish_non_exhaustive()
    }
}

impl Hosts {
    /// Joins through the run's rendezvous as `host`; `None` (logged) when it cannot.
    pub fn start(bus: &BusConfig, rendezvous: &[String], host: &str, pipeline: &str) -> Option<Self> {
        let bus = Bus::new("graspflow-launch", launcher_client(bus, rendezvous));
        let topic = TopicConfig::new(HOSTS_TOPIC, Backend::Zenoh);
        let joined = bus.publisher::<LauncherStatus>(&topic).map_err(JoinError::from).and_then(|publisher| {
            let subscriber = bus.subscriber(&topic, QueuePolicy::Queue(256))?;
            Ok((publisher, subscriber))
        });
        match joined {
            Ok((publisher, subscriber)) => Some(Self {
                _bus: bus,
                publisher,
                subscriber,
                host: host.to_string(),
                pipeline: pipeline.to_string(),
                last_said: None,
                peers: BTreeMap::new(),
            }),
            Err(err) => {
                tracing::warn!("the other hosts will not hear of this one: {err}");
                None
            }
        }
    }

    /// Says it runs when due, hears what came, and notes silences; the host that ended, and why,
    /// when one did.
    pub fn poll(&mut self) -> Option<(String, String)> {
        if self.last_said.is_none_or(|at| at.elapsed() >= SAY_EVERY) {
            self.say(LAUNCHER_RUNNING, "");
            self.last_said = Some(Instant::now());
        }
        let mut ended = None;
        while let Ok(Some(status)) = self.subscriber.try_recv() {
            ended = ended.or(self.heard(status));
        }
        self.note_silences();
        ended
    }

    /// Tells the other hosts this one ended, and why.
    pub fn say_ended(&mut self, reason: &str) {
        for _ in 0..LAST_WORDS {
            self.say(LAUNCHER_ENDED, reason);
            std::thread::sleep(SAY_EVERY / 5);
        }
    }

    pub fn summaries(&self) -> Vec<HostSummary> {
        self.peers.values().map(|p| p.summary.clone()).collect()
    }

    fn say(&self, state: &str, reason: &str) {
        let status = LauncherStatus {
            host: self.host.clone(),
            pipeline: self.pipeline.clone(),
            state: state.to_string(),
            reason: reason.to_string(),
            stamp_nanos: wall_nanos(),
        };
        if let Err(err) = self.publisher.publish(&status) {
            tracing::debug!("{HOSTS_TOPIC}: {err}");
        }
    }

    /// Takes in one word; the host and its reason when it says it ended.
    fn heard(&mut self, status: LauncherStatus) -> Option<(String, String)> {
        if status.host == self.host || status.pipeline != self.pipeline {
            return None;
        }
        let offset_ms = (wall_nanos() - status.stamp_nanos) as f64 / 1e6;
        let peer = self.peers.entry(status.host.clone()).or_insert_with(|| joined(&status.host, offset_ms));
        if peer.silent {
            tracing::info!(host = %status.host, "heard again after {:.1} s", peer.last_heard.elapsed().as_secs_f64());
            peer.silent = false;
        }
        peer.last_heard = Instant::now();
        peer.summary.clock_offset_ms = peer.summary.clock_offset_ms.min(offset_ms);
        peer.words += 1;
        if peer.words == OFFSET_WORDS {
            judge_clock(&peer.summary);
        }
        (status.state == LAUNCHER_ENDED && peer.summary.ended.is_none()).then(|| {
            peer.summary.ended = Some(status.reason.clone());
            (status.host, status.reason)
        })
    }

    fn note_silences(&mut self) {
        for (host, peer) in &mut self.peers {
            if !peer.silent && peer.summary.ended.is_none() && peer.last_heard.elapsed() >= SILENT_AFTER {
                tracing::warn!(%host, "went away: nothing heard for {:.1} s", peer.last_heard.elapsed().as_secs_f64());
                peer.silent = true;
                peer.summary.went_away += 1;
            }
        }
    }
}

/// A host heard for the first time.
fn joined(host: &str, offset_ms: f64) -> Peer {
    tracing::info!(%host, "joined");
    Peer {
        summary: HostSummary {
            host: host.to_string(),
            clock_offset_ms: offset_ms,
            went_away: 0,
            ended: None,
        },
        last_heard: Instant::now(),
        silent: false,
        words: 0,
    }
}

fn judge_clock(summary: &HostSummary) {
    let (host, offset_ms) = (&summary.host, summary.clock_offset_ms);
    if offset_ms.abs() > CLOCK_WARN_MS {
        tracing::warn!(%host, "its clock is {offset_ms:+.1} ms from this host's (past {CLOCK_WARN_MS} ms): synchronise the clocks (chrony, PTP)");
    } else {
        tracing::info!(%host, "clock offset {offset_ms:+.2} ms (with the one-way delay)");
    }
}

fn wall_nanos() -> i64 {
    now_unix_nanos() as i64
}
