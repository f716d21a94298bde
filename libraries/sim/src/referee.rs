//! The judge of a trial: it sets the world up as the scene message says, watches which arm moves,
//! and gives the verdict the moment that arm's hand closes (or when the trial times out).

use crate::scene::Placement;
use crate::world::{World, HAND_CLOSED_BELOW, HAND_OPEN_ABOVE};
use crate::Rng;
use graspflow_robot::{Arm, ARM_JOINTS};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{
    GraspResult, SimScene, ARM_LEFT, FAILURE_COLLISION, FAILURE_MISSED, FAILURE_TIMEOUT,
};
use graspflow_schemas::std_msgs::Header;

/// A trial from its scene until its verdict.
#[derive(Debug)]
struct Trial {
    number: u32,
    started_secs: f64,
    /// The last arm commanded.
    moving: Option<Arm>,
    /// Whether that arm's hand has opened (to close on the cube later).
    opened: bool,
}

#[derive(Debug)]
pub struct Referee {
    /// The demonstrated initial state of each arm: trials start near it.
    initial: [[f64; ARM_JOINTS + 1]; 2],
    timeout_secs: f64,
    rng: Rng,
    trial: Option<Trial>,
}

impl Referee {
    pub fn new(initial: [[f64; ARM_JOINTS + 1]; 2], timeout_secs: f64, seed: u64) -> Self {
        Self { initial, timeout_secs, rng: Rng::new(seed ^ 0x7e1a_1500), trial: None }
    }

    /// A trial starts: the cube where the scene says, each arm joint within `start_noise_rad` of
    /// its demonstrated start (uniform), the hands as demonstrated. The head stays where it is:
    /// finding the cube is the robot's job.
    pub fn start(&mut self, world: &mut World, scene: &SimScene) {
        let cube = Placement {
            x_m: scene.torso_from_cube.x,
            y_m: scene.torso_from_cube.y,
            table_offset_m: scene.table_height_offset_m,
        };
        world.place_cube(Some(cube));
        let noise = scene.start_noise_rad.abs();
        for (arm, initial) in [Arm::Left, Arm::Right].into_iter().zip(self.initial) {
            let mut start = initial;
            for angle in &mut start[..ARM_JOINTS] {
                *angle += self.rng.range(-noise, noise);
            }
            world.body_mut().place_arm(arm, &start);
        }
        world.reset_clearance();
        self.trial = Some(Trial {
            number: scene.trial,
            started_secs: world.elapsed_secs(),
            moving: None,
            opened: false,
        });
    }

    /// A set-point for `joint` was applied.
    pub fn commanded(&mut self, joint: &str) {
        if let (Some(trial), Some(arm)) = (self.trial.as_mut(), Arm::of_joint(joint)) {
            if trial.moving != Some(arm) {
                trial.opened = false;
            }
            trial.moving = Some(arm);
        }
    }

    /// The verdict, once the moving arm's hand has closed or the trial has timed out.
    pub fn judge(&mut self, world: &World) -> Option<GraspResult> {
        let trial = self.trial.as_mut()?;
        if let Some(arm) = trial.moving {
            trial.opened |= world.body().hand_opening(arm) > HAND_OPEN_ABOVE;
        }
        let closing = trial.moving.filter(|_| trial.opened);
        let closed = closing.filter(|arm| world.body().hand_opening(*arm) < HAND_CLOSED_BELOW);
        let result = match closed {
            Some(arm) => verdict(world, trial.number, arm),
            None if world.elapsed_secs() - trial.started_secs >= self.timeout_secs => {
                let reason = format!("no hand closed within {} s", self.timeout_secs);
                let arm = trial.moving.map_or(ARM_LEFT, Arm::code);
                failed(world, trial.number, arm, FAILURE_TIMEOUT, reason)
            }
            None => return None,
        };
        self.trial = None;
        Some(result)
    }
}

/// Success when the cube's grasp point is inside the grasp envelope as the hand closes and no
/// link of the arm went into the table or through the cube on the way.
fn verdict(world: &World, trial: u32, arm: Arm) -> GraspResult {
    let clearance_mm = world.contact().clearance(arm).map_or(f64::NAN, |c| c.clearance_m * 1000.0);
    let Some(outcome) = world.outcome(arm) else {
        return failed(world, trial, arm.code(), FAILURE_MISSED, "no cube on the table".into());
    };
    let (failure, reason) = if let Some(hit) = world.contact().collision(arm) {
        let why = format!(
            "{} went {:.1} mm into the {} at {:.2} s",
            hit.link,
            hit.depth_m * 1000.0,
            hit.obstacle,
            hit.at_secs
        );
        (FAILURE_COLLISION, why)
    } else if !outcome.success {
        let why = format!(
            "the cube's grasp point was {:.1} mm from the hand point across and {:.1} mm vertically as the hand closed",
            outcome.lateral_error_mm, outcome.vertical_error_mm
        );
        (FAILURE_MISSED, why)
    } else {
        ("", String::new())
    };
    GraspResult {
        header: Header::new(Time::now(), "torso"),
        trial,
        success: failure.is_empty(),
        arm: arm.code(),
        hand_error_mm: outcome.hand_error_mm,
        lateral_error_mm: outcome.lateral_error_mm,
        vertical_error_mm: outcome.vertical_error_mm,
        table_clearance_mm: clearance_mm,
        tool_point: world.tool().name().to_string(),
        failure: failure.to_string(),
        reason,
    }
}

fn failed(world: &World, trial: u32, arm: u8, failure: &str, reason: String) -> GraspResult {
    GraspResult {
        header: Header::new(Time::now(), "torso"),
        trial,
        success: false,
        arm,
        hand_error_mm: f64::NAN,
        lateral_error_mm: f64::NAN,
        vertical_error_mm: f64::NAN,
        table_clearance_mm: f64::NAN,
        tool_point: world.tool().name().to_string(),
        failure: failure.to_string(),
        reason,
    }
}
