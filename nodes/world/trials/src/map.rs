//! The top-down success map: every placement coloured by its outcome, the demonstrated positions
//! marked, as the robot sees the table (forward up, its left on the left).

use crate::Outcome;
use graspflow_figures::canvas::{save_png, text, Area, DrawError, FigureError};
use graspflow_sim::scene::marked_positions;
use plotters::prelude::*;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
#[error("success map: {0}")]
pub struct MapError(#[from] pub FigureError);

fn colour(outcome: &Outcome) -> RGBColor {
    match outcome.failure.as_deref() {
        None => RGBColor(30, 150, 60),
        Some("missed") => RGBColor(220, 120, 0),
        Some("collision") => RGBColor(200, 0, 0),
        Some("not_found") => RGBColor(120, 60, 180),
        Some("wrong_arm") => RGBColor(0, 120, 200),
        Some(_) => RGBColor(90, 90, 90),
    }
}

const LEGEND: [(&str, RGBColor); 6] = [
    ("success", RGBColor(30, 150, 60)),
    ("missed", RGBColor(220, 120, 0)),
    ("collision", RGBColor(200, 0, 0)),
    ("not_found", RGBColor(120, 60, 180)),
    ("wrong_arm", RGBColor(0, 120, 200)),
    ("other failure", RGBColor(90, 90, 90)),
];

/// Draws `outcomes` into `path` (PNG, 800 x 560), titled `title`.
pub fn draw_success_map(path: &Path, outcomes: &[Outcome], title: &str) -> Result<(), MapError> {
    Ok(save_png(path, (800, 560), |root| draw(root, outcomes, title))?)
}

fn draw(root: &Area, outcomes: &[Outcome], title: &str) -> Result<(), DrawError> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, text(20))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.32f64..-0.32f64, 0.19f64..0.31f64)?;
    chart
        .configure_mesh()
        .x_desc("y (m, the robot's left to the left)")
        .y_desc("x (m, forward)")
        .label_style(text(13))
        .draw()?;
    let marked = marked_positions().into_iter().map(|p| Cross::new((p.y_m, p.x_m), 6, BLACK.stroke_width(2)));
    chart.draw_series(marked)?;
    let dots = outcomes.iter().map(|o| Circle::new((o.y_m, o.x_m), 5, colour(o).filled()));
    chart.draw_series(dots)?;
    for (name, colour) in LEGEND {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(name)
            .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
    }
    chart
        .draw_series(std::iter::empty::<Cross<(f64, f64), i32>>())?
        .label("demonstrated position")
        .legend(|(x, y)| Cross::new((x, y), 5, BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(text(12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
