//! Where the head looks while it searches: a serpentine raster over the configured yaw and pitch
//! ranges, spaced so that neighbouring views overlap (the bottom camera sees about 1.0 x 0.77 rad).

use crate::head::HeadAngles;

/// Spacing of the raster, radians: about half the field of view each way, so every point of the
/// ranges is seen well inside some view.
pub const SCAN_STEP_RAD: HeadAngles = (0.4, 0.3);

/// The raster's views, nearest row (highest pitch, looking down at the table's near part) first.
pub fn scan_pattern(yaw_rad: (f64, f64), pitch_rad: (f64, f64)) -> Vec<HeadAngles> {
    let yaws = spaced(yaw_rad, SCAN_STEP_RAD.0);
    let pitches = spaced(pitch_rad, SCAN_STEP_RAD.1);
    pitches
        .iter()
        .rev()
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
