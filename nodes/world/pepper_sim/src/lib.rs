//! **`pepper_sim`**: the simulated Pepper of `graspflow-sim` run in real time: its camera and
//! joints published, set-points and trial requests applied as they arrive.
//!
//! | port | direction | type | what |
//! |---|---|---|---|
//! | `image` | out | `sensor_msgs/msg/Image` | 320x240 rgb8 bottom-camera frames at `fps` |
//! | `joint_states` | out | `sensor_msgs/msg/JointState` | head, arms and hands at `joint_rate_hz` |
//! | `grasp_result` | out | `graspflow_msgs/msg/GraspResult` | the verdict of each trial |
//! | `scene_markers` | out | `visualization_msgs/msg/Marker` | table, cube and mark for viewers (sim only), every `markers_secs` |
//! | `joint_commands` | in | `sensor_msgs/msg/JointState` | position set-points by joint name |
//! | `head_commands` | in | `sensor_msgs/msg/JointState` | head set-points (head joints only) |
//! | `scene` | in | `graspflow_msgs/msg/SimScene` | start a trial: cube, table, arm starts (sim only) |
//!
//! Parameters (defaults): `fps` (30), `joint_rate_hz` (50), `seed` (0), `noise_std` (2, 8-bit
//! steps), `lighting_jitter` (0.1), `encoder_noise_rad` (0.001), `head_lag_secs` (0.1),
//! `cube_x_m`/`cube_y_m` (0.25, 0.075; the cube before any scene), `head_yaw_rad`/`head_pitch_rad`
//! (0, 0.2), `tool` (`naoqi_hand`), `trial_timeout_secs` (30), `markers_secs` (0.5), `urdf` (the
//! committed Pepper).

mod markers;

use graspflow_robot::{default_urdf, Arm, Pepper, ToolPoint};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{GraspResult, SimScene};
use graspflow_schemas::sensor_msgs::{Image, JointState};
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::visualization_msgs::Marker;
use graspflow_schemas::Message;
use graspflow_sdk::{
    publish_if_wired, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger,
};
use graspflow_sim::body::Compliance;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{Demonstrator, DemonstratorConfig};
use graspflow_sim::referee::Referee;
use graspflow_sim::render::{Lighting, Renderer};
use graspflow_sim::scene::Placement;
use graspflow_sim::world::{World, WorldConfig};
use graspflow_transport::{Publisher, Subscriber};
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "pepper_sim",
    summary: "the simulated Pepper: camera frames, joint states, compliant arms and head, grasp verdicts",
    params: &[
        ParamInfo::new("fps", ParamKind::PositiveNumber, "camera frames per second (30)"),
        ParamInfo::new("joint_rate_hz", ParamKind::PositiveNumber, "joint states per second (50)"),
        ParamInfo::new("seed", ParamKind::Count, "seed of noise, lighting and disturbances (0)"),
        ParamInfo::new("noise_std", ParamKind::Number, "sensor noise, 8-bit steps (2)"),
        ParamInfo::new("lighting_jitter", ParamKind::Number, "per-frame lighting gain variation (0.1)"),
        ParamInfo::new("encoder_noise_rad", ParamKind::Number, "noise of every joint reading (0.001)"),
        ParamInfo::new("head_lag_secs", ParamKind::PositiveNumber, "time constant of the head's lag (0.1)"),
        ParamInfo::new("cube_x_m", ParamKind::Number, "cube position before any scene (0.25)"),
        ParamInfo::new("cube_y_m", ParamKind::Number, "cube position before any scene (0.075)"),
        ParamInfo::new("head_yaw_rad", ParamKind::Number, "head yaw at start (0)"),
        ParamInfo::new("head_pitch_rad", ParamKind::Number, "head pitch at start (0.2)"),
        ParamInfo::new("tool", ParamKind::String, "hand point grasps are judged at (naoqi_hand)"),
        ParamInfo::new(
            "trial_timeout_secs",
            ParamKind::PositiveNumber,
            "a trial whose hand never closes fails after (30)",
        ),
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
        ParamInfo::new("markers_secs", ParamKind::PositiveNumber, "period of the scene markers (0.5)"),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "joint_commands", msg_type: Some(JointState::TYPE_NAME) },
        PortInfo { name: "head_commands", msg_type: Some(JointState::TYPE_NAME) },
        PortInfo { name: "scene", msg_type: Some(SimScene::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "image", msg_type: Some(Image::TYPE_NAME) },
        PortInfo { name: "joint_states", msg_type: Some(JointState::TYPE_NAME) },
        PortInfo { name: "grasp_result", msg_type: Some(GraspResult::TYPE_NAME) },
        PortInfo { name: "scene_markers", msg_type: Some(Marker::TYPE_NAME) },
    ]),
    trigger: Trigger::Clock,
};

#[derive(Debug)]
struct Settings {
    fps: f64,
    joint_rate_hz: f64,
    markers_secs: f64,
}

struct Wiring {
    image: Option<Publisher<Image>>,
    joint_states: Option<Publisher<JointState>>,
    grasp_result: Option<Publisher<GraspResult>>,
    scene_markers: Option<Publisher<Marker>>,
    joint_commands: Option<Subscriber<JointState>>,
    head_commands: Option<Subscriber<JointState>>,
    scene: Option<Subscriber<SimScene>>,
}

/// The simulator as the node runs it: the world plus the referee of trials.
#[derive(Debug)]
pub struct Sim {
    world: World,
    settings: Settings,
    referee: Referee,
}

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let mut sim = Sim::from_params(ctx)?;
    let mut ports = open_ports(ctx)?;
    let joint_period = Duration::from_secs_f64(1.0 / sim.settings.joint_rate_hz);
    let frame_period = Duration::from_secs_f64(1.0 / sim.settings.fps);
    let markers_period = Duration::from_secs_f64(sim.settings.markers_secs);
    let start = Instant::now();
    let (mut next_joints, mut next_frame, mut next_markers) = (start, start, start);
    tracing::info!(fps = sim.settings.fps, joint_rate_hz = sim.settings.joint_rate_hz, "pepper_sim running");
    while !ctx.should_stop() {
        sim.apply_inputs(&mut ports, ctx.id());
        let now = Instant::now();
        sim.advance_to((now - start).as_secs_f64());
        if now >= next_joints {
            next_joints += joint_period;
            publish_if_wired(&ports.joint_states, &sim.world.body_mut().joint_state(Time::now()))?;
        }
        if now >= next_frame {
            next_frame += frame_period;
            if let Some(image) = &ports.image {
                image.publish(&sim.frame())?;
            }
        }
        if now >= next_markers {
            next_markers += markers_period;
            sim.publish_markers(&ports.scene_markers)?;
        }
        if let Some(result) = sim.referee.judge(&sim.world) {
            tracing::info!(
                trial = result.trial,
                success = result.success,
                error_mm = result.hand_error_mm,
                failure = %result.failure,
                "trial"
            );
            publish_if_wired(&ports.grasp_result, &result)?;
        }
        std::thread::sleep(next_joints.min(next_frame).saturating_duration_since(Instant::now()));
    }
    Ok(())
}

fn open_ports(ctx: &Context) -> Result<Wiring, NodeError> {
    Ok(Wiring {
        image: ctx.optional_output("image")?,
        joint_states: ctx.optional_output("joint_states")?,
        grasp_result: ctx.optional_output("grasp_result")?,
        scene_markers: ctx.optional_output("scene_markers")?,
        joint_commands: ctx.optional_input("joint_commands")?,
        head_commands: ctx.optional_input("head_commands")?,
        scene: ctx.optional_input("scene")?,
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
        let tool: ToolPoint = tool_name
            .parse()
            .map_err(|err: graspflow_robot::UnknownToolPoint| bad("tool", err.to_string()))?;
        let seed: u64 = ctx.param_or("seed", 0)?;
        let compliance = Compliance {
            encoder_noise_rad: ctx.param_or("encoder_noise_rad", Compliance::default().encoder_noise_rad)?,
            head_lag_secs: ctx.param_or("head_lag_secs", Compliance::default().head_lag_secs)?,
            ..Compliance::default()
        };
        let config = WorldConfig {
            compliance,
            lighting: Lighting { gain: 1.0, noise_std: ctx.param_or("noise_std", 2.0)? },
            lighting_jitter: ctx.param_or("lighting_jitter", 0.1)?,
            tool,
            seed,
        };
        let settings = Settings {
            fps: ctx.param_or("fps", 30.0)?,
            joint_rate_hz: ctx.param_or("joint_rate_hz", 50.0)?,
            markers_secs: ctx.param_or("markers_secs", 0.5)?,
        };
        let cube = Placement::at(ctx.param_or("cube_x_m", 0.25)?, ctx.param_or("cube_y_m", 0.075)?);
        let head = (ctx.param_or("head_yaw_rad", 0.0)?, ctx.param_or("head_pitch_rad", 0.2)?);
        let timeout_secs = ctx.param_or("trial_timeout_secs", 30.0)?;
        Ok(Self::new(pepper, config, settings, (cube, head), timeout_secs))
    }

    fn new(
        pepper: Pepper,
        config: WorldConfig,
        settings: Settings,
        (cube, head): (Placement, (f64, f64)),
        timeout_secs: f64,
    ) -> Self {
        let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
        let demonstrator = Demonstrator::new(&pepper, &renderer, DemonstratorConfig::default(), config.seed);
        let initial = [Arm::Left, Arm::Right].map(|arm| demonstrator.initial_state(arm));
        let mut world = World::new(pepper.clone(), renderer, config);
        world.place_cube(Some(cube));
        for (name, angle) in [("HeadYaw", head.0), ("HeadPitch", head.1)] {
            let _ = world.body_mut().place(name, angle);
        }
        let referee = Referee::new(initial, timeout_secs, config.seed);
        Self { world, settings, referee }
    }

    /// Steps the world up to `elapsed_secs` since the node started.
    fn advance_to(&mut self, elapsed_secs: f64) {
        let behind_secs = elapsed_secs - self.world.elapsed_secs();
        if behind_secs > 0.0 {
            self.world.step(behind_secs);
        }
    }

    fn apply_inputs(&mut self, ports: &mut Wiring, node: &str) {
        while let Some(scene) = ports.scene.as_mut().and_then(|input| receive(input, node)) {
            self.referee.start(&mut self.world, &scene);
        }
        while let Some(command) = ports.joint_commands.as_mut().and_then(|input| receive(input, node)) {
            self.command(&command, node, |_| true);
        }
        while let Some(command) = ports.head_commands.as_mut().and_then(|input| receive(input, node)) {
            self.command(&command, node, |name| name.starts_with("Head"));
        }
    }

    /// Applies the set-points of `command` whose joints `allowed` admits (the head port moves
    /// the head only).
    fn command(&mut self, command: &JointState, node: &str, allowed: impl Fn(&str) -> bool) {
        for (name, target) in command.name.iter().zip(&command.position) {
            if !allowed(name) {
                tracing::warn!(node, joint = %name, "head_commands: not a head joint, ignored");
                continue;
            }
            if !target.is_finite() {
                tracing::warn!(node, joint = %name, "a non-finite set-point, ignored");
                continue;
            }
            match self.world.body_mut().command(name, *target) {
                Err(err) => tracing::warn!(node, "joint_commands: {err}"),
                Ok(limited) => {
                    if limited {
                        tracing::warn!(node, joint = %name, target, "set-point outside the joint limits: held at the limit");
                    }
                    self.referee.commanded(name);
                }
            }
        }
    }

    fn publish_markers(&self, port: &Option<Publisher<Marker>>) -> Result<(), NodeError> {
        let Some(publisher) = port else { return Ok(()) };
        for marker in markers::scene_markers(self.world.cube(), Time::now()) {
            publisher.publish(&marker)?;
        }
        Ok(())
    }

    fn frame(&mut self) -> Image {
        let frame = self.world.render();
        let mut image =
            Image::rgb8(Header::new(Time::now(), "CameraBottom_optical_frame"), frame.width, frame.height);
        image.data = frame.rgb;
        image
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
