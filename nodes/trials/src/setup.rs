//! Where each trial puts the cube and the head.

use graspflow_robot::{Arm, Pepper};
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{DemonstrationError, Demonstrator, DemonstratorConfig};
use graspflow_sim::render::Renderer;
use graspflow_sim::scene::{marked_positions, Placement, REACH_ABS_Y_M, REACH_X_M};
use graspflow_sim::Rng;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlacementMode {
    Random,
    Grid,
}

impl std::str::FromStr for PlacementMode {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "random" => Ok(Self::Random),
            "grid" => Ok(Self::Grid),
            other => Err(format!("{other:?} is not a placement (random | grid)")),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialSetup {
    pub trial: u32,
    pub placement: Placement,
    pub head_yaw_rad: f64,
    pub head_pitch_rad: f64,
    /// The arm a person would use; `None` in the middle band, where either is right.
    pub expected_arm: Option<Arm>,
}

/// `count` trials, seeded: placements per `mode`, and a head orientation that sees each.
pub fn plan_trials(
    pepper: &Pepper,
    mode: PlacementMode,
    count: u32,
    seed: u64,
) -> Result<Vec<TrialSetup>, DemonstrationError> {
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    let config = DemonstratorConfig::default();
    let mut demonstrator = Demonstrator::new(pepper, &renderer, config, seed);
    let mut rng = Rng::new(seed ^ 0x5eed_7a1e);
    let grid = marked_positions();
    (0..count)
        .map(|trial| {
            let placement = match mode {
                PlacementMode::Random => random_placement(&mut rng),
                PlacementMode::Grid => grid[trial as usize % grid.len()],
            };
            let (head_yaw_rad, head_pitch_rad) = demonstrator.head_view(&placement)?;
            let expected_arm = expected_arm(&placement, config.overlap_band_m);
            Ok(TrialSetup { trial, placement, head_yaw_rad, head_pitch_rad, expected_arm })
        })
        .collect()
}

fn random_placement(rng: &mut Rng) -> Placement {
    let x_m = rng.range(REACH_X_M.0, REACH_X_M.1);
    let abs_y_m = rng.range(REACH_ABS_Y_M.0, REACH_ABS_Y_M.1);
    let y_m = if rng.uniform() < 0.5 { abs_y_m } else { -abs_y_m };
    Placement { x_m, y_m }
}

fn expected_arm(placement: &Placement, band_m: f64) -> Option<Arm> {
    if placement.y_m.abs() < band_m / 2.0 {
        None
    } else if placement.y_m > 0.0 {
        Some(Arm::Left)
    } else {
        Some(Arm::Right)
    }
}
