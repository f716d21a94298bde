//! The table the robot works at, as the user measured it (torso frame, metres), and the check
//! that a plan keeps every link of the arm (`graspflow_robot::collision`) at least a margin away
//! from its top over the whole motion, the hand closed at the end included.

use crate::plan::Plan;
use graspflow_robot::collision::{arm_shape, nearest, table_top};
use graspflow_robot::{ArmAngles, Pepper, ARM_JOINTS};

/// The farthest apart two samples of a plan come where the arm is near the table: a link moving
/// at the arm's top speed travels under 1 cm between them.
const SAMPLE_SECS: f64 = 0.005;

/// More than the farthest any point of the arm's shape lies from the shoulder (Pepper's upper
/// arm is 181 mm, forearm and hand to the fingertips under 250 mm): joints turning at a summed
/// rate of w rad/s move no point of the arm faster than w times this.
const ARM_REACH_M: f64 = 0.5;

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
    /// link comes nearer the table than the margin. Samples are [`SAMPLE_SECS`] apart where the
    /// arm is near the table; farther away, as far apart as the arm cannot close its distance to
    /// the margin in between at the plan's top speed, which skips most of a reach that starts high.
    pub fn check(&self, plan: &Plan, closed_hand: Option<f64>) -> Result<(), TooClose> {
        let duration_secs = plan.duration_secs();
        let speed_m_per_s = fastest_point_m_per_s(plan);
        let mut at_secs = 0.0;
        loop {
            let row = plan.at(at_secs);
            let slack_m = self.check_row(plan, &row, row.get(ARM_JOINTS).copied().unwrap_or(1.0), at_secs)?;
            if at_secs >= duration_secs {
                break;
            }
            at_secs = (at_secs + (slack_m / speed_m_per_s).max(SAMPLE_SECS)).min(duration_secs);
        }
        match closed_hand {
            Some(opening) => self.check_row(plan, plan.goal(), opening, duration_secs).map(|_| ()),
            None => Ok(()),
        }
    }

    /// How much farther from the table than the margin the arm is at `row` (infinite when it is
    /// not over it), or the link that is too close.
    fn check_row(&self, plan: &Plan, row: &[f64], opening: f64, at_secs: f64) -> Result<f64, TooClose> {
        let angles: ArmAngles = std::array::from_fn(|j| row.get(j).copied().unwrap_or(0.0));
        let shape = arm_shape(&self.pepper, plan.arm, &angles, opening);
        let TableScene { top_z_m, x_m, y_m, margin_m } = self.scene;
        match nearest(&shape, &table_top(top_z_m, x_m, y_m)) {
            Some(near) if near.clearance_m < margin_m => {
                Err(TooClose { link: near.link, at_secs, clearance_m: near.clearance_m })
            }
            Some(near) => Ok(near.clearance_m - margin_m),
            None => Ok(f64::INFINITY),
        }
    }
}

/// A bound on how fast any point of the arm moves over `plan`: its fastest segment's summed joint
/// rates (the hand's opening counted as radians) times [`ARM_REACH_M`].
fn fastest_point_m_per_s(plan: &Plan) -> f64 {
    let segments = plan.times_secs.windows(2).zip(plan.positions.windows(2));
    let rates = segments.map(|(t, p)| {
        let turned: f64 = p[0].iter().zip(&p[1]).map(|(a, b)| (b - a).abs()).sum();
        turned / (t[1] - t[0])
    });
    rates.fold(0.0, f64::max) * ARM_REACH_M
}
