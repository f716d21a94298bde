//! Video files and camera devices through OpenCV's `VideoCapture` (feature `opencv`).

use crate::convert::{Layout, RawFrame};
use crate::folder::FileError;
use opencv::core::Mat;
use opencv::prelude::*;
use opencv::videoio::{VideoCapture, CAP_ANY};
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
#[error("cannot open {what}: {message}")]
pub struct CaptureOpenError {
    pub what: String,
    pub message: String,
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
        let fail = |message: String| CaptureOpenError { what: what.clone(), message };
        if !path.is_file() {
            return Err(fail("no such file".into()));
        }
        let capture = VideoCapture::from_file(path, CAP_ANY).map_err(|e| fail(e.to_string()))?;
        Self::opened(capture, what)
    }

    /// A camera device: a V4L2 index (`0`) or a device path (`/dev/video0`).
    pub fn open_device(device: &str) -> Result<Self, CaptureOpenError> {
        let what = format!("camera device {device}");
        let fail = |message: String| CaptureOpenError { what: what.clone(), message };
        let capture = match device.parse::<i32>() {
            Ok(index) => VideoCapture::new(index, CAP_ANY),
            Err(_) => VideoCapture::from_file(device, CAP_ANY),
        }
        .map_err(|e| fail(e.to_string()))?;
        Self::opened(capture, what)
    }

    fn opened(capture: VideoCapture, what: String) -> Result<Self, CaptureOpenError> {
        match capture.is_opened() {
            Ok(true) => Ok(Self { capture, what }),
            Ok(false) => Err(CaptureOpenError { what, message: "OpenCV could not open it".into() }),
            Err(err) => Err(CaptureOpenError { what, message: err.to_string() }),
        }
    }

    /// The next frame, `None` at the end of the stream.
    pub fn next_frame(&mut self) -> Option<Result<RawFrame, FileError>> {
        let mut mat = Mat::default();
        match self.capture.read(&mut mat) {
            Ok(false) => None,
            Ok(true) => Some(
                raw_frame(&mat).map_err(|message| FileError { path: PathBuf::from(&self.what), message }),
            ),
            Err(err) => Some(Err(FileError { path: PathBuf::from(&self.what), message: err.to_string() })),
        }
    }
}

fn raw_frame(mat: &Mat) -> Result<RawFrame, String> {
    let layout = match mat.channels() {
        1 => Layout::Gray,
        3 => Layout::Bgr,
        4 => return Err("4-channel frames are not supported".into()),
        n => return Err(format!("{n}-channel frame")),
    };
    let continuous =
        if mat.is_continuous() { mat.clone() } else { mat.try_clone().map_err(|e| e.to_string())? };
    let samples = continuous.data_bytes().map_err(|e| e.to_string())?.to_vec();
    Ok(RawFrame { width: mat.cols() as usize, height: mat.rows() as usize, layout, samples })
}
