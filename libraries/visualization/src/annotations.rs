//! A detection drawn over its camera frame.

use graspflow_schemas::foxglove_msgs::{
    CircleAnnotation, Color, ImageAnnotations, Point2, PointsAnnotation, TextAnnotation, POINTS_LINE_STRIP,
};
use graspflow_schemas::graspflow_msgs::MarkerDetection;

const MARK: Color = Color { r: 0.1, g: 1.0, b: 0.2, a: 1.0 };
const CLEAR: Color = Color { r: 0.0, g: 0.0, b: 0.0, a: 0.0 };
const LABEL_BACKGROUND: Color = Color { r: 0.0, g: 0.0, b: 0.0, a: 0.6 };
const CROSS_HALF_PX: f64 = 6.0;
const MIN_DIAMETER_PX: f64 = 8.0;

/// The annotation of one detection, stamped with its frame's stamp. Foxglove counts pixels from
/// the top-left corner of the top-left pixel; detections count from its centre (OpenCV), so
/// positions move by half a pixel.
pub fn annotate(detection: &MarkerDetection) -> ImageAnnotations {
    let timestamp = detection.header.stamp;
    if !detection.found {
        let text = label(timestamp, Point2 { x: 4.0, y: 14.0 }, "no mark".into());
        return ImageAnnotations { texts: vec![text], ..Default::default() };
    }
    let centre = Point2 { x: detection.cx + 0.5, y: detection.cy + 0.5 };
    // The diameter of a disc of the mark's area, so the circle grows as the mark nears.
    let diameter = (4.0 * f64::from(detection.area_px) / std::f64::consts::PI).sqrt().max(MIN_DIAMETER_PX);
    let circle = CircleAnnotation {
        timestamp,
        position: centre,
        diameter,
        thickness: 2.0,
        fill_color: CLEAR,
        outline_color: MARK,
    };
    let text = format!("mark ({:.1}, {:.1}) {} px", detection.cx, detection.cy, detection.area_px);
    let below = Point2 { x: centre.x - diameter / 2.0, y: centre.y + diameter / 2.0 + 12.0 };
    ImageAnnotations {
        circles: vec![circle],
        points: cross(timestamp, centre),
        texts: vec![label(timestamp, below, text)],
    }
}

fn cross(timestamp: graspflow_schemas::builtin_interfaces::Time, centre: Point2) -> Vec<PointsAnnotation> {
    let line = |dx: f64, dy: f64| PointsAnnotation {
        timestamp,
        points_type: POINTS_LINE_STRIP,
        points: vec![
            Point2 { x: centre.x - dx, y: centre.y - dy },
            Point2 { x: centre.x + dx, y: centre.y + dy },
        ],
        outline_color: MARK,
        thickness: 1.0,
        ..Default::default()
    };
    vec![line(CROSS_HALF_PX, 0.0), line(0.0, CROSS_HALF_PX)]
}

fn label(
    timestamp: graspflow_schemas::builtin_interfaces::Time,
    position: Point2,
    text: String,
) -> TextAnnotation {
    TextAnnotation {
        timestamp,
        position,
        text,
        font_size: 12.0,
        text_color: MARK,
        background_color: LABEL_BACKGROUND,
    }
}
