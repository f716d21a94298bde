//! Property-based fuzzing of the MCAP reader on mutated recordings: the first 192 KiB of the
//! committed demo recording (`recordings/grasp_sim_demo.mcap`, a real run) and a small one
//! written here with a chunk per message, with bytes flipped, a length field forged and the tail
//! cut. Every case opens to a recording (maybe with its damage listed) or an error, never a panic;
//! every message read decodes to a value or an error. `GRASPFLOW_FUZZ_CASES` sets the number of
//! cases (default 500).

use graspflow_recording::{Recording, RecordingWriter};
use graspflow_schemas::graspflow_msgs::ArmChoice;
use graspflow_schemas::{type_info, Message};
use proptest::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;
use std::time::Duration;

const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../recordings/grasp_sim_demo.mcap");
const DEMO_PREFIX_BYTES: usize = 192 * 1024;

fn cases() -> u32 {
    std::env::var("GRASPFLOW_FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(500)
}

/// The two recordings the cases damage.
fn originals() -> &'static [Vec<u8>; 2] {
    static ORIGINALS: OnceLock<[Vec<u8>; 2]> = OnceLock::new();
    ORIGINALS.get_or_init(|| {
        let mut demo = std::fs::read(DEMO).expect("the committed demo recording");
        demo.truncate(DEMO_PREFIX_BYTES);
        [demo, small_recording()]
    })
}

fn small_recording() -> Vec<u8> {
    let path = std::env::temp_dir().join(format!("gf-test-fuzz-{}.mcap", std::process::id()));
    let mut writer = RecordingWriter::create(&path, &BTreeMap::new(), Duration::ZERO).expect("create");
    let info = type_info(ArmChoice::TYPE_NAME).expect("known");
    for n in 0..12u32 {
        let choice = ArmChoice { arm: (n % 2) as u8, cx: f64::from(n), ..Default::default() };
        let log = 1_000_000_000 + u64::from(n);
        writer
            .write("/arm_choice", info, u64::from(n), log, &choice.encode().expect("encode"))
            .expect("write");
    }
    writer.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("read back");
    let _ = std::fs::remove_file(&path);
    bytes
}

/// Opens `bytes` and decodes what it holds with each channel's type.
fn read_all(bytes: &[u8]) {
    let Ok(recording) = Recording::from_bytes(Path::new("fuzzed.mcap"), bytes) else { return };
    for message in &recording.messages {
        let schema = recording.channels.get(&message.channel_id).map(|c| c.schema_name.as_str());
        if let Some(info) = schema.and_then(type_info) {
            let _ = (info.decode_json)(&message.data);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn damaged_recordings_never_panic(
        which in 0..2usize,
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..6),
        length in proptest::option::of((any::<prop::sample::Index>(), any::<u64>())),
        cut in any::<prop::sample::Index>(),
    ) {
        let mut bytes = originals()[which].clone();
        for (at, value) in flips {
            let at = at.index(bytes.len());
            bytes[at] ^= value;
        }
        // MCAP record lengths are u64 after the opcode: forge one anywhere.
        if let Some((at, claim)) = length {
            let at = at.index(bytes.len() - 8);
            bytes[at..at + 8].copy_from_slice(&claim.to_le_bytes());
        }
        read_all(&bytes);
        bytes.truncate(cut.index(bytes.len() + 1));
        read_all(&bytes);
    }
}
