//! The graph builder: what `run`'s taps, links and host and `replay`'s cut do to a pipeline.

use graspflow_launch::provenance::{DefaultModel, Provenance};
use graspflow_launch::replay::{Replay, StandIn};
use graspflow_launch::taps::{Record, View};
use graspflow_launch::{BuildError, GraphBuilder, Links};
use graspflow_sdk::{ParamInfo, ParamKind, Ports, ProgramInfo, Trigger};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Stand-ins for the recorder and viewer programs: only their declarations matter here.
const RECORDER: ProgramInfo = ProgramInfo {
    name: "recorder",
    summary: "records its inputs",
    params: &[
        ParamInfo::new("output", ParamKind::String, "the file"),
        ParamInfo::new("metadata", ParamKind::Any, "string pairs"),
    ],
    inputs: Ports::Any,
    outputs: Ports::Fixed(&[]),
    trigger: Trigger::Inputs,
};
const VIEWER: ProgramInfo = ProgramInfo {
    name: "viewer",
    summary: "serves its inputs",
    params: &[ParamInfo::new("address", ParamKind::String, "HOST:PORT")],
    inputs: Ports::Any,
    outputs: Ports::Fixed(&[]),
    trigger: Trigger::Inputs,
};

fn catalog() -> Vec<ProgramInfo> {
    vec![graspflow_echo::PROGRAM, graspflow_counter::PROGRAM, graspflow_sink::PROGRAM, RECORDER, VIEWER]
}

fn chain() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/valid-chain.yaml")
}

fn builder() -> GraphBuilder {
    GraphBuilder::from_file(&chain(), &["source.count=3".into()], &catalog()).expect("valid")
}

fn record(topics: &[&str]) -> Record {
    let provenance = Provenance {
        version: "0.0.0-test".into(),
        default_model: Some(DefaultModel { dir: "no-such-model".into(), programs: vec!["echo".into()] }),
    };
    let topics = topics.iter().map(|t| t.to_string()).collect();
    Record { program: "recorder".into(), file: "out.mcap".into(), topics, provenance }
}

fn replay(stand_in: StandIn, shadow: &[&str]) -> Replay {
    Replay {
        recorded: BTreeSet::from(["/count".to_string()]),
        stand_in,
        shadow: shadow.iter().map(|s| s.to_string()).collect(),
        topics: Vec::new(),
    }
}

#[test]
fn taps_start_first_on_the_asked_host_and_read_their_topics() {
    let view = View { program: "viewer".into(), address: "127.0.0.1:8765".into() };
    let plan = builder().record(Some(record(&["/count"]))).view(Some(view)).host(Some("robot".into()));
    let plan = plan.build().expect("builds");
    let ids: Vec<&str> = plan.graph.nodes.iter().map(|n| n.id.as_str()).collect();
    assert_eq!(ids, ["viewer", "recorder", "source", "relay", "sink"]);
    let recorder = &plan.graph.nodes[1];
    assert!(recorder.starts_first && recorder.host.as_deref() == Some("robot"), "{recorder:?}");
    assert_eq!(recorder.inputs.keys().collect::<Vec<_>>(), ["count"]);
    let output = recorder.params["output"].as_str().expect("a path");
    assert!(Path::new(output).is_absolute() && output.ends_with("out.mcap"), "{output}");
    let metadata = &recorder.params["metadata"];
    assert_eq!(metadata["graspflow_version"], "0.0.0-test");
    assert!(metadata["model.relay"].as_str().is_some_and(|m| m.starts_with("no-such-model")), "{metadata}");
    assert_eq!(plan.graph.topics["/count"].subscribers, ["relay", "recorder", "viewer"]);
    assert_eq!(plan.host.as_deref(), Some("robot"));
    assert_eq!(plan.overrides, ["source.count=3"]);
}

#[test]
fn a_tap_of_a_topic_the_pipeline_lacks_names_the_topic_and_the_file() {
    let err = builder().record(Some(record(&["/nope"]))).build().expect_err("no such topic").to_string();
    assert!(err.contains("topic \"/nope\"") && err.contains("valid-chain.yaml"), "{err}");
}

#[test]
fn a_tap_program_must_be_in_the_catalogue_and_take_what_it_is_given() {
    let mut unknown = record(&[]);
    unknown.program = "rosbag".into();
    let err = builder().record(Some(unknown)).build().expect_err("unknown program").to_string();
    assert!(err.contains("recorder program \"rosbag\""), "{err}");
    let view = View { program: "recorder".into(), address: "127.0.0.1:1".into() };
    let err = builder().view(Some(view)).build().expect_err("no address").to_string();
    assert!(err.contains("declares no parameter \"address\""), "{err}");
}

#[test]
fn links_replace_the_files_endpoints_and_certificates() {
    let links = Links {
        listen: Some("tcp/127.0.0.1:7447".into()),
        connect: vec!["tcp/10.0.0.2:7447".into()],
        certs: Some("certs".into()),
    };
    let plan = builder().links(links).build().expect("builds");
    let zenoh = &plan.graph.bus.zenoh;
    assert_eq!(
        (zenoh.listen.as_slice(), zenoh.connect.as_slice()),
        (["tcp/127.0.0.1:7447".to_string()].as_slice(), ["tcp/10.0.0.2:7447".to_string()].as_slice())
    );
    assert_eq!(zenoh.tls.as_ref().map(|tls| tls.dir.as_path()), Some(Path::new("certs")));
}

#[test]
fn a_replay_runs_the_kept_nodes_apart_fed_by_the_recording() {
    let plan = builder().replay(replay(StandIn::Keep(vec!["relay".into()]), &[])).build().expect("builds");
    let ids: Vec<&str> = plan.graph.nodes.iter().map(|n| n.id.as_str()).collect();
    assert_eq!(ids, ["relay"]);
    assert_eq!(plan.graph.name, "chain-replay");
    assert!(plan.graph.bus.prefix.starts_with("fixture-chain-replay-"), "{}", plan.graph.bus.prefix);
    let topics = plan.replay.expect("replay topics");
    let names =
        |t: &[graspflow_recording::ReplayTopic]| t.iter().map(|t| t.topic.name.clone()).collect::<Vec<_>>();
    assert_eq!(
        (names(&topics.inputs), names(&topics.outputs)),
        (vec!["/count".to_string()], vec!["/relayed".to_string()])
    );
    assert_eq!(plan.graph.topics["/count"].publisher, None, "the replay publishes it");
}

#[test]
fn a_replay_that_names_no_node_says_which_it_could_stand_in_for() {
    let err = builder().replay(replay(StandIn::Unsaid, &[])).build().expect_err("unsaid");
    match err {
        BuildError::NoStandIn { reactive, clocked, .. } => {
            assert_eq!((reactive, clocked), (vec!["relay".to_string()], Vec::<String>::new()));
        }
        other => panic!("{other}"),
    }
    let err = builder().replay(replay(StandIn::Replace(vec!["camera".into()]), &[])).build();
    let err = err.expect_err("no such node").to_string();
    assert!(err.contains("node \"camera\" is not in pipeline") && err.contains("valid-chain.yaml"), "{err}");
}

#[test]
fn a_shadow_copies_the_kept_nodes_with_its_overrides() {
    let shadow = replay(StandIn::Keep(vec!["relay".into()]), &["relay.count=1"]);
    let plan = builder().replay(shadow).build().expect("builds");
    let copy = plan.graph.nodes.iter().find(|n| n.id == "relay-shadow").expect("the copy");
    assert_eq!(copy.params["count"], 1);
    assert_eq!(copy.outputs["x"].topic, "/shadow/relayed");
    let topics = plan.replay.expect("replay topics");
    assert_eq!(topics.shadow_pairs, [("/relayed".to_string(), "/shadow/relayed".to_string())]);
    for (shadow, said) in
        [("source.count=1", "is not kept"), ("relay.rate=1", "declares no parameter \"rate\"")]
    {
        let err = builder().replay(replay(StandIn::Keep(vec!["relay".into()]), &[shadow])).build();
        let err = err.expect_err(shadow).to_string();
        assert!(err.contains(said), "{shadow}: {err}");
    }
}
