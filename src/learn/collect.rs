//! Demonstrations from the simulator: the scripted person at the 24 marked positions, each view
//! rendered. `collect_from_sim` detects the mark in each frame straight away; `collect_cmd` writes
//! the frames, head states and demonstrations to an MCAP recording instead (see `demos`).

use super::demos::DemoWriter;
use super::progress_bar;
use anyhow::Result;
use graspflow_detector::{DetectorConfig, ImageView, MarkerDetector, RustDetector};
use graspflow_learn::dataset::Sample;
use graspflow_learn::trajectory::Point;
use graspflow_robot::{Arm, Pepper};
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{views_per_position, Demonstration, Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Frame, Lighting, Renderer};
use graspflow_sim::scene::marked_positions;
use graspflow_sim::Rng;
use std::path::Path;

/// One view of a demonstration: which demonstration, the head orientation and the frame.
pub struct View<'a> {
    pub position: usize,
    pub demonstration: &'a Demonstration,
    pub head_yaw_rad: f64,
    pub head_pitch_rad: f64,
    pub frame: Frame,
}

/// The paper's collection on the simulator: `images` views over the 24 marked positions, each
/// handed to `visit` in order.
fn for_each_view(images: usize, seed: u64, mut visit: impl FnMut(View) -> Result<()>) -> Result<()> {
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

/// What one image teaches, before its mark is detected.
#[derive(Clone, Debug)]
pub struct Shown {
    pub position: usize,
    pub arm: Arm,
    pub head_yaw_rad: f64,
    pub head_pitch_rad: f64,
    pub initial: Point,
    pub final_angles: Point,
}

/// Turns images into samples with the detector; frames without a detection are counted.
#[derive(Debug)]
pub struct SampleMaker {
    detector: RustDetector,
    pub samples: Vec<Sample>,
    pub missed: usize,
}

impl SampleMaker {
    pub fn new() -> Self {
        Self { detector: RustDetector::new(DetectorConfig::default()), samples: Vec::new(), missed: 0 }
    }

    pub fn add(&mut self, shown: &Shown, image: &ImageView) -> Result<()> {
        let found = self.detector.detect(image)?;
        let index = self.samples.len() + self.missed;
        if !found.found {
            self.missed += 1;
            return Ok(());
        }
        self.samples.push(Sample {
            image: index,
            position: shown.position,
            arm: shown.arm,
            cx: found.cx,
            cy: found.cy,
            head_pitch: shown.head_pitch_rad,
            head_yaw: shown.head_yaw_rad,
            initial: shown.initial,
            final_angles: shown.final_angles,
        });
        Ok(())
    }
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
pub fn collect_from_sim(images: usize, seed: u64) -> Result<(Vec<Sample>, usize)> {
    let mut maker = SampleMaker::new();
    let bar = progress_bar(images as u64, "rendering and detecting");
    for_each_view(images, seed, |view| {
        bar.inc(1);
        maker.add(&shown(&view), &image_view(&view.frame))
    })?;
    bar.finish_and_clear();
    Ok((maker.samples, maker.missed))
}

/// `graspflow collect`: the collection written to `out` as an MCAP recording.
pub fn collect_cmd(out: &Path, images: usize, seed: u64) -> Result<()> {
    let mut writer = DemoWriter::create(out, images, seed)?;
    let bar = progress_bar(images as u64, "rendering and recording");
    for_each_view(images, seed, |view| {
        bar.inc(1);
        writer.write_view(&view)
    })?;
    bar.finish_and_clear();
    let summary = writer.finish()?;
    println!("{summary}");
    Ok(())
}
