//! The executor's state machine, free of any transport and clock: the node feeds it messages and
//! the time (seconds on a monotonic clock), and publishes what it returns.

use crate::limits::ArmLimits;
use crate::plan::Plan;
use crate::validate::{validate, ValidationConfig};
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

#[derive(Debug)]
struct Running {
    plan: Plan,
    started_secs: f64,
    max_error_rad: f64,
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
}

impl Executor {
    pub fn new(limits: [ArmLimits; 2], config: ExecutorConfig) -> Self {
        Self { limits, config, running: None, measured: None, estop: false, armed_after: None }
    }

    pub fn is_executing(&self) -> bool {
        self.running.is_some()
    }

    pub fn on_joint_state(&mut self, now_secs: f64, state: JointState) -> Vec<Output> {
        let error = self.running.as_mut().map(|running| {
            let desired = running.plan.at(now_secs - running.started_secs);
            let error = tracking_error(&running.plan.joint_names, &desired, &state);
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
        match validate(trajectory, &self.limits, measured, &self.config.validation) {
            Err(rejection) => {
                tracing::warn!("rejected a trajectory: {rejection}");
                rejected(arm, &trajectory.header, &rejection.to_string())
            }
            Ok(plan) => self.start(now_secs, plan),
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
        let executing = status(Some(plan.arm), &header, EXECUTION_EXECUTING, "", 0.0);
        let mut outputs = vec![Output::Status(executing), Output::Start(plan.clone())];
        self.running = Some(Running { plan, started_secs: now_secs, max_error_rad: 0.0 });
        outputs.extend(self.tick(now_secs));
        outputs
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
            return self.finish(t_secs - duration_secs);
        }
        vec![Output::Command(command(&running.plan.joint_names, &running.plan.at(t_secs)))]
    }

    /// After the last point: success once the goal is reached, abort after `goal_time_secs`.
    fn finish(&mut self, late_secs: f64) -> Vec<Output> {
        let Some(running) = &self.running else { return Vec::new() };
        let goal = running.plan.goal();
        let error = self
            .measured
            .as_ref()
            .map_or(f64::INFINITY, |(_, state)| tracking_error(&running.plan.joint_names, goal, state));
        let mut outputs = vec![Output::Command(command(&running.plan.joint_names, goal))];
        if error <= self.config.goal_tolerance_rad {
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

    /// Stops the motion in progress (a violation, or the robot backend failed): holds the arm at
    /// its measured positions and reports why.
    pub fn abort(&mut self, reason: String) -> Vec<Output> {
        let Some(running) = self.running.take() else { return Vec::new() };
        tracing::warn!(arm = ?running.plan.arm, "aborted: {reason}");
        let mut outputs = vec![Output::Stop(running.plan.joint_names.clone())];
        if let Some((_, state)) = &self.measured {
            let names = &running.plan.joint_names;
            let held: Option<Vec<f64>> = names.iter().map(|name| state.position_of(name)).collect();
            if let Some(held) = held {
                outputs.push(Output::Command(command(names, &held)));
            }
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

/// The largest gap between `desired` and the measured positions of `names`.
fn tracking_error(names: &[String], desired: &[f64], state: &JointState) -> f64 {
    names
        .iter()
        .zip(desired)
        .map(|(name, want)| state.position_of(name).map_or(f64::INFINITY, |have| (have - want).abs()))
        .fold(0.0, f64::max)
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
