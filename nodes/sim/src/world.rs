//! The simulated world: the compliant body, the cube on the table, the camera, and the judge of a
//! grasp. It advances only when stepped, so a test (or a recording) drives it deterministically.

use crate::body::{Body, Compliance};
use crate::render::{Frame, Lighting, Renderer};
use crate::rng::Rng;
use crate::scene::Placement;
use graspflow_robot::{Arm, Pepper, ToolPoint};

/// A grasp succeeds when the hand point ends within this distance of the cube's centre.
pub const GRASP_TOLERANCE_M: f64 = 0.02;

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

/// How a grasp ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub success: bool,
    /// Hand point to cube centre, millimetres.
    pub hand_error_mm: f64,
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
}

impl World {
    pub fn new(pepper: Pepper, renderer: Renderer, config: WorldConfig) -> Self {
        let body = Body::new(&pepper, config.compliance, config.seed);
        let rng = Rng::new(config.seed ^ 0x5eed_f00d);
        Self { pepper, renderer, body, cube: None, config, rng, elapsed_secs: 0.0 }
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

    /// Advances the body by `dt_secs` in steps of at most 5 ms, so the lag stays stable.
    pub fn step(&mut self, dt_secs: f64) {
        let steps = (dt_secs / 0.005).ceil().max(1.0);
        for _ in 0..steps as usize {
            self.body.step(dt_secs / steps);
        }
        self.elapsed_secs += dt_secs;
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

    /// Where `arm`'s hand point is relative to the cube centre now, or `None` without a cube.
    pub fn outcome(&self, arm: Arm) -> Option<Outcome> {
        let cube = self.cube?;
        let hand = self.pepper.torso_from_hand(arm, &self.body.arm_angles(arm), self.config.tool);
        let error_m = (hand - cube.cube_centre()).norm();
        Some(Outcome { success: error_m <= GRASP_TOLERANCE_M, hand_error_mm: error_m * 1000.0 })
    }

    pub fn tool(&self) -> ToolPoint {
        self.config.tool
    }
}
