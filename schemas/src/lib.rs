//! graspflow's message types: plain data, encoded as ROS 2 compatible CDR.
//!
//! Every type implements [`Message`]: a ROS 2 type name (`sensor_msgs/msg/Image`), its `.msg`
//! definition text in the form MCAP's `ros2msg` schema encoding expects (dependencies appended),
//! and CDR encode/decode with the 4-byte encapsulation header that ROS 2 writes. Standard ROS 2
//! types are used where one fits; the rest live in `graspflow_msgs`.
//!
//! Tracing rule: a message derived from a camera frame carries that frame's `header.stamp`, so a
//! result can be traced back to the frame it came from, and latency is `now - header.stamp`.

#[macro_use]
mod definitions;
#[macro_use]
mod viz_definitions;
pub mod builtin_interfaces;
mod cdr;
pub mod foxglove_msgs;
pub mod geometry_msgs;
pub mod graspflow_msgs;
mod registry;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod trajectory_msgs;
pub mod visualization_msgs;

pub use cdr::{decode, encode, encode_to, encoded_len, DecodeError, EncodeError, CDR_LE_HEADER};
pub use registry::{type_info, type_info_by_hash, TypeInfo, ALL_TYPES};

/// A typed message that can travel on a graspflow topic.
pub trait Message:
    serde::Serialize + serde::de::DeserializeOwned + Clone + std::fmt::Debug + Send + 'static
{
    /// The ROS 2 type name, e.g. `sensor_msgs/msg/Image`.
    const TYPE_NAME: &'static str;
    /// The `.msg` text of this type followed by those of the types it uses (MCAP `ros2msg`).
    const DEFINITION: &'static str;

    /// A fingerprint of name and definition; publishers stamp it on every sample so that a
    /// subscriber can tell a wrong type on its topic from a malformed payload.
    fn type_hash() -> u64 {
        type_hash(Self::TYPE_NAME, Self::DEFINITION)
    }

    /// The stamp of the camera frame this message came from, nanoseconds since the epoch, for
    /// the types that carry one along the grasp chain (frame, detection, choice, trajectory): the
    /// hop trace follows a frame from node to node by it. `None` for the others.
    fn trace_stamp(&self) -> Option<i64> {
        None
    }

    fn encode(&self) -> Result<Vec<u8>, EncodeError> {
        encode(self, Self::TYPE_NAME)
    }

    fn encoded_len(&self) -> Result<usize, EncodeError> {
        encoded_len(self, Self::TYPE_NAME)
    }

    fn encode_to(&self, out: &mut dyn std::io::Write) -> Result<(), EncodeError> {
        encode_to(self, out, Self::TYPE_NAME)
    }

    fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        decode(bytes, Self::TYPE_NAME)
    }
}

/// FNV-1a over the type name, a NUL and the definition: stable across builds and platforms.
pub const fn type_hash(type_name: &str, definition: &str) -> u64 {
    let hash = fnv1a(0xcbf2_9ce4_8422_2325, type_name.as_bytes());
    fnv1a(hash.wrapping_mul(FNV_PRIME), definition.as_bytes())
}

const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

const fn fnv1a(mut hash: u64, bytes: &[u8]) -> u64 {
    let mut i = 0;
    while i < bytes.len() {
        hash ^= bytes[i] as u64;
        hash = hash.wrapping_mul(FNV_PRIME);
        i += 1;
    }
    hash
}
