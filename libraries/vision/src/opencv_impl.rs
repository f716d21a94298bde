//! The OpenCV detector (feature `opencv`): the same method as [`crate::RustDetector`] in OpenCV
//! calls: `cvtColor` to HSV, two `inRange` for red on both sides of hue 0, a 3x3 opening,
//! `connectedComponentsWithStats`, and `moments` of the redness weights over the blob dilated by the
//! ring.

use crate::{BlobChoice, DetectError, Detection, DetectorConfig, ImageView, MarkerDetector, RING_PX};
use opencv::core::{self, Mat, Point, Scalar, Size, Vector, CV_32F, CV_32S, CV_8UC3};
use opencv::imgproc;
use opencv::prelude::*;

#[derive(Debug)]
pub struct OpenCvDetector {
    config: DetectorConfig,
}

impl OpenCvDetector {
    pub fn new(config: DetectorConfig) -> Self {
        Self { config }
    }
}

impl MarkerDetector for OpenCvDetector {
    fn detect(&mut self, image: &ImageView<'_>) -> Result<Detection, DetectError> {
        detect(image, &self.config)
            .map_err(|err| DetectError { implementation: "opencv", message: err.to_string() })
    }

    fn config(&self) -> &DetectorConfig {
        &self.config
    }
}

fn detect(image: &ImageView<'_>, config: &DetectorConfig) -> opencv::Result<Detection> {
    let rgb = rgb_mat(image)?;
    let mask = red_mask(&rgb, config)?;
    let (mut labels, mut stats, mut centroids) = (Mat::default(), Mat::default(), Mat::default());
    let count =
        imgproc::connected_components_with_stats(&mask, &mut labels, &mut stats, &mut centroids, 8, CV_32S)?;
    let Some(label) = choose(&stats, &centroids, count, config)? else { return Ok(Detection::none(image)) };
    // Weights and moments only around the blob: the rest of the frame holds none of it.
    let window = window(&stats, label, image)?;
    let mut blob = Mat::default();
    core::compare(&labels.roi(window)?, &Scalar::all(f64::from(label)), &mut blob, core::CMP_EQ)?;
    let (cx, cy, area) = soft_centroid(&rgb.roi(window)?.try_clone()?, &blob, config)?;
    let blob_px = *stats.at_2d::<i32>(label, imgproc::CC_STAT_AREA)?;
    let near_border = window.x == 0
        || window.y == 0
        || window.x + window.width == image.width as i32
        || window.y + window.height == image.height as i32;
    let (x, y) = (f64::from(window.x), f64::from(window.y));
    Ok(Detection::found(image, cx + x, cy + y, area, blob_px as u32, near_border))
}

/// The blob's bounding box grown by the ring, inside the image.
fn window(stats: &Mat, label: i32, image: &ImageView<'_>) -> opencv::Result<core::Rect> {
    let at = |field| stats.at_2d::<i32>(label, field).copied();
    let grow = RING_PX as i32;
    let (left, top) = ((at(imgproc::CC_STAT_LEFT)? - grow).max(0), (at(imgproc::CC_STAT_TOP)? - grow).max(0));
    let right = (at(imgproc::CC_STAT_LEFT)? + at(imgproc::CC_STAT_WIDTH)? + grow).min(image.width as i32);
    let bottom = (at(imgproc::CC_STAT_TOP)? + at(imgproc::CC_STAT_HEIGHT)? + grow).min(image.height as i32);
    Ok(core::Rect::new(left, top, right - left, bottom - top))
}

fn rgb_mat(image: &ImageView<'_>) -> opencv::Result<Mat> {
    let flat = Mat::from_slice(image.rgb)?;
    let shaped = flat.reshape(3, image.height as i32)?;
    let mut owned = Mat::default();
    shaped.copy_to(&mut owned)?;
    debug_assert_eq!(owned.typ(), CV_8UC3);
    Ok(owned)
}

fn red_mask(rgb: &Mat, config: &DetectorConfig) -> opencv::Result<Mat> {
    let mut hsv = Mat::default();
    imgproc::cvt_color_def(rgb, &mut hsv, imgproc::COLOR_RGB2HSV)?;
    let (s, v) = (f64::from(config.saturation_min), f64::from(config.value_min));
    let (mut low, mut high, mut both) = (Mat::default(), Mat::default(), Mat::default());
    let low_hue = Scalar::new(f64::from(config.hue_low_max), 255.0, 255.0, 0.0);
    core::in_range(&hsv, &Scalar::new(0.0, s, v, 0.0), &low_hue, &mut low)?;
    let high_hue = Scalar::new(f64::from(config.hue_high_min), s, v, 0.0);
    core::in_range(&hsv, &high_hue, &Scalar::new(180.0, 255.0, 255.0, 0.0), &mut high)?;
    core::bitwise_or(&low, &high, &mut both, &core::no_array())?;
    let kernel = imgproc::get_structuring_element_def(imgproc::MORPH_RECT, Size::new(3, 3))?;
    let mut opened = Mat::default();
    let border = imgproc::morphology_default_border_value()?;
    let anchor = Point::new(-1, -1);
    imgproc::morphology_ex(
        &both,
        &mut opened,
        imgproc::MORPH_OPEN,
        &kernel,
        anchor,
        1,
        core::BORDER_CONSTANT,
        border,
    )?;
    Ok(opened)
}

fn choose(stats: &Mat, centroids: &Mat, count: i32, config: &DetectorConfig) -> opencv::Result<Option<i32>> {
    let mut best: Option<(i32, f64)> = None;
    for label in 1..count {
        let area = *stats.at_2d::<i32>(label, imgproc::CC_STAT_AREA)?;
        if area < config.min_area_px as i32 {
            continue;
        }
        let score = match config.choice {
            BlobChoice::Largest => f64::from(area),
            BlobChoice::Lowest => *centroids.at_2d::<f64>(label, 1)?,
        };
        if best.is_none_or(|(_, s)| score > s) {
            best = Some((label, score));
        }
    }
    Ok(best.map(|(label, _)| label))
}

/// Red minus the larger of green and blue, as f32.
fn redness(rgb: &Mat) -> opencv::Result<Mat> {
    let mut channels = Vector::<Mat>::new();
    core::split(rgb, &mut channels)?;
    let mut green_or_blue = Mat::default();
    core::max(&channels.get(1)?, &channels.get(2)?, &mut green_or_blue)?;
    let mut out = Mat::default();
    core::subtract(&channels.get(0)?, &green_or_blue, &mut out, &core::no_array(), CV_32F)?;
    Ok(out)
}

/// Centroid (in the window) and soft area of the redness weights over the blob dilated by the ring.
fn soft_centroid(rgb: &Mat, blob: &Mat, config: &DetectorConfig) -> opencv::Result<(f64, f64, f64)> {
    let redness = redness(rgb)?;
    let full = interior_redness(&redness, blob)?;
    let floor = config.soft_floor;
    let mut scaled = Mat::default();
    redness.convert_to(&mut scaled, CV_32F, 1.0 / (full - floor), -floor / (full - floor))?;
    let (mut capped, mut weights) = (Mat::default(), Mat::default());
    imgproc::threshold(&scaled, &mut capped, 1.0, 1.0, imgproc::THRESH_TRUNC)?;
    imgproc::threshold(&capped, &mut weights, 0.0, 0.0, imgproc::THRESH_TOZERO)?;
    let side = 2 * RING_PX as i32 + 1;
    let ring_kernel = imgproc::get_structuring_element_def(imgproc::MORPH_RECT, Size::new(side, side))?;
    let mut ring = Mat::default();
    imgproc::dilate_def(blob, &mut ring, &ring_kernel)?;
    let mut masked = Mat::zeros_size(weights.size()?, CV_32F)?.to_mat()?;
    weights.copy_to_masked(&mut masked, &ring)?;
    let m = imgproc::moments(&masked, false)?;
    Ok((m.m10 / m.m00, m.m01 / m.m00, m.m00))
}

/// The mean redness of blob pixels whose four neighbours are in the blob (an erosion by a cross).
fn interior_redness(redness: &Mat, blob: &Mat) -> opencv::Result<f64> {
    let cross = imgproc::get_structuring_element_def(imgproc::MORPH_CROSS, Size::new(3, 3))?;
    let mut interior = Mat::default();
    let border = Scalar::all(0.0);
    imgproc::erode(blob, &mut interior, &cross, Point::new(-1, -1), 1, core::BORDER_CONSTANT, border)?;
    if core::count_non_zero(&interior)? > 0 {
        return Ok(core::mean(redness, &interior)?[0]);
    }
    let (mut max, mut min) = (0.0, 0.0);
    core::min_max_loc(redness, Some(&mut min), Some(&mut max), None, None, blob)?;
    Ok(max)
}
