//! Fixture files: every `valid-*.yaml` loads; every `invalid-*.yaml` fails with the message
//! (and `line:column`) its first line announces after `# expect: `.

use graspflow_launch::latches::latched_here;
use graspflow_launch::{load, Executable, RestartPolicy};
use graspflow_sdk::ProgramInfo;
use std::path::{Path, PathBuf};

fn catalog() -> Vec<ProgramInfo> {
    vec![graspflow_echo::PROGRAM, graspflow_counter::PROGRAM, graspflow_sink::PROGRAM]
}

fn fixtures(prefix: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("fixtures dir")
        .map(|entry| entry.expect("entry").path())
        .filter(|path| path.file_name().is_some_and(|n| n.to_string_lossy().starts_with(prefix)))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no {prefix}* fixtures");
    files
}

#[test]
fn valid_fixtures_load() {
    for file in fixtures("valid-") {
        if let Err(err) = load(&file, &[], &catalog()) {
            panic!("{err}");
        }
    }
}

#[test]
fn invalid_fixtures_fail_with_their_message() {
    let mut failures = Vec::new();
    for file in fixtures("invalid-") {
        let text = std::fs::read_to_string(&file).expect("read");
        let expected =
            text.lines().next().and_then(|l| l.strip_prefix("# expect: ")).expect("# expect: line");
        let err = load(&file, &[], &catalog()).expect_err(&file.display().to_string()).to_string();
        if !err.contains(expected) || !err.starts_with(&file.display().to_string()) {
            failures.push(format!("{}:\n  expected {expected:?}\n  got      {err:?}", file.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_chain_is_wired_with_inferred_types_and_policies() {
    let file = fixtures("valid-chain").remove(0);
    let graph = load(&file, &["source.count=3".into()], &catalog()).expect("valid");
    assert_eq!(graph.name, "chain");
    let relay = graph.nodes.iter().find(|n| n.id == "relay").expect("relay");
    assert_eq!(relay.inputs["x"].msg_type, "std_msgs/msg/Header", "inferred from the counter");
    assert_eq!(relay.restart.policy, RestartPolicy::OnFailure);
    assert_eq!(relay.executable, Executable::Builtin("echo".into()));
    assert_eq!(graph.topics["/relayed"].backend, graspflow_transport::Backend::Iceoryx2);
    assert_eq!(graph.topics["/relayed"].subscribers, ["sink"]);
    let source = graph.nodes.iter().find(|n| n.id == "source").expect("source");
    assert_eq!(source.params["count"], 3, "--set overrides the file");
    assert!(source.is_source() && !relay.is_source());
}

#[test]
fn overrides_of_unknown_nodes_or_bad_params_are_errors() {
    let file = fixtures("valid-chain").remove(0);
    let err = load(&file, &["camera.rate=3".into()], &catalog()).expect_err("no such node").to_string();
    assert!(err.contains("no node \"camera\""), "{err}");
    let err = load(&file, &["source.rate_hz=0".into()], &catalog()).expect_err("rate 0").to_string();
    assert!(err.contains("rate_hz must be a number greater than 0"), "{err}");
}

#[test]
fn hosts_select_their_nodes() {
    let file = fixtures("valid-external").remove(0);
    let graph = load(&file, &[], &catalog()).expect("valid");
    assert_eq!(graph.nodes_on(Some("robot")).count(), 1);
    assert_eq!(graph.nodes_on(Some("laptop")).count(), 0);
    assert_eq!(graph.nodes_on(None).count(), 1);
}

#[test]
fn the_committed_json_schema_is_current() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../pipelines/pipeline.schema.json");
    let current = graspflow_launch::json_schema();
    let on_disk = std::fs::read_to_string(&committed).unwrap_or_default();
    assert!(
        on_disk == current,
        "pipelines/pipeline.schema.json is stale: regenerate it with `graspflow schema > pipelines/pipeline.schema.json`"
    );
}

#[test]
fn auto_topics_take_shared_memory_only_where_it_reaches_every_reader() {
    use graspflow_transport::Backend::{Iceoryx2, Zenoh};
    let file = fixtures("valid-auto-backends").remove(0);
    let graph = load(&file, &[], &catalog()).expect("valid");
    let backend = |topic: &str| graph.topics[topic].backend;
    assert_eq!(backend("/same_host"), Iceoryx2, "publisher and reader on host robot");
    assert_eq!(backend("/to_workstation"), Zenoh, "read on another host");
    assert_eq!(backend("/from_outside"), Zenoh, "fed from outside the graph");
    assert_eq!(backend("/crowded"), Zenoh, "3 readers and 3 taps exceed max_subscribers 5");
    assert_eq!(backend("/told"), Zenoh, "the file says zenoh");
    let detector = graph.nodes.iter().find(|n| n.id == "detector").expect("detector");
    assert_eq!(
        (detector.inputs["x"].backend, detector.outputs["x"].backend),
        (Iceoryx2, Zenoh),
        "ports follow"
    );
}

#[test]
fn latched_topics_take_zenoh_and_the_launcher_of_each_reading_host_holds_them() {
    let file = fixtures("valid-latched").remove(0);
    let graph = load(&file, &[], &catalog()).expect("valid");
    for topic in ["/count", "/stop"] {
        assert!(graph.topics[topic].latched, "{topic}");
        assert_eq!(
            graph.topics[topic].backend,
            graspflow_transport::Backend::Zenoh,
            "{topic}: latches are zenoh's"
        );
    }
    let sink = graph.nodes.iter().find(|n| n.id == "sink").expect("sink");
    assert!(sink.inputs["in"].topic_config().latched, "the subscriber asks the latch");
    assert_eq!(latched_here(&graph, Some("robot")), ["/count"]);
    assert_eq!(latched_here(&graph, Some("workstation")), ["/stop"]);
    let rules = graspflow_launch::acl::rules(&graph, "workstation", None).to_string();
    assert!(rules.contains(r#""id":"node-relay-asks""#), "{rules}");
    assert!(rules.contains(r#""id":"latch-answers""#) && rules.contains("stop/@latch"), "{rules}");
}
