//! Tapping topics into a recording: plain subscribers with their own queues, so recording never
//! slows a publisher down.

use crate::{now_nanos, RecordingWriter, WriteError};
use graspflow_transport::RawSubscriber;
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Sleep between rounds over the subscribers when none had a sample: short, because the log
/// time of a message is when the recorder takes it.
const IDLE: Duration = Duration::from_micros(300);

/// Writes every sample of `topics` into `writer` until `stop` is set; returns the number written.
/// A sample of a type graspflow does not know is skipped with a warning (once per topic).
pub fn record(
    subscribers: &mut [RawSubscriber],
    writer: &mut RecordingWriter,
    stop: &AtomicBool,
) -> Result<u64, WriteError> {
    let mut unknown = BTreeSet::new();
    while !stop.load(Ordering::Relaxed) {
        let mut busy = false;
        for subscriber in subscribers.iter_mut() {
            busy |= drain(subscriber, writer, &mut unknown)?;
        }
        if !busy {
            writer.flush_if_due()?;
            std::thread::sleep(IDLE);
        }
    }
    for subscriber in subscribers.iter_mut() {
        drain(subscriber, writer, &mut unknown)?;
    }
    Ok(writer.messages())
}

fn drain(
    subscriber: &mut RawSubscriber,
    writer: &mut RecordingWriter,
    unknown: &mut BTreeSet<String>,
) -> Result<bool, WriteError> {
    let mut any = false;
    loop {
        let sample = match subscriber.try_recv() {
            Ok(Some(sample)) => sample,
            Ok(None) => return Ok(any),
            Err(err) => {
                tracing::warn!("recording {}: {err}", subscriber.topic());
                return Ok(true);
            }
        };
        any = true;
        let log_time_nanos = now_nanos();
        let Some(info) = graspflow_schemas::type_info_by_hash(sample.header.type_hash) else {
            if unknown.insert(subscriber.topic().to_string()) {
                tracing::warn!(
                    "recording {}: a sample of an unknown type (hash {:016x}) is skipped",
                    subscriber.topic(),
                    sample.header.type_hash
                );
            }
            continue;
        };
        writer.write(subscriber.topic(), info, sample.header.seq, log_time_nanos, &sample.payload)?;
    }
}
