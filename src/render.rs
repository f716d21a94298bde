//! `graspflow mcap render`: the arguments and the line printed; the picture is drawn by
//! `graspflow_figures::render`.

use anyhow::Result;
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
        let rendered = graspflow_figures::render::render(&self.file, self.at, &self.output)?;
        let moment = &rendered.moment;
        let frame = moment.image.as_ref().map_or("none".into(), |image| {
            format!("{}.{:09}", image.header.stamp.sec, image.header.stamp.nanosec)
        });
        println!(
            "{}: {} at {:.3} s (frame {frame}, {} frames of the arm, hand path of {} points)",
            self.output.display(),
            self.file.display(),
            rendered.at_secs,
            moment.poses.len(),
            moment.hand_path.len()
        );
        Ok(())
    }
}
