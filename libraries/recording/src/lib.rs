//! MCAP recordings of a graph's topics, in the layout ROS 2 tools read: one channel per topic,
//! its schema the type's ROS 2 definition (`ros2msg`), messages in CDR (`cdr`), zstd chunks, the
//! summary and indexes written on close.
//!
//! - [`RecordingWriter`] writes a file and ends a chunk at least every `flush_every` (one second
//!   by default), so a recorder killed mid-run loses at most that much.
//! - [`Recording::open`] reads a file whole, damaged ones too: a truncated tail, a chunk whose CRC
//!   fails or that does not decompress, a message on an unknown channel are skipped and described
//!   in [`Recording::damage`]; an empty file or one that is not MCAP is an [`OpenError`].
//! - [`Info`] (what `graspflow mcap info` prints) and [`recover`] (the readable part of a damaged
//!   file, written as a new complete one).
//! - [`record`]: taps topics on a bus into a writer; [`replay`]: publishes a recording's input
//!   topics into a running graph, on the recorded clock, as fast as possible, or in lockstep
//!   (each input only after the outputs recorded before it came back); [`compare`]: the replayed
//!   outputs against the recorded ones, message by message.
//!
//! The `recorder` node program that records a graph's topics lives in `nodes/tools/recorder/`.
//!
//! Log time is when the recorder received a message (nanoseconds since the Unix epoch); publish
//! time is the message's `header.stamp` for types that start with a header, else the log time.

mod compare;
mod info;
mod reader;
mod record;
mod replay;
mod schema;
mod writer;

pub use compare::{compare, Difference};
pub use info::{Info, TopicInfo};
pub use reader::{Channel, OpenError, Recorded, Recording};
pub use record::record;
pub use replay::{expected_outputs, replay, Pace, ReplayError, ReplayOutcome, ReplayTopic, Replayed};
pub use schema::{check_schema, header_stamp_nanos, SchemaError, MESSAGE_ENCODING, SCHEMA_ENCODING};
pub use writer::{recover, RecordingWriter, WriteError, DEFAULT_FLUSH_EVERY};

/// Nanoseconds since the Unix epoch, now.
pub fn now_nanos() -> u64 {
    let since_epoch = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    u64::try_from(since_epoch.as_nanos()).unwrap_or(u64::MAX)
}
