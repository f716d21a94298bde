//! Reading a recording whole, including damaged ones: whatever can be read is kept, and what
//! could not be is said in `damage`, never a panic.

use mcap::read::{LinearReader, Options};
use mcap::records::{ChunkHeader, Record};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{path}: empty file (0 bytes), not an MCAP recording")]
    Empty { path: String },
    #[error("{path}: not an MCAP file (it does not start with the MCAP magic bytes)")]
    NotMcap { path: String },
}

/// One channel: a topic and the schema its messages were written with.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Channel {
    pub id: u16,
    pub topic: String,
    pub schema_name: String,
    pub schema_encoding: String,
    pub schema_data: Vec<u8>,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
}

/// One recorded message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Recorded {
    pub channel_id: u16,
    pub sequence: u32,
    pub log_time_nanos: u64,
    pub publish_time_nanos: u64,
    pub data: Vec<u8>,
}

/// Everything readable in one file, in file order.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    pub path: PathBuf,
    pub file_bytes: u64,
    pub channels: BTreeMap<u16, Channel>,
    pub messages: Vec<Recorded>,
    /// Metadata records by name (`graspflow` holds the pipeline, models and git revision).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The file ends with its footer and magic: it was closed properly.
    pub complete: bool,
    /// What could not be read, and why.
    pub damage: Vec<String>,
}

#[derive(Default)]
struct Schema {
    name: String,
    encoding: String,
    data: Vec<u8>,
}

impl Recording {
    pub fn open(path: &Path) -> Result<Self, OpenError> {
        let bytes = std::fs::read(path)
            .map_err(|source| OpenError::Io { path: path.display().to_string(), source })?;
        Self::from_bytes(path, &bytes)
    }

    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self, OpenError> {
        let shown = || path.display().to_string();
        if bytes.is_empty() {
            return Err(OpenError::Empty { path: shown() });
        }
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(OpenError::NotMcap { path: shown() });
        }
        let mut scan = Scan {
            recording: Recording { path: path.to_path_buf(), ..Default::default() },
            ..Default::default()
        };
        scan.recording.file_bytes = bytes.len() as u64;
        let mut footer = false;
        let reader = LinearReader::new_with_options(bytes, Options::IgnoreEndMagic.into())
            .map_err(|_| OpenError::NotMcap { path: shown() })?;
        for record in reader {
            match record {
                Ok(Record::Footer(_)) => footer = true,
                Ok(Record::Chunk { header, data }) => scan.chunk(header, &data),
                Ok(record) => scan.record(record),
                Err(err) => {
                    scan.lost_tail(&err);
                    break;
                }
            }
        }
        scan.recording.complete = footer && bytes.ends_with(mcap::MAGIC);
        if !footer {
            scan.recording.damage.insert(0, "no footer: the recording was not closed (the recorder was killed, or the file was cut); everything up to the last complete chunk was read".into());
        }
        Ok(scan.recording)
    }

    /// The topic of a message's channel.
    pub fn topic_of(&self, message: &Recorded) -> Option<&str> {
        self.channels.get(&message.channel_id).map(|c| c.topic.as_str())
    }

    /// The channel of a topic (the first, if a file holds several).
    pub fn channel_of(&self, topic: &str) -> Option<&Channel> {
        self.channels.values().find(|c| c.topic == topic)
    }
}

/// Chunks graspflow writes are a few megabytes; a larger claim is a damaged header.
const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// Why a chunk's records were lost; the reader keeps it in [`Recording::damage`].
#[derive(Debug, thiserror::Error)]
enum ChunkError {
    #[error("its header claims {0} bytes uncompressed")]
    TooLarge(u64),
    #[error("compression {0:?} is not one graspflow reads (zstd or none)")]
    Compression(String),
    #[error("zstd: {0}")]
    Zstd(std::io::Error),
    #[error("it holds {held} bytes uncompressed, not the {claimed} its header claims")]
    Size { held: u64, claimed: u64 },
    #[error("its records do not match its CRC")]
    Crc,
    #[error("{0}")]
    Records(mcap::McapError),
    #[error("the MCAP parser failed on it")]
    ParserPanicked,
}

/// A chunk's records. The chunk is decompressed here, growing with what the data really holds
/// (never reserving what a header claims), checked against its size and CRC, and parsed as a
/// buffer of known length, which bounds every record length inside it: the mcap crate's own
/// chunk reader reserves whatever a record inside claims, and a forged one aborts the process.
fn read_chunk(header: ChunkHeader, data: &[u8]) -> Result<Vec<Record<'static>>, ChunkError> {
    if header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(ChunkError::TooLarge(header.uncompressed_size));
    }
    let content = decompress(&header, data)?;
    if header.uncompressed_crc != 0 && crc32fast::hash(&content) != header.uncompressed_crc {
        return Err(ChunkError::Crc);
    }
    let parse = || {
        LinearReader::sans_magic(&content)
            .map(|r| r.map(Record::into_owned))
            .collect::<Result<Vec<_>, mcap::McapError>>()
    };
    match std::panic::catch_unwind(parse) {
        Ok(records) => records.map_err(ChunkError::Records),
        Err(_) => Err(ChunkError::ParserPanicked),
    }
}

fn decompress(header: &ChunkHeader, data: &[u8]) -> Result<Vec<u8>, ChunkError> {
    let content = match header.compression.as_str() {
        "" => data.to_vec(),
        "zstd" => {
            let decoder = zstd::stream::read::Decoder::new(data).map_err(ChunkError::Zstd)?;
            let mut content = Vec::new();
            decoder.take(header.uncompressed_size + 1).read_to_end(&mut content).map_err(ChunkError::Zstd)?;
            content
        }
        other => return Err(ChunkError::Compression(other.to_string())),
    };
    if content.len() as u64 != header.uncompressed_size {
        return Err(ChunkError::Size { held: content.len() as u64, claimed: header.uncompressed_size });
    }
    Ok(content)
}

#[derive(Default)]
struct Scan {
    recording: Recording,
    schemas: BTreeMap<u16, Schema>,
    chunks: usize,
    unknown_channel: usize,
}

impl Scan {
    fn chunk(&mut self, header: ChunkHeader, data: &[u8]) {
        self.chunks += 1;
        let span = (header.message_start_time, header.message_end_time);
        match read_chunk(header, data) {
            Ok(records) => records.into_iter().for_each(|record| self.record(record)),
            Err(err) => self
                .recording
                .damage
                .push(format!("chunk {} (log times {} to {} ns) lost: {err}", self.chunks, span.0, span.1)),
        }
    }

    fn record(&mut self, record: Record) {
        match record {
            Record::Schema { header, data } => {
                let schema = Schema { name: header.name, encoding: header.encoding, data: data.into_owned() };
                self.schemas.insert(header.id, schema);
            }
            Record::Channel(channel) => self.channel(channel),
            Record::Message { header, data } => self.message(header, data.into_owned()),
            Record::Metadata(metadata) => {
                self.recording.metadata.insert(metadata.name, metadata.metadata);
            }
            _ => {}
        }
    }

    fn channel(&mut self, channel: mcap::records::Channel) {
        let fallback = Schema::default();
        let schema = self.schemas.get(&channel.schema_id).unwrap_or(&fallback);
        if channel.schema_id != 0 && schema.name.is_empty() {
            self.recording.damage.push(format!(
                "channel {} ({}) names schema {} that the file does not hold",
                channel.id, channel.topic, channel.schema_id
            ));
        }
        let entry = Channel {
            id: channel.id,
            topic: channel.topic,
            schema_name: schema.name.clone(),
            schema_encoding: schema.encoding.clone(),
            schema_data: schema.data.clone(),
            message_encoding: channel.message_encoding,
            metadata: channel.metadata,
        };
        self.recording.channels.insert(channel.id, entry);
    }

    fn message(&mut self, header: mcap::records::MessageHeader, data: Vec<u8>) {
        if !self.recording.channels.contains_key(&header.channel_id) {
            self.unknown_channel += 1;
            if self.unknown_channel == 1 {
                self.recording.damage.push(format!(
                    "messages on channel {} that the file never defines are skipped",
                    header.channel_id
                ));
            }
            return;
        }
        self.recording.messages.push(Recorded {
            channel_id: header.channel_id,
            sequence: header.sequence,
            log_time_nanos: header.log_time,
            publish_time_nanos: header.publish_time,
            data,
        });
    }

    fn lost_tail(&mut self, err: &mcap::McapError) {
        let last = self.recording.messages.last().map_or(0, |m| m.log_time_nanos);
        self.recording.damage.push(format!(
            "reading stopped after {} messages (last log time {last} ns): {err}; the rest of the file is lost",
            self.recording.messages.len()
        ));
    }
}
