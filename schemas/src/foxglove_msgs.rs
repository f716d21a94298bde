//! `foxglove_msgs`: annotations Foxglove's image panel draws over a camera image.

use crate::builtin_interfaces::Time;
use crate::Message;
use serde::{Deserialize, Serialize};

pub const POINTS_LINE_LOOP: u8 = 2;
pub const POINTS_LINE_STRIP: u8 = 3;

/// `foxglove_msgs/msg/ImageAnnotations`: shapes in pixel coordinates of one image, drawn by the
/// image panel over the image whose stamp matches.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ImageAnnotations {
    pub circles: Vec<CircleAnnotation>,
    pub points: Vec<PointsAnnotation>,
    pub texts: Vec<TextAnnotation>,
}

/// `foxglove_msgs/msg/Point2`: pixels from the top-left corner of the top-left pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point2 {
    pub x: f64,
    pub y: f64,
}

/// `foxglove_msgs/msg/Color`, each channel 0..1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Color {
    pub r: f64,
    pub g: f64,
    pub b: f64,
    pub a: f64,
}

/// `foxglove_msgs/msg/CircleAnnotation`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CircleAnnotation {
    pub timestamp: Time,
    pub position: Point2,
    pub diameter: f64,
    pub thickness: f64,
    pub fill_color: Color,
    pub outline_color: Color,
}

/// `foxglove_msgs/msg/PointsAnnotation`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointsAnnotation {
    pub timestamp: Time,
    #[serde(rename = "type")]
    pub points_type: u8,
    pub points: Vec<Point2>,
    pub outline_color: Color,
    pub outline_colors: Vec<Color>,
    pub fill_color: Color,
    pub thickness: f64,
}

/// `foxglove_msgs/msg/TextAnnotation`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TextAnnotation {
    pub timestamp: Time,
    pub position: Point2,
    pub text: String,
    pub font_size: f64,
    pub text_color: Color,
    pub background_color: Color,
}

impl Message for ImageAnnotations {
    const TYPE_NAME: &'static str = "foxglove_msgs/msg/ImageAnnotations";
    const DEFINITION: &'static str = concat!(
        image_annotations_msg!(),
        dependency!("foxglove_msgs/CircleAnnotation", circle_annotation_msg!()),
        dependency!("builtin_interfaces/Time", time_msg!()),
        dependency!("foxglove_msgs/Point2", point2_msg!()),
        dependency!("foxglove_msgs/Color", color_msg!()),
        dependency!("foxglove_msgs/PointsAnnotation", points_annotation_msg!()),
        dependency!("foxglove_msgs/TextAnnotation", text_annotation_msg!()),
    );
}
