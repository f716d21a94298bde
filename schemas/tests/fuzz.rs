//! Property-based fuzzing of every CDR message type: each type's encoding, with bytes flipped, a
//! length field overwritten and the tail cut, decodes to a value or an error, never a panic.
//! `GRASPFLOW_FUZZ_CASES` sets the number of cases (default 2000).

use graspflow_schemas::{with_message_type, Message, ALL_TYPES};
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("GRASPFLOW_FUZZ_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(2000)
}

/// Every type's default, encoded: the mutations below then forge its lengths and contents.
fn encodings() -> Vec<(&'static str, Vec<u8>)> {
    ALL_TYPES
        .iter()
        .map(|info| {
            let bytes = with_message_type!(info.name, T => T::default().encode().expect("encode a default"), unknown => Vec::new());
            (info.name, bytes)
        })
        .collect()
}

fn decode_all(bytes: &[u8]) {
    for info in &ALL_TYPES {
        let _ = (info.decode_json)(bytes);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn damaged_encodings_of_every_type_never_panic(
        which in any::<prop::sample::Index>(),
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..4),
        length in (any::<prop::sample::Index>(), any::<u32>()),
        cut in any::<prop::sample::Index>(),
    ) {
        let all = encodings();
        let (name, mut bytes) = all[which.index(all.len())].clone();
        prop_assert!(!bytes.is_empty(), "{name} encodes to nothing");
        for (at, value) in flips {
            let at = at.index(bytes.len());
            bytes[at] ^= value;
        }
        if bytes.len() >= 4 {
            // A sequence or string length, four aligned bytes anywhere past the encapsulation.
            let at = length.0.index(bytes.len() - 3) & !3;
            bytes[at..at + 4].copy_from_slice(&length.1.to_le_bytes());
        }
        decode_all(&bytes);
        bytes.truncate(cut.index(bytes.len() + 1));
        decode_all(&bytes);
    }
}
