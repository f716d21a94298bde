//! `graspflow topic list|echo|hz|bw|pub`: watch and steer a running graph from another terminal.
//! Taps are ordinary subscribers with their own queues: they never slow the publishers down.
//! Which graph: see [`crate::running`].

use crate::running::{Found, Target};
use anyhow::{bail, Context as _, Result};
use graspflow_transport::{Backend, Bus, QueuePolicy, RawSample, RawSubscriber, TopicConfig};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

const POLL: Duration = Duration::from_millis(100);
/// Arrays longer than this (image data) are summarised, not printed.
const MAX_ARRAY: usize = 16;

/// Watch the topics of a running graph.
#[derive(clap::Subcommand, Debug)]
pub enum TopicCommand {
    /// The topics with a live publisher, their types and backends (of every running pipeline
    /// when several run and none is chosen).
    List {
        #[command(flatten)]
        target: Tap,
    },
    /// Print the messages of a topic, decoded (images summarised).
    Echo {
        topic: String,
        /// Stop after this many messages.
        #[arg(long)]
        count: Option<u64>,
        /// One JSON object per line.
        #[arg(long)]
        json: bool,
        /// Stop after this many seconds.
        #[arg(long = "for", value_name = "SECONDS")]
        duration_secs: Option<f64>,
        #[command(flatten)]
        target: Tap,
    },
    /// Publish a message given as JSON (unset fields keep their defaults; a zero header stamp is now).
    Pub {
        topic: String,
        /// ROS 2 type name, e.g. std_msgs/msg/Bool.
        msg_type: String,
        /// e.g. '{"data": true}'.
        fields: String,
        /// How many times to publish it.
        #[arg(long, default_value_t = 1)]
        times: u64,
        /// Messages per second when publishing more than once.
        #[arg(long, default_value_t = 1.0)]
        rate: f64,
        #[command(flatten)]
        target: Tap,
    },
    /// The rate of a topic: mean, min, max and std dev of the period.
    Hz(RateArgs),
    /// The bandwidth of a topic.
    Bw(RateArgs),
}

/// What `topic hz` and `topic bw` watch, and for how long.
#[derive(clap::Args, Debug)]
pub struct RateArgs {
    topic: String,
    /// Messages the statistics are taken over.
    #[arg(long, default_value_t = 100)]
    window: usize,
    /// Stop after this many seconds.
    #[arg(long = "for", value_name = "SECONDS")]
    duration_secs: Option<f64>,
    #[command(flatten)]
    target: Tap,
}

impl TopicCommand {
    pub fn run(self) -> Result<()> {
        match self {
            Self::List { target } => list(&target),
            Self::Echo { topic, count, json, duration_secs, target } => {
                echo(&target, &topic, count, duration_secs, json)
            }
            Self::Hz(a) => hz(&a.target, &a.topic, a.window, a.duration_secs),
            Self::Bw(a) => bw(&a.target, &a.topic, a.window, a.duration_secs),
            Self::Pub { topic, msg_type, fields, times, rate, target } => {
                let args =
                    PubArgs { topic: &topic, msg_type: &msg_type, fields: &fields, times, rate_hz: rate };
                publish(&target, &args)
            }
        }
    }
}

/// The graph a tap watches, and on which backends.
#[derive(clap::Args, Debug)]
pub struct Tap {
    #[command(flatten)]
    target: Target,
    /// zenoh or iceoryx2; both are watched when absent.
    #[arg(long, value_parser = parse_backend)]
    backend: Option<Backend>,
}

fn parse_backend(text: &str) -> Result<Backend, String> {
    match text {
        "zenoh" => Ok(Backend::Zenoh),
        "iceoryx2" => Ok(Backend::Iceoryx2),
        other => Err(format!("unknown backend {other:?}: zenoh or iceoryx2")),
    }
}

impl Tap {
    fn bus(&self) -> Result<Bus> {
        Ok(self.target.resolve()?.bus("tap"))
    }

    /// One subscriber per backend that may carry the topic.
    fn subscribe(&self, bus: &Bus, topic: &str) -> Result<Vec<RawSubscriber>> {
        let backends = match self.backend {
            Some(backend) => vec![backend],
            None => vec![Backend::Zenoh, Backend::Iceoryx2],
        };
        let subscribe =
            |backend| bus.raw_subscriber(&TopicConfig::new(topic, backend), QueuePolicy::Queue(256));
        Ok(backends.into_iter().map(subscribe).collect::<Result<_, _>>()?)
    }
}

/// The topics of the chosen graph; with several running and none chosen, of each in turn.
pub fn list(tap: &Tap) -> Result<()> {
    if tap.target.connects() {
        return list_one(&tap.target.resolve()?);
    }
    let candidates = tap.target.candidates()?;
    if candidates.len() < 2 {
        return list_one(&tap.target.pick(candidates)?);
    }
    for running in candidates {
        println!("pipeline {} (prefix {}, {}):", running.name, running.prefix, running.endpoints.join(" "));
        list_one(&Found::of(running))?;
    }
    eprintln!("(several pipelines run: tap one with --pipeline NAME or --prefix P)");
    Ok(())
}

fn list_one(found: &Found) -> Result<()> {
    let bus = found.bus("tap");
    let topics = bus.list_topics(Duration::from_secs(1))?;
    if topics.is_empty() {
        println!("no topics under prefix {:?} yet (is the graph still starting?)", found.prefix);
    }
    let declared = declared_types(found);
    for t in topics {
        let publishers = t.publishers.map_or("-".to_string(), |n| n.to_string());
        let msg_type = t.msg_type.as_deref().or_else(|| declared.get(&t.topic).map(String::as_str));
        println!(
            "{:<32} {:<40} {:<9} publishers: {publishers}",
            t.topic,
            msg_type.unwrap_or("(from samples)"),
            t.backend
        );
    }
    Ok(())
}

/// The types the running pipeline's file declares, by topic: iceoryx2 services carry none.
fn declared_types(found: &Found) -> std::collections::BTreeMap<String, String> {
    let Some(running) = &found.running else { return Default::default() };
    let Ok(graph) = crate::builtin::load(&running.file, &running.overrides) else {
        return Default::default();
    };
    graph.topics.into_iter().map(|(name, topic)| (name, topic.msg_type)).collect()
}

/// Calls `each` for every sample until `count` samples, `duration`, or Ctrl-C.
fn tap(
    target: &Tap,
    topic: &str,
    count: Option<u64>,
    duration: Option<f64>,
    mut each: impl FnMut(&RawSample) -> Result<()>,
) -> Result<()> {
    let duration = duration.map(|secs| crate::args::seconds("--for", secs)).transpose()?;
    let bus = target.bus()?;
    let mut subscribers = target.subscribe(&bus, topic)?;
    let stop = graspflow_sdk::stop_on_signals()?;
    let deadline = duration.map(|d| Instant::now() + d);
    // Watching two backends, wait briefly on each in turn, so a sample is timed when it comes.
    let wait = if subscribers.len() > 1 { Duration::from_millis(1) } else { POLL };
    let mut seen = 0;
    while !stop.load(Ordering::Relaxed) && deadline.is_none_or(|d| Instant::now() < d) {
        for subscriber in &mut subscribers {
            match subscriber.recv_timeout(wait) {
                Ok(Some(sample)) => {
                    each(&sample)?;
                    seen += 1;
                }
                Ok(None) => {}
                Err(err) => eprintln!("warning: {err}"),
            }
            if count.is_some_and(|n| seen >= n) {
                return Ok(());
            }
        }
    }
    Ok(())
}

pub fn echo(target: &Tap, topic: &str, count: Option<u64>, duration: Option<f64>, json: bool) -> Result<()> {
    tap(target, topic, count, duration, |sample| {
        let Some(info) = graspflow_schemas::type_info_by_hash(sample.header.type_hash) else {
            println!(
                "({} bytes of an unknown type, hash {:016x})",
                sample.payload.len(),
                sample.header.type_hash
            );
            return Ok(());
        };
        let value =
            summarise((info.decode_json)(&sample.payload).with_context(|| format!("decoding {topic}"))?);
        if json {
            println!("{}", serde_json::to_string(&value)?);
        } else {
            println!(
                "# {} seq {}\n{}\n---",
                info.name,
                sample.header.seq,
                serde_json::to_string_pretty(&value)?
            );
        }
        Ok(())
    })
}

fn summarise(value: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match value {
        Value::Array(items) if items.len() > MAX_ARRAY && items.iter().all(Value::is_number) => {
            Value::String(format!("<{} values>", items.len()))
        }
        Value::Array(items) => Value::Array(items.into_iter().map(summarise).collect()),
        Value::Object(map) => Value::Object(map.into_iter().map(|(k, v)| (k, summarise(v))).collect()),
        other => other,
    }
}

/// Arrival statistics over the last `window` samples.
struct Window {
    arrivals: std::collections::VecDeque<(Instant, usize)>,
    window: usize,
}

impl Window {
    fn push(&mut self, bytes: usize) {
        self.arrivals.push_back((Instant::now(), bytes));
        if self.arrivals.len() > self.window {
            self.arrivals.pop_front();
        }
    }

    fn periods(&self) -> Vec<f64> {
        let times: Vec<Instant> = self.arrivals.iter().map(|(t, _)| *t).collect();
        times.windows(2).map(|w| (w[1] - w[0]).as_secs_f64()).collect()
    }
}

pub fn hz(target: &Tap, topic: &str, window: usize, duration: Option<f64>) -> Result<()> {
    rate_report(target, topic, window, duration, |w| {
        let periods = w.periods();
        if periods.is_empty() {
            return "waiting for messages".into();
        }
        let mean = periods.iter().sum::<f64>() / periods.len() as f64;
        let std = (periods.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / periods.len() as f64).sqrt();
        let min = periods.iter().copied().fold(f64::INFINITY, f64::min);
        let max = periods.iter().copied().fold(0.0, f64::max);
        format!(
            "average rate: {:.3} Hz\n  min: {min:.4}s max: {max:.4}s std dev: {std:.5}s window: {}",
            1.0 / mean,
            periods.len() + 1
        )
    })
}

pub fn bw(target: &Tap, topic: &str, window: usize, duration: Option<f64>) -> Result<()> {
    rate_report(target, topic, window, duration, |w| {
        let periods = w.periods();
        if periods.is_empty() {
            return "waiting for messages".into();
        }
        let span: f64 = periods.iter().sum();
        let bytes: usize = w.arrivals.iter().skip(1).map(|(_, b)| b).sum();
        let mean = w.arrivals.iter().map(|(_, b)| *b).sum::<usize>() as f64 / w.arrivals.len() as f64;
        format!(
            "{:.2} KB/s from {} messages\n  mean size: {:.0} B",
            bytes as f64 / span / 1000.0,
            w.arrivals.len(),
            mean
        )
    })
}

fn rate_report(
    target: &Tap,
    topic: &str,
    window: usize,
    duration: Option<f64>,
    describe: impl Fn(&Window) -> String,
) -> Result<()> {
    if window < 2 {
        bail!("--window must be 2 or more");
    }
    let mut w = Window { arrivals: Default::default(), window };
    let mut last_print = Instant::now();
    tap(target, topic, None, duration, |sample| {
        w.push(sample.payload.len());
        if last_print.elapsed() >= Duration::from_secs(1) {
            println!("{}", describe(&w));
            last_print = Instant::now();
        }
        Ok(())
    })?;
    println!("{}", describe(&w));
    Ok(())
}

/// What `topic pub` sends, where, and how often.
#[derive(Debug)]
pub struct PubArgs<'a> {
    pub topic: &'a str,
    pub msg_type: &'a str,
    /// JSON of the fields to set; the rest keep their defaults, and a zero `header.stamp` is now.
    pub fields: &'a str,
    pub times: u64,
    pub rate_hz: f64,
}

/// `graspflow topic pub`: publishes a message typed in as JSON, as `ros2 topic pub` does.
pub fn publish(target: &Tap, args: &PubArgs) -> Result<()> {
    if !(args.rate_hz.is_finite() && args.rate_hz > 0.0) {
        bail!("--rate must be a number of messages per second above 0, not {}", args.rate_hz);
    }
    let fields: serde_json::Value =
        serde_json::from_str(args.fields).with_context(|| format!("message fields {:?}", args.fields))?;
    let info = graspflow_schemas::type_info(args.msg_type).with_context(|| {
        format!("unknown message type {:?} (`graspflow types` lists them)", args.msg_type)
    })?;
    let bus = target.bus()?;
    let backend = target.backend.unwrap_or(Backend::Zenoh);
    let publisher = bus.raw_publisher(&TopicConfig::new(args.topic, backend), info.hash)?;
    let deadline = Instant::now() + Duration::from_secs(3);
    while !publisher.has_subscribers() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    if !publisher.has_subscribers() {
        eprintln!("warning: no subscriber of {} has shown up; publishing anyway", args.topic);
    }
    for n in 0..args.times {
        let payload = encode_fields(args.msg_type, &fields)?;
        publisher.publish_bytes(payload)?;
        println!("published {} #{} on {}", args.msg_type, n + 1, args.topic);
        if n + 1 < args.times {
            std::thread::sleep(Duration::from_secs_f64(1.0 / args.rate_hz));
        }
    }
    // Give zenoh a moment to flush before the session closes.
    std::thread::sleep(Duration::from_millis(200));
    Ok(())
}

fn encode_fields(msg_type: &str, fields: &serde_json::Value) -> Result<Vec<u8>> {
    use graspflow_schemas::Message;
    graspflow_schemas::with_message_type!(msg_type, T => {
        let mut value = serde_json::to_value(T::default())?;
        merge(&mut value, fields);
        stamp_now(&mut value);
        let message: T = serde_json::from_value(value).with_context(|| format!("fields of {msg_type}"))?;
        Ok(message.encode()?)
    }, unknown => bail!("unknown message type {msg_type:?}"))
}

fn merge(base: &mut serde_json::Value, fields: &serde_json::Value) {
    match (base, fields) {
        (serde_json::Value::Object(base), serde_json::Value::Object(fields)) => {
            for (key, value) in fields {
                merge(base.entry(key.clone()).or_insert(serde_json::Value::Null), value);
            }
        }
        (base, fields) => *base = fields.clone(),
    }
}

fn stamp_now(value: &mut serde_json::Value) {
    let Some(stamp) = value.pointer_mut("/header/stamp") else { return };
    if stamp["sec"] == 0 && stamp["nanosec"] == 0 {
        let now = graspflow_schemas::builtin_interfaces::Time::now();
        *stamp = serde_json::json!({"sec": now.sec, "nanosec": now.nanosec});
    }
}
