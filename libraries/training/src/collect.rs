//! Demonstrations from the simulator: the scripted person at the 24 marked positions, each view
//! rendered. `collect_from_sim` detects the mark in each frame straight away; `collect_to_file`
//! writes the frames, head states and demonstrations to an MCAP recording instead (see `demos`).

use crate::demos::{DemoWriter, RecordError, Written};
use crate::progress::progress_bar;
use crate::views::{SampleMaker, Shown, View};
use graspflow_learn::dataset::Sample;
use graspflow_robot::{DescriptionError, Pepper};
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{views_per_position, DemonstrationError, Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Frame, Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use graspflow_sim::Rng;
use graspflow_vision::{DetectError, ImageView};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum CollectError {
    #[error(transparent)]
    Robot(#[from] DescriptionError),
    #[error(transparent)]
    Demonstrate(#[from] DemonstrationError),
    #[error(transparent)]
    Detect(#[from] DetectError),
    #[error(transparent)]
    Record(#[from] RecordError),
}

/// The paper's collection on the simulator: `images` views over the 24 marked positions, each
/// handed to `visit` in order.
fn for_each_view(
    images: usize,
    seed: u64,
    mut visit: impl FnMut(View) -> Result<(), CollectError>,
) -> Result<(), CollectError> {
    let pepper = Pepper::load_default()?;
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), seed);
    let mut rng = Rng::new(seed ^ 0xc011_ec75);
    let positions = marked_positions();
    for (position, (placement, views)) in
        positions.iter().zip(views_per_position(images, positions.len())).enumerate()
    {
        let demonstration = demonstrator.demonstrate(*placement, views)?;
        for &(head_yaw_rad, head_pitch_rad) in &demonstration.head_views_rad {
            let lighting = Lighting { gain: rng.range(0.85, 1.15), noise_std: 2.0 };
            let cube = Some(*placement);
            let frame =
                renderer.render(head_yaw_rad, head_pitch_rad, cube, &lighting, rng.uniform().to_bits());
            visit(View { position, demonstration: &demonstration, head_yaw_rad, head_pitch_rad, frame })?;
        }
    }
    Ok(())
}

fn shown(view: &View) -> Shown {
    Shown {
        position: view.position,
        arm: view.demonstration.arm,
        head_yaw_rad: view.head_yaw_rad,
        head_pitch_rad: view.head_pitch_rad,
        initial: view.demonstration.initial,
        final_angles: view.demonstration.final_angles,
    }
}

fn image_view(frame: &Frame) -> ImageView<'_> {
    ImageView { width: frame.width as usize, height: frame.height as usize, rgb: &frame.rgb }
}

/// The collection, detected: samples and the number of frames without a detection.
pub fn collect_from_sim(images: usize, seed: u64) -> Result<(Vec<Sample>, usize), CollectError> {
    let mut maker = SampleMaker::new();
    let bar = progress_bar(images as u64, "rendering and detecting");
    for_each_view(images, seed, |view| {
        bar.inc(1);
        Ok(maker.add(&shown(&view), &image_view(&view.frame))?)
    })?;
    bar.finish_and_clear();
    Ok((maker.samples, maker.missed))
}

/// `graspflow collect`: the collection written to `out` as an MCAP recording.
pub fn collect_to_file(out: &Path, images: usize, seed: u64) -> Result<Written, CollectError> {
    let mut writer = DemoWriter::create(out, images, seed)?;
    let bar = progress_bar(images as u64, "rendering and recording");
    for_each_view(images, seed, |view| {
        bar.inc(1);
        Ok(writer.write_view(&view)?)
    })?;
    bar.finish_and_clear();
    Ok(writer.finish()?)
}
