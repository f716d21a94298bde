//! Detection accuracy on the simulator's frames against the rendered ground truth: every marked
//! position, the demonstrator's head orientations, sensor noise and lighting variation.

use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Frame, Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use graspflow_sim::Rng;
use graspflow_vision::{hsv, DetectorConfig, ImageView, MarkerDetector, RustDetector};

fn renderer() -> Renderer {
    Renderer::new(Pepper::load_default().expect("URDF"), Intrinsics::default())
}

fn view(frame: &Frame) -> ImageView<'_> {
    ImageView { width: frame.width as usize, height: frame.height as usize, rgb: &frame.rgb }
}

/// `per_position` noisy, variably lit frames at each of the 24 positions.
fn frames(per_position: usize) -> Vec<Frame> {
    let renderer = renderer();
    let pepper = Pepper::load_default().expect("URDF");
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), 21);
    let mut rng = Rng::new(4);
    let mut frames = Vec::new();
    for placement in marked_positions() {
        let demo = demonstrator.demonstrate(placement, per_position).expect("reachable");
        for (yaw, pitch) in demo.head_views_rad {
            let lighting = Lighting { gain: rng.range(0.8, 1.2), noise_std: rng.range(0.0, 4.0) };
            frames.push(renderer.render(yaw, pitch, Some(placement), &lighting, rng.uniform().to_bits()));
        }
    }
    frames
}

#[test]
fn centroids_match_the_ground_truth_over_all_positions_and_head_orientations() {
    let mut detector = RustDetector::new(DetectorConfig::default());
    let frames = frames(12);
    let mut errors = Vec::new();
    for frame in &frames {
        let truth = frame.mark_centroid_px.expect("the demonstrator's views see the mark");
        let found = detector.detect(&view(frame)).expect("detect");
        assert!(found.found, "missed the mark at {truth}");
        errors.push(((found.cx - truth.x).powi(2) + (found.cy - truth.y).powi(2)).sqrt());
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let max = errors.iter().copied().fold(0.0, f64::max);
    println!("centroid error over {} frames: mean {mean:.3} px, max {max:.3} px", errors.len());
    assert!(errors.len() >= 288, "{} frames", errors.len());
    assert!(mean < 0.3, "mean error {mean:.3} px over {} frames", errors.len());
    assert!(max < 1.0, "max error {max:.3} px over {} frames", errors.len());
}

#[test]
fn frames_without_the_cube_give_no_detection() {
    let renderer = renderer();
    let mut detector = RustDetector::new(DetectorConfig::default());
    let mut rng = Rng::new(9);
    for i in 0..40 {
        let (yaw, pitch) = (rng.range(-0.6, 0.6), rng.range(-0.3, 0.5));
        let lighting = Lighting { gain: rng.range(0.8, 1.2), noise_std: 4.0 };
        let frame = renderer.render(yaw, pitch, None, &lighting, i);
        let found = detector.detect(&view(&frame)).expect("detect");
        assert!(!found.found, "false detection at head ({yaw:.2}, {pitch:.2}): {found:?}");
        assert_eq!(found.confidence, 0.0);
    }
}

#[test]
fn specks_and_small_blobs_are_ignored_and_the_choice_is_configurable() {
    let (width, height) = (64, 48);
    let mut rgb = vec![20u8; width * height * 3];
    let mut paint = |x0: usize, y0: usize, side: usize| {
        for y in y0..y0 + side {
            for x in x0..x0 + side {
                rgb[(y * width + x) * 3..(y * width + x) * 3 + 3].copy_from_slice(&[200, 20, 25]);
            }
        }
    };
    paint(5, 5, 1); // a speck: removed by the opening
    paint(10, 8, 8); // the largest blob, centre (13.5, 11.5)
    paint(40, 36, 6); // lower in the image, centre (42.5, 38.5)
    let image = ImageView { width, height, rgb: &rgb };
    let largest = RustDetector::new(DetectorConfig::default()).detect(&image).expect("detect");
    assert!((largest.cx - 13.5).abs() < 1e-9 && (largest.cy - 11.5).abs() < 1e-9, "{largest:?}");
    let lowest = DetectorConfig { choice: "lowest".parse().expect("choice"), ..DetectorConfig::default() };
    let found = RustDetector::new(lowest).detect(&image).expect("detect");
    assert!((found.cx - 42.5).abs() < 1e-9 && (found.cy - 38.5).abs() < 1e-9, "{found:?}");
    let strict = DetectorConfig { min_area_px: 100, ..DetectorConfig::default() };
    assert!(!RustDetector::new(strict).detect(&image).expect("detect").found);
}

#[test]
fn hue_wraps_around_zero() {
    let (hue_orange_red, ..) = hsv(200, 30, 10);
    let (hue_magenta_red, ..) = hsv(200, 10, 30);
    assert!(hue_orange_red < 10.0 && hue_magenta_red > 170.0, "{hue_orange_red} {hue_magenta_red}");
    assert_eq!(hsv(0, 0, 0), (0.0, 0, 0));
    assert_eq!(hsv(255, 255, 255).1, 0);
}
