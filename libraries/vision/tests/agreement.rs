//! The OpenCV detector and the pure-Rust one agree on the simulator's frames (feature `opencv`).
#![cfg(feature = "opencv")]

use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use graspflow_sim::Rng;
use graspflow_vision::{DetectorConfig, ImageView, MarkerDetector, OpenCvDetector, RustDetector};

#[test]
fn both_implementations_agree_within_a_tenth_of_a_pixel() {
    let renderer = Renderer::new(Pepper::load_default().expect("URDF"), Intrinsics::default());
    let mut rust = RustDetector::new(DetectorConfig::default());
    let mut opencv = OpenCvDetector::new(DetectorConfig::default());
    let pepper = Pepper::load_default().expect("URDF");
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), 17);
    let mut rng = Rng::new(17);
    let (mut compared, mut empty, mut widest) = (0, 0, 0.0f64);
    for (i, placement) in marked_positions().into_iter().enumerate() {
        // Views that see the mark, and for every sixth position an empty table from random views.
        let cube = (i % 6 != 5).then_some(placement);
        let views = demonstrator.demonstrate(placement, 4).expect("reachable").head_views_rad;
        for (yaw, pitch) in views {
            let lighting = Lighting { gain: rng.range(0.8, 1.2), noise_std: rng.range(0.0, 4.0) };
            let frame = renderer.render(yaw, pitch, cube, &lighting, rng.uniform().to_bits());
            let image = ImageView { width: 320, height: 240, rgb: &frame.rgb };
            let (a, b) = (rust.detect(&image).expect("rust"), opencv.detect(&image).expect("opencv"));
            assert_eq!(a.found, b.found, "head ({yaw:.2}, {pitch:.2}) {cube:?}: {a:?} vs {b:?}");
            if a.found {
                let gap = ((a.cx - b.cx).powi(2) + (a.cy - b.cy).powi(2)).sqrt();
                assert!(gap < 0.1, "head ({yaw:.2}, {pitch:.2}): rust {a:?}, opencv {b:?}");
                widest = widest.max(gap);
                compared += 1;
            } else {
                empty += 1;
            }
        }
    }
    println!("{compared} frames with a mark: largest rust-opencv gap {widest:.4} px; {empty} empty frames");
    assert!(compared >= 80 && empty >= 16, "{compared} frames with a mark, {empty} without");
}
