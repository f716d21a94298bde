//! Time to render one 320x240 frame of the bottom camera. See README.md beside this file.
//!
//! `cargo bench -p graspflow-sim --bench render`

use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use std::time::{Duration, Instant};

fn main() {
    let renderer = Renderer::new(Pepper::load_default().expect("URDF"), Intrinsics::default());
    let lighting = Lighting { gain: 1.0, noise_std: 2.0 };
    let positions = marked_positions();
    let mut times: Vec<Duration> = (0..240)
        .map(|i| {
            let start = Instant::now();
            std::hint::black_box(renderer.render(
                0.0,
                0.1,
                Some(positions[i % positions.len()]),
                &lighting,
                i as u64,
            ));
            start.elapsed()
        })
        .collect();
    times.sort();
    let ms = |p: f64| times[((times.len() - 1) as f64 * p) as usize].as_secs_f64() * 1e3;
    let copy = {
        let frame = vec![7u8; 320 * 240 * 3];
        let start = Instant::now();
        for _ in 0..1000 {
            std::hint::black_box(frame.clone());
        }
        start.elapsed().as_secs_f64() * 1e3 / 1000.0
    };
    println!("| what                                   | p50 ms | p99 ms |");
    println!("|----------------------------------------|-------:|-------:|");
    println!("| render one frame (cube, noise)         | {:>6.2} | {:>6.2} |", ms(0.5), ms(0.99));
    println!("| copy one frame (baseline)              | {copy:>6.3} |      - |");
    println!("budget of a 30 fps camera: 33.3 ms per frame");
}
