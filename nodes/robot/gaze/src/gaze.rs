//! The gaze behaviour as a clock-free state machine: the node feeds it grasp requests, joint
//! states, detections and the time (seconds, on the clock the stamps use), and publishes what it
//! returns: head set-points, statuses, and the one detection of a ready view.

use crate::head::{step_toward, HeadAngles, HeadCommandError, HeadLimits};
use crate::scan::scan_pattern;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{
    GazeStatus, MarkerDetection, GAZE_CONFIRMING, GAZE_NOT_FOUND, GAZE_READY, GAZE_SEARCHING, GAZE_SERVOING,
};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use std::collections::VecDeque;

/// How the gaze behaves; the defaults are the pipelines'.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeConfig {
    /// Where the mark is brought in the image, pixels (the centre of the 320x240 frame).
    pub target_px: (f64, f64),
    /// Close enough to the target to be ready, pixels.
    pub tolerance_px: f64,
    /// Frames the mark must be seen in, one after another, before servoing.
    pub confirm_frames: usize,
    /// Frames without the mark during servoing that start the search again.
    pub lost_frames: usize,
    /// Settled frames looked at per scan view before the next view.
    pub dwell_frames: usize,
    /// A search that has not made the view ready by then ends as `not_found`.
    pub search_budget_secs: f64,
    /// The head counts as settled when every reading of the last `settle_secs` is within
    /// `settle_tolerance_rad` of the set-point.
    pub settle_secs: f64,
    pub settle_tolerance_rad: f64,
    /// The ranges the head searches and servos within, radians: the demonstrations' head views
    /// were drawn from these, so the ready views lie inside what the model was trained on.
    pub yaw_range_rad: (f64, f64),
    pub pitch_range_rad: (f64, f64),
    /// Share of each head joint's top speed that set-points may move at.
    pub speed_fraction: f64,
    /// Share of the pixel error corrected per servo step.
    pub servo_gain: f64,
    /// Focal lengths of the camera, pixels (the facts file's defaults).
    pub focal_px: (f64, f64),
    /// A view at the edge of the ranges is accepted when the mark is at least this far inside
    /// the image (the demonstrations kept 15 px).
    pub edge_margin_px: f64,
}

impl Default for GazeConfig {
    fn default() -> Self {
        Self {
            target_px: (160.0, 120.0),
            tolerance_px: 8.0,
            confirm_frames: 3,
            lost_frames: 4,
            dwell_frames: 2,
            search_budget_secs: 8.0,
            settle_secs: 0.15,
            settle_tolerance_rad: 0.006,
            yaw_range_rad: (-0.6, 0.6),
            pitch_range_rad: (-0.3, 0.5),
            speed_fraction: 0.3,
            servo_gain: 0.9,
            focal_px: (278.236, 279.380),
            edge_margin_px: 15.0,
        }
    }
}

/// What the node must publish.
#[derive(Clone, Debug, PartialEq)]
pub enum GazeOutput {
    /// A head set-point (yaw, pitch), already checked against the limits and speeds.
    Command(HeadAngles),
    Status(GazeStatus),
    /// The detection from the ready view: the selector and generator act on this one only.
    Ready(MarkerDetection),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Idle,
    Searching { view: usize, misses: usize },
    Confirming { seen: usize },
    Servoing { lost: usize },
}

#[derive(Debug)]
pub struct Gaze {
    config: GazeConfig,
    limits: HeadLimits,
    scan: Vec<HeadAngles>,
    phase: Phase,
    trial: u32,
    started_secs: f64,
    /// Where the head is to go, and the rate-limited set-point on its way there.
    target: HeadAngles,
    setpoint: Option<HeadAngles>,
    /// When the set-point last reached its target (None while moving).
    arrived_secs: Option<f64>,
    last_tick_secs: Option<f64>,
    /// Measured head angles by stamp (seconds), oldest first.
    readings: VecDeque<(f64, HeadAngles)>,
}

/// Readings kept: two seconds at 50 Hz.
const READINGS: usize = 100;

impl Gaze {
    pub fn new(config: GazeConfig, limits: HeadLimits) -> Self {
        let scan = scan_pattern(config.yaw_range_rad, config.pitch_range_rad);
        Self {
            config,
            limits,
            scan,
            phase: Phase::Idle,
            trial: 0,
            started_secs: 0.0,
            target: (0.0, 0.0),
            setpoint: None,
            arrived_secs: None,
            last_tick_secs: None,
            readings: VecDeque::with_capacity(READINGS),
        }
    }

    pub fn is_idle(&self) -> bool {
        self.phase == Phase::Idle
    }

    /// A grasp is asked for: search from the head's current view.
    pub fn on_request(&mut self, trial: u32, now_secs: f64) -> Vec<GazeOutput> {
        self.trial = trial;
        self.started_secs = now_secs;
        if let Some((_, measured)) = self.readings.back() {
            let here = self.limits.clamp(*measured, self.config.yaw_range_rad, self.config.pitch_range_rad);
            self.aim(here);
        }
        self.phase = Phase::Searching { view: 0, misses: 0 };
        vec![self.status(GAZE_SEARCHING, now_secs, None, "")]
    }

    pub fn on_joint_state(&mut self, state: &JointState) {
        let (Some(yaw), Some(pitch)) = (state.position_of("HeadYaw"), state.position_of("HeadPitch")) else {
            return;
        };
        if !(yaw.is_finite() && pitch.is_finite()) {
            return;
        }
        if self.readings.len() == READINGS {
            self.readings.pop_front();
        }
        self.readings.push_back((secs(&state.header.stamp), (yaw, pitch)));
        if self.setpoint.is_none() {
            self.setpoint = Some((yaw, pitch));
            self.target = (yaw, pitch);
        }
    }

    /// A detection; only those from frames taken while the head was settled count.
    pub fn on_detection(&mut self, detection: &MarkerDetection) -> Vec<GazeOutput> {
        let stamp_secs = secs(&detection.header.stamp);
        if self.phase == Phase::Idle || !self.settled_at(stamp_secs) {
            return Vec::new();
        }
        let found = detection.found && detection.cx.is_finite() && detection.cy.is_finite();
        match self.phase {
            Phase::Idle => Vec::new(),
            Phase::Searching { view, misses } => self.search(found, view, misses, stamp_secs, detection),
            Phase::Confirming { seen } => self.confirm(found, seen, stamp_secs, detection),
            Phase::Servoing { lost } => self.servo(found, lost, stamp_secs, detection),
        }
    }

    fn search(
        &mut self,
        found: bool,
        view: usize,
        misses: usize,
        stamp_secs: f64,
        detection: &MarkerDetection,
    ) -> Vec<GazeOutput> {
        if found {
            self.phase = Phase::Confirming { seen: 0 };
            return self.confirm(true, 0, stamp_secs, detection);
        }
        if misses + 1 < self.config.dwell_frames {
            self.phase = Phase::Searching { view, misses: misses + 1 };
            return Vec::new();
        }
        let next = self.scan[view % self.scan.len()];
        self.phase = Phase::Searching { view: view + 1, misses: 0 };
        self.aim(next);
        Vec::new()
    }

    fn confirm(
        &mut self,
        found: bool,
        seen: usize,
        stamp_secs: f64,
        detection: &MarkerDetection,
    ) -> Vec<GazeOutput> {
        if !found {
            self.phase = Phase::Searching { view: 0, misses: 0 };
            return vec![self.status(GAZE_SEARCHING, stamp_secs, None, "the mark was not seen again")];
        }
        if seen + 1 < self.config.confirm_frames {
            self.phase = Phase::Confirming { seen: seen + 1 };
            return if seen == 0 {
                vec![self.status(GAZE_CONFIRMING, stamp_secs, Some(detection), "")]
            } else {
                Vec::new()
            };
        }
        self.phase = Phase::Servoing { lost: 0 };
        let mut outputs = vec![self.status(GAZE_SERVOING, stamp_secs, Some(detection), "")];
        outputs.extend(self.servo(true, 0, stamp_secs, detection));
        outputs
    }

    /// One servo step on a settled frame: ready when the mark is at the target (or as near as
    /// the ranges allow), else a new set-point that brings it there.
    fn servo(
        &mut self,
        found: bool,
        lost: usize,
        stamp_secs: f64,
        detection: &MarkerDetection,
    ) -> Vec<GazeOutput> {
        if !found {
            if lost + 1 >= self.config.lost_frames {
                self.phase = Phase::Searching { view: 0, misses: 0 };
                return vec![self.status(
                    GAZE_SEARCHING,
                    stamp_secs,
                    None,
                    "the mark was lost while servoing",
                )];
            }
            self.phase = Phase::Servoing { lost: lost + 1 };
            return Vec::new();
        }
        self.phase = Phase::Servoing { lost: 0 };
        let (tx, ty) = self.config.target_px;
        let (ex, ey) = (detection.cx - tx, detection.cy - ty);
        if ex.hypot(ey) <= self.config.tolerance_px {
            return self.ready(stamp_secs, detection, "");
        }
        let Some(seen_from) = self.reading_at(stamp_secs) else { return Vec::new() };
        let (fx, fy) = self.config.focal_px;
        let gain = self.config.servo_gain;
        let wanted = (seen_from.0 - gain * (ex / fx).atan(), seen_from.1 + gain * (ey / fy).atan());
        let next = self.limits.clamp(wanted, self.config.yaw_range_rad, self.config.pitch_range_rad);
        tracing::debug!(cx = detection.cx, cy = detection.cy, yaw = next.0, pitch = next.1, "servo step");
        // At the edge of a range the error along that axis cannot shrink: ready once the other
        // axis is on target and the mark is well inside the image.
        let (yaw_held, pitch_held) = ((wanted.0 - next.0).abs() > 1e-6, (wanted.1 - next.1).abs() > 1e-6);
        let tolerance = self.config.tolerance_px;
        let rest_on_target = (yaw_held || ex.abs() <= tolerance) && (pitch_held || ey.abs() <= tolerance);
        if (yaw_held || pitch_held) && rest_on_target && self.inside_margin(detection) {
            return self.ready(stamp_secs, detection, "at the edge of the head's range");
        }
        self.aim(next);
        Vec::new()
    }

    fn ready(&mut self, stamp_secs: f64, detection: &MarkerDetection, note: &str) -> Vec<GazeOutput> {
        self.phase = Phase::Idle;
        let status = self.status(GAZE_READY, stamp_secs, Some(detection), note);
        vec![GazeOutput::Ready(detection.clone()), status]
    }

    fn inside_margin(&self, detection: &MarkerDetection) -> bool {
        let margin = self.config.edge_margin_px;
        let (w, h) = (f64::from(detection.image_width), f64::from(detection.image_height));
        (margin..=w - margin).contains(&detection.cx) && (margin..=h - margin).contains(&detection.cy)
    }

    /// One control period: the set-point moves toward the target; a search past its budget ends.
    pub fn tick(&mut self, now_secs: f64) -> Result<Vec<GazeOutput>, HeadCommandError> {
        let dt_secs = self.last_tick_secs.map_or(0.0, |last| (now_secs - last).max(0.0));
        self.last_tick_secs = Some(now_secs);
        if self.phase != Phase::Idle && now_secs - self.started_secs > self.config.search_budget_secs {
            self.phase = Phase::Idle;
            let reason = format!("no ready view of the mark within {} s", self.config.search_budget_secs);
            return Ok(vec![self.status(GAZE_NOT_FOUND, now_secs, None, &reason)]);
        }
        let Some(from) = self.setpoint else { return Ok(Vec::new()) };
        if self.arrived_secs.is_some() {
            return Ok(Vec::new());
        }
        let fraction = self.config.speed_fraction;
        let next = step_toward(&self.limits, from, self.target, dt_secs, fraction);
        self.limits.check(from, next, dt_secs, fraction)?;
        self.setpoint = Some(next);
        if next == self.target {
            self.arrived_secs = Some(now_secs);
        }
        Ok(vec![GazeOutput::Command(next)])
    }

    /// Ends the search at once (the command path failed): `not_found` with the reason.
    pub fn abandon(&mut self, now_secs: f64, reason: &str) -> Vec<GazeOutput> {
        if self.phase == Phase::Idle {
            return Vec::new();
        }
        self.phase = Phase::Idle;
        vec![self.status(GAZE_NOT_FOUND, now_secs, None, reason)]
    }

    /// A new target for the head; the set-point goes there at the allowed speed.
    fn aim(&mut self, target: HeadAngles) {
        if target != self.target {
            self.target = target;
            self.arrived_secs = None;
        }
    }

    /// Whether the frame stamped `stamp_secs` was taken with the head at rest on its target.
    fn settled_at(&self, stamp_secs: f64) -> bool {
        let Some(arrived_secs) = self.arrived_secs else { return false };
        let window_start = stamp_secs - self.config.settle_secs;
        if window_start < arrived_secs {
            return false;
        }
        let tolerance = self.config.settle_tolerance_rad;
        let window: Vec<&HeadAngles> = self
            .readings
            .iter()
            .filter(|(t, _)| (window_start..=stamp_secs).contains(t))
            .map(|(_, a)| a)
            .collect();
        window.len() >= 3
            && window.iter().all(|(yaw, pitch)| {
                (yaw - self.target.0).abs() <= tolerance && (pitch - self.target.1).abs() <= tolerance
            })
    }

    /// The latest reading stamped at or before `stamp_secs`.
    fn reading_at(&self, stamp_secs: f64) -> Option<HeadAngles> {
        self.readings.iter().rev().find(|(t, _)| *t <= stamp_secs).map(|(_, a)| *a)
    }

    fn status(
        &self,
        state: &str,
        at_secs: f64,
        detection: Option<&MarkerDetection>,
        reason: &str,
    ) -> GazeOutput {
        let head = detection
            .and_then(|d| self.reading_at(secs(&d.header.stamp)))
            .or_else(|| self.readings.back().map(|(_, a)| *a))
            .unwrap_or((f64::NAN, f64::NAN));
        let stamp = detection.map_or_else(|| Time::from_nanos((at_secs * 1e9) as u64), |d| d.header.stamp);
        GazeOutput::Status(GazeStatus {
            header: Header::new(stamp, ""),
            trial: self.trial,
            state: state.to_string(),
            cx: detection.map_or(f64::NAN, |d| d.cx),
            cy: detection.map_or(f64::NAN, |d| d.cy),
            head_yaw: head.0,
            head_pitch: head.1,
            elapsed_secs: at_secs - self.started_secs,
            reason: reason.to_string(),
        })
    }
}

fn secs(stamp: &Time) -> f64 {
    stamp.as_nanos() as f64 * 1e-9
}
