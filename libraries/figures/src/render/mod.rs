//! `graspflow mcap render`: one moment of a recording as a picture, the project's own stand-in
//! for a Foxglove screenshot: the camera frame with the detection drawn as Foxglove's image panel
//! draws its annotation, and beside it the arm from the recorded transforms, the planned hand
//! path and the simulator's table and cube, seen from the side and from above.

mod draw;
mod error;
mod moment;

pub use error::{RenderError, CAMERA_TOPIC};
pub use moment::{first_hand_path_secs, Moment};

use graspflow_recording::Recording;
use std::path::Path;

/// The moment drawn, and when it is (seconds from the recording's start).
#[derive(Debug)]
pub struct Rendered {
    pub at_secs: f64,
    pub moment: Moment,
}

/// Draws the moment `at_secs` into `recording` (default: 1.5 s after the first planned hand path,
/// when the arm is on its way) to `output` as PNG.
pub fn render(recording: &Path, at_secs: Option<f64>, output: &Path) -> Result<Rendered, RenderError> {
    let opened = Recording::open(recording).map_err(|cause| RenderError::Open { cause })?;
    let at_secs = match at_secs {
        Some(at) => at,
        None => first_hand_path_secs(&opened).map_or(0.0, |secs| secs + 1.5),
    };
    let moment = Moment::of(&opened, at_secs)?;
    draw::save(&moment, output)?;
    Ok(Rendered { at_secs, moment })
}
