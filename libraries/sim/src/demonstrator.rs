//! The scripted demonstrator: it stands in for the person who guided Pepper's arm to the cube.
//! For a cube position it picks the arm a person would (left half of the table: left arm; right
//! half: right; either, at random, inside a middle band), finds the final joint angles with IK at a
//! hand point placed near the cube centre with human-like scatter, nearest a preferred grasping
//! posture (a person keeps a similar posture from one grasp to the next), and looks at the cube from
//! several head orientations, so that the paper's collection (24 positions, 574 images) can be
//! reproduced. Every choice is drawn from one seed.
//!
//! Two people: [`DemonstratorConfig::default`] grasps the way our simulator's judge accepts (the
//! hand point over the cube), [`DemonstratorConfig::qibullet`] the way Bullet's Pepper holds the
//! cube (a whole hand pose found in `libraries/qibullet/FINDINGS.md`).

use crate::render::Renderer;
use crate::rng::Rng;
use crate::scene::Placement;
use graspflow_robot::grasp_ik::{solve_grasp, WristGrasp};
use graspflow_robot::ik::{self, Unreachable};
use graspflow_robot::{Arm, ArmAngles, Pepper, ToolPoint, ARM_JOINTS};
use nalgebra::{Point3, Unit, Vector3};

/// How the demonstrator behaves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DemonstratorConfig {
    pub tool: ToolPoint,
    /// Width of the band around y = 0 where either arm may be used.
    pub overlap_band_m: f64,
    /// Standard deviation of where the person puts the hand point around the cube centre (each
    /// axis), at most `max_scatter_m` from it.
    pub hand_scatter_m: f64,
    pub max_scatter_m: f64,
    /// Standard deviation of the variation of the demonstrated initial state, per joint.
    pub initial_scatter_rad: f64,
    /// Hand opening at the start and the end of a demonstration (0 closed .. 1 open).
    pub hand_initial: f64,
    pub hand_final: f64,
    /// The posture the person prefers to grasp with, left arm (the right arm's is its mirror);
    /// radians, `Arm::joint_names` order without the hand. The default keeps every link of the
    /// arm, fingers closed, at least 7 mm above the table and every link but the fingers at least
    /// 7 mm from the cube at the band's corners (found by
    /// `cargo run --release -p graspflow-sim --example grasp_posture`).
    pub grasp_posture_rad: ArmAngles,
    /// `None`: the hand point at the cube's grasp point, nearest `grasp_posture_rad`. `Some`: the
    /// whole wrist pose over the cube's centre, by IK from `grasp_posture_rad`.
    pub wrist_grasp: Option<WristGrasp>,
    /// The initial state the person starts from, left arm (the right arm's is its mirror), radians.
    pub start_rad: ArmAngles,
    /// Head orientations are drawn in these ranges, radians, keeping those that see the mark at
    /// least `view_margin_px` inside the image.
    pub head_yaw_rad: (f64, f64),
    pub head_pitch_rad: (f64, f64),
    pub view_margin_px: f64,
}

impl Default for DemonstratorConfig {
    fn default() -> Self {
        Self {
            tool: ToolPoint::default(),
            overlap_band_m: 0.03,
            hand_scatter_m: 0.002,
            max_scatter_m: 0.005,
            initial_scatter_rad: 0.02,
            hand_initial: 0.3,
            hand_final: 0.9,
            grasp_posture_rad: [0.03, 0.57, -0.14, -1.19, -0.05],
            wrist_grasp: None,
            start_rad: [-0.1, 0.3, -1.2, -1.1, 0.0],
            head_yaw_rad: (-0.6, 0.6),
            head_pitch_rad: (-0.3, 0.5),
            view_margin_px: 15.0,
        }
    }
}

/// The grasp name `graspflow train --demonstrator` and the `qibullet` node take.
#[derive(Debug, thiserror::Error)]
#[error("unknown demonstrator {0:?}: pepper_sim or qibullet")]
pub struct UnknownDemonstrator(pub String);

impl DemonstratorConfig {
    /// The person demonstrating the grasp Bullet's Pepper holds (`libraries/qibullet/FINDINGS.md`,
    /// the recipe of `grasp_recipe.py`): the cube's centre at (0.085, 0.005, -0.045) m in the right
    /// wrist frame with the wrist direction (0, 0.25, 0.968) pointing up (the forearm level, the
    /// hand rolled 14.5 degrees thumb side up), from a start 0.10 m above the band's centre.
    pub fn qibullet() -> Self {
        let up = Unit::new_normalize(Vector3::new(0.0, 0.25, (1.0_f64 - 0.25 * 0.25).sqrt()));
        Self {
            grasp_posture_rad: [0.146, 0.785, -0.090, -1.334, -0.307],
            wrist_grasp: Some(WristGrasp {
                wrist_from_object: Vector3::new(0.085, 0.005, -0.045),
                up_in_wrist: up,
            }),
            start_rad: [-0.665, 0.657, 0.636, -1.386, -0.917],
            ..Self::default()
        }
    }

    /// `pepper_sim` (the default) or `qibullet`.
    pub fn named(name: &str) -> Result<Self, UnknownDemonstrator> {
        match name {
            "pepper_sim" => Ok(Self::default()),
            "qibullet" => Ok(Self::qibullet()),
            _ => Err(UnknownDemonstrator(name.to_string())),
        }
    }
}

/// One demonstrated grasp: which arm, from which initial state to which final state (five arm
/// joints and the hand), and the head orientations the cube was seen from.
#[derive(Clone, Debug, PartialEq)]
pub struct Demonstration {
    pub placement: Placement,
    pub arm: Arm,
    pub initial: [f64; ARM_JOINTS + 1],
    pub final_angles: [f64; ARM_JOINTS + 1],
    /// (yaw, pitch) radians.
    pub head_views_rad: Vec<(f64, f64)>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DemonstrationError {
    #[error("cannot demonstrate a grasp at ({x_m:.3}, {y_m:.3}) m")]
    Unreachable { x_m: f64, y_m: f64, source: Unreachable },
    #[error("no head orientation within the configured ranges sees the mark at ({x_m:.3}, {y_m:.3}) m")]
    NotInView { x_m: f64, y_m: f64 },
}

#[derive(Debug)]
pub struct Demonstrator<'a> {
    pepper: &'a Pepper,
    renderer: &'a Renderer,
    config: DemonstratorConfig,
    rng: Rng,
    /// The person's initial state for each arm, demonstrated once per session (the paper has 2).
    initial: [[f64; ARM_JOINTS + 1]; 2],
}

/// A second start for a wrist grasp's IK, left arm, should the preferred posture not reach.
const SPARE_GRASP_SEED_RAD: ArmAngles = [0.3, 0.7, -0.4, -1.3, 0.0];

/// Head orientations tried per wanted view before giving up on a position.
const VIEW_ATTEMPTS: usize = 200;

impl<'a> Demonstrator<'a> {
    pub fn new(pepper: &'a Pepper, renderer: &'a Renderer, config: DemonstratorConfig, seed: u64) -> Self {
        let mut rng = Rng::new(seed);
        let initial = [Arm::Left, Arm::Right].map(|arm| initial_state(pepper, arm, &config, &mut rng));
        Self { pepper, renderer, config, rng, initial }
    }

    /// The demonstrated initial state of `arm`.
    pub fn initial_state(&self, arm: Arm) -> [f64; ARM_JOINTS + 1] {
        self.initial[usize::from(arm == Arm::Right)]
    }

    /// The arm a person would use for a cube at `placement`.
    pub fn choose_arm(&mut self, placement: &Placement) -> Arm {
        let half_band = self.config.overlap_band_m / 2.0;
        if placement.y_m.abs() < half_band {
            if self.rng.uniform() < 0.5 {
                Arm::Left
            } else {
                Arm::Right
            }
        } else if placement.y_m > 0.0 {
            Arm::Left
        } else {
            Arm::Right
        }
    }

    /// A demonstration at `placement` seen from `views` head orientations.
    pub fn demonstrate(
        &mut self,
        placement: Placement,
        views: usize,
    ) -> Result<Demonstration, DemonstrationError> {
        let arm = self.choose_arm(&placement);
        let final_angles = self.final_angles(arm, &placement)?;
        let head_views_rad = (0..views).map(|_| self.head_view(&placement)).collect::<Result<_, _>>()?;
        Ok(Demonstration { placement, arm, initial: self.initial_state(arm), final_angles, head_views_rad })
    }

    fn final_angles(
        &mut self,
        arm: Arm,
        placement: &Placement,
    ) -> Result<[f64; ARM_JOINTS + 1], DemonstrationError> {
        let preferred = mirrored(arm, self.config.grasp_posture_rad);
        let solved = match self.config.wrist_grasp {
            None => {
                let target = placement.grasp_point() + self.scatter();
                ik::solve_near(self.pepper, arm, self.config.tool, &target, &preferred)
            }
            Some(grasp) => {
                let target = placement.cube_centre() + self.scatter();
                let seeds = [preferred, mirrored(arm, SPARE_GRASP_SEED_RAD)];
                solve_grasp(self.pepper, arm, &grasp, &target, &seeds)
            }
        };
        let angles = solved.map_err(|source| DemonstrationError::Unreachable {
            x_m: placement.x_m,
            y_m: placement.y_m,
            source,
        })?;
        let mut final_angles = [self.config.hand_final; ARM_JOINTS + 1];
        final_angles[..ARM_JOINTS].copy_from_slice(&angles);
        Ok(final_angles)
    }

    fn scatter(&mut self) -> Vector3<f64> {
        let (std, max) = (self.config.hand_scatter_m, self.config.max_scatter_m);
        let offset = Vector3::new(self.rng.gaussian(), self.rng.gaussian(), self.rng.gaussian()) * std;
        if offset.norm() > max {
            offset * (max / offset.norm())
        } else {
            offset
        }
    }

    /// A head orientation (yaw, pitch) from which the mark at `placement` is well inside the image.
    pub fn head_view(&mut self, placement: &Placement) -> Result<(f64, f64), DemonstrationError> {
        let (yaw_range, pitch_range) = (self.config.head_yaw_rad, self.config.head_pitch_rad);
        for _ in 0..VIEW_ATTEMPTS {
            let yaw = self.rng.range(yaw_range.0, yaw_range.1);
            let pitch = self.rng.range(pitch_range.0, pitch_range.1);
            if self.sees(yaw, pitch, &placement.mark_centre()) {
                return Ok((yaw, pitch));
            }
        }
        Err(DemonstrationError::NotInView { x_m: placement.x_m, y_m: placement.y_m })
    }

    fn sees(&self, yaw: f64, pitch: f64, point: &Point3<f64>) -> bool {
        let margin = self.config.view_margin_px;
        let intrinsics = self.renderer.intrinsics();
        let (w, h) = (f64::from(intrinsics.width), f64::from(intrinsics.height));
        self.renderer
            .project(yaw, pitch, point)
            .is_some_and(|p| p.x >= margin && p.y >= margin && p.x <= w - margin && p.y <= h - margin)
    }
}

/// The demonstrated initial state, `config.start_rad` varied per session. The default's hand is held
/// up in front of the chest, above the table, from where a joint-space cubic to any marked
/// position's grasp keeps every link at least 8 mm above the table, even from starts perturbed by
/// +-0.2 rad on every joint, each of which is within the joint and elbow anti-collision limits
/// (measured by
/// `cargo run --release -p graspflow-sim --example start_clearance -- -0.1 0.3 -1.2 -1.1 0`).
fn initial_state(
    pepper: &Pepper,
    arm: Arm,
    config: &DemonstratorConfig,
    rng: &mut Rng,
) -> [f64; ARM_JOINTS + 1] {
    let nominal = mirrored(arm, config.start_rad);
    let varied: ArmAngles = std::array::from_fn(|i| nominal[i] + config.initial_scatter_rad * rng.gaussian());
    let angles = ik::clamp(arm, &pepper.limits(arm), varied);
    let mut initial = [config.hand_initial; ARM_JOINTS + 1];
    initial[..ARM_JOINTS].copy_from_slice(&angles);
    initial
}

/// A left-arm posture as `arm`'s: the arms mirror each other in the torso's x-z plane, so every
/// joint but shoulder pitch changes sign.
fn mirrored(arm: Arm, left: ArmAngles) -> ArmAngles {
    let side = if arm == Arm::Left { 1.0 } else { -1.0 };
    let [pitch, roll, elbow_yaw, elbow_roll, wrist_yaw] = left;
    [pitch, roll * side, elbow_yaw * side, elbow_roll * side, wrist_yaw * side]
}

/// How many images each of `positions` gets so that they add up to `total`: as even as possible,
/// the first positions one more.
pub fn views_per_position(total: usize, positions: usize) -> Vec<usize> {
    (0..positions).map(|i| total / positions + usize::from(i < total % positions)).collect()
}
