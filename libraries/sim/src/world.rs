//! The simulated world: the compliant body, the cube on the table, the camera, and the judge of a
//! grasp. It advances only when stepped, so a test (or a recording) drives it deterministically.

use crate::body::{Body, Compliance};
use crate::contact::ContactJudge;
use crate::render::{Frame, Lighting, Renderer};
use crate::rng::Rng;
use crate::scene::{Placement, CUBE_SIDE_M};
use graspflow_robot::{Arm, Pepper, ToolPoint};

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
    /// The cube's grasp point inside the grasp envelope.
    pub success: bool,
    /// Hand point to the cube's grasp point, millimetres: all of it, in the table's plane,
    /// vertically.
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
    /// Every link against table and cube since [`World::reset_clearance`], at `judged_from_secs`.
    contact: ContactJudge,
    judged_from_secs: f64,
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
            contact: ContactJudge::default(),
            judged_from_secs: 0.0,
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
    /// each, every link of both arms is judged against the table and the cube.
    pub fn step(&mut self, dt_secs: f64) {
        let steps = (dt_secs / 0.005).ceil().max(1.0);
        for k in 1..=steps as usize {
            self.body.step(dt_secs / steps);
            let at_secs = self.elapsed_secs + dt_secs * k as f64 / steps - self.judged_from_secs;
            for arm in [Arm::Left, Arm::Right] {
                let posture = (&self.body.arm_angles(arm), self.body.hand_opening(arm));
                self.contact.observe(&self.pepper, arm, posture, self.cube, at_secs);
            }
        }
        self.elapsed_secs += dt_secs;
    }

    /// Starts judging contact afresh (a new trial).
    pub fn reset_clearance(&mut self) {
        self.contact.reset();
        self.judged_from_secs = self.elapsed_secs;
    }

    /// What the judge saw of the arms since the last reset.
    pub fn contact(&self) -> &ContactJudge {
        &self.contact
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

    /// Where `arm`'s hand point is relative to the cube's grasp point now, and whether the cube is
    /// inside the grasp envelope; `None` without a cube.
    pub fn outcome(&self, arm: Arm) -> Option<Outcome> {
        let cube = self.cube?;
        let hand = self.pepper.torso_from_hand(arm, &self.body.arm_angles(arm), self.config.tool);
        let offset = hand - cube.grasp_point();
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
