//! Demonstrations from the simulator: the scripted person at the 24 marked positions, each image
//! rendered and run through the detector.

use super::progress_bar;
use anyhow::Result;
use graspflow_detector::{DetectorConfig, ImageView, MarkerDetector, RustDetector};
use graspflow_learn::dataset::Sample;
use graspflow_robot::{default_urdf, Pepper};
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{views_per_position, Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use graspflow_sim::Rng;

/// The paper's collection on the simulator: `images` over the 24 marked positions.
pub fn collect_from_sim(images: usize, seed: u64) -> Result<(Vec<Sample>, usize)> {
    let pepper = Pepper::load(&default_urdf())?;
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), seed);
    let mut detector = RustDetector::new(DetectorConfig::default());
    let mut rng = Rng::new(seed ^ 0xc011_ec75);
    let positions = marked_positions();
    let (mut samples, mut missed) = (Vec::new(), 0);
    let bar = progress_bar(images as u64, "rendering and detecting");
    for (position, (placement, views)) in
        positions.iter().zip(views_per_position(images, positions.len())).enumerate()
    {
        let demo = demonstrator.demonstrate(*placement, views)?;
        for (yaw, pitch) in demo.head_views_rad {
            let lighting = Lighting { gain: rng.range(0.85, 1.15), noise_std: 2.0 };
            let frame = renderer.render(yaw, pitch, Some(*placement), &lighting, rng.uniform().to_bits());
            let view =
                ImageView { width: frame.width as usize, height: frame.height as usize, rgb: &frame.rgb };
            let found = detector.detect(&view)?;
            bar.inc(1);
            let image = samples.len() + missed;
            if !found.found {
                missed += 1;
                continue;
            }
            samples.push(Sample {
                image,
                position,
                arm: demo.arm,
                cx: found.cx,
                cy: found.cy,
                head_pitch: pitch,
                head_yaw: yaw,
                initial: demo.initial,
                final_angles: demo.final_angles,
            });
        }
    }
    bar.finish_and_clear();
    Ok((samples, missed))
}
