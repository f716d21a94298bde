//! How fast the recorder writes camera frames, and the highest frame rate it records from the bus
//! without losing one. See benches/README.md for the method.
//!
//! `cargo bench --bench record_throughput [-- --frames N --secs S]`

mod common;

use anyhow::{Context, Result};
use common::arg;
use graspflow_recording::{Recording, RecordingWriter};
use graspflow_robot::Pepper;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::sensor_msgs::Image;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::{type_info, Message};
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::Placement;
use graspflow_transport::{Backend, Bus, BusConfig, QueuePolicy, TopicConfig};
use graspflow_trials::percentile;
use std::collections::BTreeMap;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Encoded 320x240 rgb8 frames as the simulated camera renders them (noise included: it is what
/// limits compression).
fn frames(count: usize) -> Result<Vec<Vec<u8>>> {
    let pepper = Pepper::load_default()?;
    let renderer = Renderer::new(pepper, Intrinsics::default());
    // The simulator's defaults (`noise_std` 2, as `pepper_sim` renders), each frame its own noise.
    let lighting = Lighting { gain: 1.0, noise_std: 2.0 };
    (0..count)
        .map(|n| {
            let placement = Placement::at(0.2 + 0.002 * n as f64, 0.0);
            let frame = renderer.render(0.0, 0.25, Some(placement), &lighting, n as u64);
            let mut image = Image::rgb8(Header::new(Time::now(), "camera"), frame.width, frame.height);
            image.data = frame.rgb;
            Ok(image.encode()?)
        })
        .collect()
}

fn stats(label: &str, per_frame_secs: &mut [f64], bytes: usize, total_secs: f64) {
    per_frame_secs.sort_by(f64::total_cmp);
    println!(
        "{label:<34} {:>8.0} frames/s {:>8.1} MB/s   per frame p50 {:.3} ms  p99 {:.3} ms",
        per_frame_secs.len() as f64 / total_secs,
        bytes as f64 / total_secs / 1e6,
        percentile(per_frame_secs, 0.5) * 1e3,
        percentile(per_frame_secs, 0.99) * 1e3
    );
}

/// The writer alone (zstd chunks, indexes), against writing the same bytes to a plain file.
fn writer(frames: &[Vec<u8>], repeat: usize, dir: &std::path::Path) -> Result<()> {
    let info = type_info(Image::TYPE_NAME).context("image type")?;
    let bytes: usize = frames.iter().map(Vec::len).sum::<usize>() * repeat;
    let path = dir.join("writer.mcap");
    let mut writer = RecordingWriter::create(&path, &BTreeMap::new(), Duration::from_secs(1))?;
    let (mut each, started) = (Vec::new(), Instant::now());
    for n in 0..frames.len() * repeat {
        let t = Instant::now();
        writer.write("/camera/image", info, n as u64, n as u64, &frames[n % frames.len()])?;
        each.push(t.elapsed().as_secs_f64());
    }
    writer.finish()?;
    let total = started.elapsed().as_secs_f64();
    stats("RecordingWriter (zstd MCAP)", &mut each, bytes, total);
    let size = std::fs::metadata(&path)?.len();
    println!(
        "{:<34} {:.1} MB on disk for {:.1} MB of frames ({:.2}x)",
        "",
        size as f64 / 1e6,
        bytes as f64 / 1e6,
        bytes as f64 / size as f64
    );
    let mut plain = std::io::BufWriter::new(std::fs::File::create(dir.join("plain.bin"))?);
    let (mut each, started) = (Vec::new(), Instant::now());
    for n in 0..frames.len() * repeat {
        let t = Instant::now();
        plain.write_all(&frames[n % frames.len()])?;
        each.push(t.elapsed().as_secs_f64());
    }
    plain.flush()?;
    stats("baseline: BufWriter<File>", &mut each, bytes, started.elapsed().as_secs_f64());
    Ok(())
}

/// Frames published on iceoryx2 at `rate_hz` for `secs`, recorded from a subscriber as
/// `graspflow record` does; returns (published, recorded).
fn sustained(frames: &[Vec<u8>], rate_hz: f64, secs: f64, dir: &std::path::Path) -> Result<(u64, u64)> {
    let prefix = format!("bench-record-{}-{}", std::process::id(), rate_hz as u64);
    let config = BusConfig { prefix, ..Default::default() };
    let topic = TopicConfig::new("/camera/image", Backend::Iceoryx2);
    let (pub_bus, sub_bus) = (Bus::new("bench-pub", config.clone()), Bus::new("bench-rec", config.clone()));
    let mut subscriber =
        sub_bus.raw_subscriber(&topic, QueuePolicy::Queue(config.iceoryx2.max_queue_depth))?;
    let publisher = pub_bus.raw_publisher(&topic, type_info(Image::TYPE_NAME).context("image")?.hash)?;
    let path = dir.join(format!("sustained-{rate_hz}.mcap"));
    let stop = Arc::new(AtomicBool::new(false));
    let recorder = {
        let (stop, path) = (Arc::clone(&stop), path.clone());
        std::thread::spawn(move || -> Result<u64> {
            let mut writer = RecordingWriter::create(&path, &BTreeMap::new(), Duration::from_secs(1))?;
            graspflow_recording::record(std::slice::from_mut(&mut subscriber), &mut writer, &stop)?;
            Ok(writer.finish()?)
        })
    };
    std::thread::sleep(Duration::from_millis(200));
    let (period, started) = (Duration::from_secs_f64(1.0 / rate_hz), Instant::now());
    let mut published = 0u64;
    while started.elapsed().as_secs_f64() < secs {
        publisher.publish_slice(&frames[published as usize % frames.len()])?;
        published += 1;
        let next = started + period * published as u32;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    std::thread::sleep(Duration::from_millis(300));
    stop.store(true, Ordering::Relaxed);
    let written = recorder.join().map_err(|_| anyhow::anyhow!("recorder panicked"))??;
    let read = Recording::open(&path)?.messages.len() as u64;
    anyhow::ensure!(read == written, "the file holds {read} of {written} messages");
    Ok((published, read))
}

fn main() -> Result<()> {
    let (count, secs) = (arg("--frames", 300), arg("--secs", 3.0));
    let dir = std::env::temp_dir().join(format!("graspflow-bench-record-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let frames = frames(count)?;
    println!(
        "{} distinct rendered frames of {} bytes; {} cores",
        frames.len(),
        frames[0].len(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    writer(&frames, 1, &dir)?;
    let mut best = 0.0;
    for rate in [30.0, 60.0, 120.0, 240.0, 480.0, 960.0, 1920.0, 3840.0] {
        let (published, recorded) = sustained(&frames, rate, secs, &dir)?;
        println!("bus -> recorder at {rate:>4} fps for {secs} s: published {published}, recorded {recorded}, lost {}", published - recorded);
        if recorded < published {
            break;
        }
        best = rate;
    }
    println!(
        "highest rate recorded without a loss: {best} fps ({:.1} MB/s of frames)",
        best * frames[0].len() as f64 / 1e6
    );
    let _ = std::fs::remove_dir_all(&dir);
    graspflow_transport::cleanup_dead_nodes();
    Ok(())
}
