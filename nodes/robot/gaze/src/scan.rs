//! Where the head looks while it searches: a raster over the configured yaw and pitch ranges, its
//! rows taken from the middle of the pitch range outward (the middle row alone sees the whole
//! workspace in front of the robot, so the search usually ends in its first row) and each row swept
//! from where the last one ended.

use crate::head::HeadAngles;

/// Spacing of the raster, radians: about 60 % and 50 % of the bottom camera's field of view
/// (1.0 x 0.77 rad), so neighbouring views overlap and every point of the ranges is seen well inside
/// some view.
pub const SCAN_STEP_RAD: HeadAngles = (0.6, 0.4);

/// The raster's views in the order the search visits them.
pub fn scan_pattern(yaw_rad: (f64, f64), pitch_rad: (f64, f64)) -> Vec<HeadAngles> {
    let yaws = spaced(yaw_rad, SCAN_STEP_RAD.0);
    let mut pitches = spaced(pitch_rad, SCAN_STEP_RAD.1);
    let middle = (pitch_rad.0 + pitch_rad.1) / 2.0;
    pitches.sort_by(|a, b| (a - middle).abs().total_cmp(&(b - middle).abs()));
    pitches
        .iter()
        .enumerate()
        .flat_map(|(row, pitch)| {
            let mut row_yaws = yaws.clone();
            if row % 2 == 1 {
                row_yaws.reverse();
            }
            row_yaws.into_iter().map(move |yaw| (yaw, *pitch))
        })
        .collect()
}

/// Evenly spaced values covering `range` at most `step` apart, both ends included.
fn spaced((low, high): (f64, f64), step: f64) -> Vec<f64> {
    let span = (high - low).max(0.0);
    let gaps = (span / step).ceil().max(1.0) as usize;
    (0..=gaps).map(|i| low + span * i as f64 / gaps as f64).collect()
}
