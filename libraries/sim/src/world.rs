//! The simulated world: the compliant body, the cube on the table, the camera, and the judge of a
//! grasp. It advances only when stepped, so a test (or a recording) drives it deterministically.

use crate::body::{Body, Compliance};
use crate::render::{Frame, Lighting, Renderer};
use crate::rng::Rng;
use crate::scene::{Placement, CUBE_SIDE_M, TABLE_X_M, TABLE_Y_M};
use graspflow_robot::{Arm, ArmAngles, Pepper, ToolPoint};
use nalgebra::Point3;

/// The hand's grasp envelope around the hand point: a closing hand holds the cube when its centre
/// is at most this far from the hand point in the table's plane (the fingers then close on the
/// cube's faces with at least 2.5 mm to spare of its 17.5 mm half side; Pepper's hand opening is
/// not in the facts file, so this is the tighter of the two)...
pub const ENVELOPE_LATERAL_M: f64 = 0.015;
/// ... and at most this far along the vertical (the palm inside the cube's height band: half the
/// 35 mm side).
pub const ENVELOPE_VERTICAL_M: f64 = CUBE_SIDE_M / 2.0;
/// A hand that has opened past `HAND_OPEN_ABOVE` counts as closed (the moment a grasp is judged)
/// once it is below `HAND_CLOSED_BELOW`; the demonstrations start at 0.3 and end at 0.9 open.
pub const HAND_OPEN_ABOVE: f64 = 0.6;
pub const HAND_CLOSED_BELOW: f64 = 0.25;
/// The table top's thickness: a point of the arm inside it, over the table, is a collision.
pub const TABLE_THICKNESS_M: f64 = 0.03;
/// A point of the arm is judged against the table once it has been this far above the top: the
/// first samples of a point rising from below the table would otherwise set the clearance.
pub const RISEN_ABOVE_M: f64 = 0.005;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldConfig {
    pub compliance: Compliance,
    /// Nominal lighting and sensor noise.
    pub lighting: Lighting,
    /// Each frame's lighting gain varies uniformly by up to this fraction.
    pub lighting_jitter: f64,
    /// The hand point a grasp is judged at.
    pub tool: ToolPoint,
    pub seed: u64,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            compliance: Compliance::default(),
            lighting: Lighting { gain: 1.0, noise_std: 2.0 },
            lighting_jitter: 0.1,
            tool: ToolPoint::default(),
            seed: 0,
        }
    }
}

/// Where the hand was relative to the cube when it closed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The cube centre inside the grasp envelope.
    pub success: bool,
    /// Hand point to cube centre, millimetres: all of it, in the table's plane, vertically.
    pub hand_error_mm: f64,
    pub lateral_error_mm: f64,
    pub vertical_error_mm: f64,
}

#[derive(Debug)]
pub struct World {
    pepper: Pepper,
    renderer: Renderer,
    body: Body,
    cube: Option<Placement>,
    config: WorldConfig,
    rng: Rng,
    elapsed_secs: f64,
    /// Lowest clearance of each arm's forearm and hand above the table top, over the table,
    /// since [`World::reset_clearance`].
    clearance_m: [f64; 2],
    /// The highest each of each arm's [`arm_points`] has been above the table top since the
    /// reset, once that is `RISEN_ABOVE_M` or more (`None` before).
    peaks: [[Option<f64>; ARM_POINTS]; 2],
}

impl World {
    pub fn new(pepper: Pepper, renderer: Renderer, config: WorldConfig) -> Self {
        let body = Body::new(&pepper, config.compliance, config.seed);
        let rng = Rng::new(config.seed ^ 0x5eed_f00d);
        Self {
            pepper,
            renderer,
            body,
            cube: None,
            config,
            rng,
            elapsed_secs: 0.0,
            clearance_m: [f64::INFINITY; 2],
            peaks: [[None; ARM_POINTS]; 2],
        }
    }

    pub fn pepper(&self) -> &Pepper {
        &self.pepper
    }

    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    pub fn body(&self) -> &Body {
        &self.body
    }

    pub fn body_mut(&mut self) -> &mut Body {
        &mut self.body
    }

    pub fn cube(&self) -> Option<Placement> {
        self.cube
    }

    pub fn place_cube(&mut self, cube: Option<Placement>) {
        self.cube = cube;
    }

    pub fn elapsed_secs(&self) -> f64 {
        self.elapsed_secs
    }

    /// Advances the body by `dt_secs` in steps of at most 5 ms, so the lag stays stable; after
    /// each, the arms' clearance above the table.
    pub fn step(&mut self, dt_secs: f64) {
        let steps = (dt_secs / 0.005).ceil().max(1.0);
        for _ in 0..steps as usize {
            self.body.step(dt_secs / steps);
            for arm in [Arm::Left, Arm::Right] {
                self.track_clearance(arm);
            }
        }
        self.elapsed_secs += dt_secs;
    }

    /// Starts tracking the arms' clearance afresh (a new trial).
    pub fn reset_clearance(&mut self) {
        self.clearance_m = [f64::INFINITY; 2];
        self.peaks = [[None; ARM_POINTS]; 2];
    }

    /// The lowest clearance of `arm` above the table top since the last reset; negative when a
    /// part went into the table.
    pub fn clearance_m(&self, arm: Arm) -> f64 {
        self.clearance_m[usize::from(arm == Arm::Right)]
    }

    /// Updates `arm`'s lowest clearance: the height above the table top of each of its points
    /// that is over the table, has been `RISEN_ABOVE_M` above the top since the reset, and is
    /// coming down from the highest it has been. The demonstrated start holds the hand under the
    /// table's near part (a limitation of the scene, see the simulator docs), so a part rising from
    /// below is not judged; one coming down onto the table is.
    fn track_clearance(&mut self, arm: Arm) {
        let top_z = self.cube.map_or(crate::scene::TABLE_TOP_Z_M, |c| c.table_top_z_m());
        let side = usize::from(arm == Arm::Right);
        let points = arm_points(&self.pepper, arm, &self.body.arm_angles(arm));
        for (point, peak) in points.iter().zip(&mut self.peaks[side]) {
            let over = (TABLE_X_M.0..=TABLE_X_M.1).contains(&point.x)
                && (TABLE_Y_M.0..=TABLE_Y_M.1).contains(&point.y);
            let height = point.z - top_z;
            match peak {
                Some(highest) if height >= *highest => *highest = height,
                Some(_) if over && height > -TABLE_THICKNESS_M => {
                    self.clearance_m[side] = self.clearance_m[side].min(height);
                }
                Some(_) => {}
                None if height >= RISEN_ABOVE_M => *peak = Some(height),
                None => {}
            }
        }
    }

    /// What the bottom camera sees now, with this frame's lighting and noise.
    pub fn render(&mut self) -> Frame {
        let (yaw, pitch) = self.body.head_rad();
        let jitter = self.config.lighting_jitter;
        let gain = self.config.lighting.gain * (1.0 + self.rng.range(-jitter, jitter));
        let lighting = Lighting { gain, ..self.config.lighting };
        let noise_seed = self.rng.uniform().to_bits();
        self.renderer.render(yaw, pitch, self.cube, &lighting, noise_seed)
    }

    /// Where `arm`'s hand point is relative to the cube centre now, and whether the cube is
    /// inside the grasp envelope; `None` without a cube.
    pub fn outcome(&self, arm: Arm) -> Option<Outcome> {
        let cube = self.cube?;
        let hand = self.pepper.torso_from_hand(arm, &self.body.arm_angles(arm), self.config.tool);
        let offset = hand - cube.cube_centre();
        let lateral_m = offset.xy().norm();
        let vertical_m = offset.z.abs();
        Some(Outcome {
            success: lateral_m <= ENVELOPE_LATERAL_M && vertical_m <= ENVELOPE_VERTICAL_M,
            hand_error_mm: offset.norm() * 1000.0,
            lateral_error_mm: lateral_m * 1000.0,
            vertical_error_mm: vertical_m * 1000.0,
        })
    }

    pub fn tool(&self) -> ToolPoint {
        self.config.tool
    }
}

/// How many points of an arm [`arm_points`] gives.
pub const ARM_POINTS: usize = FOREARM_SAMPLES + 3;
const FOREARM_SAMPLES: usize = 9;

/// The points of `arm` checked against the table: the forearm from elbow to wrist (9 samples)
/// and the hand's three published points (gripper origin, NAOqi's hand point at the palm,
/// qibullet's).
pub fn arm_points(pepper: &Pepper, arm: Arm, angles: &ArmAngles) -> [Point3<f64>; ARM_POINTS] {
    let torso_from_wrist = pepper.torso_from_wrist(arm, angles);
    std::array::from_fn(|i| {
        let wrist_from_point = if i < FOREARM_SAMPLES {
            let share = i as f64 / (FOREARM_SAMPLES - 1) as f64;
            nalgebra::Vector3::new(-0.15 * (1.0 - share), 0.0, 0.0)
        } else {
            ToolPoint::ALL[i - FOREARM_SAMPLES].wrist_from_tool()
        };
        torso_from_wrist * Point3::from(wrist_from_point)
    })
}
