//! `graspflow mcap render`: one moment of a recording as a picture, the project's own stand-in
//! for a Foxglove screenshot: the camera frame with the detection drawn as Foxglove's image panel
//! draws its annotation, and beside it the arm from the recorded transforms, the planned hand
//! path and the simulator's table and cube, seen from the side and from above.

mod draw;
mod moment;

use anyhow::{Context as _, Result};
use graspflow_recording::Recording;
use std::path::PathBuf;

/// Draw one moment of a recording: camera with detection, arm, hand path (PNG).
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// A recording made with `graspflow run --record` of a graph that publishes /tf (the grasp
    /// pipelines do).
    file: PathBuf,
    /// Seconds from the recording's start (default: 1.5 s after the first planned
    /// hand path, when the arm is on its way).
    #[arg(long, value_name = "SECONDS")]
    at: Option<f64>,
    /// The picture to write.
    #[arg(short, long, value_name = "FILE.png")]
    output: PathBuf,
}

impl RenderArgs {
    pub fn run(self) -> Result<()> {
        let recording =
            Recording::open(&self.file).with_context(|| format!("opening {}", self.file.display()))?;
        let at_secs = match self.at {
            Some(at) => at,
            None => moment::first_hand_path_secs(&recording).map_or(0.0, |secs| secs + 1.5),
        };
        let moment = moment::Moment::of(&recording, at_secs)?;
        draw::save(&moment, &self.output)?;
        println!(
            "{}: {} at {:.3} s (frame {}, {} frames of the arm, hand path of {} points)",
            self.output.display(),
            self.file.display(),
            at_secs,
            moment.image.as_ref().map_or("none".into(), |image| format!(
                "{}.{:09}",
                image.header.stamp.sec, image.header.stamp.nanosec
            )),
            moment.poses.len(),
            moment.hand_path.len()
        );
        Ok(())
    }
}
