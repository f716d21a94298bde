//! **`marker_detector`**: finds the red mark on the cube in each camera frame and publishes its
//! centroid (Cx, Cy), the paper's only cue of where the cube is.
//!
//! - Subscribes to `image` (`sensor_msgs/msg/Image`, `rgb8`; keep-latest is the natural queue
//!   policy: a detector that falls behind should see the newest frame).
//! - Publishes `detection` (`graspflow_msgs/msg/MarkerDetection`) for **every** frame: the centroid
//!   in pixels from the top-left corner, the pixel area, a confidence and the frame's stamp, or
//!   `found: false`, so downstream tells "nothing seen" from "nothing arrived".
//!
//! Method ([`RustDetector`], no system libraries; an OpenCV twin with the same interface behind the
//! `opencv` feature): HSV threshold where red wraps around hue 0 (both ends), a 3x3 opening, the
//! chosen 8-connected component above a minimum area, and a sub-pixel centroid from image moments
//! weighted by how red each pixel of the blob and a ring around it is.
//!
//! Parameters (defaults, OpenCV's HSV scales: hue 0..180, saturation and value 0..255):
//! `hue_low_max` (10), `hue_high_min` (170), `saturation_min` (100), `value_min` (50),
//! `min_area_px` (20), `choice` (`largest`, or `lowest`: the blob nearest the image bottom),
//! `soft_floor` (20: redness, red minus max(green, blue), counted as none of the mark),
//! `implementation` (`rust`, or `opencv` when built with the feature).

use graspflow_schemas::graspflow_msgs::MarkerDetection;
use graspflow_schemas::sensor_msgs::Image;
use graspflow_schemas::Message;
use graspflow_sdk::{
    Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger, POLL_INTERVAL,
};
use graspflow_vision::{
    to_message, BlobChoice, DetectError, DetectorConfig, ImageError, ImageView, MarkerDetector, RustDetector,
};

/// Why one frame gave no detection (logged, and the frame skipped).
#[derive(Debug, thiserror::Error)]
enum FrameError {
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error(transparent)]
    Detect(#[from] DetectError),
}

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "marker_detector",
    summary: "find the red mark in each camera frame: centroid (Cx, Cy), area, confidence",
    params: &[
        ParamInfo::new("hue_low_max", ParamKind::Number, "red hues up from 0 (10, of 180)"),
        ParamInfo::new("hue_high_min", ParamKind::Number, "red hues down from 180 (170)"),
        ParamInfo::new("saturation_min", ParamKind::Count, "least saturation, 0..255 (100)"),
        ParamInfo::new("value_min", ParamKind::Count, "least value, 0..255 (50)"),
        ParamInfo::new("min_area_px", ParamKind::Count, "smallest blob that is a mark (20)"),
        ParamInfo::new("choice", ParamKind::String, "which of several blobs: largest | lowest (largest)"),
        ParamInfo::new("soft_floor", ParamKind::Number, "redness that counts as none of the mark (20)"),
        ParamInfo::new("implementation", ParamKind::String, "rust | opencv (rust)"),
    ],
    inputs: Ports::Fixed(&[PortInfo { name: "image", msg_type: Some(Image::TYPE_NAME) }]),
    outputs: Ports::Fixed(&[PortInfo { name: "detection", msg_type: Some(MarkerDetection::TYPE_NAME) }]),
    trigger: Trigger::Inputs,
};

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let mut detector = detector(ctx, config(ctx)?)?;
    let mut frames = ctx.input::<Image>("image")?;
    let detections = ctx.output::<MarkerDetection>("detection")?;
    let (mut seen, mut skipped) = (0u64, 0u64);
    while !ctx.should_stop() {
        let frame = match frames.recv_timeout(POLL_INTERVAL) {
            Ok(Some(frame)) => frame,
            Ok(None) => continue,
            Err(err) => {
                skipped += 1;
                tracing::warn!("skipped a frame: {err}");
                continue;
            }
        };
        let detection = ImageView::of(&frame)
            .map_err(FrameError::from)
            .and_then(|view| detector.detect(&view).map_err(FrameError::from));
        match detection {
            Ok(detection) => {
                seen += 1;
                detections.publish(&to_message(&detection, &frame.header))?;
            }
            Err(err) => {
                skipped += 1;
                tracing::warn!(skipped, "skipped a frame: {err}");
            }
        }
    }
    tracing::info!(frames = seen, skipped, "marker_detector done");
    Ok(())
}

fn config(ctx: &Context) -> Result<DetectorConfig, NodeError> {
    let defaults = DetectorConfig::default();
    let choice: String = ctx.param_or("choice", "largest".to_string())?;
    let choice: BlobChoice = choice.parse().map_err(|message| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter choice: {message}"),
    })?;
    Ok(DetectorConfig {
        hue_low_max: ctx.param_or("hue_low_max", defaults.hue_low_max)?,
        hue_high_min: ctx.param_or("hue_high_min", defaults.hue_high_min)?,
        saturation_min: ctx.param_or("saturation_min", defaults.saturation_min)?,
        value_min: ctx.param_or("value_min", defaults.value_min)?,
        min_area_px: ctx.param_or("min_area_px", defaults.min_area_px)?,
        choice,
        soft_floor: ctx.param_or("soft_floor", defaults.soft_floor)?,
    })
}

fn detector(ctx: &Context, config: DetectorConfig) -> Result<Box<dyn MarkerDetector>, NodeError> {
    let implementation: String = ctx.param_or("implementation", "rust".to_string())?;
    match implementation.as_str() {
        "rust" => Ok(Box::new(RustDetector::new(config))),
        #[cfg(feature = "opencv")]
        "opencv" => Ok(Box::new(graspflow_vision::OpenCvDetector::new(config))),
        other => Err(NodeError::Failed {
            node: ctx.id().to_string(),
            message: format!("parameter implementation: {other:?} is not built in (rust{})", opencv_hint()),
        }),
    }
}

fn opencv_hint() -> &'static str {
    if cfg!(feature = "opencv") {
        ", opencv"
    } else {
        "; opencv needs `--features opencv`"
    }
}
