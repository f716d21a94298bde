//! How a message type is stored in MCAP, and whether a recorded channel still matches it.

use graspflow_schemas::TypeInfo;

/// Schema encoding of ROS 2 message definitions, as rosbag2 writes them.
pub const SCHEMA_ENCODING: &str = "ros2msg";
/// Message encoding: CDR with the 4-byte encapsulation header.
pub const MESSAGE_ENCODING: &str = "cdr";

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SchemaError {
    #[error(
        "topic {topic}: recorded type {name:?} is not a type graspflow knows (`graspflow types` lists them)"
    )]
    UnknownType { topic: String, name: String },
    #[error("topic {topic}: recorded with schema encoding {encoding:?} and message encoding {message_encoding:?}; graspflow replays ros2msg/cdr")]
    Encoding { topic: String, encoding: String, message_encoding: String },
    #[error("topic {topic}: recorded as {recorded}, but the pipeline declares it {declared}")]
    OtherType { topic: String, recorded: String, declared: String },
    #[error("topic {topic}: the recorded definition of {name} differs from the current one (first difference at line {line}: recorded {recorded:?}, now {current:?})")]
    Changed { topic: String, name: String, line: usize, recorded: String, current: String },
}

/// The current type of a recorded channel, or why its messages cannot be decoded as it.
pub fn check_schema(channel: &crate::Channel) -> Result<&'static TypeInfo, SchemaError> {
    let topic = channel.topic.clone();
    if channel.schema_encoding != SCHEMA_ENCODING || channel.message_encoding != MESSAGE_ENCODING {
        return Err(SchemaError::Encoding {
            topic,
            encoding: channel.schema_encoding.clone(),
            message_encoding: channel.message_encoding.clone(),
        });
    }
    let info = graspflow_schemas::type_info(&channel.schema_name).ok_or_else(|| {
        SchemaError::UnknownType { topic: topic.clone(), name: channel.schema_name.clone() }
    })?;
    let recorded = String::from_utf8_lossy(&channel.schema_data);
    if recorded != info.definition {
        let (line, recorded, current) = first_difference(&recorded, info.definition);
        return Err(SchemaError::Changed { topic, name: info.name.to_string(), line, recorded, current });
    }
    Ok(info)
}

fn first_difference(a: &str, b: &str) -> (usize, String, String) {
    let (mut left, mut right) = (a.lines(), b.lines());
    for line in 1.. {
        match (left.next(), right.next()) {
            (Some(x), Some(y)) if x == y => continue,
            (None, None) => return (line, String::new(), String::new()),
            (x, y) => return (line, x.unwrap_or("").to_string(), y.unwrap_or("").to_string()),
        }
    }
    (0, String::new(), String::new())
}

/// Whether the type's first field is a `std_msgs/Header` (constants and comments aside).
fn starts_with_header(definition: &str) -> bool {
    let first_field = definition
        .lines()
        .take_while(|line| !line.starts_with("===="))
        .map(str::trim)
        .find(|line| !line.is_empty() && !line.starts_with('#') && !line.contains('='));
    first_field.and_then(|line| line.split_whitespace().next()).is_some_and(|ty| ty == "std_msgs/Header")
}

/// `header.stamp` of a CDR payload whose type starts with a header; `None` for other types or
/// a payload too short to hold one.
pub fn header_stamp_nanos(info: &TypeInfo, payload: &[u8]) -> Option<u64> {
    if !starts_with_header(info.definition) || payload.get(..2)? != [0, 1] {
        return None;
    }
    let sec = i32::from_le_bytes(payload.get(4..8)?.try_into().ok()?);
    let nanosec = u32::from_le_bytes(payload.get(8..12)?.try_into().ok()?);
    Some(u64::try_from(sec).ok()? * 1_000_000_000 + u64::from(nanosec))
}

#[cfg(test)]
mod tests {
    use super::*;
    use graspflow_schemas::graspflow_msgs::ArmChoice;
    use graspflow_schemas::std_msgs::{Bool, Header};
    use graspflow_schemas::{builtin_interfaces::Time, Message};

    #[test]
    fn the_stamp_is_read_from_stamped_types_only() {
        let info = graspflow_schemas::type_info(ArmChoice::TYPE_NAME).expect("known");
        let choice = ArmChoice {
            header: Header { stamp: Time { sec: 12, nanosec: 34 }, frame_id: "x".into() },
            ..Default::default()
        };
        let payload = choice.encode().expect("encodes");
        assert_eq!(header_stamp_nanos(info, &payload), Some(12_000_000_034));
        let info = graspflow_schemas::type_info(Bool::TYPE_NAME).expect("known");
        assert_eq!(header_stamp_nanos(info, &Bool { data: true }.encode().expect("encodes")), None);
    }
}
