//! One conformance suite, run against every backend: zenoh over TCP, zenoh over a unix socket,
//! zenoh peers that meet at a router and link directly (how a launcher's nodes reach each other),
//! and iceoryx2 shared memory. Each test uses its own endpoints, key prefix and service names,
//! so tests run in parallel. Waits have deadlines; no test asserts a duration.

use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::sensor_msgs::Image;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_transport::*;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

const DEADLINE: Duration = Duration::from_secs(20);
const QUIET: Duration = Duration::from_millis(300);

#[derive(Clone, Copy, Debug)]
enum Variant {
    ZenohTcp,
    ZenohUnix,
    ZenohPeersViaRouter,
    Iceoryx2,
}

/// Two buses that reach each other, as two processes of one graph would, and a fresh topic.
struct Pair {
    a: Bus,
    b: Bus,
    topic: TopicConfig,
    /// The rendezvous of [`Variant::ZenohPeersViaRouter`], kept while the pair lives.
    _router: Option<ZenohRouter>,
}

fn unique(label: &str) -> String {
    static NEXT: AtomicU32 = AtomicU32::new(0);
    format!("gf-test-{label}-{}-{}", std::process::id(), NEXT.fetch_add(1, Ordering::Relaxed))
}

fn free_tcp_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind an ephemeral port");
    listener.local_addr().expect("local address").port()
}

fn isolated_zenoh(listen: Vec<String>, connect: Vec<String>) -> ZenohConfig {
    ZenohConfig {
        mode: ZenohMode::Peer,
        listen,
        connect,
        multicast_scouting: false,
        ..ZenohConfig::default()
    }
}

fn pair(variant: Variant) -> Pair {
    let prefix = unique("bus");
    let (backend, endpoint) = match variant {
        Variant::ZenohTcp => (Backend::Zenoh, format!("tcp/127.0.0.1:{}", free_tcp_port())),
        Variant::ZenohUnix => {
            (Backend::Zenoh, format!("unixsock-stream/{}/{prefix}.sock", std::env::temp_dir().display()))
        }
        Variant::ZenohPeersViaRouter => return peers_via_router(),
        Variant::Iceoryx2 => (Backend::Iceoryx2, String::new()),
    };
    let config = |zenoh| BusConfig {
        prefix: prefix.clone(),
        zenoh,
        iceoryx2: Iceoryx2Config::default(),
        ..BusConfig::default()
    };
    let a = Bus::new(unique("a"), config(isolated_zenoh(vec![endpoint.clone()], vec![])));
    let b = Bus::new(unique("b"), config(isolated_zenoh(vec![], vec![endpoint])));
    Pair { a, b, topic: TopicConfig::new("/conformance/topic", backend), _router: None }
}

/// Two peers that listen on loopback ports of their own and connect to a router, as
/// `node_links: direct` makes a launcher's nodes.
fn peers_via_router() -> Pair {
    let rendezvous = format!("tcp/127.0.0.1:{}", free_tcp_port());
    let router = ZenohRouter::start(&isolated_zenoh(vec![rendezvous.clone()], vec![])).expect("router");
    let prefix = unique("bus");
    let bus = |name| {
        let zenoh = isolated_zenoh(vec!["tcp/127.0.0.1:0".into()], vec![rendezvous.clone()]);
        Bus::new(
            unique(name),
            BusConfig {
                prefix: prefix.clone(),
                zenoh,
                iceoryx2: Iceoryx2Config::default(),
                ..BusConfig::default()
            },
        )
    };
    let (a, b) = (bus("a"), bus("b"));
    Pair { a, b, topic: TopicConfig::new("/conformance/topic", Backend::Zenoh), _router: Some(router) }
}

fn header(n: i32) -> Header {
    Header::new(Time { sec: n, nanosec: 0 }, "data")
}

fn probe() -> Header {
    Header::new(Time::default(), "probe")
}

/// Publishes probes until every subscriber has one, then drains them: discovery is done.
fn connect(publisher: &Publisher<Header>, subscribers: &mut [&mut Subscriber<Header>]) {
    let deadline = Instant::now() + DEADLINE;
    for subscriber in subscribers.iter_mut() {
        loop {
            assert!(Instant::now() < deadline, "no probe reached {} within {DEADLINE:?}", subscriber.topic());
            publisher.publish(&probe()).expect("publish probe");
            if subscriber.recv_timeout(Duration::from_millis(20)).expect("probe").is_some() {
                break;
            }
        }
    }
    std::thread::sleep(QUIET);
    for subscriber in subscribers.iter_mut() {
        while subscriber.recv_timeout(QUIET).expect("drain").is_some() {}
    }
}

/// Receives until `n` data messages came, failing on any error or at the deadline.
fn receive_n(subscriber: &mut Subscriber<Header>, n: usize) -> Vec<i32> {
    let deadline = Instant::now() + DEADLINE;
    let mut got = Vec::new();
    while got.len() < n {
        assert!(Instant::now() < deadline, "only {} of {n} messages arrived: {got:?}", got.len());
        if let Some(message) = subscriber.recv_timeout(Duration::from_millis(50)).expect("receive") {
            assert_eq!(message.frame_id, "data");
            got.push(message.stamp.sec);
        }
    }
    got
}

fn delivers_every_message_in_order(variant: Variant) {
    let p = pair(variant);
    let publisher = p.a.publisher::<Header>(&p.topic).expect("publisher");
    let mut subscriber = p.b.subscriber::<Header>(&p.topic, QueuePolicy::Queue(1024)).expect("subscriber");
    connect(&publisher, &mut [&mut subscriber]);
    let n = 500;
    let expected: Vec<i32> = (0..n).collect();
    let mut got = Vec::new();
    for i in 0..n {
        publisher.publish(&header(i)).expect("publish");
        while let Some(message) = subscriber.try_recv().expect("receive") {
            got.push(message.stamp.sec);
        }
    }
    got.extend(receive_n(&mut subscriber, expected.len() - got.len()));
    assert_eq!(got, expected);
    assert_eq!(subscriber.stats().dropped, 0);
}

fn every_subscriber_gets_everything(variant: Variant) {
    let p = pair(variant);
    let publisher = p.a.publisher::<Header>(&p.topic).expect("publisher");
    let mut subs: Vec<Subscriber<Header>> = (0..3)
        .map(|i| {
            let bus = if i == 0 { &p.a } else { &p.b };
            bus.subscriber::<Header>(&p.topic, QueuePolicy::Queue(32)).expect("subscriber")
        })
        .collect();
    connect(&publisher, &mut subs.iter_mut().collect::<Vec<_>>());
    for i in 0..30 {
        publisher.publish(&header(i)).expect("publish");
    }
    for subscriber in &mut subs {
        assert_eq!(receive_n(subscriber, 30), (0..30).collect::<Vec<_>>());
    }
}

fn a_late_subscriber_gets_what_follows(variant: Variant) {
    let p = pair(variant);
    let publisher = p.a.publisher::<Header>(&p.topic).expect("publisher");
    for i in 0..10 {
        publisher.publish(&header(-1 - i)).expect("publish before anyone listens");
    }
    let mut late = p.b.subscriber::<Header>(&p.topic, QueuePolicy::Queue(64)).expect("subscriber");
    connect(&publisher, &mut [&mut late]);
    for i in 0..20 {
        publisher.publish(&header(i)).expect("publish");
    }
    assert_eq!(receive_n(&mut late, 20), (0..20).collect::<Vec<_>>());
}

fn a_publisher_may_go_away_and_come_back(variant: Variant) {
    let p = pair(variant);
    let mut subscriber = p.b.subscriber::<Header>(&p.topic, QueuePolicy::Queue(64)).expect("subscriber");
    let first = p.a.publisher::<Header>(&p.topic).expect("publisher");
    connect(&first, &mut [&mut subscriber]);
    first.publish(&header(1)).expect("publish");
    assert_eq!(receive_n(&mut subscriber, 1), [1]);
    drop(first);
    assert!(subscriber.recv_timeout(QUIET).expect("silence is not an error").is_none());
    let second = p.a.publisher::<Header>(&p.topic).expect("second publisher");
    connect(&second, &mut [&mut subscriber]);
    second.publish(&header(2)).expect("publish");
    assert_eq!(receive_n(&mut subscriber, 1), [2]);
    assert_eq!(subscriber.stats().dropped, 0, "a new publisher is not a gap");
}

fn bad_samples_are_errors_and_the_subscriber_goes_on(variant: Variant) {
    let p = pair(variant);
    let publisher = p.a.publisher::<Header>(&p.topic).expect("publisher");
    let garbage = p.a.raw_publisher(&p.topic, Header::type_hash()).expect("raw publisher");
    let wrong = p.a.publisher::<Image>(&p.topic).expect("publisher of another type");
    let mut subscriber = p.b.subscriber::<Header>(&p.topic, QueuePolicy::Queue(64)).expect("subscriber");
    connect(&publisher, &mut [&mut subscriber]);

    garbage.publish_bytes(vec![0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, 9]).expect("publish garbage");
    let err = next_error(&mut subscriber);
    assert!(matches!(err, ReceiveError::Malformed { .. }), "{err}");
    assert!(err.to_string().contains("/conformance/topic"), "{err}");

    wrong.publish(&Image::rgb8(probe(), 2, 2)).expect("publish image");
    let err = next_error(&mut subscriber);
    assert!(matches!(err, ReceiveError::WrongType { expected: "std_msgs/msg/Header", .. }), "{err}");

    publisher.publish(&header(7)).expect("publish");
    assert_eq!(receive_n(&mut subscriber, 1), [7]);
    let stats = subscriber.stats();
    assert_eq!((stats.malformed, stats.wrong_type), (1, 1), "{stats:?}");
}

fn next_error(subscriber: &mut Subscriber<Header>) -> ReceiveError {
    let deadline = Instant::now() + DEADLINE;
    loop {
        assert!(Instant::now() < deadline, "no error arrived");
        match subscriber.recv_timeout(Duration::from_millis(50)) {
            Err(err) => return err,
            Ok(Some(message)) => panic!("expected an error, got {message:?}"),
            Ok(None) => {}
        }
    }
}

fn oversized_payloads_are_refused_on_both_ends(variant: Variant) {
    let p = pair(variant);
    let small = p.topic.clone().with_max_payload_bytes(64);
    let strict = p.a.publisher::<Header>(&small).expect("publisher");
    let big = Header::new(Time::default(), "x".repeat(100));
    let err = strict.publish(&big).expect_err("over the limit");
    assert!(matches!(err, PublishError::Oversized { max: 64, .. }), "{err}");

    let lax = p.a.publisher::<Header>(&p.topic).expect("publisher");
    let mut subscriber = p.b.subscriber::<Header>(&small, QueuePolicy::Queue(8)).expect("subscriber");
    connect(&lax, &mut [&mut subscriber]);
    lax.publish(&big).expect("publish");
    let err = next_error(&mut subscriber);
    assert!(matches!(err, ReceiveError::Oversized { max: 64, .. }), "{err}");
    lax.publish(&header(3)).expect("publish");
    assert_eq!(receive_n(&mut subscriber, 1), [3]);
    assert_eq!(subscriber.stats().oversized, 1);
}

fn overflow_drops_the_oldest_and_counts_it(variant: Variant) {
    let p = pair(variant);
    let publisher = p.a.publisher::<Header>(&p.topic).expect("publisher");
    let mut subscriber = p.b.subscriber::<Header>(&p.topic, QueuePolicy::Queue(4)).expect("subscriber");
    connect(&publisher, &mut [&mut subscriber]);
    for i in 0..20 {
        publisher.publish(&header(i)).expect("publish");
    }
    std::thread::sleep(QUIET);
    let mut got = Vec::new();
    while let Some(message) = subscriber.recv_timeout(QUIET).expect("receive") {
        got.push(message.stamp.sec);
    }
    assert_eq!(got.last(), Some(&19), "the newest survives: {got:?}");
    assert!(got.len() < 20, "a queue of 4 cannot hold 20: {got:?}");
    assert_eq!(subscriber.stats().dropped, 20 - got.len() as u64, "{:?}", subscriber.stats());
}

fn keep_latest_hands_out_the_newest(variant: Variant) {
    let p = pair(variant);
    let publisher = p.a.publisher::<Header>(&p.topic).expect("publisher");
    let mut subscriber = p.b.subscriber::<Header>(&p.topic, QueuePolicy::KeepLatest).expect("subscriber");
    connect(&publisher, &mut [&mut subscriber]);
    for i in 0..30 {
        publisher.publish(&header(i)).expect("publish");
    }
    std::thread::sleep(QUIET);
    let newest = subscriber.recv_timeout(DEADLINE).expect("receive").expect("a message");
    assert_eq!(newest.stamp.sec, 29);
    assert_eq!(subscriber.stats().dropped, 29);
}

fn frames_cross_intact(variant: Variant) {
    let p = pair(variant);
    let topic = TopicConfig::new("/conformance/frames", p.topic.backend);
    let publisher = p.a.publisher::<Image>(&topic).expect("publisher");
    let mut subscriber = p.b.subscriber::<Image>(&topic, QueuePolicy::Queue(4)).expect("subscriber");
    let mut frame = Image::rgb8(probe(), 320, 240);
    let deadline = Instant::now() + DEADLINE;
    let received = loop {
        assert!(Instant::now() < deadline, "no frame arrived");
        frame.data.iter_mut().enumerate().for_each(|(i, px)| *px = (i % 253) as u8);
        publisher.publish(&frame).expect("publish frame");
        if let Some(image) = subscriber.recv_timeout(Duration::from_millis(50)).expect("receive") {
            break image;
        }
    };
    assert_eq!(received, frame);
}

/// A wait over two subscribers, one of them silent, ends when the other gets a sample from
/// another thread, well before its deadline; the sample is then there to take.
fn an_input_wait_ends_when_any_input_has_a_sample(variant: Variant) {
    let p = pair(variant);
    let publisher = p.a.publisher::<Header>(&p.topic).expect("publisher");
    let mut subscriber = p.b.subscriber::<Header>(&p.topic, QueuePolicy::Queue(16)).expect("subscriber");
    let silent_topic = TopicConfig::new("/conformance/silent", p.topic.backend);
    let silent = p.b.subscriber::<Header>(&silent_topic, QueuePolicy::Queue(16)).expect("silent subscriber");
    connect(&publisher, &mut [&mut subscriber]);
    let mut wait = InputWait::new().expect("an input wait");
    wait.watch(silent.raw());
    wait.watch(subscriber.raw());
    let sender = std::thread::spawn(move || {
        std::thread::sleep(QUIET);
        publisher.publish(&header(7)).expect("publish");
        publisher
    });
    let deadline = Instant::now() + DEADLINE;
    wait.wait(deadline);
    assert!(Instant::now() < deadline, "the wait ran to its deadline: the sample did not end it");
    let publisher = sender.join().expect("the publishing thread");
    assert_eq!(subscriber.try_recv().expect("receive").map(|m| m.stamp.sec), Some(7));
    drop(publisher);
}

macro_rules! conformance {
    ($($variant:ident),*) => {$(
        #[allow(non_snake_case)]
        mod $variant {
            use super::*;
            #[test] fn delivers_every_message_in_order() { super::delivers_every_message_in_order(Variant::$variant) }
            #[test] fn every_subscriber_gets_everything() { super::every_subscriber_gets_everything(Variant::$variant) }
            #[test] fn a_late_subscriber_gets_what_follows() { super::a_late_subscriber_gets_what_follows(Variant::$variant) }
            #[test] fn a_publisher_may_go_away_and_come_back() { super::a_publisher_may_go_away_and_come_back(Variant::$variant) }
            #[test] fn bad_samples_are_errors() { super::bad_samples_are_errors_and_the_subscriber_goes_on(Variant::$variant) }
            #[test] fn oversized_payloads_are_refused() { super::oversized_payloads_are_refused_on_both_ends(Variant::$variant) }
            #[test] fn overflow_drops_the_oldest() { super::overflow_drops_the_oldest_and_counts_it(Variant::$variant) }
            #[test] fn keep_latest_hands_out_the_newest() { super::keep_latest_hands_out_the_newest(Variant::$variant) }
            #[test] fn frames_cross_intact() { super::frames_cross_intact(Variant::$variant) }
            #[test] fn an_input_wait_ends_when_any_input_has_a_sample() { super::an_input_wait_ends_when_any_input_has_a_sample(Variant::$variant) }
        }
    )*};
}

conformance!(ZenohTcp, ZenohUnix, ZenohPeersViaRouter, Iceoryx2);

#[test]
fn a_taken_port_names_the_topic_and_the_backend() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    let endpoint = format!("tcp/{}", taken.local_addr().expect("address"));
    let config = BusConfig {
        prefix: unique("port"),
        zenoh: isolated_zenoh(vec![endpoint.clone()], vec![]),
        ..Default::default()
    };
    let bus = Bus::new(unique("taken"), config);
    let err = bus
        .publisher::<Header>(&TopicConfig::new("/camera/image", Backend::Zenoh))
        .expect_err("port is taken");
    let text =
        format!("{err}: {}", std::error::Error::source(&err).map(|s| s.to_string()).unwrap_or_default());
    assert!(text.contains("/camera/image") && text.contains("zenoh") && text.contains(&endpoint), "{text}");
}

#[test]
fn exhausted_iceoryx2_capacity_names_the_topic() {
    let iceoryx2 = Iceoryx2Config { max_publishers: 1, ..Default::default() };
    let bus = Bus::new(unique("cap"), BusConfig { prefix: unique("cap"), iceoryx2, ..Default::default() });
    let topic = TopicConfig::new("/camera/image", Backend::Iceoryx2);
    let _first = bus.publisher::<Image>(&topic).expect("first publisher");
    let err = bus.publisher::<Image>(&topic).expect_err("only one publisher fits");
    let text = err.to_string();
    assert!(text.contains("/camera/image") && text.contains("iceoryx2"), "{text}");
}

#[test]
fn a_foreign_zenoh_sample_without_header_is_counted() {
    use zenoh::Wait;
    let p = pair(Variant::ZenohTcp);
    let publisher = p.a.publisher::<Header>(&p.topic).expect("publisher");
    let mut subscriber = p.b.subscriber::<Header>(&p.topic, QueuePolicy::Queue(8)).expect("subscriber");
    connect(&publisher, &mut [&mut subscriber]);
    let endpoint = p.b.config().zenoh.connect.clone();
    let foreign = zenoh::open({
        let mut config = zenoh::Config::default();
        config
            .insert_json5("connect/endpoints", &serde_json::to_string(&endpoint).expect("json"))
            .expect("connect");
        config.insert_json5("scouting/multicast/enabled", "false").expect("scouting");
        config
    })
    .wait()
    .expect("foreign session");
    let key = p.topic.address(&p.a.config().prefix);
    let deadline = Instant::now() + DEADLINE;
    loop {
        assert!(Instant::now() < deadline, "the foreign sample never arrived");
        foreign.put(key.clone(), vec![1u8, 2, 3]).wait().expect("foreign put");
        if let Err(err) = subscriber.recv_timeout(Duration::from_millis(50)) {
            assert!(matches!(err, ReceiveError::MissingHeader { .. }), "{err}");
            break;
        }
    }
    assert!(subscriber.stats().wrong_type >= 1);
}

#[test]
fn a_latched_subscriber_starts_with_the_latchs_last_sample() {
    let p = pair(Variant::ZenohTcp);
    let latch = p.a.latch(&p.topic).expect("latch");
    let publisher = p.b.publisher::<Header>(&p.topic).expect("publisher");
    let deadline = Instant::now() + DEADLINE;
    while !latch.holds() {
        assert!(Instant::now() < deadline, "the latch never got a sample");
        publisher.publish(&header(7)).expect("publish");
        std::thread::sleep(Duration::from_millis(20));
    }
    let latched = p.topic.clone().latched(true);
    let mut late = p.b.subscriber::<Header>(&latched, QueuePolicy::Queue(8)).expect("latched subscriber");
    assert_eq!(receive_n(&mut late, 1), [7], "the latch's sample comes first");
    let mut plain = p.b.subscriber::<Header>(&p.topic, QueuePolicy::Queue(8)).expect("subscriber");
    assert!(plain.recv_timeout(QUIET).expect("receive").is_none(), "a plain late subscriber gets nothing");
}

#[test]
fn a_latched_subscriber_without_a_latch_starts_empty() {
    let p = pair(Variant::ZenohTcp);
    let latched = p.topic.clone().latched(true);
    let mut subscriber = p.b.subscriber::<Header>(&latched, QueuePolicy::Queue(8)).expect("subscriber");
    assert!(subscriber.recv_timeout(QUIET).expect("receive").is_none());
}
