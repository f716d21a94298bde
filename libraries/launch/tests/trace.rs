//! The hop trace's stages from hand-made batches: a chain walked back from its end, the end
//! topic's hops, a chain across two clocks left out, and damaged batches read without a panic.

use graspflow_launch::trace::{StageKind, StageTable};
use graspflow_schemas::graspflow_msgs::{TraceEvents, TRACE_PUBLISHED, TRACE_RECEIVED};

/// One node's batch of (topic, stamp, kind, monotonic micros) on `clock`.
fn batch(node: &str, clock: &str, events: &[(&str, i64, u8, i64)]) -> TraceEvents {
    TraceEvents {
        node: node.into(),
        clock_id: clock.into(),
        topics: events.iter().map(|e| e.0.to_string()).collect(),
        stamp_nanos: events.iter().map(|e| e.1).collect(),
        kinds: events.iter().map(|e| e.2).collect(),
        monotonic_nanos: events.iter().map(|e| e.3 * 1000).collect(),
    }
}

/// camera -> detector -> generator -> executor, one frame stamped `stamp`, starting at `t` µs;
/// the detector also saw an earlier frame (stamp 1) that went nowhere.
fn chain(stamp: i64, t: i64, clock_of_generator: &str) -> Vec<TraceEvents> {
    let (r, p) = (TRACE_RECEIVED, TRACE_PUBLISHED);
    vec![
        batch("camera", "boot-a", &[("/camera/image", stamp, p, t)]),
        batch(
            "detector",
            "boot-a",
            &[
                ("/camera/image", 1, r, t - 50),
                ("/camera/image", stamp, r, t + 100),
                ("/marker", stamp, p, t + 160),
            ],
        ),
        batch(
            "generator",
            clock_of_generator,
            &[("/marker", stamp, r, t + 400), ("/trajectory", stamp, p, t + 450)],
        ),
        batch(
            "executor",
            "boot-a",
            &[("/trajectory", stamp, r, t + 1450), ("/joint_commands", stamp, p, t + 1500)],
        ),
    ]
}

fn ms(table: &StageTable, name: &str) -> Vec<f64> {
    let stage =
        table.stages.iter().find(|s| s.name == name).unwrap_or_else(|| panic!("no stage {name}: {table:?}"));
    stage.samples_ms.iter().map(|v| (v * 1000.0).round() / 1000.0).collect()
}

#[test]
fn a_chain_is_walked_back_from_its_end_by_the_frames_stamp() {
    let mut batches = chain(7, 10_000, "boot-a");
    batches.extend(chain(8, 20_000, "boot-a"));
    let table = StageTable::from_batches(&batches, "/trajectory");
    assert_eq!((table.frames, table.across_clocks), (2, 0));
    let names: Vec<&str> = table.stages.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "camera to detector",
            "in detector",
            "detector to generator",
            "in generator",
            "generator to executor",
            "total: camera to /trajectory"
        ]
    );
    assert_eq!(ms(&table, "camera to detector"), [0.1, 0.1]);
    assert_eq!(ms(&table, "in detector"), [0.06, 0.06]);
    assert_eq!(ms(&table, "detector to generator"), [0.24, 0.24]);
    assert_eq!(ms(&table, "in generator"), [0.05, 0.05]);
    assert_eq!(ms(&table, "generator to executor"), [1.0, 1.0]);
    assert_eq!(ms(&table, "total: camera to /trajectory"), [0.45, 0.45]);
    assert_eq!(table.stages[1].kind, StageKind::Node);
    assert_eq!(table.stages[2].topic.as_deref(), Some("/marker"));
    let json = table.to_json();
    assert_eq!(json["in generator"]["order"], 3);
    assert_eq!(json["in generator"]["samples"], 2);
    assert!((json["generator to executor"]["p99"].as_f64().expect("p99") - 1.0).abs() < 1e-9);
    assert!(table.render().contains("frames traced to /trajectory: 2"));
}

#[test]
fn a_chain_on_to_the_first_motion_command_adds_the_executor_and_its_total() {
    let mut batches = chain(7, 10_000, "boot-a");
    batches.extend(chain(8, 20_000, "boot-a"));
    let table = StageTable::from_batches(&batches, graspflow_launch::trace::MOTION_END_TOPIC);
    assert_eq!(table.frames, 2);
    let names: Vec<&str> = table.stages.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names[4..], ["generator to executor", "in executor", "total: camera to /joint_commands"]);
    assert_eq!(ms(&table, "in executor"), [0.05, 0.05]);
    let total = table.total().expect("a total");
    assert_eq!(
        total.samples_ms.iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
        [1.5, 1.5]
    );
    assert!(StageTable::from_batches(&batches, "/nowhere").total().is_none());
}

#[test]
fn a_chain_across_two_clocks_is_counted_and_left_out() {
    let mut batches = chain(7, 10_000, "boot-b");
    batches.extend(chain(8, 20_000, "boot-a"));
    let table = StageTable::from_batches(&batches, "/trajectory");
    assert_eq!((table.frames, table.across_clocks), (1, 1));
    assert_eq!(ms(&table, "in detector"), [0.06]);
}

#[test]
fn another_end_topic_and_damaged_batches_give_what_they_hold() {
    let batches = chain(7, 10_000, "boot-a");
    let to_marker = StageTable::from_batches(&batches, "/marker");
    assert_eq!(to_marker.frames, 1);
    assert_eq!(ms(&to_marker, "detector to generator"), [0.24]);
    assert_eq!(StageTable::from_batches(&batches, "/nowhere").frames, 0);
    let mut short = batches.clone();
    short[1].kinds.truncate(1);
    short[2].monotonic_nanos.clear();
    let table = StageTable::from_batches(&short, "/trajectory");
    assert_eq!(table.frames, 0, "the generator's events are gone, so no chain ends: {table:?}");
}
