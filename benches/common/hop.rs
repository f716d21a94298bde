//! One-way hops timed by the payload itself: the sender writes the system clock (nanoseconds) and
//! a sequence number into the first 16 bytes, the receiver subtracts the clock on arrival. Both
//! ends on one host, so one clock. Included by `#[path]` from `oneway` and `cross_host` (not a
//! part of `common`, which the library crates' benches share too).

use anyhow::{bail, Result};
use graspflow_transport::{RawPublisher, RawSubscriber};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Messages sent before the timed ones.
pub const WARMUP: usize = 100;

fn now_nanos() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_nanos() as u64).unwrap_or(0)
}

/// Sends WARMUP + `count` payloads of `size` bytes at `rate_hz`, once a subscriber is there.
pub fn send(publisher: &RawPublisher, size: usize, count: usize, rate_hz: f64) -> Result<()> {
    let deadline = Instant::now() + Duration::from_secs(20);
    while !publisher.has_subscribers() {
        if Instant::now() > deadline {
            bail!("no subscriber showed up");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    // Time for the links to settle (peers linking directly) before the first sample.
    std::thread::sleep(Duration::from_millis(500));
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let mut payload = vec![0x5a_u8; size];
    let mut next = Instant::now();
    for seq in 0..(WARMUP + count) as u64 {
        next += period;
        if let Some(wait) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        payload[8..16].copy_from_slice(&seq.to_le_bytes());
        payload[..8].copy_from_slice(&now_nanos().to_le_bytes());
        publisher.publish_slice(&payload)?;
    }
    std::thread::sleep(Duration::from_millis(500));
    Ok(())
}

/// The latencies (microseconds) of the `count` timed messages, and how many were lost.
pub fn collect(
    subscriber: &mut RawSubscriber,
    size: usize,
    count: usize,
    rate_hz: f64,
) -> Result<(Vec<f64>, u64)> {
    let (mut latencies_us, mut last_seq, mut lost) = (Vec::with_capacity(count), None, 0);
    let give_up = Instant::now() + Duration::from_secs_f64(30.0 + (WARMUP + count) as f64 / rate_hz * 1.5);
    while latencies_us.len() < count {
        if Instant::now() > give_up {
            bail!("only {} of {count} messages arrived", latencies_us.len());
        }
        let got = subscriber.recv_with(Duration::from_millis(200), |_, payload| {
            let now = now_nanos();
            let word = |i: usize| u64::from_le_bytes(payload[i..i + 8].try_into().unwrap_or_default());
            (now.saturating_sub(word(0)), word(8), payload.len())
        })?;
        let Some((nanos, seq, len)) = got else { continue };
        if len != size {
            bail!("got {len} bytes, sent {size}");
        }
        lost += last_seq.map_or(0, |prev: u64| seq.saturating_sub(prev + 1));
        last_seq = Some(seq);
        if seq >= WARMUP as u64 {
            latencies_us.push(nanos as f64 / 1000.0);
        }
    }
    Ok((latencies_us, lost))
}

/// One table row: `name` padded to `width`, the payload's size, p50, p99 and max of
/// `latencies_us` (sorted here) and the messages lost.
pub fn row(name: &str, width: usize, size: usize, mut latencies_us: Vec<f64>, lost: u64) -> String {
    latencies_us.sort_by(f64::total_cmp);
    let (p50, p99) = (percentile(&latencies_us, 0.5), percentile(&latencies_us, 0.99));
    let max = latencies_us[latencies_us.len() - 1];
    format!("| {name:<width$} | {size:>7} | {p50:>9.1} | {p99:>9.1} | {max:>9.1} | {lost:>4} |")
}

/// The `p` quantile of sorted values (nearest rank).
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
}
