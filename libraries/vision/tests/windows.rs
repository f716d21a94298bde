//! The windowed detector equals the frame-wide one it replaced (`reference/`), bit for bit, on
//! random scenes of red, orange and magenta patches, specks, noise and borders, with either blob
//! choice and several minimum areas, and on the simulator's frames.

mod reference;

use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use graspflow_sim::Rng;
use graspflow_vision::{BlobChoice, Detection, DetectorConfig, ImageView, MarkerDetector, RustDetector};
use proptest::prelude::*;
use reference::{DenseDetector, Found};

/// Patch colours around the red boundaries: deep red, dark red, orange, magenta-red, pink.
const COLOURS: [[u8; 3]; 6] =
    [[220, 20, 25], [120, 10, 30], [230, 80, 20], [210, 20, 70], [240, 150, 160], [90, 40, 40]];

fn scene(width: usize, height: usize, seed: u64) -> Vec<u8> {
    let mut rng = Rng::new(seed);
    let mut rgb: Vec<u8> = (0..width * height * 3).map(|_| (rng.range(40.0, 120.0)) as u8).collect();
    for _ in 0..(rng.uniform() * 7.0) as usize {
        let colour = COLOURS[(rng.uniform() * COLOURS.len() as f64) as usize % COLOURS.len()];
        let (w, h) = (1 + (rng.uniform() * 18.0) as usize, 1 + (rng.uniform() * 14.0) as usize);
        let (x0, y0) = ((rng.uniform() * width as f64) as usize, (rng.uniform() * height as f64) as usize);
        for y in y0..(y0 + h).min(height) {
            for x in x0..(x0 + w).min(width) {
                for (c, value) in colour.iter().enumerate() {
                    let noisy = f64::from(*value) + rng.range(-25.0, 25.0);
                    rgb[(y * width + x) * 3 + c] = noisy.clamp(0.0, 255.0) as u8;
                }
            }
        }
    }
    rgb
}

fn assert_same(found: &Detection, reference: Option<Found>, what: &str) {
    match reference {
        None => assert!(!found.found, "{what}: the reference found nothing, the detector {found:?}"),
        Some(expected) => {
            assert!(found.found, "{what}: the reference found {expected:?}, the detector nothing");
            let got = (found.cx, found.cy, found.area_px, found.blob_px);
            assert_eq!(got, (expected.cx, expected.cy, expected.area_px, expected.blob_px), "{what}");
            let size = (expected.area_px / 100.0).min(1.0) as f32;
            let confidence = if expected.near_border { size * 0.5 } else { size };
            assert_eq!(found.confidence, confidence, "{what}");
        }
    }
}

fn cases() -> u32 {
    std::env::var("GRASPFLOW_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn windows_give_the_frame_wide_result(
        width in 3usize..72,
        height in 3usize..56,
        seed in any::<u64>(),
        lowest in any::<bool>(),
        min_area_px in prop::sample::select(vec![1u32, 4, 20]),
    ) {
        let rgb = scene(width, height, seed);
        let image = ImageView { width, height, rgb: &rgb };
        let choice = if lowest { BlobChoice::Lowest } else { BlobChoice::Largest };
        let config = DetectorConfig { choice, min_area_px, ..DetectorConfig::default() };
        let found = RustDetector::new(config).detect(&image).expect("detect");
        let reference = DenseDetector::default().detect(&image, &config);
        assert_same(&found, reference, &format!("{width}x{height} seed {seed} {choice:?} min {min_area_px}"));
    }
}

#[test]
fn windows_give_the_frame_wide_result_on_rendered_frames() {
    let renderer = Renderer::new(Pepper::load_default().expect("URDF"), Intrinsics::default());
    let (mut detector, mut dense) = (RustDetector::new(DetectorConfig::default()), DenseDetector::default());
    let mut rng = Rng::new(3);
    for (i, placement) in marked_positions().into_iter().enumerate() {
        let lighting = Lighting { gain: rng.range(0.8, 1.2), noise_std: rng.range(0.0, 4.0) };
        let (yaw, pitch) = (rng.range(-0.3, 0.3), rng.range(0.1, 0.5));
        let frame = renderer.render(yaw, pitch, Some(placement), &lighting, i as u64);
        let image = ImageView { width: frame.width as usize, height: frame.height as usize, rgb: &frame.rgb };
        let found = detector.detect(&image).expect("detect");
        assert_same(&found, dense.detect(&image, detector.config()), &format!("position {i}"));
    }
}
