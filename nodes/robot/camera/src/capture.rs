//! Video files and camera devices through OpenCV's `VideoCapture` (feature `opencv`).

use crate::convert::{Layout, RawFrame};
use opencv::core::Mat;
use opencv::prelude::*;
use opencv::videoio::{VideoCapture, CAP_ANY};

#[derive(Debug, thiserror::Error)]
#[error("cannot open {what}: {cause}")]
pub struct CaptureOpenError {
    pub what: String,
    pub cause: OpenCause,
}

/// Why a video file or device did not open.
#[derive(Debug, thiserror::Error)]
pub enum OpenCause {
    #[error("no such file")]
    NoSuchFile,
    #[error("OpenCV could not open it")]
    NotOpened,
    #[error("{0}")]
    OpenCv(opencv::Error),
}

/// One frame that could not be read or used; the source goes on with the next.
#[derive(Debug, thiserror::Error)]
#[error("{what}: {cause}")]
pub struct CaptureFrameError {
    pub what: String,
    pub cause: FrameCause,
}

#[derive(Debug, thiserror::Error)]
pub enum FrameCause {
    #[error("{0}")]
    OpenCv(opencv::Error),
    #[error("{0}-channel frames are not supported")]
    Channels(i32),
}

#[derive(Debug)]
pub struct CaptureSource {
    capture: VideoCapture,
    what: String,
}

impl CaptureSource {
    /// A video file.
    pub fn open_file(path: &std::path::Path) -> Result<Self, CaptureOpenError> {
        let what = format!("video file {}", path.display());
        if !path.is_file() {
            return Err(CaptureOpenError { what, cause: OpenCause::NoSuchFile });
        }
        Self::opened(VideoCapture::from_file(path, CAP_ANY), what)
    }

    /// A camera device: a V4L2 index (`0`) or a device path (`/dev/video0`).
    pub fn open_device(device: &str) -> Result<Self, CaptureOpenError> {
        let capture = match device.parse::<i32>() {
            Ok(index) => VideoCapture::new(index, CAP_ANY),
            Err(_) => VideoCapture::from_file(device, CAP_ANY),
        };
        Self::opened(capture, format!("camera device {device}"))
    }

    fn opened(capture: opencv::Result<VideoCapture>, what: String) -> Result<Self, CaptureOpenError> {
        let cause = match capture.and_then(|capture| capture.is_opened().map(|open| (capture, open))) {
            Ok((capture, true)) => return Ok(Self { capture, what }),
            Ok((_, false)) => OpenCause::NotOpened,
            Err(err) => OpenCause::OpenCv(err),
        };
        Err(CaptureOpenError { what, cause })
    }

    /// The next frame, `None` at the end of the stream.
    pub fn next_frame(&mut self) -> Option<Result<RawFrame, CaptureFrameError>> {
        let mut mat = Mat::default();
        let frame = match self.capture.read(&mut mat) {
            Ok(false) => return None,
            Ok(true) => raw_frame(&mat),
            Err(err) => Err(FrameCause::OpenCv(err)),
        };
        Some(frame.map_err(|cause| CaptureFrameError { what: self.what.clone(), cause }))
    }
}

fn raw_frame(mat: &Mat) -> Result<RawFrame, FrameCause> {
    let layout = match mat.channels() {
        1 => Layout::Gray,
        3 => Layout::Bgr,
        n => return Err(FrameCause::Channels(n)),
    };
    let continuous =
        if mat.is_continuous() { mat.clone() } else { mat.try_clone().map_err(FrameCause::OpenCv)? };
    let samples = continuous.data_bytes().map_err(FrameCause::OpenCv)?.to_vec();
    Ok(RawFrame { width: mat.cols() as usize, height: mat.rows() as usize, layout, samples })
}
