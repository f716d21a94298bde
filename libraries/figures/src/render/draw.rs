//! The picture of a [`Moment`]: the camera panel as Foxglove's image panel draws it, and the
//! scene from the side and from above (torso frame; the table and cube as the simulator placed
//! them, the arm's links as lines between the recorded frames).

use super::error::RenderError;
use super::moment::Moment;
use crate::canvas::{save_png, text, Area, DrawError};
use graspflow_schemas::foxglove_msgs::{Color as AnnotationColor, ImageAnnotations};
use graspflow_schemas::sensor_msgs::Image;
use graspflow_schemas::visualization_msgs::Marker;
use plotters::prelude::*;
use std::path::Path;

const CAMERA_PX: (u32, u32) = (480, 360);
const VIEW_PX: u32 = 280;

/// Which two torso axes a view shows, horizontally and vertically.
#[derive(Clone, Copy)]
enum View {
    /// From the robot's right: x forward to the right, z up.
    Side,
    /// From above: y (the robot's left) to the left, x forward up.
    Top,
}

impl View {
    fn project(self, [x, y, z]: [f64; 3]) -> (f64, f64) {
        match self {
            View::Side => (x, z),
            View::Top => (-y, x),
        }
    }

    fn ranges(self) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
        match self {
            View::Side => (-0.2..0.7, -0.35..0.45),
            View::Top => (-0.5..0.5, -0.2..0.7),
        }
    }

    fn caption(self) -> &'static str {
        match self {
            View::Side => "side: x forward, z up (m)",
            View::Top => "top: x forward, across -y (m)",
        }
    }
}

pub fn save(moment: &Moment, path: &Path) -> Result<(), RenderError> {
    if let Some(image) = &moment.image {
        check_rgb8(image)?;
    }
    Ok(save_png(path, (CAMERA_PX.0 + 2 * VIEW_PX, CAMERA_PX.1), |root| {
        let (camera_area, views) = root.split_horizontally(CAMERA_PX.0);
        let (side, top) = views.split_horizontally(VIEW_PX);
        camera(&camera_area, moment)?;
        view(&side, moment, View::Side)?;
        view(&top, moment, View::Top)
    })?)
}

/// The camera panel reads the frame as rgb8; checked before drawing starts.
fn check_rgb8(image: &Image) -> Result<(), RenderError> {
    let (width, height) = (image.width as usize, image.height as usize);
    if image.encoding != "rgb8" || image.data.len() < width * height * 3 {
        return Err(RenderError::NotRgb8 {
            encoding: image.encoding.clone(),
            width: image.width,
            height: image.height,
        });
    }
    Ok(())
}

fn camera(area: &Area, moment: &Moment) -> Result<(), DrawError> {
    let Some(image) = &moment.image else {
        area.draw(&Text::new("no camera frame yet", (20, 20), text(16)))?;
        return Ok(());
    };
    let scale = f64::from(CAMERA_PX.0) / f64::from(image.width.max(1));
    draw_pixels(area, image, scale)?;
    if let Some(annotation) = &moment.annotation {
        draw_annotation(area, annotation, scale)?;
    }
    let label =
        format!("/camera/image {}.{:03}", image.header.stamp.sec, image.header.stamp.nanosec / 1_000_000);
    area.draw(&Text::new(label, (6, CAMERA_PX.1 as i32 - 18), text(13).color(&WHITE)))?;
    Ok(())
}

/// `image`, already checked to be rgb8, scaled by `scale` into the panel.
fn draw_pixels(area: &Area, image: &Image, scale: f64) -> Result<(), DrawError> {
    let (width, height) = (image.width as usize, image.height as usize);
    for y in 0..CAMERA_PX.1 {
        for x in 0..CAMERA_PX.0 {
            let (u, v) = ((f64::from(x) / scale) as usize, (f64::from(y) / scale) as usize);
            let i = (v.min(height - 1) * width + u.min(width - 1)) * 3;
            area.draw_pixel(
                (x as i32, y as i32),
                &RGBColor(image.data[i], image.data[i + 1], image.data[i + 2]),
            )?;
        }
    }
    Ok(())
}

fn rgb(color: &AnnotationColor) -> RGBColor {
    let channel = |c: f64| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
    RGBColor(channel(color.r), channel(color.g), channel(color.b))
}

fn draw_annotation(area: &Area, annotation: &ImageAnnotations, scale: f64) -> Result<(), DrawError> {
    let at = |x: f64, y: f64| ((x * scale) as i32, (y * scale) as i32);
    for circle in &annotation.circles {
        let style = rgb(&circle.outline_color).stroke_width(circle.thickness.max(1.0) as u32);
        let radius = (circle.diameter * scale / 2.0) as i32;
        area.draw(&Circle::new(at(circle.position.x, circle.position.y), radius, style))?;
    }
    for points in &annotation.points {
        let path: Vec<(i32, i32)> = points.points.iter().map(|p| at(p.x, p.y)).collect();
        area.draw(&PathElement::new(path, rgb(&points.outline_color).stroke_width(2)))?;
    }
    for label in &annotation.texts {
        let color = rgb(&label.text_color);
        let style = text((label.font_size * scale) as u32).color(&color);
        area.draw(&Text::new(label.text.clone(), at(label.position.x, label.position.y), style))?;
    }
    Ok(())
}

fn view(area: &Area, moment: &Moment, view: View) -> Result<(), DrawError> {
    let (horizontal, vertical) = view.ranges();
    let mut chart = ChartBuilder::on(area)
        .caption(view.caption(), text(14))
        .margin(8)
        .x_label_area_size(22)
        .y_label_area_size(34)
        .build_cartesian_2d(horizontal, vertical)?;
    chart.configure_mesh().x_labels(5).y_labels(5).label_style(text(11)).light_line_style(WHITE).draw()?;
    for marker in moment.boxes.values() {
        chart.draw_series(std::iter::once(box_of(marker, view)))?;
    }
    let point = |name: &str| moment.poses.get(name).map(|p| view.project(p.translation.vector.into()));
    let links = moment.parents.iter().filter_map(|(child, parent)| Some(vec![point(parent)?, point(child)?]));
    chart.draw_series(links.map(|ends| PathElement::new(ends, RGBColor(90, 90, 100).stroke_width(3))))?;
    chart.draw_series(
        moment.poses.keys().filter_map(|name| point(name)).map(|p| Circle::new(p, 2, BLACK.filled())),
    )?;
    let (r, g, b) = moment.hand_path_rgb;
    let color = RGBColor((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8);
    let path = moment.hand_path.iter().map(|p| view.project([p.x, p.y, p.z]));
    chart.draw_series(LineSeries::new(path, color.stroke_width(2)))?;
    Ok(())
}

/// A marker's box projected on the view: the rectangle its centre and size span.
fn box_of(marker: &Marker, view: View) -> Rectangle<(f64, f64)> {
    let c = marker.pose.position;
    let s = marker.scale;
    let (x0, y0) = view.project([c.x - s.x / 2.0, c.y - s.y / 2.0, c.z - s.z / 2.0]);
    let (x1, y1) = view.project([c.x + s.x / 2.0, c.y + s.y / 2.0, c.z + s.z / 2.0]);
    let channel = |v: f32| (v.clamp(0.0, 1.0) * 255.0) as u8;
    let color = RGBColor(channel(marker.color.r), channel(marker.color.g), channel(marker.color.b));
    Rectangle::new([(x0, y0), (x1, y1)], color.mix(0.85).filled())
}
