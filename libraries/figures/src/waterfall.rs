//! A waterfall of stages: one row each, a bar over its median and a line on to its p99, as
//! `graspflow trace -o` draws a hop trace.

use crate::canvas::{save_png, text, Area, DrawError, FigureError};
use plotters::prelude::*;
use std::path::Path;

/// What a row is, which picks its colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    Node,
    Hop,
    Total,
}

/// One stage: where its bar starts and how far its p50 and p99 reach, in ms.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub label: String,
    pub kind: RowKind,
    pub start_ms: f64,
    pub p50_ms: f64,
    pub p99_ms: f64,
}

/// Draws `rows` (the first at the top) under `caption` into the PNG `path`.
pub fn write(path: &Path, caption: &str, rows: &[Row]) -> Result<(), FigureError> {
    save_png(path, (1000, 90 + 34 * rows.len() as u32), |area| draw(area, caption, rows))
}

fn color(kind: RowKind) -> RGBColor {
    match kind {
        RowKind::Node => RGBColor(46, 125, 50),
        RowKind::Hop => RGBColor(21, 101, 192),
        RowKind::Total => RGBColor(120, 120, 120),
    }
}

fn draw(area: &Area, caption: &str, rows: &[Row]) -> Result<(), DrawError> {
    let right = rows.iter().map(|row| row.start_ms + row.p99_ms).fold(0.1, f64::max) * 1.05;
    let count = rows.len() as i32;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, text(20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(300)
        // A discrete range of plotters holds both ends: 0..count - 1 is `count` segments.
        .build_cartesian_2d(0.0..right, (0..(count - 1).max(1)).into_segmented())?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(rows.len())
        .y_label_formatter(&|segment| label(rows, segment))
        .x_desc("ms after the source published the frame")
        .label_style(text(14))
        .draw()?;
    for (i, row) in rows.iter().enumerate() {
        // Rows from the top: row 0 is drawn in the highest segment.
        let (y, start) = (count - 1 - i as i32, row.start_ms);
        let width = row.p50_ms.max(right * 0.002);
        let bar = [(start, SegmentValue::Exact(y)), (start + width, SegmentValue::Exact(y + 1))];
        chart.draw_series(std::iter::once(Rectangle::new(bar, color(row.kind).filled())))?;
        let line = vec![(start, SegmentValue::CenterOf(y)), (start + row.p99_ms, SegmentValue::CenterOf(y))];
        chart.draw_series(std::iter::once(PathElement::new(line, BLACK.stroke_width(2))))?;
    }
    Ok(())
}

fn label(rows: &[Row], segment: &SegmentValue<i32>) -> String {
    let SegmentValue::CenterOf(y) = segment else { return String::new() };
    let index = rows.len() as i32 - 1 - y;
    usize::try_from(index).ok().and_then(|i| rows.get(i)).map(|row| row.label.clone()).unwrap_or_default()
}
