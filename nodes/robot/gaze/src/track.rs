//! The head's measured angles by stamp: where the head was when a frame was taken, and whether it
//! was at rest then.

use crate::head::HeadAngles;
use graspflow_schemas::sensor_msgs::JointState;
use std::collections::VecDeque;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Reading {
    stamp_secs: f64,
    angles: HeadAngles,
    /// The measured velocities (yaw, pitch), when the joint states carry them.
    velocity_rad_per_s: Option<HeadAngles>,
}

/// Readings kept: two seconds at 50 Hz.
const READINGS: usize = 100;

/// How a head at rest is told from one that moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rest {
    /// The readings of this window before a frame are looked at.
    pub window_secs: f64,
    /// Readings of the window within this of one another, per joint.
    pub spread_rad: f64,
    /// Measured velocities of the window under this, per joint (where they are measured).
    pub speed_rad_per_s: f64,
}

#[derive(Debug, Default)]
pub struct HeadTrack {
    readings: VecDeque<Reading>,
}

impl HeadTrack {
    /// Keeps the head angles of `state`; states without both finite head angles are ignored.
    pub fn push(&mut self, state: &JointState) -> Option<HeadAngles> {
        let (Some(yaw), Some(pitch)) = (state.position_of("HeadYaw"), state.position_of("HeadPitch")) else {
            return None;
        };
        if !(yaw.is_finite() && pitch.is_finite()) {
            return None;
        }
        if self.readings.len() == READINGS {
            self.readings.pop_front();
        }
        let stamp_secs = state.header.stamp.as_nanos() as f64 * 1e-9;
        let velocity_rad_per_s = velocity_of(state, "HeadYaw").zip(velocity_of(state, "HeadPitch"));
        self.readings.push_back(Reading { stamp_secs, angles: (yaw, pitch), velocity_rad_per_s });
        Some((yaw, pitch))
    }

    pub fn latest(&self) -> Option<HeadAngles> {
        self.readings.back().map(|r| r.angles)
    }

    /// The latest reading stamped at or before `stamp_secs`, as measured.
    pub fn at_or_before(&self, stamp_secs: f64) -> Option<HeadAngles> {
        self.before(stamp_secs).map(|(_, r)| r.angles)
    }

    /// Where the head was at `stamp_secs`: the latest reading before it, carried forward at the
    /// head's velocity (measured, or from the reading before), so a frame taken while the head
    /// turns is placed between two joint states.
    pub fn at(&self, stamp_secs: f64) -> Option<HeadAngles> {
        let (index, reading) = self.before(stamp_secs)?;
        let velocity = reading.velocity_rad_per_s.or_else(|| {
            let earlier = self.readings.get(index.checked_sub(1)?)?;
            let dt_secs = reading.stamp_secs - earlier.stamp_secs;
            (dt_secs > 0.0).then(|| {
                (
                    (reading.angles.0 - earlier.angles.0) / dt_secs,
                    (reading.angles.1 - earlier.angles.1) / dt_secs,
                )
            })
        });
        let (vx, vy) = velocity.unwrap_or((0.0, 0.0));
        let ahead_secs = stamp_secs - reading.stamp_secs;
        Some((reading.angles.0 + vx * ahead_secs, reading.angles.1 + vy * ahead_secs))
    }

    /// Whether the head was at rest over the `rest.window_secs` before `stamp_secs`: its readings
    /// close together, and slow by the measured velocities of the last two (or, where the joint
    /// states carry none, by the line fitted through the window's readings).
    pub fn at_rest(&self, stamp_secs: f64, rest: &Rest) -> bool {
        let window: Vec<&Reading> = self
            .readings
            .iter()
            .filter(|r| (stamp_secs - rest.window_secs..=stamp_secs).contains(&r.stamp_secs))
            .collect();
        if window.len() < 3 {
            return false;
        }
        let spread = |axis: fn(&HeadAngles) -> f64| {
            let values = window.iter().map(|r| axis(&r.angles));
            values.clone().fold(f64::MIN, f64::max) - values.fold(f64::MAX, f64::min)
        };
        let speed =
            match window[window.len() - 2..].iter().map(|r| r.velocity_rad_per_s).collect::<Option<Vec<_>>>()
            {
                Some(measured) => measured.iter().map(|(vx, vy)| vx.abs().max(vy.abs())).fold(0.0, f64::max),
                None => slope(&window, |a| a.0).abs().max(slope(&window, |a| a.1).abs()),
            };
        speed <= rest.speed_rad_per_s
            && spread(|a| a.0) <= rest.spread_rad
            && spread(|a| a.1) <= rest.spread_rad
    }

    fn before(&self, stamp_secs: f64) -> Option<(usize, &Reading)> {
        self.readings.iter().enumerate().rev().find(|(_, r)| r.stamp_secs <= stamp_secs)
    }
}

fn velocity_of(state: &JointState, joint: &str) -> Option<f64> {
    let index = state.name.iter().position(|name| name == joint)?;
    state.velocity.get(index).copied().filter(|v| v.is_finite())
}

/// The least-squares slope of one angle of `readings` over their stamps, radians per second.
fn slope(readings: &[&Reading], axis: fn(&HeadAngles) -> f64) -> f64 {
    let n = readings.len() as f64;
    let mean_t = readings.iter().map(|r| r.stamp_secs).sum::<f64>() / n;
    let mean_a = readings.iter().map(|r| axis(&r.angles)).sum::<f64>() / n;
    let (mut covariance, mut variance) = (0.0, 0.0);
    for r in readings {
        let dt = r.stamp_secs - mean_t;
        covariance += dt * (axis(&r.angles) - mean_a);
        variance += dt * dt;
    }
    if variance > 0.0 {
        covariance / variance
    } else {
        0.0
    }
}
