//! The compliant body: every head, arm and hand joint follows its commanded angle with a first-order
//! lag under the joint's velocity limit, sags under gravity where the arm's weight pulls, and
//! wanders by a small seeded disturbance, as a position-controlled but soft real arm does. The
//! head follows with a slower lag of its own. Every reading adds seeded encoder noise, so what the
//! robot measures is never exactly where its joints are. Angles never leave the joint limits.

use crate::rng::Rng;
use graspflow_robot::{Arm, ArmAngles, BodyJoint, Pepper, ARM_JOINTS};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;

/// How the joints respond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compliance {
    /// Time constant of the lag toward the commanded angle.
    pub lag_secs: f64,
    /// How far a horizontal arm's shoulder pitch droops below its command.
    pub shoulder_sag_rad: f64,
    /// Standard deviation of the slow random disturbance on every arm joint.
    pub disturbance_std_rad: f64,
    /// Correlation time of the disturbance.
    pub disturbance_secs: f64,
    /// Time constant of the head's lag (a heavier, softer servo than the arm's).
    pub head_lag_secs: f64,
    /// Standard deviation of the noise on every joint reading. Neither the facts file nor the
    /// paper gives Pepper's figure; 1 mrad is about a 12-bit encoder's step (1.5 mrad).
    pub encoder_noise_rad: f64,
}

impl Default for Compliance {
    fn default() -> Self {
        Self {
            lag_secs: 0.06,
            shoulder_sag_rad: 0.004,
            disturbance_std_rad: 0.001,
            disturbance_secs: 0.5,
            head_lag_secs: 0.1,
            encoder_noise_rad: 0.001,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
#[error("no joint named {0:?} (the body has HeadYaw, HeadPitch, and L/R ShoulderPitch, ShoulderRoll, ElbowYaw, ElbowRoll, WristYaw, Hand)")]
pub struct UnknownJoint(pub String);

#[derive(Clone, Debug)]
struct Servo {
    joint: BodyJoint,
    /// The angle the servo drives toward, before sag and disturbance.
    servo_rad: f64,
    target_rad: f64,
    disturbance_rad: f64,
    velocity_rad_per_s: f64,
}

/// The simulated joints of Pepper's upper body.
#[derive(Clone, Debug)]
pub struct Body {
    servos: Vec<Servo>,
    compliance: Compliance,
    rng: Rng,
    /// Draws the encoder noise, apart from the disturbance so readings do not change the motion.
    encoder_rng: Rng,
}

/// Pepper's arms hanging at its sides, hands half open, head level.
pub fn rest_posture(arm: Arm) -> [f64; ARM_JOINTS + 1] {
    let side = if arm == Arm::Left { 1.0 } else { -1.0 };
    [1.55, 0.12 * side, -1.2 * side, -0.52 * side, 0.0, 0.6]
}

impl Body {
    /// The body at rest (`rest_posture`), disturbances drawn from `seed`.
    pub fn new(pepper: &Pepper, compliance: Compliance, seed: u64) -> Self {
        let servos = pepper
            .body_joints()
            .iter()
            .map(|joint| Servo {
                joint: joint.clone(),
                servo_rad: 0.0,
                target_rad: 0.0,
                disturbance_rad: 0.0,
                velocity_rad_per_s: 0.0,
            })
            .collect();
        let mut body =
            Self { servos, compliance, rng: Rng::new(seed), encoder_rng: Rng::new(seed ^ 0xe1c0_de25) };
        for arm in [Arm::Left, Arm::Right] {
            body.place_arm(arm, &rest_posture(arm));
        }
        body
    }

    /// Commands one joint; a target outside the limits is held at the nearest limit. Returns
    /// whether it had to be limited.
    pub fn command(&mut self, name: &str, target_rad: f64) -> Result<bool, UnknownJoint> {
        let servo = self.servo_mut(name)?;
        let (lower, upper) = (servo.joint.limits.lower_rad, servo.joint.limits.upper_rad);
        servo.target_rad = target_rad.clamp(lower, upper);
        Ok(servo.target_rad != target_rad)
    }

    /// Puts joints at angles at once, commands included (a reset, not a motion).
    pub fn place(&mut self, name: &str, angle_rad: f64) -> Result<(), UnknownJoint> {
        let servo = self.servo_mut(name)?;
        let angle_rad = angle_rad.clamp(servo.joint.limits.lower_rad, servo.joint.limits.upper_rad);
        servo.servo_rad = angle_rad;
        servo.target_rad = angle_rad;
        servo.velocity_rad_per_s = 0.0;
        Ok(())
    }

    /// Places one arm's five joints and hand.
    pub fn place_arm(&mut self, arm: Arm, angles: &[f64; ARM_JOINTS + 1]) {
        for (name, angle) in arm.joint_names().iter().zip(angles) {
            // Every arm joint name is a body joint: the body is built from the same URDF.
            let _ = self.place(name, *angle);
        }
    }

    /// Advances the body by `dt_secs`.
    pub fn step(&mut self, dt_secs: f64) {
        let Compliance { lag_secs, disturbance_std_rad, disturbance_secs, head_lag_secs, .. } =
            self.compliance;
        let decay = (-dt_secs / disturbance_secs).exp();
        let kick = disturbance_std_rad * (1.0 - decay * decay).sqrt();
        for index in 0..self.servos.len() {
            let equilibrium = self.servos[index].target_rad + self.sag_rad(index);
            let noise = kick * self.rng.gaussian();
            let servo = &mut self.servos[index];
            let limit = servo.joint.limits.max_velocity_rad_per_s;
            let lag = if servo.joint.name.starts_with("Head") { head_lag_secs } else { lag_secs };
            let velocity = ((equilibrium - servo.servo_rad) / lag.max(dt_secs)).clamp(-limit, limit);
            servo.servo_rad += velocity * dt_secs;
            servo.velocity_rad_per_s = velocity;
            if is_arm_joint(&servo.joint.name) {
                servo.disturbance_rad = servo.disturbance_rad * decay + noise;
            }
        }
    }

    /// Gravity pulls a shoulder pitch down (positive) most when the upper arm is horizontal.
    fn sag_rad(&self, index: usize) -> f64 {
        let servo = &self.servos[index];
        if servo.joint.name.ends_with("ShoulderPitch") {
            self.compliance.shoulder_sag_rad * servo.servo_rad.cos().max(0.0)
        } else {
            0.0
        }
    }

    /// The angle a joint is at: servo, sag and disturbance, within the limits (what physics
    /// sees; readings add encoder noise, see [`Self::joint_state`]).
    pub fn angle_rad(&self, name: &str) -> Result<f64, UnknownJoint> {
        let servo = self.servo(name)?;
        Ok(measured(servo))
    }

    pub fn arm_angles(&self, arm: Arm) -> ArmAngles {
        let names = arm.joint_names();
        std::array::from_fn(|i| self.angle_rad(names[i]).unwrap_or(0.0))
    }

    /// Head yaw and pitch, radians.
    pub fn head_rad(&self) -> (f64, f64) {
        (self.angle_rad("HeadYaw").unwrap_or(0.0), self.angle_rad("HeadPitch").unwrap_or(0.0))
    }

    /// Whether every joint of `arm` is within `tolerance_rad` of its command and slower than
    /// `speed_rad_per_s`.
    pub fn arm_settled(&self, arm: Arm, tolerance_rad: f64, speed_rad_per_s: f64) -> bool {
        arm.joint_names().iter().filter_map(|name| self.servo(name).ok()).all(|servo| {
            (servo.servo_rad - servo.target_rad).abs() < tolerance_rad + self.compliance.shoulder_sag_rad
                && servo.velocity_rad_per_s.abs() < speed_rad_per_s
        })
    }

    /// The opening of `arm`'s hand, 0 closed .. 1 open.
    pub fn hand_opening(&self, arm: Arm) -> f64 {
        self.angle_rad(arm.joint_names()[ARM_JOINTS]).unwrap_or(1.0)
    }

    /// Every joint as a `sensor_msgs/JointState`, in URDF order: each position read through its
    /// encoder (seeded noise of `encoder_noise_rad`).
    pub fn joint_state(&mut self, stamp: Time) -> JointState {
        let noise_rad = self.compliance.encoder_noise_rad;
        let position = self
            .servos
            .iter()
            .map(|servo| measured(servo) + noise_rad * self.encoder_rng.gaussian())
            .collect();
        JointState {
            header: Header::new(stamp, "torso"),
            name: self.servos.iter().map(|s| s.joint.name.clone()).collect(),
            position,
            velocity: self.servos.iter().map(|s| s.velocity_rad_per_s).collect(),
            effort: Vec::new(),
        }
    }

    fn servo(&self, name: &str) -> Result<&Servo, UnknownJoint> {
        self.servos.iter().find(|s| s.joint.name == name).ok_or_else(|| UnknownJoint(name.into()))
    }

    fn servo_mut(&mut self, name: &str) -> Result<&mut Servo, UnknownJoint> {
        self.servos.iter_mut().find(|s| s.joint.name == name).ok_or_else(|| UnknownJoint(name.into()))
    }
}

fn measured(servo: &Servo) -> f64 {
    let limits = &servo.joint.limits;
    (servo.servo_rad + servo.disturbance_rad).clamp(limits.lower_rad, limits.upper_rad)
}

fn is_arm_joint(name: &str) -> bool {
    !name.starts_with("Head") && !name.ends_with("Hand")
}
