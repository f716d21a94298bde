//! The `qibullet` node program (ports and parameters in the crate docs).

use crate::trial::{cube_pose, grasp_result, reset_request};
use crate::world::{WorldClient, WorldLaunch};
use graspflow_robot::{default_urdf, Arm, Pepper, ARM_JOINTS};
use graspflow_schemas::geometry_msgs::PoseStamped;
use graspflow_schemas::graspflow_msgs::{GraspResult, SimScene};
use graspflow_schemas::Message;
use graspflow_sdk::{
    publish_if_wired, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger,
};
use graspflow_sim::demonstrator::{Demonstrator, DemonstratorConfig};
use graspflow_sim::render::Renderer;
use graspflow_sim::Rng;
use graspflow_transport::{Publisher, Subscriber};
use serde_json::json;
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "qibullet",
    summary: "SoftBank's qiBullet as the world: Bullet physics behind the NAOqi sidecar protocol, Bullet's grasp verdicts",
    params: &[
        ParamInfo::new("python", ParamKind::String, "the qiBullet set-up's Python"),
        ParamInfo::new("script", ParamKind::String, "the world program (the shipped one)"),
        ParamInfo::new("sidecar", ParamKind::String, "the robot side's NAOqi socket (/tmp/graspflow-qibullet/sidecar.sock)"),
        ParamInfo::new("world_socket", ParamKind::String, "this node's socket to the world"),
        ParamInfo::new("seed", ParamKind::Count, "seed of the world and the start states (0)"),
        ParamInfo::new("pose_rate_hz", ParamKind::PositiveNumber, "rate of cube_pose (30)"),
        ParamInfo::new("startup_secs", ParamKind::Count, "how long the world may take to start (60)"),
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
        ParamInfo::new("demonstrator", ParamKind::String, "whose start states trials begin near: qibullet or pepper_sim (qibullet)"),
    ],
    inputs: Ports::Fixed(&[PortInfo { name: "scene", msg_type: Some(SimScene::TYPE_NAME) }]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "grasp_result", msg_type: Some(GraspResult::TYPE_NAME) },
        PortInfo { name: "cube_pose", msg_type: Some(PoseStamped::TYPE_NAME) },
    ]),
    trigger: Trigger::Clock,
};

/// The loop's one error type: the world refused or broke, or a publish failed.
#[derive(Debug, thiserror::Error)]
enum LoopError {
    #[error(transparent)]
    World(#[from] crate::world::WorldRequestError),
    #[error(transparent)]
    Publish(#[from] NodeError),
}

/// How often the world's verdict is asked for.
const STATUS_PERIOD: Duration = Duration::from_millis(100);

struct Wiring {
    scene: Subscriber<SimScene>,
    grasp_result: Option<Publisher<GraspResult>>,
    cube_pose: Option<Publisher<PoseStamped>>,
}

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let fail = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let launch = launch(ctx)?;
    let initial = demonstrated_starts(ctx)?;
    let mut rng = Rng::new(launch.seed ^ 0x7e1a_1500);
    let mut ports = Wiring {
        scene: ctx.input("scene")?,
        grasp_result: ctx.optional_output("grasp_result")?,
        cube_pose: ctx.optional_output("cube_pose")?,
    };
    let (_process, mut world) = launch.start().map_err(|e| fail(e.to_string()))?;
    tracing::info!(sidecar = %launch.sidecar.display(), "qiBullet world running");
    let pose_period = Duration::from_secs_f64(1.0 / ctx.param_or("pose_rate_hz", 30.0)?);
    let (mut next_pose, mut next_status) = (Instant::now(), Instant::now());
    let mut trial: Option<u32> = None;
    // There is no cube to report before the first scene.
    let mut placed = false;
    while !ctx.should_stop() {
        if let Ok(Some(scene)) = ports.scene.recv_timeout(Duration::from_millis(5)) {
            world
                .request("reset", reset_request(&scene, &initial, &mut rng))
                .map_err(|e| fail(e.to_string()))?;
            trial = Some(scene.trial);
            placed = true;
        }
        if placed && Instant::now() >= next_pose {
            next_pose += pose_period;
            publish_pose(&mut world, &ports.cube_pose).map_err(|e| fail(e.to_string()))?;
        }
        if Instant::now() >= next_status {
            next_status += STATUS_PERIOD;
            if let Some(number) = trial {
                if pass_verdict(&mut world, number, &ports.grasp_result).map_err(|e| fail(e.to_string()))? {
                    trial = None;
                }
            }
        }
    }
    Ok(())
}

fn publish_pose(world: &mut WorldClient, port: &Option<Publisher<PoseStamped>>) -> Result<(), LoopError> {
    if port.is_none() {
        return Ok(());
    }
    let reply = world.request("cube_pose", json!({}))?;
    if let Some(pose) = cube_pose(&reply) {
        publish_if_wired(port, &pose)?;
    }
    Ok(())
}

/// Publishes the trial's verdict once the world has one; whether it had.
fn pass_verdict(
    world: &mut WorldClient,
    trial: u32,
    port: &Option<Publisher<GraspResult>>,
) -> Result<bool, LoopError> {
    let reply = world.request("status", json!({}))?;
    let verdict = &reply["verdict"];
    if verdict.is_null() {
        return Ok(false);
    }
    let result = grasp_result(trial, verdict);
    // Bullet's whole verdict (the lift, the nearest link, where the cube sat in the wrist) is logged.
    tracing::info!(trial, success = result.success, failure = %result.failure, verdict = %verdict, "trial");
    publish_if_wired(port, &result)?;
    Ok(true)
}

fn launch(ctx: &Context) -> Result<WorldLaunch, NodeError> {
    let python: PathBuf = ctx.param_or("python", default_python())?;
    let script: PathBuf = ctx.param_or_else("script", graspflow_assets::qibullet_world)?;
    Ok(WorldLaunch {
        python,
        script,
        sidecar: ctx.param_or("sidecar", PathBuf::from("/tmp/graspflow-qibullet/sidecar.sock"))?,
        world_socket: ctx.param_or("world_socket", PathBuf::from("/tmp/graspflow-qibullet/world.sock"))?,
        seed: ctx.param_or("seed", 0)?,
        startup_secs: ctx.param_or("startup_secs", 60)?,
    })
}

/// The set-up's venv: `$GRASPFLOW_QIBULLET_VENV`, else `~/.cache/graspflow/qibullet-venv`.
fn default_python() -> PathBuf {
    let venv = std::env::var_os("GRASPFLOW_QIBULLET_VENV").map(PathBuf::from).unwrap_or_else(|| {
        let home = std::env::var_os("HOME").map_or_else(|| PathBuf::from("/root"), PathBuf::from);
        home.join(".cache/graspflow/qibullet-venv")
    });
    venv.join("bin/python")
}

/// The scripted demonstrator's start state of each arm (as `pepper_sim`'s trials start near it).
fn demonstrated_starts(ctx: &Context) -> Result<[[f64; ARM_JOINTS + 1]; 2], NodeError> {
    let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
    let pepper = Pepper::load(&urdf).map_err(|err| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter urdf: {err}"),
    })?;
    let renderer = Renderer::new(pepper.clone(), Default::default());
    let seed = ctx.param_or("seed", 0)?;
    let name: String = ctx.param_or("demonstrator", "qibullet".to_string())?;
    let config = DemonstratorConfig::named(&name).map_err(|err| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter demonstrator: {err}"),
    })?;
    let demonstrator = Demonstrator::new(&pepper, &renderer, config, seed);
    Ok([Arm::Left, Arm::Right].map(|arm| demonstrator.initial_state(arm)))
}
