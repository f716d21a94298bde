//! The head's limits and the check every head command passes before it is sent, as the executor
//! checks arm set-points: inside the joint limits, and no faster than the allowed share of the
//! joint's top speed.

use graspflow_robot::Pepper;

/// (yaw, pitch), radians.
pub type HeadAngles = (f64, f64);

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadLimits {
    pub yaw_rad: (f64, f64),
    pub pitch_rad: (f64, f64),
    pub yaw_speed_rad_per_s: f64,
    pub pitch_speed_rad_per_s: f64,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum HeadCommandError {
    #[error("{joint} set-point {angle:.4} rad is outside its limits [{lower:.4}, {upper:.4}]")]
    OutsideLimits { joint: &'static str, angle: f64, lower: f64, upper: f64 },
    #[error("{joint} set-point moves {step:.4} rad in {dt_secs:.4} s, faster than {limit:.3} rad/s")]
    TooFast { joint: &'static str, step: f64, dt_secs: f64, limit: f64 },
    #[error("{joint} set-point is not finite")]
    NotFinite { joint: &'static str },
}

impl HeadLimits {
    /// HeadYaw's and HeadPitch's limits from the robot description.
    pub fn of(pepper: &Pepper) -> Option<Self> {
        let joint =
            |name: &str| pepper.body_joints().iter().find(|j| j.name == name).map(|j| j.limits.clone());
        let (yaw, pitch) = (joint("HeadYaw")?, joint("HeadPitch")?);
        Some(Self {
            yaw_rad: (yaw.lower_rad, yaw.upper_rad),
            pitch_rad: (pitch.lower_rad, pitch.upper_rad),
            yaw_speed_rad_per_s: yaw.max_velocity_rad_per_s,
            pitch_speed_rad_per_s: pitch.max_velocity_rad_per_s,
        })
    }

    /// Whether going from `from` to `to` in `dt_secs` stays inside the limits and under
    /// `speed_fraction` of each joint's top speed.
    pub fn check(
        &self,
        from: HeadAngles,
        to: HeadAngles,
        dt_secs: f64,
        speed_fraction: f64,
    ) -> Result<(), HeadCommandError> {
        let joints = [
            ("HeadYaw", from.0, to.0, self.yaw_rad, self.yaw_speed_rad_per_s),
            ("HeadPitch", from.1, to.1, self.pitch_rad, self.pitch_speed_rad_per_s),
        ];
        for (joint, from, to, (lower, upper), speed) in joints {
            if !to.is_finite() {
                return Err(HeadCommandError::NotFinite { joint });
            }
            if !(lower..=upper).contains(&to) {
                return Err(HeadCommandError::OutsideLimits { joint, angle: to, lower, upper });
            }
            let limit = speed * speed_fraction;
            let step = (to - from).abs();
            // A hair of slack for rounding: the mover steps exactly at the limit.
            if step > limit * dt_secs * (1.0 + 1e-9) + 1e-12 {
                return Err(HeadCommandError::TooFast { joint, step, dt_secs, limit });
            }
        }
        Ok(())
    }

    /// `angles` brought inside `yaw_rad` x `pitch_rad` ranges that are themselves inside the
    /// limits.
    pub fn clamp(&self, angles: HeadAngles, yaw_rad: (f64, f64), pitch_rad: (f64, f64)) -> HeadAngles {
        let yaw = angles.0.clamp(yaw_rad.0.max(self.yaw_rad.0), yaw_rad.1.min(self.yaw_rad.1));
        let pitch = angles.1.clamp(pitch_rad.0.max(self.pitch_rad.0), pitch_rad.1.min(self.pitch_rad.1));
        (yaw, pitch)
    }
}

/// Moves a set-point toward a target at most `speed_fraction` of the top speeds per step.
pub fn step_toward(
    limits: &HeadLimits,
    from: HeadAngles,
    to: HeadAngles,
    dt_secs: f64,
    fraction: f64,
) -> HeadAngles {
    let toward = |from: f64, to: f64, speed: f64| {
        let max_step = speed * fraction * dt_secs;
        from + (to - from).clamp(-max_step, max_step)
    };
    (toward(from.0, to.0, limits.yaw_speed_rad_per_s), toward(from.1, to.1, limits.pitch_speed_rad_per_s))
}
