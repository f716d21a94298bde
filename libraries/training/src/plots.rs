//! The report's charts on a [`graspflow_figures::canvas`] area: overlaid error histograms and
//! lines on a log scale, each with a legend.

use graspflow_figures::canvas::{text, Area, DrawError};
use plotters::prelude::*;

/// One histogram's data: a name for the legend, the values and a colour.
#[derive(Debug)]
pub struct Series<'a> {
    pub name: String,
    pub values: &'a [f64],
    pub color: RGBColor,
}

/// Counts of `values` in `bins` equal bins over [0, `upper`); values at or beyond land in the last.
pub fn bin_counts(values: &[f64], upper: f64, bins: usize) -> Vec<usize> {
    let mut counts = vec![0; bins];
    for value in values {
        let bin = ((value / upper) * bins as f64).floor().max(0.0) as usize;
        counts[bin.min(bins - 1)] += 1;
    }
    counts
}

/// Overlaid histograms of errors (mm) with a legend giving each series' mean and maximum.
pub fn histogram(area: &Area, title: &str, series: &[Series]) -> Result<(), DrawError> {
    let upper = series.iter().flat_map(|s| s.values.iter().copied()).fold(1.0, f64::max) * 1.05;
    const BINS: usize = 40;
    let counts: Vec<Vec<usize>> = series.iter().map(|s| bin_counts(s.values, upper, BINS)).collect();
    let tallest = counts.iter().flatten().copied().max().unwrap_or(1).max(1);
    let mut chart = ChartBuilder::on(area)
        .caption(title, text(22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..upper, 0..(tallest + tallest / 10 + 1))?;
    chart
        .configure_mesh()
        .x_desc("final hand-position error (mm)")
        .y_desc("count")
        .label_style(text(14))
        .draw()?;
    let width = upper / BINS as f64;
    for (s, counts) in series.iter().zip(&counts) {
        let bars = counts.iter().enumerate().map(|(i, count)| {
            let x = i as f64 * width;
            Rectangle::new([(x, 0), (x + width, *count)], s.color.mix(0.45).filled())
        });
        let mean = s.values.iter().sum::<f64>() / s.values.len().max(1) as f64;
        let max = s.values.iter().copied().fold(0.0, f64::max);
        let label = format!("{}: n {}, mean {mean:.2} mm, max {max:.2} mm", s.name, s.values.len());
        let color = s.color;
        chart
            .draw_series(bars)?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled()));
    }
    legend(&mut chart)
}

/// One line's data: a name for the legend, its (x, y) points and a colour.
#[derive(Debug)]
pub struct Line {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
}

/// Lines of (x, y) with a legend, `y` on a log scale.
pub fn lines(
    area: &Area,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    series: &[Line],
) -> Result<(), DrawError> {
    let points = series.iter().flat_map(|line| line.points.iter());
    let (x_max, y_min, y_max) = points
        .fold((1.0_f64, f64::MAX, f64::MIN_POSITIVE), |(x, lo, hi), (px, py)| {
            (x.max(*px), lo.min(*py), hi.max(*py))
        });
    let mut chart = ChartBuilder::on(area)
        .caption(title, text(22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_max, (y_min.max(1e-12)..y_max * 1.5).log_scale())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .light_line_style(WHITE)
        .label_style(text(14))
        .draw()?;
    for line in series {
        let color = line.color;
        chart
            .draw_series(LineSeries::new(line.points.iter().copied(), color.stroke_width(2)))?
            .label(line.name.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], color.stroke_width(2)));
    }
    legend(&mut chart)
}

/// The series' labels, top right.
fn legend<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
) -> Result<(), DrawError> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(text(14))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// A palette that tells several lines apart.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

#[cfg(test)]
mod tests {
    use super::bin_counts;

    #[test]
    fn bins_count_every_value_once_and_clamp_the_top() {
        assert_eq!(bin_counts(&[0.0, 0.5, 0.99, 1.0, 5.0], 1.0, 2), vec![1, 4]);
    }
}
