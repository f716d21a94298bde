//! The hop trace, read: from the nodes' [`TraceEvents`] (live, or from a recording), the time a
//! camera frame spent in each node and on each hop between nodes on its way to a trajectory.
//!
//! For every publication on the end topic (`/trajectory`), the chain is walked back by the
//! frame's stamp: the publishing node's latest receipt of a message with that stamp before it
//! published is its input (the node's own stage, "in generator"), that input's publication is
//! the hop before it ("selector to generator"), and so on to a node that received nothing with
//! the stamp (the source). The end topic's receipts give the last hops ("generator to
//! executor"). Only events of one monotonic clock (one host's boot) are compared; a chain that
//! crosses clocks is counted and left out.

use crate::session::launcher_client;
use graspflow_schemas::graspflow_msgs::{TraceEvents, TRACE_PUBLISHED, TRACE_RECEIVED};
use graspflow_transport::trace::TRACE_TOPIC;
use graspflow_transport::{Backend, Bus, BusConfig, QueuePolicy, Subscriber, TopicConfig};
use std::collections::HashMap;
use std::time::Duration;

/// The most nodes a chain is followed back through.
const MAX_CHAIN: usize = 64;

/// The topic the grasp chain ends on, unless told otherwise.
pub const DEFAULT_END_TOPIC: &str = "/trajectory";

/// Where the arm's motion begins: the executor notes the first set-point of each trajectory it
/// starts as coming from that trajectory's frame, so a chain ending here is "frame to first
/// motion command".
pub const MOTION_END_TOPIC: &str = "/joint_commands";

/// One event, flattened out of its batch.
#[derive(Clone, Debug)]
struct Event<'a> {
    node: &'a str,
    clock: &'a str,
    topic: &'a str,
    monotonic_nanos: i64,
}

/// The events of a set of batches, indexed for walking chains.
#[derive(Default)]
struct Index<'a> {
    /// (topic, stamp) to its first publication.
    published: HashMap<(&'a str, i64), Event<'a>>,
    /// stamp to every receipt of a message with that stamp.
    received: HashMap<i64, Vec<Event<'a>>>,
    /// The end topic's publications, with their stamps, in arrival order.
    ends: Vec<(i64, Event<'a>)>,
}

/// One stage of one chain: its name, kind, the topic a hop carries, and its milliseconds.
type Link<'a> = (String, StageKind, Option<&'a str>, f64);

/// Whether a stage is time inside a node or time between two.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StageKind {
    Node,
    Hop,
    Total,
}

/// One stage's samples, in milliseconds, one per traced frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage {
    pub name: String,
    pub kind: StageKind,
    /// The topic a hop carries (`None` for a node's own time and the total).
    pub topic: Option<String>,
    pub samples_ms: Vec<f64>,
}

impl Stage {
    /// The `q` quantile (nearest rank), 0 when there are no samples.
    pub fn quantile_ms(&self, q: f64) -> f64 {
        let mut sorted = self.samples_ms.clone();
        sorted.sort_by(f64::total_cmp);
        let rank = ((sorted.len() as f64 * q).ceil() as usize).clamp(1, sorted.len().max(1)) - 1;
        sorted.get(rank).copied().unwrap_or(0.0)
    }
}

/// The stages of every traced chain, in chain order (source first), and the total.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageTable {
    pub end_topic: String,
    pub stages: Vec<Stage>,
    /// Chains traced end to end.
    pub frames: usize,
    /// Chains left out because they crossed monotonic clocks (hosts).
    pub across_clocks: usize,
}

impl StageTable {
    /// The stages of the chains ending in a publication on `end_topic`.
    pub fn from_batches(batches: &[TraceEvents], end_topic: &str) -> Self {
        let index = Index::of(batches, end_topic);
        let mut table = Self { end_topic: end_topic.to_owned(), ..Self::default() };
        for (stamp, end) in &index.ends {
            match index.chain(*stamp, end) {
                Some(links) => table.add(&links),
                None => table.across_clocks += 1,
            }
        }
        table
    }

    fn add(&mut self, links: &[Link]) {
        self.frames += 1;
        for (name, kind, topic, ms) in links {
            let at = match self.stages.iter().position(|stage| &stage.name == name) {
                Some(at) => at,
                None => {
                    let topic = topic.map(str::to_owned);
                    self.stages.push(Stage {
                        name: name.clone(),
                        kind: *kind,
                        topic,
                        samples_ms: Vec::new(),
                    });
                    self.stages.len() - 1
                }
            };
            self.stages[at].samples_ms.push(*ms);
        }
    }

    /// Every chain's end-to-end time, whatever node it started at (the total stages together).
    pub fn total(&self) -> Option<Stage> {
        let totals = self.stages.iter().filter(|stage| stage.kind == StageKind::Total);
        let samples_ms: Vec<f64> = totals.flat_map(|stage| stage.samples_ms.iter().copied()).collect();
        let name = format!("total: to {}", self.end_topic);
        (!samples_ms.is_empty()).then_some(Stage { name, kind: StageKind::Total, topic: None, samples_ms })
    }

    /// `{stage: {p50, p99, order, kind, samples}}`, for `run --json`'s `latency_stages_ms`.
    pub fn to_json(&self) -> serde_json::Value {
        let stages = self.stages.iter().enumerate().map(|(order, stage)| {
            let value = serde_json::json!({
                "p50": stage.quantile_ms(0.5),
                "p99": stage.quantile_ms(0.99),
                "order": order,
                "kind": stage.kind,
                "samples": stage.samples_ms.len(),
            });
            (stage.name.clone(), value)
        });
        serde_json::Value::Object(stages.collect())
    }

    /// The table `graspflow trace` prints.
    pub fn render(&self) -> String {
        let mut out = format!(
            "frames traced to {}: {} (left out as they crossed hosts: {})\n",
            self.end_topic, self.frames, self.across_clocks
        );
        out += &format!("  {:<30} {:<22} {:>8} {:>8}\n", "stage", "topic", "p50 ms", "p99 ms");
        for stage in &self.stages {
            let topic = stage.topic.as_deref().unwrap_or("");
            let (p50, p99) = (stage.quantile_ms(0.5), stage.quantile_ms(0.99));
            out += &format!("  {:<30} {topic:<22} {p50:>8.3} {p99:>8.3}\n", stage.name);
        }
        out
    }
}

impl<'a> Index<'a> {
    fn of(batches: &'a [TraceEvents], end_topic: &str) -> Self {
        let mut index = Self::default();
        for batch in batches {
            for (i, topic) in batch.topics.iter().enumerate() {
                let (Some(&stamp), Some(&kind), Some(&monotonic_nanos)) =
                    (batch.stamp_nanos.get(i), batch.kinds.get(i), batch.monotonic_nanos.get(i))
                else {
                    break;
                };
                let event = Event { node: &batch.node, clock: &batch.clock_id, topic, monotonic_nanos };
                index.add(stamp, kind, event, end_topic);
            }
        }
        index
    }

    fn add(&mut self, stamp: i64, kind: u8, event: Event<'a>, end_topic: &str) {
        match kind {
            TRACE_PUBLISHED => {
                if event.topic == end_topic {
                    self.ends.push((stamp, event.clone()));
                }
                self.published.entry((event.topic, stamp)).or_insert(event);
            }
            TRACE_RECEIVED => self.received.entry(stamp).or_default().push(event),
            _ => {}
        }
    }

    /// The stages of the chain ending in `end` (source first, then the end topic's hops and the
    /// total); `None` when it crosses clocks.
    fn chain(&self, stamp: i64, end: &Event<'a>) -> Option<Vec<Link<'a>>> {
        let receipts = self.received.get(&stamp).map(Vec::as_slice).unwrap_or_default();
        let mut links = Vec::new();
        let mut publication = end.clone();
        // Each step goes back in time; the bound only guards against a cycle of equal times.
        for _ in 0..MAX_CHAIN {
            let Some(input) = latest_input(receipts, &publication) else { break };
            same_clock(&input, &publication)?;
            links.push((format!("in {}", publication.node), StageKind::Node, None, ms(&input, &publication)));
            let Some(source) = self.published.get(&(input.topic, stamp)) else { break };
            same_clock(source, &input)?;
            links.push((hop_name(source, &input), StageKind::Hop, Some(input.topic), ms(source, &input)));
            publication = source.clone();
        }
        links.reverse();
        for receipt in receipts.iter().filter(|r| r.topic == end.topic && same_clock(r, end).is_some()) {
            links.push((hop_name(end, receipt), StageKind::Hop, Some(end.topic), ms(end, receipt)));
        }
        let total = format!("total: {} to {}", publication.node, end.topic);
        links.push((total, StageKind::Total, None, ms(&publication, end)));
        Some(links)
    }
}

/// What `publication`'s node last received with the stamp before publishing it.
fn latest_input<'a>(receipts: &[Event<'a>], publication: &Event<'a>) -> Option<Event<'a>> {
    receipts
        .iter()
        .filter(|r| r.node == publication.node && r.monotonic_nanos <= publication.monotonic_nanos)
        .filter(|r| r.topic != publication.topic)
        .max_by_key(|r| r.monotonic_nanos)
        .cloned()
}

fn same_clock(a: &Event, b: &Event) -> Option<()> {
    (a.clock == b.clock).then_some(())
}

fn hop_name(from: &Event, to: &Event) -> String {
    format!("{} to {}", from.node, to.node)
}

fn ms(from: &Event, to: &Event) -> f64 {
    (to.monotonic_nanos - from.monotonic_nanos) as f64 * 1e-6
}

/// The launcher's subscription to the nodes' trace batches during a run.
#[derive(Debug)]
pub struct TraceCollector {
    _bus: Bus,
    subscriber: Subscriber<TraceEvents>,
    batches: Vec<TraceEvents>,
}

impl TraceCollector {
    /// Subscribes through the run's rendezvous; `None` (logged) when it cannot.
    pub fn start(bus: &BusConfig, rendezvous: &[String]) -> Option<Self> {
        let bus = Bus::new("graspflow-launch", launcher_client(bus, rendezvous));
        let topic = TopicConfig::new(TRACE_TOPIC, Backend::Zenoh);
        match bus.subscriber::<TraceEvents>(&topic, QueuePolicy::Queue(4096)) {
            Ok(subscriber) => Some(Self { _bus: bus, subscriber, batches: Vec::new() }),
            Err(err) => {
                tracing::warn!("the run's hop trace will be missing: {err}");
                None
            }
        }
    }

    /// Takes what is waiting, without waiting.
    pub fn take_waiting(&mut self) {
        while let Ok(Some(batch)) = self.subscriber.try_recv() {
            self.batches.push(batch);
        }
    }

    /// Takes what has arrived, until nothing more came for `quiet`.
    pub fn drain(&mut self, quiet: Duration) {
        while let Ok(Some(batch)) = self.subscriber.recv_timeout(quiet) {
            self.batches.push(batch);
        }
    }

    pub fn into_batches(self) -> Vec<TraceEvents> {
        self.batches
    }
}
