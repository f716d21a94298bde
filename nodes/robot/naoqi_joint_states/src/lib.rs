//! **`naoqi_joint_states`**: the robot's measured head, arm and hand angles, read
//! through the NAOqi sidecar (`ALMotion.getAngles(names, True)`) at `rate_hz` (50) and published
//! on `joint_states` (`sensor_msgs/msg/JointState`, the simulator's joint order). Parameters:
//! `naoqi_sidecar` (`/tmp/graspflow-naoqi/sidecar.sock`), `rate_hz` (50), `urdf` (the committed Pepper, for the names).

use graspflow_naoqi::NaoqiSidecar;
use graspflow_robot::{default_urdf, Pepper};
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger};
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "naoqi_joint_states",
    summary: "a real Pepper's measured joint angles, through the NAOqi sidecar",
    params: &[
        ParamInfo::new(
            "naoqi_sidecar",
            ParamKind::String,
            "the NAOqi sidecar's unix socket (/tmp/graspflow-naoqi/sidecar.sock)",
        ),
        ParamInfo::new("rate_hz", ParamKind::PositiveNumber, "joint states per second (50)"),
        ParamInfo::new("urdf", ParamKind::String, "robot description (the committed Pepper)"),
    ],
    inputs: Ports::Fixed(&[]),
    outputs: Ports::Fixed(&[PortInfo { name: "joint_states", msg_type: Some(JointState::TYPE_NAME) }]),
    trigger: Trigger::Clock,
};

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let fail = |message: String| NodeError::Failed { node: ctx.id().to_string(), message };
    let urdf: PathBuf = ctx.param_or_else("urdf", default_urdf)?;
    let pepper = Pepper::load(&urdf).map_err(|err| fail(format!("parameter urdf: {err}")))?;
    let names: Vec<String> = pepper.body_joints().iter().map(|joint| joint.name.clone()).collect();
    let address: String = ctx.param_or("naoqi_sidecar", graspflow_naoqi::DEFAULT_SIDECAR.to_string())?;
    let mut robot = NaoqiSidecar::connect(&address).map_err(|err| fail(err.to_string()))?;
    let period = Duration::from_secs_f64(1.0 / ctx.param_or::<f64>("rate_hz", 50.0)?);
    let states = ctx.output::<JointState>("joint_states")?;
    let mut next = Instant::now();
    while !ctx.should_stop() {
        let position = robot.angles(&names).map_err(|err| fail(err.to_string()))?;
        let header = Header::new(Time::now(), "torso");
        states.publish(&JointState { header, name: names.clone(), position, ..Default::default() })?;
        next += period;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    Ok(())
}
