//! Finding the red mark on the cube in a camera frame: its centroid (Cx, Cy), the paper's only cue
//! of where the cube is. The `marker_detector` node program (`nodes/robot/marker_detector/`) runs
//! it on every frame of the graph.
//!
//! Method ([`RustDetector`], no system libraries; an OpenCV twin with the same interface behind the
//! `opencv` feature): HSV threshold where red wraps around hue 0 (both ends), a 3x3 opening, the
//! chosen 8-connected component above a minimum area, and a sub-pixel centroid from image moments
//! weighted by how red each pixel of the blob and a ring around it is.
//!
//! [`DetectorConfig`] (defaults, OpenCV's HSV scales: hue 0..180, saturation and value 0..255):
//! `hue_low_max` (10), `hue_high_min` (170), `saturation_min` (100), `value_min` (50),
//! `min_area_px` (20), `choice` (`largest`, or `lowest`: the blob nearest the image bottom),
//! `soft_floor` (20: redness, red minus max(green, blue), counted as none of the mark). The node's
//! parameters, which fill it, are in `graspflow-marker-detector`.

mod message;
mod rust_impl;

#[cfg(feature = "opencv")]
mod opencv_impl;

pub use message::to_message;
pub use rust_impl::{hsv, RustDetector};

#[cfg(feature = "opencv")]
pub use opencv_impl::OpenCvDetector;

/// Which red blob is the mark when there are several.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BlobChoice {
    #[default]
    Largest,
    /// The one lowest in the image, nearest the robot.
    Lowest,
}

/// A blob choice that is neither `largest` nor `lowest`.
#[derive(Debug, thiserror::Error)]
#[error("unknown blob choice {0:?}: largest or lowest")]
pub struct UnknownBlobChoice(pub String);

impl std::str::FromStr for BlobChoice {
    type Err = UnknownBlobChoice;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "largest" => Ok(Self::Largest),
            "lowest" => Ok(Self::Lowest),
            other => Err(UnknownBlobChoice(other.to_string())),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetectorConfig {
    pub hue_low_max: f32,
    pub hue_high_min: f32,
    pub saturation_min: u8,
    pub value_min: u8,
    pub min_area_px: u32,
    pub choice: BlobChoice,
    pub soft_floor: f64,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        Self {
            hue_low_max: 10.0,
            hue_high_min: 170.0,
            saturation_min: 100,
            value_min: 50,
            min_area_px: 20,
            choice: BlobChoice::Largest,
            soft_floor: 20.0,
        }
    }
}

/// A borrowed rgb8 image, rows packed (`rgb.len() == width * height * 3`).
#[derive(Clone, Copy, Debug)]
pub struct ImageView<'a> {
    pub width: usize,
    pub height: usize,
    pub rgb: &'a [u8],
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ImageError {
    #[error("encoding {0:?} is not rgb8")]
    Encoding(String),
    #[error("a {width}x{height} rgb8 image with step {step} needs {needed} bytes, has {have}")]
    Size { width: u32, height: u32, step: u32, needed: usize, have: usize },
    #[error("a {width}x{height} image is too small to hold a mark")]
    TooSmall { width: u32, height: u32 },
}

impl<'a> ImageView<'a> {
    /// A view of an `rgb8` `sensor_msgs/Image` whose rows are packed.
    pub fn of(image: &'a graspflow_schemas::sensor_msgs::Image) -> Result<Self, ImageError> {
        let (width, height, step) = (image.width, image.height, image.step);
        if image.encoding != "rgb8" {
            return Err(ImageError::Encoding(image.encoding.clone()));
        }
        if width < 3 || height < 3 {
            return Err(ImageError::TooSmall { width, height });
        }
        let needed = width as usize * height as usize * 3;
        if step != width * 3 || image.data.len() != needed {
            return Err(ImageError::Size { width, height, step, needed, have: image.data.len() });
        }
        Ok(Self { width: width as usize, height: height as usize, rgb: &image.data })
    }
}

/// What a detector found in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    pub found: bool,
    /// Centroid, pixels from the top-left corner (OpenCV convention: pixel centres at integers).
    pub cx: f64,
    pub cy: f64,
    /// Soft area (partly covered pixels counted by their share).
    pub area_px: f64,
    /// Pixels of the thresholded blob.
    pub blob_px: u32,
    /// 0 (nothing) .. 1: grows with the soft area up to 100 px; halved for a blob within two
    /// pixels of the image border (its centroid is then that of the visible part).
    pub confidence: f32,
    pub width: usize,
    pub height: usize,
}

impl Detection {
    pub fn none(image: &ImageView<'_>) -> Self {
        Self {
            found: false,
            cx: 0.0,
            cy: 0.0,
            area_px: 0.0,
            blob_px: 0,
            confidence: 0.0,
            width: image.width,
            height: image.height,
        }
    }

    pub(crate) fn found(
        image: &ImageView<'_>,
        cx: f64,
        cy: f64,
        area_px: f64,
        blob_px: u32,
        near_border: bool,
    ) -> Self {
        let size = (area_px / 100.0).min(1.0) as f32;
        let confidence = if near_border { size * 0.5 } else { size };
        Self { found: true, cx, cy, area_px, blob_px, confidence, width: image.width, height: image.height }
    }
}

/// A red-marker detector; the implementations agree to within 0.1 px.
pub trait MarkerDetector: Send {
    fn detect(&mut self, image: &ImageView<'_>) -> Result<Detection, DetectError>;
    fn config(&self) -> &DetectorConfig;
}

/// How far around the thresholded blob partly red pixels are counted.
pub(crate) const RING_PX: usize = 2;

/// A detector implementation failed on a frame (the pure-Rust one never does).
#[derive(Debug, thiserror::Error)]
#[error("{implementation} detector: {message}")]
pub struct DetectError {
    pub implementation: &'static str,
    pub message: String,
}
