//! Publishing a recording's inputs into a running graph and collecting what the graph answers.
//!
//! Lockstep: inputs are published in the order they were published live (by header stamp), and
//! after each, the outputs the recording shows it caused (those carrying its stamp) are waited
//! for before the next input goes out; inputs on different topics are a few milliseconds apart
//! so that they arrive in that order. Nodes that join streams by stamp (the selector, the
//! generator) then see the same inputs whatever the machine's load, and a replay gives the same
//! outputs every time.

use crate::{check_schema, header_stamp_nanos, now_nanos, Recording, SchemaError};
use graspflow_schemas::TypeInfo;
use graspflow_transport::{
    Bus, PublishError, PublisherCreateError, QueuePolicy, RawPublisher, RawSubscriber, SubscriberCreateError,
    TopicConfig,
};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

const POLL: Duration = Duration::from_micros(200);
/// The graph is done answering when it has been quiet this long after the last input.
const QUIET: Duration = Duration::from_millis(500);
/// ... or at the latest this long after it.
const DRAIN_LIMIT: Duration = Duration::from_secs(5);
/// In lockstep, between inputs on different topics: messages on different topics travel by
/// different routes (a frame over shared memory, a joint state through the zenoh router), and
/// a node must get them in the recorded order.
const HANDOFF: Duration = Duration::from_millis(5);
/// How long lockstep waits for an input to come back through the zenoh router.
const ECHO_LIMIT: Duration = Duration::from_secs(1);
/// How long the graph's nodes may take to come up (models load before ports open).
const READY_LIMIT: Duration = Duration::from_secs(60);

/// A topic of the replay, with the type its messages have.
#[derive(Clone, Debug)]
pub struct ReplayTopic {
    pub topic: TopicConfig,
    pub info: &'static TypeInfo,
    /// For an output: the recorded topic it stands beside (a shadow copy's output), expected
    /// wherever the recording shows a message on that topic.
    pub beside: Option<String>,
    /// For an input: how many of the graph's nodes read it. Where the transport counts
    /// subscribers (iceoryx2), the replay waits for all of them before the first message: one
    /// node's subscriber alone would let the first frame go out before another's is connected.
    pub subscribers: usize,
}

impl ReplayTopic {
    pub fn new(topic: TopicConfig, info: &'static TypeInfo) -> Self {
        Self { topic, info, beside: None, subscribers: 1 }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pace {
    /// The recorded clock, scaled: 2.0 replays twice as fast.
    Recorded {
        speed: f64,
    },
    AsFastAsPossible,
    /// Each input after the outputs recorded before it came back (or `output_timeout` passed).
    Lockstep {
        output_timeout: Duration,
    },
}

/// One message as a replay saw it, or as the recording holds it.
#[derive(Clone, Debug)]
pub struct Replayed {
    pub topic: String,
    pub info: &'static TypeInfo,
    pub log_time_nanos: u64,
    pub data: Vec<u8>,
}

#[derive(Clone, Debug, Default)]
pub struct ReplayOutcome {
    pub sent: u64,
    pub outputs: Vec<Replayed>,
    /// Lockstep waits that ended without the output (topic and index).
    pub timeouts: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error(transparent)]
    Schema(#[from] SchemaError),
    #[error(transparent)]
    Publisher(#[from] PublisherCreateError),
    #[error(transparent)]
    Subscriber(#[from] SubscriberCreateError),
    #[error(transparent)]
    Publish(#[from] PublishError),
    #[error("the recording holds no message on the input topics {0:?}")]
    NoInputs(Vec<String>),
    #[error("the graph did not come up within {limit_secs} s: no subscriber yet on {waiting:?}")]
    NotReady { waiting: Vec<String>, limit_secs: u64 },
    #[error("replay stopped by a signal")]
    Stopped,
}

#[derive(Clone, Copy)]
enum Step {
    Send { message: usize, input: usize },
    Expect { message: usize, output: usize },
}

/// Replays `recording`'s messages on `inputs` into the graph on `bus`, collecting `outputs`.
/// With `trim`, nothing recorded after the last recorded output is sent (it caused nothing the
/// recording can compare against).
pub fn replay(
    bus: &Bus,
    recording: &Recording,
    inputs: &[ReplayTopic],
    outputs: &[ReplayTopic],
    pace: Pace,
    trim: bool,
    stop: &AtomicBool,
) -> Result<ReplayOutcome, ReplayError> {
    check_inputs(recording, inputs)?;
    let steps = schedule(recording, inputs, outputs, trim);
    if !steps.iter().any(|s| matches!(s, Step::Send { .. })) {
        return Err(ReplayError::NoInputs(inputs.iter().map(|t| t.topic.name.clone()).collect()));
    }
    let echo_bus = Bus::new(format!("replay-echo-{}", std::process::id()), bus.config().clone());
    let mut run = Run::open(bus, inputs, outputs)?;
    if matches!(pace, Pace::Lockstep { .. }) {
        run.echo_from(&echo_bus, inputs)?;
    }
    run.wait_ready(inputs, stop)?;
    let started = Instant::now();
    let first_nanos = recording.messages.iter().map(|m| m.log_time_nanos).min().unwrap_or(0);
    for (n, step) in steps.iter().enumerate() {
        if stop.load(Ordering::Relaxed) {
            return Err(ReplayError::Stopped);
        }
        if let (Pace::Lockstep { .. }, Step::Send { input, .. }, Some(Step::Send { input: previous, .. })) =
            (pace, step, n.checked_sub(1).map(|p| &steps[p]))
        {
            if input != previous {
                run.collect_until(Instant::now() + HANDOFF);
            }
        }
        match (*step, pace) {
            (Step::Send { message, input }, _) => {
                let message = &recording.messages[message];
                if let Pace::Recorded { speed } = pace {
                    let offset = (message.log_time_nanos.saturating_sub(first_nanos)) as f64 / 1e9 / speed;
                    run.collect_until(started + Duration::from_secs_f64(offset.max(0.0)));
                }
                run.publishers[input].publish_slice(&message.data)?;
                run.outcome.sent += 1;
                run.await_echo(input);
                run.collect_until(Instant::now());
            }
            (Step::Expect { output, .. }, Pace::Lockstep { output_timeout }) => {
                run.expect(output, output_timeout)
            }
            (Step::Expect { .. }, _) => {}
        }
    }
    run.drain();
    Ok(run.outcome)
}

fn check_inputs(recording: &Recording, inputs: &[ReplayTopic]) -> Result<(), ReplayError> {
    for input in inputs {
        if let Some(channel) = recording.channel_of(&input.topic.name) {
            let info = check_schema(channel)?;
            if info.name != input.info.name {
                return Err(SchemaError::OtherType {
                    topic: input.topic.name.clone(),
                    recorded: info.name.to_string(),
                    declared: input.info.name.to_string(),
                }
                .into());
            }
        }
    }
    Ok(())
}

/// The recorded messages as steps. Inputs go in the order they were published (their header
/// stamps; the log time for types without a header), so that every state stamped before a frame
/// is delivered before it. Each output is expected after the input whose stamp it carries, or
/// else after the last input the recorder had taken before it; outputs recorded before any
/// input are left out (nothing in the replay causes them).
fn schedule(recording: &Recording, inputs: &[ReplayTopic], outputs: &[ReplayTopic], trim: bool) -> Vec<Step> {
    let index_of = |topics: &[ReplayTopic], name: &str| topics.iter().position(|t| t.topic.name == name);
    let mut sends = Vec::new();
    let mut expects = Vec::new();
    for (i, m) in recording.messages.iter().enumerate() {
        let Some(topic) = recording.topic_of(m) else { continue };
        if let Some(input) = index_of(inputs, topic) {
            let stamp = header_stamp_nanos(inputs[input].info, &m.data);
            sends.push((
                stamp.unwrap_or(m.log_time_nanos),
                m.log_time_nanos,
                Step::Send { message: i, input },
            ));
        } else {
            let expected = outputs
                .iter()
                .enumerate()
                .filter(|(_, o)| o.topic.name == topic || o.beside.as_deref() == Some(topic));
            for (output, o) in expected {
                let stamp = header_stamp_nanos(o.info, &m.data);
                expects.push((stamp, m.log_time_nanos, Step::Expect { message: i, output }));
            }
        }
    }
    sends.sort_by_key(|(published, logged, _)| (*published, *logged));
    expects.sort_by_key(|(_, logged, _)| *logged);
    let by_stamp: HashMap<u64, usize> =
        sends.iter().enumerate().map(|(k, (stamp, _, _))| (*stamp, k)).collect();
    // For each log time, the latest send (in send order) taken by then.
    let mut by_log: Vec<(u64, usize)> =
        sends.iter().enumerate().map(|(k, (_, logged, _))| (*logged, k)).collect();
    by_log.sort_unstable();
    let mut latest = 0;
    let by_log: Vec<(u64, usize)> = by_log
        .into_iter()
        .map(|(t, k)| {
            latest = latest.max(k);
            (t, latest)
        })
        .collect();
    let mut after: Vec<Vec<Step>> = vec![Vec::new(); sends.len()];
    for (stamp, logged, step) in expects {
        let taken = by_log.partition_point(|(t, _)| *t <= logged).checked_sub(1).map(|i| by_log[i].1);
        if let Some(k) = stamp.and_then(|s| by_stamp.get(&s).copied()).or(taken) {
            after[k].push(step);
        }
    }
    let mut steps: Vec<Step> = Vec::new();
    for ((_, _, send), expected) in sends.into_iter().zip(after) {
        steps.push(send);
        steps.extend(expected);
    }
    if trim {
        let last = steps.iter().rposition(|s| matches!(s, Step::Expect { .. }));
        steps.truncate(last.map_or(steps.len(), |i| i + 1));
    }
    steps
}

/// The recorded messages on `outputs` that a replay of `inputs` expects back, in the order a
/// lockstep replay waits for them (outputs standing beside a recorded topic have none of their own).
pub fn expected_outputs(
    recording: &Recording,
    inputs: &[ReplayTopic],
    outputs: &[ReplayTopic],
    trim: bool,
) -> Vec<Replayed> {
    let expected = schedule(recording, inputs, outputs, trim).into_iter().filter_map(|step| match step {
        Step::Expect { message, output } if outputs[output].beside.is_none() => Some((message, output)),
        Step::Expect { .. } => None,
        Step::Send { .. } => None,
    });
    expected
        .map(|(message, output)| Replayed {
            topic: outputs[output].topic.name.clone(),
            info: outputs[output].info,
            log_time_nanos: recording.messages[message].log_time_nanos,
            data: recording.messages[message].data.clone(),
        })
        .collect()
}

struct Run<'b> {
    bus: &'b Bus,
    publishers: Vec<RawPublisher>,
    /// In lockstep, a subscriber of each zenoh input in a session of its own: when an input
    /// comes back through the router, the router has sent it on to the graph's nodes too.
    echoes: Vec<Option<RawSubscriber>>,
    sent_on: Vec<usize>,
    echoed: Vec<usize>,
    subscribers: Vec<(RawSubscriber, &'static TypeInfo)>,
    received: Vec<usize>,
    expected: Vec<usize>,
    outcome: ReplayOutcome,
}

impl<'b> Run<'b> {
    fn open(bus: &'b Bus, inputs: &[ReplayTopic], outputs: &[ReplayTopic]) -> Result<Self, ReplayError> {
        let subscribers = outputs
            .iter()
            .map(|o| Ok((bus.raw_subscriber(&o.topic, queue_for(bus, &o.topic))?, o.info)))
            .collect::<Result<Vec<_>, ReplayError>>()?;
        let publishers =
            inputs.iter().map(|i| bus.raw_publisher(&i.topic, i.info.hash)).collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            bus,
            echoes: inputs.iter().map(|_| None).collect(),
            sent_on: vec![0; inputs.len()],
            echoed: vec![0; inputs.len()],
            publishers,
            received: vec![0; outputs.len()],
            expected: vec![0; outputs.len()],
            subscribers,
            outcome: ReplayOutcome::default(),
        })
    }

    fn echo_from(&mut self, echo_bus: &Bus, inputs: &[ReplayTopic]) -> Result<(), ReplayError> {
        for (slot, input) in self.echoes.iter_mut().zip(inputs) {
            if input.topic.backend == graspflow_transport::Backend::Zenoh {
                *slot = Some(echo_bus.raw_subscriber(&input.topic, QueuePolicy::Queue(4096))?);
            }
        }
        Ok(())
    }

    /// Until what was sent on `input` has come back through the router (zenoh inputs in
    /// lockstep; iceoryx2 delivers into the subscribers' queues as it publishes).
    fn await_echo(&mut self, input: usize) {
        self.sent_on[input] += 1;
        let Some(echo) = self.echoes[input].as_mut() else { return };
        let deadline = Instant::now() + ECHO_LIMIT;
        while self.echoed[input] < self.sent_on[input] && Instant::now() < deadline {
            if let Ok(Some(_)) = echo.recv_timeout(Duration::from_millis(1)) {
                self.echoed[input] += 1;
            }
        }
    }

    /// Until every input has a subscriber and every output a publisher.
    fn wait_ready(&mut self, inputs: &[ReplayTopic], stop: &AtomicBool) -> Result<(), ReplayError> {
        let deadline = Instant::now() + READY_LIMIT;
        loop {
            let mut waiting = self.inputs_without_readers(inputs);
            waiting.extend(self.outputs_without_publisher());
            if waiting.is_empty() {
                // Subscriptions declared with the ports may still be on their way to the router.
                std::thread::sleep(Duration::from_millis(300));
                return Ok(());
            }
            if stop.load(Ordering::Relaxed) {
                return Err(ReplayError::Stopped);
            }
            if Instant::now() > deadline {
                return Err(ReplayError::NotReady { waiting, limit_secs: READY_LIMIT.as_secs() });
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// The inputs that not every graph node reading them is connected to yet (where the
    /// transport counts subscribers; elsewhere, those with none).
    fn inputs_without_readers(&self, inputs: &[ReplayTopic]) -> Vec<String> {
        let unread = |(p, input): &(&RawPublisher, &ReplayTopic)| match p.subscriber_count() {
            Some(count) => count < input.subscribers,
            None => !p.has_subscribers(),
        };
        self.publishers.iter().zip(inputs).filter(unread).map(|(p, _)| p.topic().to_string()).collect()
    }

    fn outputs_without_publisher(&self) -> Vec<String> {
        let listed = self.bus.list_topics(Duration::from_millis(200)).unwrap_or_default();
        self.subscribers
            .iter()
            .map(|(s, _)| s.topic().to_string())
            .filter(|topic| !listed.iter().any(|l| &l.topic == topic && l.publishers.is_none_or(|n| n > 0)))
            .map(|topic| format!("{topic} (no publisher)"))
            .collect()
    }

    /// Takes every output that has arrived, waiting until `deadline`.
    fn collect_until(&mut self, deadline: Instant) {
        loop {
            let got = self.poll();
            if Instant::now() >= deadline {
                return;
            }
            if !got {
                std::thread::sleep(POLL.min(deadline.saturating_duration_since(Instant::now())));
            }
        }
    }

    fn poll(&mut self) -> bool {
        let mut got = false;
        for (i, (subscriber, declared)) in self.subscribers.iter_mut().enumerate() {
            while let Ok(Some(sample)) = subscriber.try_recv() {
                let info = graspflow_schemas::type_info_by_hash(sample.header.type_hash).unwrap_or(declared);
                self.outcome.outputs.push(Replayed {
                    topic: subscriber.topic().to_string(),
                    info,
                    log_time_nanos: now_nanos(),
                    data: sample.payload,
                });
                self.received[i] += 1;
                got = true;
            }
        }
        got
    }

    fn expect(&mut self, output: usize, timeout: Duration) {
        self.expected[output] += 1;
        let deadline = Instant::now() + timeout;
        while self.received[output] < self.expected[output] {
            if Instant::now() >= deadline {
                let topic = self.subscribers[output].0.topic().to_string();
                self.outcome.timeouts.push(format!("{topic} #{}", self.expected[output] - 1));
                // Count it as come, so that later waits on the topic are not all late by one.
                self.received[output] += 1;
                return;
            }
            if !self.poll() {
                std::thread::sleep(POLL);
            }
        }
    }

    fn drain(&mut self) {
        let limit = Instant::now() + DRAIN_LIMIT;
        let mut quiet_since = Instant::now();
        while Instant::now() < limit && quiet_since.elapsed() < QUIET {
            if self.poll() {
                quiet_since = Instant::now();
            } else {
                std::thread::sleep(Duration::from_millis(1));
            }
        }
    }
}

fn queue_for(bus: &Bus, topic: &TopicConfig) -> QueuePolicy {
    match topic.backend {
        graspflow_transport::Backend::Zenoh => QueuePolicy::Queue(4096),
        graspflow_transport::Backend::Iceoryx2 => QueuePolicy::Queue(bus.config().iceoryx2.max_queue_depth),
    }
}
