//! The top-down success map: every placement coloured by its outcome, the demonstrated positions
//! marked, as the robot sees the table (forward up, its left on the left).

use crate::Outcome;
use graspflow_sim::scene::marked_positions;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

const FONT: &str = "sans-serif";

#[derive(Debug, thiserror::Error)]
#[error("success map {path}: {message}")]
pub struct MapError {
    pub path: String,
    pub message: String,
}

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
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, graspflow_assets::DEJAVU_SANS);
    });
    let fail = |message: String| MapError { path: path.display().to_string(), message };
    let (width, height) = (800u32, 560u32);
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(&root, outcomes, title).map_err(fail)?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    write_png(path, width, height, &rgb).map_err(|e| fail(e.to_string()))
}

fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), Box<dyn std::error::Error>> {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut encoder = png::Encoder::new(file, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(rgb)?;
    Ok(())
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw(root: &Area, outcomes: &[Outcome], title: &str) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 20))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.32f64..-0.32f64, 0.19f64..0.31f64)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("y (m, the robot's left to the left)")
        .y_desc("x (m, forward)")
        .label_style((FONT, 13))
        .draw()
        .map_err(|e| e.to_string())?;
    let marked = marked_positions().into_iter().map(|p| Cross::new((p.y_m, p.x_m), 6, BLACK.stroke_width(2)));
    chart.draw_series(marked).map_err(|e| e.to_string())?;
    let dots = outcomes.iter().map(|o| Circle::new((o.y_m, o.x_m), 5, colour(o).filled()));
    chart.draw_series(dots).map_err(|e| e.to_string())?;
    for (name, colour) in LEGEND {
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(|e| e.to_string())?
            .label(name)
            .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
    }
    chart
        .draw_series(std::iter::empty::<Cross<(f64, f64), i32>>())
        .map_err(|e| e.to_string())?
        .label("demonstrated position")
        .legend(|(x, y)| Cross::new((x, y), 5, BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}
