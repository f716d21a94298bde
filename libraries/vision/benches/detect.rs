//! Time to find the mark in one 320x240 frame, pure Rust and (with `--features opencv`) OpenCV
//! side by side on the same frames. See README.md beside this file.
//!
//! `cargo bench -p graspflow-vision --bench detect [--features opencv]`

use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use graspflow_vision::{DetectorConfig, ImageView, MarkerDetector, RustDetector};
use std::time::{Duration, Instant};

const ROUNDS: usize = 20;

fn frames() -> Vec<Vec<u8>> {
    let pepper = Pepper::load_default().expect("URDF");
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), 1);
    let lighting = Lighting { gain: 1.0, noise_std: 2.0 };
    let mut frames = Vec::new();
    for (i, placement) in marked_positions().into_iter().enumerate() {
        let (yaw, pitch) = demonstrator.demonstrate(placement, 1).expect("reachable").head_views_rad[0];
        frames.push(renderer.render(yaw, pitch, Some(placement), &lighting, i as u64).rgb);
    }
    frames.push(renderer.render(0.0, 0.2, None, &lighting, 99).rgb);
    frames
}

fn time(detector: &mut dyn MarkerDetector, frames: &[Vec<u8>]) -> Vec<Duration> {
    let mut times = Vec::new();
    for _ in 0..ROUNDS {
        for rgb in frames {
            let image = ImageView { width: 320, height: 240, rgb };
            let start = Instant::now();
            std::hint::black_box(detector.detect(&image).expect("detect"));
            times.push(start.elapsed());
        }
    }
    times.sort();
    times
}

fn row(name: &str, times: &[Duration]) {
    let us = |p: f64| times[((times.len() - 1) as f64 * p) as usize].as_secs_f64() * 1e6;
    println!("| {name:<28} | {:>7.1} | {:>7.1} | {:>6} |", us(0.5), us(0.99), times.len());
}

fn main() {
    let frames = frames();
    println!("| detector                     |  p50 us |  p99 us | frames |");
    println!("|------------------------------|--------:|--------:|-------:|");
    row("pure Rust", &time(&mut RustDetector::new(DetectorConfig::default()), &frames));
    #[cfg(feature = "opencv")]
    row("OpenCV", &time(&mut graspflow_vision::OpenCvDetector::new(DetectorConfig::default()), &frames));
    #[cfg(not(feature = "opencv"))]
    println!("(OpenCV: run with --features opencv)");
}
