//! Where the head looks while it searches: a raster over the configured yaw and pitch ranges, its
//! rows taken from the middle of the pitch range outward (the middle row alone sees the whole
//! workspace in front of the robot, so the search usually ends in its first row), starting at the
//! view nearest the head and each row swept from where the last one ended.

use crate::head::HeadAngles;

/// Spacing of the raster, radians: about 60 % and 50 % of the bottom camera's field of view
/// (1.0 x 0.77 rad), so neighbouring views overlap and every point of the ranges is seen well inside
/// some view.
pub const SCAN_STEP_RAD: HeadAngles = (0.6, 0.4);

/// Every view of the raster, row by row, each row swept back from where the last one ended.
pub fn scan_pattern(yaw_rad: (f64, f64), pitch_rad: (f64, f64)) -> Vec<HeadAngles> {
    let rows = scan_rows(yaw_rad, pitch_rad);
    rows.into_iter()
        .enumerate()
        .flat_map(|(index, mut row)| {
            if index % 2 == 1 {
                row.reverse();
            }
            row
        })
        .collect()
}

/// The raster's rows, the middle of the pitch range first, each from low yaw to high.
pub fn scan_rows(yaw_rad: (f64, f64), pitch_rad: (f64, f64)) -> Vec<Vec<HeadAngles>> {
    let yaws = spaced(yaw_rad, SCAN_STEP_RAD.0);
    let mut pitches = spaced(pitch_rad, SCAN_STEP_RAD.1);
    let middle = (pitch_rad.0 + pitch_rad.1) / 2.0;
    pitches.sort_by(|a, b| (a - middle).abs().total_cmp(&(b - middle).abs()));
    pitches.iter().map(|pitch| yaws.iter().map(|yaw| (*yaw, *pitch)).collect()).collect()
}

/// The views of `rows` in the order a search starting at `from` visits them. The view at `from`
/// has been looked at: the first row's views it covers (within half a step) are left out and
/// the farthest of the others comes first, so the head sweeps across the rest of the row
/// (frames taken on the way count); every later row goes from the view nearest the one before.
pub fn scan_from(rows: &[Vec<HeadAngles>], from: HeadAngles) -> Vec<HeadAngles> {
    let mut order = Vec::with_capacity(rows.iter().map(Vec::len).sum());
    let mut at = from;
    for (index, row) in rows.iter().enumerate() {
        let mut left = row.clone();
        if index == 0 {
            left.retain(|view| !covers(from, *view));
            if let Some(farthest) = pick(&left, |a, b| distance(a, from).total_cmp(&distance(b, from))) {
                at = left.remove(farthest);
                order.push(at);
            }
        }
        while let Some(nearest) = pick(&left, |a, b| distance(b, at).total_cmp(&distance(a, at))) {
            at = left.remove(nearest);
            order.push(at);
        }
    }
    if order.is_empty() {
        order.extend(rows.iter().flatten());
    }
    order
}

/// The index of the greatest view of `views` by `order`.
fn pick(views: &[HeadAngles], order: impl Fn(HeadAngles, HeadAngles) -> std::cmp::Ordering) -> Option<usize> {
    (0..views.len()).max_by(|&a, &b| order(views[a], views[b]))
}

/// Whether the view at `from` sees what the scan view `view` would (within half a step).
fn covers(from: HeadAngles, view: HeadAngles) -> bool {
    (from.0 - view.0).abs() < SCAN_STEP_RAD.0 / 2.0 && (from.1 - view.1).abs() < SCAN_STEP_RAD.1 / 2.0
}

fn distance(a: HeadAngles, b: HeadAngles) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

/// Evenly spaced values covering `range` at most `step` apart, both ends included.
fn spaced((low, high): (f64, f64), step: f64) -> Vec<f64> {
    let span = (high - low).max(0.0);
    let gaps = (span / step).ceil().max(1.0) as usize;
    (0..=gaps).map(|i| low + span * i as f64 / gaps as f64).collect()
}
