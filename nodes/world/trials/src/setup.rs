//! Where each trial puts the cube, how far its start state is perturbed, and how high the table
//! is: the evaluation modes.

use graspflow_robot::ik;
use graspflow_robot::{Arm, Pepper, ToolPoint};
use graspflow_sim::scene::{marked_positions, Placement, REACH_ABS_Y_M, REACH_X_M};
use graspflow_sim::Rng;

/// The band of either arm around y = 0 (the demonstrator's).
pub const OVERLAP_BAND_M: f64 = 0.03;
/// How far beyond the demonstrated band `extrapolate` places the cube.
pub const EXTRAPOLATE_M: f64 = 0.015;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlacementMode {
    /// Uniform in the band the marked positions span.
    Random,
    /// The 24 marked positions in turn.
    Grid,
    /// Up to 15 mm beyond the demonstrated band, where the arm still reaches.
    Extrapolate,
}

impl PlacementMode {
    pub fn name(&self) -> &'static str {
        match self {
            Self::Random => "random",
            Self::Grid => "grid",
            Self::Extrapolate => "extrapolate",
        }
    }
}

/// A placement mode that is none of `random`, `grid`, `extrapolate`.
#[derive(Debug, thiserror::Error)]
#[error("{0:?} is not a placement (random | grid | extrapolate)")]
pub struct UnknownPlacement(pub String);

impl std::str::FromStr for PlacementMode {
    type Err = UnknownPlacement;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "random" => Ok(Self::Random),
            "grid" => Ok(Self::Grid),
            "extrapolate" => Ok(Self::Extrapolate),
            other => Err(UnknownPlacement(other.to_string())),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialSetup {
    pub trial: u32,
    /// Where the cube is, on a table `placement.table_offset_m` higher than the demonstrations'.
    pub placement: Placement,
    /// The arm a person would use; `None` in the middle band, where either is right.
    pub expected_arm: Option<Arm>,
}

/// `count` trials, seeded: placements per `mode`, each on a table `table_offset_m` higher.
pub fn plan_trials(
    pepper: &Pepper,
    mode: PlacementMode,
    count: u32,
    seed: u64,
    table_offset_m: f64,
) -> Vec<TrialSetup> {
    let mut rng = Rng::new(seed ^ 0x5eed_7a1e);
    let grid = marked_positions();
    (0..count)
        .map(|trial| {
            let (x_m, y_m) = match mode {
                PlacementMode::Random => random_in_band(&mut rng),
                PlacementMode::Grid => {
                    (grid[trial as usize % grid.len()].x_m, grid[trial as usize % grid.len()].y_m)
                }
                PlacementMode::Extrapolate => beyond_band(pepper, &mut rng),
            };
            let placement = Placement { x_m, y_m, table_offset_m };
            TrialSetup { trial, placement, expected_arm: expected_arm(y_m) }
        })
        .collect()
}

fn random_in_band(rng: &mut Rng) -> (f64, f64) {
    let x_m = rng.range(REACH_X_M.0, REACH_X_M.1);
    let abs_y_m = rng.range(REACH_ABS_Y_M.0, REACH_ABS_Y_M.1);
    (x_m, if rng.uniform() < 0.5 { abs_y_m } else { -abs_y_m })
}

/// A point at most [`EXTRAPOLATE_M`] outside the band (in x, in |y|, or both) that the expected
/// arm's hand point still reaches (IK).
fn beyond_band(pepper: &Pepper, rng: &mut Rng) -> (f64, f64) {
    let widen = |(low, high): (f64, f64)| (low - EXTRAPOLATE_M, high + EXTRAPOLATE_M);
    let (x_range, y_range) = (widen(REACH_X_M), widen(REACH_ABS_Y_M));
    loop {
        let x_m = rng.range(x_range.0, x_range.1);
        let abs_y_m = rng.range(y_range.0.max(0.0), y_range.1);
        let inside = (REACH_X_M.0..=REACH_X_M.1).contains(&x_m)
            && (REACH_ABS_Y_M.0..=REACH_ABS_Y_M.1).contains(&abs_y_m);
        let y_m = if rng.uniform() < 0.5 { abs_y_m } else { -abs_y_m };
        if !inside && reachable(pepper, x_m, y_m) {
            return (x_m, y_m);
        }
    }
}

fn reachable(pepper: &Pepper, x_m: f64, y_m: f64) -> bool {
    let (arm, side) = if y_m >= 0.0 { (Arm::Left, 1.0) } else { (Arm::Right, -1.0) };
    // The demonstrator's grasping posture, as the start of the search.
    let seed = [0.8, 0.3 * side, -0.3 * side, -1.2 * side, 0.0];
    let centre = Placement::at(x_m, y_m).cube_centre();
    ik::solve(pepper, arm, ToolPoint::default(), &centre, &seed).is_ok()
}

fn expected_arm(y_m: f64) -> Option<Arm> {
    if y_m.abs() < OVERLAP_BAND_M / 2.0 {
        None
    } else if y_m > 0.0 {
        Some(Arm::Left)
    } else {
        Some(Arm::Right)
    }
}
