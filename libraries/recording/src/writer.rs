//! Writing recordings: one channel per topic, zstd chunks ended at least every `flush_every`.

use crate::schema::{header_stamp_nanos, MESSAGE_ENCODING, SCHEMA_ENCODING};
use crate::Recording;
use graspflow_schemas::TypeInfo;
use mcap::records::{MessageHeader, Metadata};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How much a killed recorder may lose: the chunk being filled.
pub const DEFAULT_FLUSH_EVERY: Duration = Duration::from_secs(1);

#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("{path}: {source}")]
    Create { path: String, source: std::io::Error },
    #[error("{path}: writing MCAP: {source}")]
    Mcap { path: String, source: mcap::McapError },
    #[error("{path}: topic {topic} was first written as {first} and now as {now}")]
    TypeChanged { path: String, topic: String, first: String, now: String },
}

/// Writes one recording; `finish` writes the summary and indexes.
pub struct RecordingWriter {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    channels: HashMap<String, (u16, &'static str)>,
    schemas: HashMap<&'static str, u16>,
    flush_every: Duration,
    last_flush: Instant,
    messages: u64,
}

impl std::fmt::Debug for RecordingWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordingWriter")
            .field("path", &self.path)
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

impl RecordingWriter {
    /// Creates `path` with a `graspflow` metadata record holding `metadata`.
    pub fn create(
        path: &Path,
        metadata: &BTreeMap<String, String>,
        flush_every: Duration,
    ) -> Result<Self, WriteError> {
        let shown = path.display().to_string();
        let file = File::create(path).map_err(|source| WriteError::Create { path: shown.clone(), source })?;
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("ros2")
            .library(concat!("graspflow ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|source| WriteError::Mcap { path: shown, source })?;
        let mut this = Self {
            path: path.to_path_buf(),
            writer,
            channels: HashMap::new(),
            schemas: HashMap::new(),
            flush_every,
            last_flush: Instant::now(),
            messages: 0,
        };
        let record = Metadata { name: "graspflow".into(), metadata: metadata.clone() };
        this.writer.write_metadata(&record).map_err(|e| this.mcap_error(e))?;
        Ok(this)
    }

    fn mcap_error(&self, source: mcap::McapError) -> WriteError {
        WriteError::Mcap { path: self.path.display().to_string(), source }
    }

    fn channel(&mut self, topic: &str, info: &'static TypeInfo) -> Result<u16, WriteError> {
        if let Some(&(id, first)) = self.channels.get(topic) {
            if first != info.name {
                return Err(WriteError::TypeChanged {
                    path: self.path.display().to_string(),
                    topic: topic.to_string(),
                    first: first.to_string(),
                    now: info.name.to_string(),
                });
            }
            return Ok(id);
        }
        let schema = match self.schemas.get(info.name) {
            Some(&id) => id,
            None => {
                let added = self.writer.add_schema(info.name, SCHEMA_ENCODING, info.definition.as_bytes());
                let id = added.map_err(|e| self.mcap_error(e))?;
                self.schemas.insert(info.name, id);
                id
            }
        };
        let added = self.writer.add_channel(schema, topic, MESSAGE_ENCODING, &BTreeMap::new());
        let id = added.map_err(|e| self.mcap_error(e))?;
        self.channels.insert(topic.to_string(), (id, info.name));
        Ok(id)
    }

    /// Writes one message received at `log_time_nanos`; ends the chunk when one is due.
    pub fn write(
        &mut self,
        topic: &str,
        info: &'static TypeInfo,
        sequence: u64,
        log_time_nanos: u64,
        payload: &[u8],
    ) -> Result<(), WriteError> {
        let channel_id = self.channel(topic, info)?;
        let header = MessageHeader {
            channel_id,
            sequence: (sequence & u64::from(u32::MAX)) as u32,
            log_time: log_time_nanos,
            publish_time: header_stamp_nanos(info, payload).unwrap_or(log_time_nanos),
        };
        self.writer.write_to_known_channel(&header, payload).map_err(|e| self.mcap_error(e))?;
        self.messages += 1;
        self.flush_if_due()
    }

    /// Ends the current chunk and flushes the file if `flush_every` has passed since the last.
    pub fn flush_if_due(&mut self) -> Result<(), WriteError> {
        if self.last_flush.elapsed() >= self.flush_every {
            self.writer.flush().map_err(|e| self.mcap_error(e))?;
            self.last_flush = Instant::now();
        }
        Ok(())
    }

    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Writes the summary, indexes and footer; returns the number of messages.
    pub fn finish(mut self) -> Result<u64, WriteError> {
        self.writer.finish().map_err(|e| self.mcap_error(e))?;
        Ok(self.messages)
    }
}

/// Writes what `recording` could read to `out` as a complete file; returns the messages kept.
/// Channels whose type graspflow does not know are dropped (and said so in the error list).
pub fn recover(recording: &Recording, out: &Path) -> Result<(u64, Vec<String>), WriteError> {
    let metadata = recording.metadata.get("graspflow").cloned().unwrap_or_default();
    let mut writer = RecordingWriter::create(out, &metadata, Duration::MAX)?;
    let mut dropped = Vec::new();
    for message in &recording.messages {
        let Some(channel) = recording.channels.get(&message.channel_id) else { continue };
        match crate::check_schema(channel) {
            Ok(info) => writer.write_kept(&channel.topic, info, message)?,
            Err(err) if !dropped.contains(&err.to_string()) => dropped.push(err.to_string()),
            Err(_) => {}
        }
    }
    Ok((writer.finish()?, dropped))
}

impl RecordingWriter {
    /// Writes a message read from another recording, keeping its times.
    fn write_kept(
        &mut self,
        topic: &str,
        info: &'static TypeInfo,
        message: &crate::Recorded,
    ) -> Result<(), WriteError> {
        let channel_id = self.channel(topic, info)?;
        let header = MessageHeader {
            channel_id,
            sequence: message.sequence,
            log_time: message.log_time_nanos,
            publish_time: message.publish_time_nanos,
        };
        self.writer.write_to_known_channel(&header, &message.data).map_err(|e| self.mcap_error(e))?;
        self.messages += 1;
        Ok(())
    }
}
