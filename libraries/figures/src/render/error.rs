//! Why a moment could not be drawn; shared by finding the moment and drawing it.

use crate::canvas::FigureError;
use graspflow_recording::OpenError;
use std::path::PathBuf;

/// The camera topic whose frames the picture shows.
pub const CAMERA_TOPIC: &str = "/camera/image";

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// `cause` names the file.
    #[error("opening {cause}")]
    Open { cause: OpenError },
    #[error("{}: the recording holds no messages", path.display())]
    Empty { path: PathBuf },
    #[error("--at {at_secs}: {} lasts {duration_secs:.3} s; give 0 to {duration_secs:.3}", path.display())]
    OutOfRange { path: PathBuf, at_secs: f64, duration_secs: f64 },
    #[error(
        "{}: nothing to draw yet: no {CAMERA_TOPIC} frame and no /tf by then (record a grasp pipeline, which publishes both)",
        path.display()
    )]
    NothingToDraw { path: PathBuf },
    #[error("the camera frame is {encoding} {width}x{height}, not rgb8")]
    NotRgb8 { encoding: String, width: u32, height: u32 },
    #[error(transparent)]
    Figure(#[from] FigureError),
}
