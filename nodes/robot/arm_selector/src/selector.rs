//! The selection logic, free of any transport: head angles by stamp, then the SVM.

use graspflow_learn::svm::ArmSelector;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{ArmChoice, MarkerDetection};
use graspflow_schemas::sensor_msgs::JointState;
use std::collections::VecDeque;

/// Joint states kept for matching: two seconds at 50 Hz.
const HISTORY: usize = 100;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectorConfig {
    pub match_tolerance_secs: f64,
    pub max_head_speed_rad_per_s: f64,
}

impl Default for SelectorConfig {
    fn default() -> Self {
        // 2.5 periods of 50 Hz joint states: on a loaded machine two states arrive up to ~30 ms
        // apart, and the speed check already refuses a head that moved in between.
        Self { match_tolerance_secs: 0.05, max_head_speed_rad_per_s: 0.05 }
    }
}

/// Why a detection gave no choice.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Skip {
    #[error("no mark in the frame")]
    NoMark,
    #[error("no head joint state within {tolerance_secs} s before the frame (the latest before it is {age_secs:?} s older)")]
    NoHeadState { tolerance_secs: f64, age_secs: Option<f64> },
    #[error("the head was turning at {speed_rad_per_s:.3} rad/s")]
    HeadMoving { speed_rad_per_s: f64 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct HeadSample {
    stamp_nanos: i64,
    yaw_rad: f64,
    pitch_rad: f64,
    speed_rad_per_s: f64,
}

/// The recent head angles, by stamp.
#[derive(Debug, Default)]
pub struct HeadTrack {
    samples: VecDeque<HeadSample>,
}

impl HeadTrack {
    /// Keeps the head angles of `state`; states without both head joints are ignored.
    pub fn push(&mut self, state: &JointState) {
        let (Some(yaw_rad), Some(pitch_rad)) = (state.position_of("HeadYaw"), state.position_of("HeadPitch"))
        else {
            return;
        };
        let speed = |joint: &str| {
            let index = state.name.iter().position(|name| name == joint);
            index.and_then(|i| state.velocity.get(i)).map_or(0.0, |v| v.abs())
        };
        let speed_rad_per_s = speed("HeadYaw").max(speed("HeadPitch"));
        let stamp_nanos = nanos(&state.header.stamp);
        self.samples.push_back(HeadSample { stamp_nanos, yaw_rad, pitch_rad, speed_rad_per_s });
        if self.samples.len() > HISTORY {
            self.samples.pop_front();
        }
    }

    /// The latest sample taken at or before `stamp_nanos`, and how much earlier. Never a later
    /// one: whether it had arrived would depend on which message came first, and a replay
    /// would not give the same choice.
    fn at_or_before(&self, stamp_nanos: i64) -> Option<(HeadSample, f64)> {
        self.samples
            .iter()
            .filter(|s| s.stamp_nanos <= stamp_nanos)
            .max_by_key(|s| s.stamp_nanos)
            .map(|s| (*s, (stamp_nanos - s.stamp_nanos) as f64 * 1e-9))
    }
}

fn nanos(time: &Time) -> i64 {
    i64::try_from(time.as_nanos()).unwrap_or(i64::MAX)
}

/// The SVM and the head track: one [`ArmChoice`] per usable detection.
#[derive(Debug)]
pub struct Selector {
    svm: ArmSelector,
    head: HeadTrack,
    config: SelectorConfig,
}

impl Selector {
    pub fn new(svm: ArmSelector, config: SelectorConfig) -> Self {
        Self { svm, head: HeadTrack::default(), config }
    }

    pub fn on_joint_state(&mut self, state: &JointState) {
        self.head.push(state);
    }

    pub fn on_detection(&self, detection: &MarkerDetection) -> Result<ArmChoice, Skip> {
        if !detection.found {
            return Err(Skip::NoMark);
        }
        let tolerance_secs = self.config.match_tolerance_secs;
        let before = self.head.at_or_before(nanos(&detection.header.stamp));
        let head = match before {
            Some((head, age_secs)) if age_secs <= tolerance_secs => head,
            _ => return Err(Skip::NoHeadState { tolerance_secs, age_secs: before.map(|n| n.1) }),
        };
        if head.speed_rad_per_s > self.config.max_head_speed_rad_per_s {
            return Err(Skip::HeadMoving { speed_rad_per_s: head.speed_rad_per_s });
        }
        Ok(self.choose(detection, head.pitch_rad, head.yaw_rad))
    }

    fn choose(&self, detection: &MarkerDetection, head_pitch: f64, head_yaw: f64) -> ArmChoice {
        let features = [detection.cx, detection.cy, head_pitch, head_yaw];
        let arm = self.svm.choose(&features);
        ArmChoice {
            header: detection.header.clone(),
            arm: arm.code(),
            cx: detection.cx,
            cy: detection.cy,
            head_pitch,
            head_yaw,
            decision_value: self.svm.decision_value(&features),
        }
    }
}
