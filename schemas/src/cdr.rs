//! CDR encoding with the ROS 2 encapsulation header.

use byteorder::{BigEndian, LittleEndian};

/// The encapsulation header ROS 2 writes: CDR, little-endian, no options.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
const CDR_BE_KIND: [u8; 2] = [0x00, 0x00];
const CDR_LE_KIND: [u8; 2] = [0x00, 0x01];
/// ROS 2 middlewares pad a payload to a multiple of 4 bytes.
const MAX_TRAILING_PADDING: usize = 3;

#[derive(Debug, thiserror::Error)]
#[error("cannot encode {type_name} as CDR: {source}")]
pub struct EncodeError {
    pub type_name: &'static str,
    #[source]
    pub source: cdr_encoding::Error,
}

#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    #[error("{type_name}: payload of {len} bytes is shorter than the 4-byte CDR header")]
    TooShort { type_name: &'static str, len: usize },
    #[error("{type_name}: unsupported CDR encapsulation {kind:02x?} (expected 00 01 or 00 00)")]
    Encapsulation { type_name: &'static str, kind: [u8; 2] },
    #[error("{type_name}: malformed CDR: {source}")]
    Cdr {
        type_name: &'static str,
        #[source]
        source: cdr_encoding::Error,
    },
    #[error("{type_name}: {extra} bytes left over after the message (wrong type?)")]
    Trailing { type_name: &'static str, extra: usize },
}

/// Encodes `value` as little-endian CDR behind the ROS 2 encapsulation header.
pub fn encode<T: serde::Serialize>(value: &T, type_name: &'static str) -> Result<Vec<u8>, EncodeError> {
    let mut out = CDR_LE_HEADER.to_vec();
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, value)
        .map_err(|source| EncodeError { type_name, source })?;
    Ok(out)
}

/// The size of `encode`'s output, computed without touching the payload's bytes.
pub fn encoded_len<T: serde::Serialize>(value: &T, type_name: &'static str) -> Result<usize, EncodeError> {
    let mut counter = ByteCounter(CDR_LE_HEADER.len());
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut counter, value)
        .map_err(|source| EncodeError { type_name, source })?;
    Ok(counter.0)
}

/// Encodes like [`encode`] into `out` (shared memory loaned from a publisher, say); a writer that
/// fills up before the end is an error.
pub fn encode_to<T: serde::Serialize>(
    value: &T,
    out: &mut dyn std::io::Write,
    type_name: &'static str,
) -> Result<(), EncodeError> {
    let error = |source| EncodeError { type_name, source };
    out.write_all(&CDR_LE_HEADER).map_err(|err| error(cdr_encoding::Error::from(err)))?;
    cdr_encoding::to_writer::<T, LittleEndian, _>(out, value).map_err(error)
}

struct ByteCounter(usize);

impl std::io::Write for ByteCounter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0 += buf.len();
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Decodes a CDR payload (either byte order) that starts with its encapsulation header.
pub fn decode<T: serde::de::DeserializeOwned>(
    bytes: &[u8],
    type_name: &'static str,
) -> Result<T, DecodeError> {
    if bytes.len() < CDR_LE_HEADER.len() {
        return Err(DecodeError::TooShort { type_name, len: bytes.len() });
    }
    let (header, body) = bytes.split_at(CDR_LE_HEADER.len());
    let kind = [header[0], header[1]];
    let decoded = match kind {
        CDR_LE_KIND => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        CDR_BE_KIND => cdr_encoding::from_bytes::<T, BigEndian>(body),
        _ => return Err(DecodeError::Encapsulation { type_name, kind }),
    };
    let (value, consumed) = decoded.map_err(|source| DecodeError::Cdr { type_name, source })?;
    let extra = body.len().saturating_sub(consumed);
    if extra > MAX_TRAILING_PADDING {
        return Err(DecodeError::Trailing { type_name, extra });
    }
    Ok(value)
}
