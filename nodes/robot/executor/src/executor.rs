//! The executor's state machine, free of any transport and clock: the node feeds it messages and
//! the time (seconds on a monotonic clock), and publishes what it returns.

use crate::limits::ArmLimits;
use crate::plan::Plan;
use crate::table::TableGuard;
use crate::validate::{validate, Rejection, ValidationConfig};
use graspflow_robot::Arm;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{
    ExecutionStatus, ARM_LEFT, EXECUTION_ABORTED, EXECUTION_EXECUTING, EXECUTION_REJECTED,
    EXECUTION_SUCCEEDED,
};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::trajectory_msgs::JointTrajectory;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExecutorConfig {
    pub validation: ValidationConfig,
    pub path_tolerance_rad: f64,
    pub goal_tolerance_rad: f64,
    pub goal_time_secs: f64,
    pub watchdog_secs: f64,
    /// With requests: the frame must be this much younger than the request.
    pub settle_secs: f64,
    /// Execute only after a request (true when the node has a `grasp_request` input).
    pub require_request: bool,
    /// After the goal, close the hand to this opening (0 closed .. 1 open) over `close_secs`:
    /// the grasp. `None` leaves the hand where the trajectory put it.
    pub close_hand_to: Option<f64>,
    pub close_secs: f64,
    /// After closing, hold still this long before lifting, so the fingers settle on the object.
    pub grip_secs: f64,
    /// After closing, pitch the shoulder up by this much over `lift_secs` (0: no lift).
    pub lift_rad: f64,
    pub lift_secs: f64,
}

impl Default for ExecutorConfig {
    fn default() -> Self {
        Self {
            validation: ValidationConfig::default(),
            path_tolerance_rad: 0.25,
            goal_tolerance_rad: 0.05,
            goal_time_secs: 1.0,
            watchdog_secs: 0.1,
            settle_secs: 0.5,
            require_request: false,
            close_hand_to: None,
            close_secs: 0.6,
            grip_secs: 0.0,
            lift_rad: 0.0,
            lift_secs: 1.0,
        }
    }
}

/// What the node must publish.
#[derive(Clone, Debug, PartialEq)]
pub enum Output {
    /// A set-point for the arm (also a hold: the measured positions).
    Command(JointState),
    Status(ExecutionStatus),
    /// A validated plan starts: for backends that take whole trajectories (NAOqi).
    Start(Plan),
    /// Motion of these joints must stop now: for backends that run trajectories themselves.
    Stop(Vec<String>),
}

/// Points of the lift's cubic: dense enough that a backend interpolating linearly stays smooth.
const LIFT_POINTS: usize = 11;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Following the generated trajectory to its goal.
    Reach,
    /// Closing the hand at the goal.
    Close,
    /// Raising the closed hand by pitching the shoulder up.
    Lift,
}

#[derive(Debug)]
struct Running {
    plan: Plan,
    phase: Phase,
    started_secs: f64,
    max_error_rad: f64,
    /// The last set-point sent: what a fault holds when the measurement cannot be trusted.
    last_setpoint: Vec<f64>,
}

#[derive(Debug)]
pub struct Executor {
    limits: [ArmLimits; 2],
    config: ExecutorConfig,
    running: Option<Running>,
    measured: Option<(f64, JointState)>,
    estop: bool,
    /// Frames taken at or after this may be executed (with `require_request`).
    armed_after: Option<Time>,
    /// Where the table is: plans that come too near it are refused.
    table: Option<TableGuard>,
}

impl Executor {
    pub fn new(limits: [ArmLimits; 2], config: ExecutorConfig) -> Self {
        Self { limits, config, running: None, measured: None, estop: false, armed_after: None, table: None }
    }

    /// Refuses, from now on, every plan that brings a link of the arm too near `guard`'s table.
    pub fn with_table(mut self, guard: TableGuard) -> Self {
        self.table = Some(guard);
        self
    }

    pub fn is_executing(&self) -> bool {
        self.running.is_some()
    }

    /// A measured state. While executing, a joint of the motion that is missing from it or not
    /// finite is a sensor fault: the motion stops, held at the last set-point.
    pub fn on_joint_state(&mut self, now_secs: f64, state: JointState) -> Vec<Output> {
        if let Some(fault) = self.running.as_ref().and_then(|r| sensor_fault(&r.plan.joint_names, &state)) {
            self.measured = None;
            return self.abort(fault);
        }
        let error = self.running.as_mut().map(|running| {
            let desired = running.plan.at(now_secs - running.started_secs);
            let (names, desired) = tracked(running, &desired);
            let error = tracking_error(&names, &desired, &state);
            running.max_error_rad = running.max_error_rad.max(error);
            error
        });
        self.measured = Some((now_secs, state));
        match error {
            Some(error) if error > self.config.path_tolerance_rad => {
                self.abort(format!("tracking error {error:.3} rad exceeds the path tolerance"))
            }
            _ => self.tick(now_secs),
        }
    }

    /// A grasp request stamped `stamp` arms the executor for one trajectory.
    pub fn on_request(&mut self, stamp: Time) {
        let settle_nanos = (self.config.settle_secs * 1e9) as u64;
        self.armed_after = Some(Time::from_nanos(stamp.as_nanos() + settle_nanos));
    }

    /// `engaged` stops any motion at once and refuses trajectories until it is released.
    pub fn on_estop(&mut self, engaged: bool) -> Vec<Output> {
        let was = std::mem::replace(&mut self.estop, engaged);
        if engaged && !was {
            tracing::warn!("emergency stop engaged");
            return self.abort("emergency stop".into());
        }
        if was && !engaged {
            tracing::info!("emergency stop released");
        }
        Vec::new()
    }

    pub fn on_trajectory(&mut self, now_secs: f64, trajectory: &JointTrajectory) -> Vec<Output> {
        if self.running.is_some() || !self.wanted(trajectory) {
            return Vec::new();
        }
        self.armed_after = None;
        let arm = trajectory.joint_names.first().and_then(|name| Arm::of_joint(name));
        if self.estop {
            return rejected(arm, &trajectory.header, "emergency stop engaged");
        }
        let measured = match &self.measured {
            Some((at_secs, state)) if now_secs - at_secs <= self.config.watchdog_secs => state,
            _ => return rejected(arm, &trajectory.header, "no recent joint state"),
        };
        let checked = validate(trajectory, &self.limits, measured, &self.config.validation)
            .and_then(|plan| self.clear_of_table(plan));
        match checked {
            Err(rejection) => {
                tracing::warn!("rejected a trajectory: {rejection}");
                rejected(arm, &trajectory.header, &rejection.to_string())
            }
            Ok(plan) => self.start(now_secs, plan),
        }
    }

    fn clear_of_table(&self, plan: Plan) -> Result<Plan, Rejection> {
        let Some(guard) = &self.table else {
            return Ok(plan);
        };
        match guard.check(&plan, self.config.close_hand_to) {
            Ok(()) => Ok(plan),
            Err(too_close) => Err(Rejection::NearTable {
                link: too_close.link,
                at_secs: too_close.at_secs,
                clearance_mm: too_close.clearance_m * 1000.0,
                margin_mm: guard.scene.margin_m * 1000.0,
            }),
        }
    }

    /// Whether an idle executor takes this trajectory (with requests: a fresh enough frame).
    fn wanted(&self, trajectory: &JointTrajectory) -> bool {
        if !self.config.require_request {
            return true;
        }
        self.armed_after.is_some_and(|after| trajectory.header.stamp.as_nanos() >= after.as_nanos())
    }

    fn start(&mut self, now_secs: f64, plan: Plan) -> Vec<Output> {
        let header = Header::new(plan.frame_stamp, "");
        let corrected = match plan.corrections {
            c if c.values > 0 => format!("corrected {} values by up to {:.3} rad", c.values, c.largest_rad),
            _ => String::new(),
        };
        let executing = status(Some(plan.arm), &header, EXECUTION_EXECUTING, &corrected, 0.0);
        let mut outputs = vec![Output::Status(executing)];
        outputs.extend(self.begin(now_secs, plan, Phase::Reach, 0.0));
        outputs
    }

    fn begin(&mut self, now_secs: f64, plan: Plan, phase: Phase, max_error_rad: f64) -> Vec<Output> {
        let last_setpoint = plan.positions.first().cloned().unwrap_or_default();
        let outputs = vec![Output::Start(plan.clone())];
        self.running = Some(Running { plan, phase, started_secs: now_secs, max_error_rad, last_setpoint });
        outputs.into_iter().chain(self.tick(now_secs)).collect()
    }

    /// One control period: the next set-point, or the end of the motion, or a watchdog stop.
    pub fn tick(&mut self, now_secs: f64) -> Vec<Output> {
        let Some(running) = &self.running else { return Vec::new() };
        let silent_secs = self.measured.as_ref().map_or(f64::INFINITY, |(at, _)| now_secs - at);
        if silent_secs > self.config.watchdog_secs {
            return self.abort(format!("joint states silent for {silent_secs:.3} s (watchdog)"));
        }
        let t_secs = now_secs - running.started_secs;
        let duration_secs = running.plan.duration_secs();
        if t_secs >= duration_secs {
            return self.finish(now_secs, t_secs - duration_secs);
        }
        let setpoint = running.plan.at(t_secs);
        self.send(setpoint)
    }

    /// A set-point for the running plan, remembered as the one a fault holds.
    fn send(&mut self, setpoint: Vec<f64>) -> Vec<Output> {
        let Some(running) = self.running.as_mut() else { return Vec::new() };
        running.last_setpoint.clone_from(&setpoint);
        vec![Output::Command(command(&running.plan.joint_names, &setpoint))]
    }

    /// After the last point: the goal reached, the hand closes (if configured) and the motion
    /// succeeds; the goal not reached within `goal_time_secs` aborts.
    fn finish(&mut self, now_secs: f64, late_secs: f64) -> Vec<Output> {
        let Some(running) = &self.running else { return Vec::new() };
        let goal = running.plan.goal().to_vec();
        let error = self.goal_error(running);
        let mut outputs = self.send(goal);
        let Some(running) = &self.running else { return outputs };
        if error <= self.config.goal_tolerance_rad {
            if let Some((plan, phase)) = self.next_phase(running) {
                let max_error_rad = running.max_error_rad;
                outputs.extend(self.begin(now_secs, plan, phase, max_error_rad));
                return outputs;
            }
            let done = status(
                Some(running.plan.arm),
                &header_of(&running.plan),
                EXECUTION_SUCCEEDED,
                "",
                running.max_error_rad,
            );
            self.running = None;
            outputs.push(Output::Status(done));
        } else if late_secs > self.config.goal_time_secs {
            return self.abort(format!(
                "goal not reached within {} s (error {error:.3} rad)",
                self.config.goal_time_secs
            ));
        }
        outputs
    }

    /// How far the measured arm is from the goal (the hand left out once closing, see [`tracked`]).
    fn goal_error(&self, running: &Running) -> f64 {
        let Some((_, state)) = &self.measured else { return f64::INFINITY };
        let (names, goal) = tracked(running, running.plan.goal());
        tracking_error(&names, &goal, state)
    }

    /// What follows a finished phase: the reach closes the hand (when configured), the closed
    /// hand is lifted (when configured).
    fn next_phase(&self, running: &Running) -> Option<(Plan, Phase)> {
        match running.phase {
            Phase::Reach => self.closing_plan(running).map(|plan| (plan, Phase::Close)),
            Phase::Close => self.lifting_plan(running).map(|plan| (plan, Phase::Lift)),
            Phase::Lift => None,
        }
    }

    /// The shoulder pitched up by `lift_rad` (towards its upper reach: pitch decreases) along a
    /// cubic that starts and ends at rest: a held object is not jerked out of the hand.
    fn lifting_plan(&self, running: &Running) -> Option<Plan> {
        if self.config.lift_rad <= 0.0 {
            return None;
        }
        let low = running.plan.goal().to_vec();
        let (times_secs, positions) = (0..LIFT_POINTS)
            .map(|k| {
                let s = k as f64 / (LIFT_POINTS - 1) as f64;
                let mut row = low.clone();
                row[0] -= self.config.lift_rad * (3.0 * s * s - 2.0 * s * s * s);
                (s * self.config.lift_secs, row)
            })
            .unzip();
        Some(Plan { times_secs, positions, ..running.plan.clone() })
    }

    /// The hand closing at the reached goal, when configured and the plan moves a hand.
    fn closing_plan(&self, running: &Running) -> Option<Plan> {
        let closed = self.config.close_hand_to?;
        let hand = running.plan.joint_names.iter().position(|name| name.ends_with("Hand"))?;
        let open = running.plan.goal().to_vec();
        let mut shut = open.clone();
        shut[hand] = closed;
        let (mut times_secs, mut positions) = (vec![0.0, self.config.close_secs], vec![open, shut.clone()]);
        if self.config.grip_secs > 0.0 {
            times_secs.push(self.config.close_secs + self.config.grip_secs);
            positions.push(shut);
        }
        Some(Plan { times_secs, positions, ..running.plan.clone() })
    }

    /// Stops the motion in progress (a violation, a sensor fault, or the robot backend failed):
    /// holds the arm at its measured positions (at the last set-point when a measurement is
    /// missing or not finite) and reports why.
    pub fn abort(&mut self, reason: String) -> Vec<Output> {
        let Some(running) = self.running.take() else { return Vec::new() };
        tracing::warn!(arm = ?running.plan.arm, "aborted: {reason}");
        let mut outputs = vec![Output::Stop(running.plan.joint_names.clone())];
        let names = &running.plan.joint_names;
        let measured: Option<Vec<f64>> = self
            .measured
            .as_ref()
            .and_then(|(_, state)| names.iter().map(|name| state.position_of(name)).collect());
        let held =
            measured.filter(|held| held.iter().all(|v| v.is_finite())).unwrap_or(running.last_setpoint);
        if held.len() == names.len() && held.iter().all(|v| v.is_finite()) {
            outputs.push(Output::Command(command(names, &held)));
        }
        let header = header_of(&running.plan);
        outputs.push(Output::Status(status(
            Some(running.plan.arm),
            &header,
            EXECUTION_ABORTED,
            &reason,
            running.max_error_rad,
        )));
        outputs
    }
}

fn header_of(plan: &Plan) -> Header {
    Header::new(plan.frame_stamp, "")
}

/// The joints whose tracking is checked, with their `desired` positions: while closing and
/// lifting the hand is left out, since a hand closed on an object stalls short of its set-point.
fn tracked(running: &Running, desired: &[f64]) -> (Vec<String>, Vec<f64>) {
    let closing = running.phase != Phase::Reach;
    running
        .plan
        .joint_names
        .iter()
        .zip(desired)
        .filter(|(name, _)| !(closing && name.ends_with("Hand")))
        .map(|(name, want)| (name.clone(), *want))
        .unzip()
}

/// The largest gap between `desired` and the measured positions of `names`; infinite when one is
/// missing or not finite (`f64::max` would drop a NaN).
fn tracking_error(names: &[String], desired: &[f64], state: &JointState) -> f64 {
    names
        .iter()
        .zip(desired)
        .map(|(name, want)| match state.position_of(name) {
            Some(have) if have.is_finite() => (have - want).abs(),
            _ => f64::INFINITY,
        })
        .fold(0.0, f64::max)
}

/// The first joint of `names` that `state` does not measure, or measures as NaN or infinite.
fn sensor_fault(names: &[String], state: &JointState) -> Option<String> {
    names.iter().find_map(|name| match state.position_of(name) {
        None => Some(format!("sensor fault: the joint state has no {name}")),
        Some(value) if !value.is_finite() => Some(format!("sensor fault: measured {name} is {value}")),
        Some(_) => None,
    })
}

fn command(names: &[String], positions: &[f64]) -> JointState {
    JointState {
        header: Header::new(Time::now(), "torso"),
        name: names.to_vec(),
        position: positions.to_vec(),
        ..Default::default()
    }
}

fn rejected(arm: Option<Arm>, frame: &Header, reason: &str) -> Vec<Output> {
    vec![Output::Status(status(arm, frame, EXECUTION_REJECTED, reason, 0.0))]
}

fn status(
    arm: Option<Arm>,
    frame: &Header,
    state: &str,
    reason: &str,
    max_error_rad: f64,
) -> ExecutionStatus {
    ExecutionStatus {
        header: Header::new(frame.stamp, ""),
        arm: arm.map_or(ARM_LEFT, Arm::code),
        state: state.to_string(),
        reason: reason.to_string(),
        max_tracking_error_rad: max_error_rad,
    }
}
