//! The gaze behaviour as a clock-free state machine: the node feeds it grasp requests, joint
//! states, detections and the time (seconds, on the clock the stamps use), and publishes what it
//! returns: head set-points, statuses, and the one detection of a ready view.

use crate::head::{step_toward, HeadAngles, HeadCommandError, HeadLimits};
use crate::scan::{scan_from, scan_rows};
use crate::track::{HeadTrack, Rest};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{
    GazeStatus, MarkerDetection, GAZE_NOT_FOUND, GAZE_READY, GAZE_SEARCHING, GAZE_SERVOING,
};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;

/// How the gaze behaves; the defaults are the pipelines'.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GazeConfig {
    /// Where the head brings a mark it turns to, pixels (the centre of the 320x240 frame).
    pub target_px: (f64, f64),
    /// A view at rest is ready with the mark within this of the target, pixels; `None`: anywhere
    /// at least `edge_margin_px` inside the image (the demonstrations' support, so the head turns
    /// only to a mark it found while searching or one at the edge of the image).
    pub tolerance_px: Option<f64>,
    /// Frames the mark must be seen in, one after another, before a view is ready.
    pub confirm_frames: usize,
    /// Frames without the mark while turning to it that start the search again.
    pub lost_frames: usize,
    /// Frames without the mark looked at near each scan view before the next.
    pub dwell_frames: usize,
    /// A search that has not made the view ready by then ends as `not_found`.
    pub search_budget_secs: f64,
    /// The head is at rest when the readings of the last `settle_secs` lie within
    /// `settle_tolerance_rad` of one another and it turns slower than `settle_speed_rad_per_s`
    /// (the arm selector's own bound on a usable view) by its measured velocities, or by the
    /// readings where the joint states carry no velocities.
    pub settle_secs: f64,
    pub settle_tolerance_rad: f64,
    pub settle_speed_rad_per_s: f64,
    /// The ranges the head searches and servos within, radians: the demonstrations' head views
    /// were drawn from these, so the ready views lie inside what the model was trained on.
    pub yaw_range_rad: (f64, f64),
    pub pitch_range_rad: (f64, f64),
    /// Share of each head joint's top speed that set-points may move at.
    pub speed_fraction: f64,
    /// Share of the pixel error corrected per servo step.
    pub servo_gain: f64,
    /// Half the width and height of the box around the target a turn brings the mark into,
    /// pixels (35 px inside the margin): the shortest turn that puts the mark well inside the
    /// image, so the head comes to rest sooner; (0, 0) centres it.
    pub hold_box_px: (f64, f64),
    /// Focal lengths of the camera, pixels (the facts file's defaults).
    pub focal_px: (f64, f64),
    /// A ready view shows the mark at least this far inside the image (the demonstrations kept
    /// 15 px).
    pub edge_margin_px: f64,
}

impl Default for GazeConfig {
    fn default() -> Self {
        Self {
            target_px: (160.0, 120.0),
            tolerance_px: None,
            confirm_frames: 3,
            lost_frames: 4,
            dwell_frames: 1,
            search_budget_secs: 8.0,
            settle_secs: 0.1,
            settle_tolerance_rad: 0.006,
            settle_speed_rad_per_s: 0.05,
            yaw_range_rad: (-0.6, 0.6),
            pitch_range_rad: (-0.3, 0.5),
            speed_fraction: 0.6,
            servo_gain: 0.9,
            hold_box_px: (110.0, 75.0),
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
    /// Going through the scan views; `misses` frames without the mark near the current one.
    Searching {
        view: usize,
        misses: usize,
    },
    /// The mark was seen: the head turns to it (or holds), `lost` frames without it since.
    OnMark {
        lost: usize,
    },
}

/// A scan view counts as looked at once the head is this near it (the views overlap by more).
const SCAN_REACH_RAD: f64 = 0.1;
/// A sighting while the head turns moves its target only when it differs by more than this:
/// the view at rest corrects what is left.
const REAIM_RAD: f64 = 0.02;
/// At the edge of the ranges a servo step that moves the target less than this makes no progress.
const NO_PROGRESS_RAD: f64 = 1e-3;

#[derive(Debug)]
pub struct Gaze {
    config: GazeConfig,
    limits: HeadLimits,
    rows: Vec<Vec<HeadAngles>>,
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
    track: HeadTrack,
    /// Frames in a row that showed the mark, counted in every phase (a view already at rest on
    /// the mark when the request comes is ready on the next frame).
    sightings: usize,
}

impl Gaze {
    pub fn new(config: GazeConfig, limits: HeadLimits) -> Self {
        let rows = scan_rows(config.yaw_range_rad, config.pitch_range_rad);
        Self {
            config,
            limits,
            rows,
            scan: Vec::new(),
            phase: Phase::Idle,
            trial: 0,
            started_secs: 0.0,
            target: (0.0, 0.0),
            setpoint: None,
            arrived_secs: None,
            last_tick_secs: None,
            track: HeadTrack::default(),
            sightings: 0,
        }
    }

    pub fn is_idle(&self) -> bool {
        self.phase == Phase::Idle
    }

    /// A grasp is asked for: a mark in view is taken where it is, else the search starts from the
    /// head's view ([`scan_from`]).
    pub fn on_request(&mut self, trial: u32, now_secs: f64) -> Vec<GazeOutput> {
        self.trial = trial;
        self.started_secs = now_secs;
        let here = self.track.latest().map(|measured| {
            self.limits.clamp(measured, self.config.yaw_range_rad, self.config.pitch_range_rad)
        });
        self.scan = scan_from(&self.rows, here.unwrap_or(self.target));
        if self.sightings > 0 {
            self.phase = Phase::OnMark { lost: 0 };
            return vec![self.status(GAZE_SERVOING, now_secs, None, "the mark is in view")];
        }
        if let Some(here) = here.filter(|_| self.setpoint.is_some()) {
            self.aim(here);
        }
        self.phase = Phase::Searching { view: 0, misses: 0 };
        vec![self.status(GAZE_SEARCHING, now_secs, None, "")]
    }

    pub fn on_joint_state(&mut self, state: &JointState) {
        if let Some(measured) = self.track.push(state) {
            if self.setpoint.is_none() {
                self.setpoint = Some(measured);
                self.target = measured;
            }
        }
    }

    /// A detection from any frame; the head angles at its stamp place the mark.
    pub fn on_detection(&mut self, detection: &MarkerDetection) -> Vec<GazeOutput> {
        let stamp_secs = secs(&detection.header.stamp);
        let found = detection.found && detection.cx.is_finite() && detection.cy.is_finite();
        self.sightings = if found { self.sightings + 1 } else { 0 };
        match self.phase {
            Phase::Idle => Vec::new(),
            Phase::Searching { view, misses } if !found => self.search(view, misses, stamp_secs),
            Phase::Searching { .. } => self.sighted(stamp_secs, detection),
            Phase::OnMark { lost } if !found => self.lost(lost, stamp_secs),
            Phase::OnMark { .. } => self.follow(stamp_secs, detection),
        }
    }

    /// No mark in this frame: once the head has looked near the current scan view, the next one.
    fn search(&mut self, view: usize, misses: usize, stamp_secs: f64) -> Vec<GazeOutput> {
        let near = self.arrived_secs.is_some_and(|arrived| stamp_secs >= arrived)
            && self.track.at(stamp_secs).is_some_and(|at| far_by(at, self.target) <= SCAN_REACH_RAD);
        if !near {
            return Vec::new();
        }
        if misses + 1 < self.config.dwell_frames {
            self.phase = Phase::Searching { view, misses: misses + 1 };
            return Vec::new();
        }
        if let Some(next) = self.scan.get(view % self.scan.len().max(1)).copied() {
            self.aim(next);
        }
        self.phase = Phase::Searching { view: view + 1, misses: 0 };
        Vec::new()
    }

    /// The mark is seen while searching: the head turns to it.
    fn sighted(&mut self, stamp_secs: f64, detection: &MarkerDetection) -> Vec<GazeOutput> {
        self.phase = Phase::OnMark { lost: 0 };
        let mut outputs = vec![self.status(GAZE_SERVOING, stamp_secs, Some(detection), "")];
        outputs.extend(self.follow(stamp_secs, detection));
        outputs
    }

    fn lost(&mut self, lost: usize, stamp_secs: f64) -> Vec<GazeOutput> {
        if lost + 1 < self.config.lost_frames {
            self.phase = Phase::OnMark { lost: lost + 1 };
            return Vec::new();
        }
        let here = self.track.latest().unwrap_or(self.target);
        self.scan = scan_from(&self.rows, here);
        self.phase = Phase::Searching { view: 0, misses: 0 };
        vec![self.status(GAZE_SEARCHING, stamp_secs, None, "the mark was lost")]
    }

    /// One frame with the mark while turning to it: ready when the head is at rest, the mark well
    /// inside the image (and within `tolerance_px`, if set), and seen in enough frames; else a
    /// servo step.
    fn follow(&mut self, stamp_secs: f64, detection: &MarkerDetection) -> Vec<GazeOutput> {
        self.phase = Phase::OnMark { lost: 0 };
        let Some(seen_from) = self.track.at(stamp_secs) else { return Vec::new() };
        let wanted = self.turn_to(seen_from, detection);
        if !self.at_rest(stamp_secs) {
            if far_by(wanted, self.target) > REAIM_RAD {
                self.aim(wanted);
            }
            return Vec::new();
        }
        let (tx, ty) = self.config.target_px;
        let off_target_px = (detection.cx - tx).hypot(detection.cy - ty);
        let near_target = self.config.tolerance_px.is_none_or(|tolerance| off_target_px <= tolerance);
        let stuck = far_by(wanted, self.target) < NO_PROGRESS_RAD;
        let acceptable = self.inside_margin(detection) && (near_target || stuck);
        if !acceptable {
            self.aim(wanted);
            return Vec::new();
        }
        if self.sightings < self.config.confirm_frames || stamp_secs < self.started_secs {
            return Vec::new();
        }
        let note = if near_target { "" } else { "at the edge of the head's range" };
        self.ready(stamp_secs, detection, note)
    }

    /// The head angles that bring the mark seen from `seen_from` to the target, in the ranges.
    fn turn_to(&self, seen_from: HeadAngles, detection: &MarkerDetection) -> HeadAngles {
        let (tx, ty) = self.config.target_px;
        let (fx, fy) = self.config.focal_px;
        let (bx, by) = self.config.hold_box_px;
        let gain = self.config.servo_gain;
        // The turn that brings the mark to the nearest point of the box around the target.
        let turn = |at: f64, target: f64, half: f64, focal: f64| {
            let to = at.clamp(target - half.abs(), target + half.abs());
            ((at - target) / focal).atan() - ((to - target) / focal).atan()
        };
        let wanted = (
            seen_from.0 - gain * turn(detection.cx, tx, bx, fx),
            seen_from.1 + gain * turn(detection.cy, ty, by, fy),
        );
        self.limits.clamp(wanted, self.config.yaw_range_rad, self.config.pitch_range_rad)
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

    /// Whether the frame stamped `stamp_secs` was taken with the set-point still and the head at
    /// rest on it.
    fn at_rest(&self, stamp_secs: f64) -> bool {
        let rest = Rest {
            window_secs: self.config.settle_secs,
            spread_rad: self.config.settle_tolerance_rad,
            speed_rad_per_s: self.config.settle_speed_rad_per_s,
        };
        self.arrived_secs.is_some_and(|arrived| stamp_secs >= arrived)
            && self.track.at_rest(stamp_secs, &rest)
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

    fn status(
        &self,
        state: &str,
        at_secs: f64,
        detection: Option<&MarkerDetection>,
        reason: &str,
    ) -> GazeOutput {
        let head = detection
            .and_then(|d| self.track.at_or_before(secs(&d.header.stamp)))
            .or_else(|| self.track.latest())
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

/// The larger of the two angle differences, radians.
fn far_by(a: HeadAngles, b: HeadAngles) -> f64 {
    (a.0 - b.0).abs().max((a.1 - b.1).abs())
}

fn secs(stamp: &Time) -> f64 {
    stamp.as_nanos() as f64 * 1e-9
}
