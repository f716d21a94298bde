//! The table the robot works at, as the user measured it (torso frame, metres), and the check
//! that a plan keeps every link of the arm (`graspflow_robot::collision`) at least a margin away
//! from its top over the whole motion, the hand closed at the end included.

use crate::plan::Plan;
use graspflow_robot::collision::{arm_shape, nearest, table_top};
use graspflow_robot::{ArmAngles, Pepper, ARM_JOINTS};

/// How finely a plan is sampled: a link moving at the arm's top speed travels under 1 cm between
/// samples.
const SAMPLE_SECS: f64 = 0.005;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableScene {
    pub top_z_m: f64,
    pub x_m: (f64, f64),
    pub y_m: (f64, f64),
    /// Nearer than this to the top is refused.
    pub margin_m: f64,
}

/// A plan that would bring `link` within the margin of the table `at_secs` into it.
#[derive(Clone, Debug, PartialEq)]
pub struct TooClose {
    pub link: String,
    pub at_secs: f64,
    pub clearance_m: f64,
}

#[derive(Clone, Debug)]
pub struct TableGuard {
    pub pepper: Pepper,
    pub scene: TableScene,
}

impl TableGuard {
    /// The first moment of `plan` (then of its goal with the hand at `closed_hand`) at which a
    /// link comes nearer the table than the margin.
    pub fn check(&self, plan: &Plan, closed_hand: Option<f64>) -> Result<(), TooClose> {
        let duration_secs = plan.duration_secs();
        let samples = (duration_secs / SAMPLE_SECS).ceil().max(1.0) as usize;
        for k in 0..=samples {
            let at_secs = duration_secs * k as f64 / samples as f64;
            let row = plan.at(at_secs);
            self.check_row(plan, &row, row.get(ARM_JOINTS).copied().unwrap_or(1.0), at_secs)?;
        }
        match closed_hand {
            Some(opening) => self.check_row(plan, plan.goal(), opening, duration_secs),
            None => Ok(()),
        }
    }

    fn check_row(&self, plan: &Plan, row: &[f64], opening: f64, at_secs: f64) -> Result<(), TooClose> {
        let angles: ArmAngles = std::array::from_fn(|j| row.get(j).copied().unwrap_or(0.0));
        let shape = arm_shape(&self.pepper, plan.arm, &angles, opening);
        let TableScene { top_z_m, x_m, y_m, margin_m } = self.scene;
        match nearest(&shape, &table_top(top_z_m, x_m, y_m)) {
            Some(near) if near.clearance_m < margin_m => {
                Err(TooClose { link: near.link, at_secs, clearance_m: near.clearance_m })
            }
            _ => Ok(()),
        }
    }
}
