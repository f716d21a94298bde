//! The simulator's demonstrations for `graspflow collect` and `graspflow train`: graspflow-sim's
//! collection handed to graspflow-training as views. Kept here, on the simulator's side, so the
//! training library never sees the simulated world.

use anyhow::Result;
use graspflow_robot::Pepper;
use graspflow_sim::collection::{for_each_view, SimView};
use graspflow_sim::demonstrator::DemonstratorConfig;
use graspflow_sim::scene::marked_positions;
use graspflow_training::demos::{DemoWriter, Written};
use graspflow_training::progress::progress_bar;
use graspflow_training::train::Demonstrations;
use graspflow_training::views::{SampleMaker, Shown, View};
use graspflow_vision::ImageView;
use std::path::Path;

fn view<'a>(sim: &'a SimView) -> View<'a> {
    let demo = sim.demonstration;
    let shown = Shown {
        position: sim.position,
        arm: demo.arm,
        head_yaw_rad: sim.head_yaw_rad,
        head_pitch_rad: sim.head_pitch_rad,
        initial: demo.initial,
        final_angles: demo.final_angles,
    };
    let (width, height) = (sim.frame.width as usize, sim.frame.height as usize);
    View { shown, image: ImageView { width, height, rgb: &sim.frame.rgb } }
}

/// The lateral offsets of the marked table positions, which `train` holds positions out by.
pub fn positions_y_m() -> Vec<f64> {
    marked_positions().iter().map(|p| p.y_m).collect()
}

/// The collection, detected: the samples and the frames without a detection. `demonstrator` names
/// the scripted person (`DemonstratorConfig::named`).
pub fn collect_from_sim(demonstrator: &str, images: usize, seed: u64) -> Result<Demonstrations> {
    let config = DemonstratorConfig::named(demonstrator)?;
    eprintln!("collecting {images} demonstration images from the simulator (seed {seed}, demonstrator {demonstrator})");
    let mut maker = SampleMaker::new();
    let bar = progress_bar(images as u64, "rendering and detecting");
    let pepper = Pepper::load_default()?;
    for_each_view(&pepper, config, images, seed, |sim| -> Result<()> {
        bar.inc(1);
        let view = view(&sim);
        Ok(maker.add(&view.shown, &view.image)?)
    })?;
    bar.finish_and_clear();
    let source = format!("pepper_sim rendering, {demonstrator} scripted demonstrator");
    Ok(Demonstrations { samples: maker.samples, missed: maker.missed, source })
}

/// `graspflow collect`: the collection written to `out` as an MCAP recording.
pub fn collect_to_file(out: &Path, demonstrator: &str, images: usize, seed: u64) -> Result<Written> {
    let config = DemonstratorConfig::named(demonstrator)?;
    let mut writer = DemoWriter::create(out, images, seed)?;
    let pepper = Pepper::load_default()?;
    let bar = progress_bar(images as u64, "rendering and recording");
    for_each_view(&pepper, config, images, seed, |sim| -> Result<()> {
        bar.inc(1);
        Ok(writer.write_view(&view(&sim))?)
    })?;
    bar.finish_and_clear();
    Ok(writer.finish()?)
}
