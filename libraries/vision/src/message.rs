//! A [`Detection`] as the `graspflow_msgs/MarkerDetection` that goes on the bus.

use crate::Detection;
use graspflow_schemas::graspflow_msgs::MarkerDetection;
use graspflow_schemas::std_msgs::Header;

/// The message for a detection in the frame with `frame_header`; the frame's stamp identifies it
/// downstream.
pub fn to_message(detection: &Detection, frame_header: &Header) -> MarkerDetection {
    MarkerDetection {
        header: frame_header.clone(),
        found: detection.found,
        cx: detection.cx,
        cy: detection.cy,
        area_px: detection.area_px.round() as u32,
        confidence: detection.confidence,
        image_width: detection.width as u32,
        image_height: detection.height as u32,
    }
}
