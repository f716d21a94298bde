//! The renderer against the camera model: the mark's rendered centroid is the projection of its
//! 3D centre, frames are deterministic by seed, and an empty table shows no red.

use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::render::{Frame, Lighting, Renderer};
use graspflow_sim::scene::{marked_positions, Placement};
use nalgebra::Point2;

fn renderer() -> Renderer {
    Renderer::new(Pepper::load_default().expect("URDF"), Intrinsics::default())
}

/// The red-weighted centroid of a noise-free frame.
fn red_centroid(frame: &Frame) -> Option<Point2<f64>> {
    let (mut sum, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for (i, px) in frame.rgb.chunks(3).enumerate() {
        let redness = (f64::from(px[0]) - f64::from(px[1].max(px[2]))).max(0.0);
        if redness > 10.0 {
            let (x, y) = ((i % frame.width as usize) as f64, (i / frame.width as usize) as f64);
            sum += redness;
            sx += redness * x;
            sy += redness * y;
        }
    }
    (sum > 0.0).then(|| Point2::new(sx / sum, sy / sum))
}

#[test]
fn distortion_round_trips() {
    let intrinsics = Intrinsics::default();
    for (u, v) in [(0.0, 0.0), (319.0, 239.0), (156.0, 126.0), (40.0, 200.0)] {
        let (x, y) = intrinsics.undistort(Point2::new(u, v));
        let back = intrinsics.distort(x, y);
        assert!((back - Point2::new(u, v)).norm() < 1e-6, "({u}, {v}) -> {back}");
    }
}

#[test]
fn the_reported_centroid_is_the_rendered_one_and_near_the_projected_centre() {
    let renderer = renderer();
    let mut checked = 0;
    for placement in marked_positions() {
        for (yaw, pitch) in [(0.0, 0.0), (0.25, 0.1), (-0.25, 0.1), (0.0, 0.25)] {
            let frame = renderer.render(yaw, pitch, Some(placement), &Lighting::default(), 1);
            let Some(centre) = frame.mark_centre_px else { continue };
            if centre.x < 20.0 || centre.y < 20.0 || centre.x > 299.0 || centre.y > 219.0 {
                continue; // a mark cut by the image border has another centroid
            }
            let truth = frame.mark_centroid_px.expect("a mark in view covers pixels");
            let seen = red_centroid(&frame).expect("a visible mark is red");
            let view = format!("{placement:?} head ({yaw}, {pitch})");
            assert!((seen - truth).norm() < 0.1, "{view}: rendered {seen}, reported {truth}");
            // A 2 cm mark seen obliquely from 25 cm: perspective moves its area centroid up to
            // about half a pixel from the image of its centre.
            assert!((truth - centre).norm() < 0.6, "{view}: centroid {truth}, projected centre {centre}");
            checked += 1;
        }
    }
    assert!(checked > 40, "only {checked} views checked");
}

#[test]
fn the_same_seed_gives_the_same_bytes() {
    let renderer = renderer();
    let lighting = Lighting { gain: 0.9, noise_std: 3.0 };
    let place = Some(Placement::at(0.27, 0.03));
    let a = renderer.render(0.1, 0.05, place, &lighting, 42);
    assert_eq!(a, renderer.render(0.1, 0.05, place, &lighting, 42));
    assert_ne!(a.rgb, renderer.render(0.1, 0.05, place, &lighting, 43).rgb);
}

#[test]
fn an_empty_table_has_no_red() {
    let frame = renderer().render(0.0, 0.0, None, &Lighting { gain: 1.1, noise_std: 4.0 }, 7);
    assert_eq!(frame.rgb.len(), 320 * 240 * 3);
    assert!(frame.mark_centre_px.is_none() && frame.mark_area_px == 0.0);
    // The mark is about 150 steps redder than green or blue; noise of 4 steps never gets near.
    let reddish =
        frame.rgb.chunks(3).filter(|px| i32::from(px[0]) - i32::from(px[1].max(px[2])) > 60).count();
    assert_eq!(reddish, 0);
}
