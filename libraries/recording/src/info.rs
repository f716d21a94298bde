//! What `graspflow mcap info` prints: topics, types, counts, time range, and whether the file
//! was closed properly.

use crate::Recording;
use serde::Serialize;
use std::fmt;

#[derive(Clone, Debug, Serialize)]
pub struct TopicInfo {
    pub topic: String,
    pub msg_type: String,
    pub messages: u64,
    pub bytes: u64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Info {
    pub path: String,
    pub file_bytes: u64,
    pub messages: u64,
    pub start_nanos: Option<u64>,
    pub end_nanos: Option<u64>,
    pub topics: Vec<TopicInfo>,
    pub complete: bool,
    pub damage: Vec<String>,
    pub metadata: std::collections::BTreeMap<String, std::collections::BTreeMap<String, String>>,
}

impl Info {
    pub fn of(recording: &Recording) -> Self {
        let mut topics: Vec<TopicInfo> = recording
            .channels
            .values()
            .map(|c| TopicInfo {
                topic: c.topic.clone(),
                msg_type: c.schema_name.clone(),
                messages: 0,
                bytes: 0,
            })
            .collect();
        let ids: Vec<u16> = recording.channels.keys().copied().collect();
        for message in &recording.messages {
            if let Ok(i) = ids.binary_search(&message.channel_id) {
                topics[i].messages += 1;
                topics[i].bytes += message.data.len() as u64;
            }
        }
        topics.sort_by(|a, b| a.topic.cmp(&b.topic));
        let times = || recording.messages.iter().map(|m| m.log_time_nanos);
        Self {
            path: recording.path.display().to_string(),
            file_bytes: recording.file_bytes,
            messages: recording.messages.len() as u64,
            start_nanos: times().min(),
            end_nanos: times().max(),
            topics,
            complete: recording.complete,
            damage: recording.damage.clone(),
            metadata: recording.metadata.clone(),
        }
    }

    pub fn duration_secs(&self) -> f64 {
        match (self.start_nanos, self.end_nanos) {
            (Some(start), Some(end)) => (end - start) as f64 / 1e9,
            _ => 0.0,
        }
    }
}

impl fmt::Display for Info {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "file:      {} ({:.1} MB)", self.path, self.file_bytes as f64 / 1e6)?;
        let state = if self.complete { "complete" } else { "NOT closed properly (truncated)" };
        writeln!(f, "state:     {state}")?;
        writeln!(f, "messages:  {}", self.messages)?;
        if let (Some(start), Some(_)) = (self.start_nanos, self.end_nanos) {
            writeln!(f, "start:     {:.3} s since the epoch", start as f64 / 1e9)?;
            writeln!(f, "duration:  {:.3} s", self.duration_secs())?;
        }
        writeln!(f, "topics:")?;
        for t in &self.topics {
            writeln!(
                f,
                "  {:<28} {:<38} {:>7} msgs {:>10.1} KB",
                t.topic,
                t.msg_type,
                t.messages,
                t.bytes as f64 / 1e3
            )?;
        }
        for (name, entries) in &self.metadata {
            writeln!(f, "metadata {name}:")?;
            for (key, value) in entries {
                writeln!(f, "  {key:<16} {value}")?;
            }
        }
        for damage in &self.damage {
            writeln!(f, "damage:    {damage}")?;
        }
        Ok(())
    }
}
