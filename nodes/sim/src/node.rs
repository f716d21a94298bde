//! The `pepper_sim` node program: the [`World`] stepped in real time, its camera and joints
//! published, set-points and trial requests applied as they arrive (see the crate docs for ports
//! and parameters).

use crate::body::Compliance;
use crate::camera::Intrinsics;
use crate::demonstrator::{Demonstrator, DemonstratorConfig};
use crate::render::{Lighting, Renderer};
use crate::scene::Placement;
use crate::world::{World, WorldConfig};
use crate::Rng;
use graspflow_robot::{default_urdf, Arm, Pepper, ToolPoint, ARM_JOINTS};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{GraspRequest, GraspResult, ARM_LEFT};
use graspflow_schemas::sensor_msgs::{Image, JointState};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger};
use graspflow_transport::{Publisher, Subscriber};
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "pepper_sim",
    summary: "the simulated Pepper: camera frames, joint states, compliant arms, grasp outcomes",
    params: &[
        ParamInfo::new("fps", ParamKind::PositiveNumber, "camera frames per second (30)"),
        ParamInfo::new("joint_rate_hz", ParamKind::PositiveNumber, "joint states per second (50)"),
        ParamInfo::new("seed", ParamKind::Count, "seed of noise, lighting and disturbances (0)"),
        ParamInfo::new("noise_std", ParamKind::Number, "sensor noise, 8-bit steps (2)"),
        ParamInfo::new("lighting_jitter", ParamKind::Number, "per-frame lighting gain variation (0.1)"),
        ParamInfo::new("cube_x_m", ParamKind::Number, "cube position before any request (0.25)"),
        ParamInfo::new("cube_y_m", ParamKind::Number, "cube position before any request (0.075)"),
        ParamInfo::new("head_yaw_rad", ParamKind::Number, "head yaw before any request (0)"),
        ParamInfo::new("head_pitch_rad", ParamKind::Number, "head pitch before any request (0.2)"),
        ParamInfo::new("tool", ParamKind::String, "hand point grasps are judged at (naoqi_hand)"),
        ParamInfo::new("settle_secs", ParamKind::PositiveNumber, "rest after motion before judging (0.3)"),
        ParamInfo::new(
            "trial_timeout_secs",
            ParamKind::PositiveNumber,
            "a trial without motion fails after (10)",
        ),
        ParamInfo::new("start_scatter_rad", ParamKind::Number, "variation of each trial's start state (0.1)"),
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "joint_commands", msg_type: Some(JointState::TYPE_NAME) },
        PortInfo { name: "grasp_request", msg_type: Some(GraspRequest::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "image", msg_type: Some(Image::TYPE_NAME) },
        PortInfo { name: "joint_states", msg_type: Some(JointState::TYPE_NAME) },
        PortInfo { name: "grasp_result", msg_type: Some(GraspResult::TYPE_NAME) },
    ]),
    trigger: Trigger::Clock,
};

/// A trial from its request until its result.
#[derive(Debug)]
struct Trial {
    number: u32,
    started_secs: f64,
    /// The arm that was commanded, and when it last was.
    moving: Option<(Arm, f64)>,
}

#[derive(Debug)]
struct Settings {
    fps: f64,
    joint_rate_hz: f64,
    settle_secs: f64,
    trial_timeout_secs: f64,
    start_scatter_rad: f64,
}

struct Wiring {
    image: Option<Publisher<Image>>,
    joint_states: Option<Publisher<JointState>>,
    grasp_result: Option<Publisher<GraspResult>>,
    joint_commands: Option<Subscriber<JointState>>,
    grasp_request: Option<Subscriber<GraspRequest>>,
}

/// The simulator as the node runs it: the world plus the trial bookkeeping.
#[derive(Debug)]
pub struct Sim {
    world: World,
    settings: Settings,
    initial: [[f64; ARM_JOINTS + 1]; 2],
    rng: Rng,
    trial: Option<Trial>,
}

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let mut sim = Sim::from_params(ctx)?;
    let mut ports = open_ports(ctx)?;
    let joint_period = Duration::from_secs_f64(1.0 / sim.settings.joint_rate_hz);
    let frame_period = Duration::from_secs_f64(1.0 / sim.settings.fps);
    let start = Instant::now();
    let (mut next_joints, mut next_frame) = (start, start);
    tracing::info!(fps = sim.settings.fps, joint_rate_hz = sim.settings.joint_rate_hz, "pepper_sim running");
    while !ctx.should_stop() {
        sim.apply_inputs(&mut ports, ctx.id());
        let now = Instant::now();
        sim.advance_to((now - start).as_secs_f64());
        if now >= next_joints {
            next_joints += joint_period;
            publish(&ports.joint_states, &sim.world.body().joint_state(Time::now()))?;
        }
        if now >= next_frame {
            next_frame += frame_period;
            if let Some(image) = &ports.image {
                image.publish(&sim.frame())?;
            }
        }
        if let Some(result) = sim.judge() {
            tracing::info!(
                trial = result.trial,
                success = result.success,
                error_mm = result.hand_error_mm,
                "trial"
            );
            publish(&ports.grasp_result, &result)?;
        }
        std::thread::sleep(next_joints.min(next_frame).saturating_duration_since(Instant::now()));
    }
    Ok(())
}

fn publish<T: Message>(port: &Option<Publisher<T>>, message: &T) -> Result<(), NodeError> {
    match port {
        Some(publisher) => Ok(publisher.publish(message)?),
        None => Ok(()),
    }
}

fn open_ports(ctx: &Context) -> Result<Wiring, NodeError> {
    Ok(Wiring {
        image: ctx.has_output("image").then(|| ctx.output("image")).transpose()?,
        joint_states: ctx.has_output("joint_states").then(|| ctx.output("joint_states")).transpose()?,
        grasp_result: ctx.has_output("grasp_result").then(|| ctx.output("grasp_result")).transpose()?,
        joint_commands: ctx.has_input("joint_commands").then(|| ctx.input("joint_commands")).transpose()?,
        grasp_request: ctx.has_input("grasp_request").then(|| ctx.input("grasp_request")).transpose()?,
    })
}

impl Sim {
    fn from_params(ctx: &Context) -> Result<Self, NodeError> {
        let bad = |param: &str, message: String| NodeError::Failed {
            node: ctx.id().to_string(),
            message: format!("parameter {param}: {message}"),
        };
        let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
        let pepper = Pepper::load(&urdf).map_err(|err| bad("urdf", err.to_string()))?;
        let tool_name: String = ctx.param_or("tool", ToolPoint::default().name().to_string())?;
        let tool: ToolPoint = tool_name.parse().map_err(|err: String| bad("tool", err))?;
        let seed: u64 = ctx.param_or("seed", 0)?;
        let config = WorldConfig {
            compliance: Compliance::default(),
            lighting: Lighting { gain: 1.0, noise_std: ctx.param_or("noise_std", 2.0)? },
            lighting_jitter: ctx.param_or("lighting_jitter", 0.1)?,
            tool,
            seed,
        };
        let settings = Settings {
            fps: ctx.param_or("fps", 30.0)?,
            joint_rate_hz: ctx.param_or("joint_rate_hz", 50.0)?,
            settle_secs: ctx.param_or("settle_secs", 0.3)?,
            trial_timeout_secs: ctx.param_or("trial_timeout_secs", 10.0)?,
            start_scatter_rad: ctx.param_or("start_scatter_rad", 0.1)?,
        };
        let cube = Placement { x_m: ctx.param_or("cube_x_m", 0.25)?, y_m: ctx.param_or("cube_y_m", 0.075)? };
        let head = (ctx.param_or("head_yaw_rad", 0.0)?, ctx.param_or("head_pitch_rad", 0.2)?);
        Ok(Self::new(pepper, config, settings, cube, head))
    }

    fn new(
        pepper: Pepper,
        config: WorldConfig,
        settings: Settings,
        cube: Placement,
        head: (f64, f64),
    ) -> Self {
        let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
        let demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), config.seed);
        let initial = [Arm::Left, Arm::Right].map(|arm| demonstrator.initial_state(arm));
        let mut world = World::new(pepper.clone(), renderer, config);
        world.place_cube(Some(cube));
        place_head(&mut world, head);
        let rng = Rng::new(config.seed ^ 0x7e1a_1500);
        Self { world, settings, initial, rng, trial: None }
    }

    /// Steps the world up to `elapsed_secs` since the node started.
    fn advance_to(&mut self, elapsed_secs: f64) {
        let behind_secs = elapsed_secs - self.world.elapsed_secs();
        if behind_secs > 0.0 {
            self.world.step(behind_secs);
        }
    }

    fn apply_inputs(&mut self, ports: &mut Wiring, node: &str) {
        while let Some(request) = ports.grasp_request.as_mut().and_then(|input| receive(input, node)) {
            self.start_trial(&request);
        }
        while let Some(command) = ports.joint_commands.as_mut().and_then(|input| receive(input, node)) {
            self.command(&command, node);
        }
    }

    /// A trial starts from the scene the request describes, arms near their demonstrated start.
    fn start_trial(&mut self, request: &GraspRequest) {
        let cube = Placement { x_m: request.torso_from_cube.x, y_m: request.torso_from_cube.y };
        self.world.place_cube(Some(cube));
        place_head(&mut self.world, (request.head_yaw, request.head_pitch));
        for (arm, initial) in [Arm::Left, Arm::Right].into_iter().zip(self.initial) {
            let scatter = self.settings.start_scatter_rad;
            let mut start = initial;
            for angle in &mut start[..ARM_JOINTS] {
                *angle += self.rng.range(-scatter, scatter);
            }
            self.world.body_mut().place_arm(arm, &start);
        }
        self.trial =
            Some(Trial { number: request.trial, started_secs: self.world.elapsed_secs(), moving: None });
    }

    fn command(&mut self, command: &JointState, node: &str) {
        let now = self.world.elapsed_secs();
        for (name, target) in command.name.iter().zip(&command.position) {
            match self.world.body_mut().command(name, *target) {
                Err(err) => tracing::warn!(node, "joint_commands: {err}"),
                Ok(true) => {
                    tracing::warn!(node, joint = %name, target, "set-point outside the joint limits: held at the limit")
                }
                Ok(false) => {}
            }
            if let (Some(trial), Some(arm)) = (self.trial.as_mut(), Arm::of_joint(name)) {
                trial.moving = Some((arm, now));
            }
        }
    }

    /// The trial's result, once its arm has rested `settle_secs` or it timed out.
    fn judge(&mut self) -> Option<GraspResult> {
        let trial = self.trial.as_ref()?;
        let now = self.world.elapsed_secs();
        let result = match trial.moving {
            Some((arm, last_command_secs)) => {
                let rested = now - last_command_secs >= self.settings.settle_secs;
                (rested && self.world.body().arm_settled(arm, 0.01, 0.05))
                    .then(|| self.result(trial.number, arm))
            }
            None => (now - trial.started_secs >= self.settings.trial_timeout_secs)
                .then(|| failed(trial.number, self.world.tool(), "no arm moved before the trial timed out")),
        };
        if result.is_some() {
            self.trial = None;
        }
        result
    }

    fn result(&self, trial: u32, arm: Arm) -> GraspResult {
        let outcome = self.world.outcome(arm);
        let (success, hand_error_mm) = outcome.map_or((false, f64::NAN), |o| (o.success, o.hand_error_mm));
        GraspResult {
            header: Header::new(Time::now(), "torso"),
            trial,
            success,
            arm: arm.code(),
            hand_error_mm,
            tool_point: self.world.tool().name().to_string(),
            reason: if success {
                String::new()
            } else {
                format!("hand ended {hand_error_mm:.1} mm from the cube centre")
            },
        }
    }

    fn frame(&mut self) -> Image {
        let frame = self.world.render();
        let mut image =
            Image::rgb8(Header::new(Time::now(), "CameraBottom_optical_frame"), frame.width, frame.height);
        image.data = frame.rgb;
        image
    }
}

fn failed(trial: u32, tool: ToolPoint, reason: &str) -> GraspResult {
    GraspResult {
        header: Header::new(Time::now(), "torso"),
        trial,
        success: false,
        arm: ARM_LEFT,
        hand_error_mm: f64::NAN,
        tool_point: tool.name().to_string(),
        reason: reason.to_string(),
    }
}

fn place_head(world: &mut World, (yaw, pitch): (f64, f64)) {
    // The head is commanded, not placed: it turns with the lag a real head has.
    for (name, angle) in [("HeadYaw", yaw), ("HeadPitch", pitch)] {
        let _ = world.body_mut().command(name, angle);
    }
}

/// The next message of an input; a bad one is logged and skipped.
fn receive<T: Message>(input: &mut Subscriber<T>, node: &str) -> Option<T> {
    loop {
        match input.try_recv() {
            Ok(message) => return message,
            Err(err) => tracing::warn!(node, "{err}"),
        }
    }
}
