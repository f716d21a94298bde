//! Writing and reading recordings, damaged ones included: every kind of damage is a clear error
//! or a partial read that says what was lost, never a panic.

use graspflow_recording::{check_schema, recover, Info, OpenError, Recording, RecordingWriter, SchemaError};
use graspflow_schemas::graspflow_msgs::ArmChoice;
use graspflow_schemas::sensor_msgs::Image;
use graspflow_schemas::std_msgs::{Bool, Header};
use graspflow_schemas::{builtin_interfaces::Time, type_info, Message};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gf-test-recording-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn choice(n: u32) -> ArmChoice {
    ArmChoice {
        header: Header { stamp: Time { sec: 100 + n as i32, nanosec: n }, frame_id: "camera".into() },
        arm: (n % 2) as u8,
        cx: f64::from(n),
        ..Default::default()
    }
}

fn image(n: u32) -> Image {
    // Sensor noise, so that chunks are about as large as a camera's.
    let mut state = 0x2545_f491_4f6c_dd1du64 ^ u64::from(n);
    let data = (0..320 * 240 * 3)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 56) as u8
        })
        .collect();
    Image {
        header: Header { stamp: Time { sec: 100 + n as i32, nanosec: n }, frame_id: "camera".into() },
        height: 240,
        width: 320,
        encoding: "rgb8".into(),
        step: 960,
        data,
        ..Default::default()
    }
}

/// `frames` images and choices, one chunk per `flush_every` messages' worth of time.
fn write_sample(path: &Path, frames: u32, flush_every: Duration) -> u64 {
    let metadata = BTreeMap::from([("pipeline".to_string(), "test.yaml".to_string())]);
    let mut writer = RecordingWriter::create(path, &metadata, flush_every).expect("create");
    let (image_info, choice_info) =
        (type_info(Image::TYPE_NAME).expect("known"), type_info(ArmChoice::TYPE_NAME).expect("known"));
    for n in 0..frames {
        let log = 1_000_000_000 + u64::from(n) * 1_000_000;
        writer
            .write("/camera/image", image_info, u64::from(n), log, &image(n).encode().expect("encodes"))
            .expect("write");
        writer
            .write("/arm_choice", choice_info, u64::from(n), log + 1, &choice(n).encode().expect("encodes"))
            .expect("write");
    }
    writer.finish().expect("finish")
}

#[test]
fn a_recording_reads_back_with_its_channels_times_and_metadata() {
    let path = temp("round-trip.mcap");
    assert_eq!(write_sample(&path, 5, Duration::from_secs(1)), 10);
    let recording = Recording::open(&path).expect("opens");
    assert!(recording.complete, "{:?}", recording.damage);
    assert!(recording.damage.is_empty());
    assert_eq!(recording.messages.len(), 10);
    let channel = recording.channel_of("/arm_choice").expect("channel");
    assert_eq!(check_schema(channel).expect("current").name, ArmChoice::TYPE_NAME);
    let third = recording
        .messages
        .iter()
        .filter(|m| recording.topic_of(m) == Some("/arm_choice"))
        .nth(2)
        .expect("3rd");
    assert_eq!(ArmChoice::decode(&third.data).expect("decodes"), choice(2));
    assert_eq!(third.publish_time_nanos, 102_000_000_002, "publish time is the header stamp");
    assert_eq!(third.log_time_nanos, 1_002_000_001);
    assert_eq!(recording.metadata["graspflow"]["pipeline"], "test.yaml");
    let info = Info::of(&recording);
    assert_eq!(info.topics.iter().map(|t| t.messages).collect::<Vec<_>>(), [5, 5]);
}

#[test]
fn an_empty_file_and_a_file_that_is_not_mcap_are_errors_naming_the_file() {
    let empty = temp("empty.mcap");
    std::fs::write(&empty, b"").expect("write");
    let err = Recording::open(&empty).expect_err("empty");
    assert!(matches!(err, OpenError::Empty { .. }) && err.to_string().contains("empty.mcap"), "{err}");
    let text = temp("not.mcap");
    std::fs::write(&text, b"name: grasp-sim\nnodes: []\n").expect("write");
    let err = Recording::open(&text).expect_err("not mcap");
    assert!(matches!(err, OpenError::NotMcap { .. }) && err.to_string().contains("not.mcap"), "{err}");
    let err = Recording::open(&temp("missing.mcap")).expect_err("missing");
    assert!(err.to_string().contains("missing.mcap"), "{err}");
}

#[test]
fn a_truncated_file_keeps_every_complete_chunk_and_says_it_was_not_closed() {
    let path = temp("truncated-source.mcap");
    // A chunk per message pair: flushing is due at every write.
    write_sample(&path, 6, Duration::ZERO);
    let bytes = std::fs::read(&path).expect("read");
    let whole = Recording::from_bytes(&path, &bytes).expect("whole");
    let cut = Recording::from_bytes(&path, &bytes[..bytes.len() * 2 / 3]).expect("partial read");
    assert!(!cut.complete);
    assert!(!cut.damage.is_empty());
    assert!(cut.messages.len() >= 4 && cut.messages.len() < whole.messages.len(), "{}", cut.messages.len());
    assert_eq!(cut.messages[..], whole.messages[..cut.messages.len()], "what was read is what was written");
}

#[test]
fn a_chunk_with_a_bad_crc_is_skipped_and_the_chunks_after_it_are_read() {
    let path = temp("crc.mcap");
    write_sample(&path, 6, Duration::ZERO);
    let mut bytes = std::fs::read(&path).expect("read");
    let whole = Recording::from_bytes(&path, &bytes).expect("whole");
    // Each chunk is one image and one choice; flip a byte of the third image's compressed data.
    let at = bytes.len() / 2;
    bytes[at] ^= 0x5a;
    let damaged = Recording::from_bytes(&path, &bytes).expect("partial read");
    assert!(!damaged.damage.is_empty(), "the damage is reported");
    assert!(damaged.damage.iter().any(|d| d.contains("lost")), "{:?}", damaged.damage);
    assert!(damaged.messages.len() < whole.messages.len());
    assert!(
        damaged.messages.len() >= whole.messages.len() / 2,
        "later chunks are read too: {}",
        damaged.messages.len()
    );
}

#[test]
fn no_truncation_or_flipped_byte_makes_the_reader_panic() {
    let path = temp("fuzz-source.mcap");
    write_sample(&path, 3, Duration::ZERO);
    let bytes = std::fs::read(&path).expect("read");
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for len in (0..bytes.len()).step_by(97) {
        let _ = Recording::from_bytes(&path, &bytes[..len]);
    }
    for _ in 0..400 {
        let mut mutated = bytes.clone();
        for _ in 0..1 + next() % 4 {
            let i = (next() % mutated.len() as u64) as usize;
            mutated[i] = next() as u8;
        }
        if let Ok(recording) = Recording::from_bytes(&path, &mutated) {
            let _ = Info::of(&recording).to_string();
        }
    }
}

#[test]
fn recover_writes_the_readable_part_as_a_complete_file() {
    let path = temp("recover-source.mcap");
    write_sample(&path, 6, Duration::ZERO);
    let bytes = std::fs::read(&path).expect("read");
    let cut = Recording::from_bytes(&path, &bytes[..bytes.len() / 2]).expect("partial");
    let out = temp("recovered.mcap");
    let (kept, dropped) = recover(&cut, &out).expect("recover");
    assert!(dropped.is_empty());
    let recovered = Recording::open(&out).expect("opens");
    assert!(recovered.complete && recovered.damage.is_empty());
    assert_eq!(kept as usize, cut.messages.len());
    assert_eq!(recovered.messages, cut.messages);
}

#[test]
fn a_changed_or_unknown_schema_is_an_error_naming_the_topic() {
    let path = temp("schema.mcap");
    write_sample(&path, 1, Duration::from_secs(1));
    let recording = Recording::open(&path).expect("opens");
    let mut channel = recording.channel_of("/arm_choice").expect("channel").clone();
    channel.schema_data =
        String::from_utf8_lossy(&channel.schema_data).replace("float64 cx", "float32 cx").into_bytes();
    let err = check_schema(&channel).expect_err("changed");
    assert!(matches!(err, SchemaError::Changed { .. }) && err.to_string().contains("/arm_choice"), "{err}");
    channel.schema_name = "robot_msgs/msg/Unknown".into();
    let err = check_schema(&channel).expect_err("unknown");
    assert!(
        matches!(err, SchemaError::UnknownType { .. }) && err.to_string().contains("/arm_choice"),
        "{err}"
    );
    let _ = Bool::default();
}
