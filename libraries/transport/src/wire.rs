//! The 24 bytes that travel beside every payload: which type, which publisher, which sample.
//! zenoh carries them as the sample's attachment, iceoryx2 as the user header.

use iceoryx2::prelude::ZeroCopySend;

pub const WIRE_HEADER_LEN: usize = 24;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ZeroCopySend)]
#[type_name("graspflow::WireHeader")]
#[repr(C)]
pub struct WireHeader {
    /// [`graspflow_schemas::Message::type_hash`] of the payload's type.
    pub type_hash: u64,
    /// Random per publisher, so that sequence gaps are counted per publisher.
    pub publisher_id: u64,
    /// Counts from 0 per publisher; a gap means samples were lost.
    pub seq: u64,
}

impl WireHeader {
    pub fn to_bytes(&self) -> [u8; WIRE_HEADER_LEN] {
        let mut out = [0; WIRE_HEADER_LEN];
        out[..8].copy_from_slice(&self.type_hash.to_le_bytes());
        out[8..16].copy_from_slice(&self.publisher_id.to_le_bytes());
        out[16..].copy_from_slice(&self.seq.to_le_bytes());
        out
    }

    /// `None` when the bytes are not a header (a sample from a foreign publisher).
    pub fn from_bytes(bytes: &[u8]) -> Option<Self> {
        let word =
            |i: usize| -> Option<u64> { Some(u64::from_le_bytes(bytes.get(i..i + 8)?.try_into().ok()?)) };
        if bytes.len() != WIRE_HEADER_LEN {
            return None;
        }
        Some(Self { type_hash: word(0)?, publisher_id: word(8)?, seq: word(16)? })
    }
}

/// A publisher id that differs between processes and between publishers of one process.
pub fn new_publisher_id() -> u64 {
    use std::hash::{BuildHasher, Hasher};
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut hasher = std::collections::hash_map::RandomState::new().build_hasher();
    hasher.write_u64(COUNTER.fetch_add(1, Ordering::Relaxed));
    hasher.write_u32(std::process::id());
    hasher.finish()
}
