//! The `trajectory_generator` node program (ports and parameters in the crate docs).

use crate::Generator;
use graspflow_learn::store::default_model_dir;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::graspflow_msgs::{ArmChoice, TrajectoryTiming};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::trajectory_msgs::JointTrajectory;
use graspflow_schemas::Message;
use graspflow_sdk::{
    receive, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger,
};
use std::path::PathBuf;
use std::time::Duration;

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "trajectory_generator",
    summary: "generate the chosen arm's 21-point joint trajectory with its GRU",
    params: &[
        ParamInfo::new("model", ParamKind::String, "model folder holding the GRUs (models/pepper-sim)"),
        ParamInfo::new("duration_secs", ParamKind::PositiveNumber, "duration of the trajectory (2.5)"),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "choice", msg_type: Some(ArmChoice::TYPE_NAME) },
        PortInfo { name: "joint_states", msg_type: Some(JointState::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[
        PortInfo { name: "trajectory", msg_type: Some(JointTrajectory::TYPE_NAME) },
        PortInfo { name: "timing", msg_type: Some(TrajectoryTiming::TYPE_NAME) },
    ]),
    trigger: Trigger::Inputs,
};

const WAIT: Duration = Duration::from_millis(5);

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let model: PathBuf = ctx.param_or_else("model", default_model_dir)?;
    let duration_secs: f64 = ctx.param_or("duration_secs", 2.5)?;
    // Subscribed before the model loads: a choice made meanwhile waits in the queue.
    let mut choices = ctx.input::<ArmChoice>("choice")?;
    let mut joint_states = ctx.input::<JointState>("joint_states")?;
    let trajectories = ctx.output::<JointTrajectory>("trajectory")?;
    let timing = ctx.optional_output::<TrajectoryTiming>("timing")?;
    let mut generator = Generator::load(&model, duration_secs).map_err(|err| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter model: {err}"),
    })?;
    tracing::info!(model = %model.display(), duration_secs, "GRUs loaded");
    let mut projected = 0u64;
    while !ctx.should_stop() {
        // Taken in while waiting too, so that a choice never waits behind a queue of them.
        take_states(&mut joint_states, &mut generator);
        let Some(choice) = receive(&mut choices, WAIT) else { continue };
        // The states that came while waiting: the frame's may be among them.
        take_states(&mut joint_states, &mut generator);
        let generated = match generator.generate(&choice) {
            Ok(generated) => generated,
            Err(err) => {
                tracing::warn!("no trajectory for a choice: {err}");
                continue;
            }
        };
        if generated.projected_points > 0 {
            projected += 1;
            tracing::debug!(
                points = generated.projected_points,
                "elbow roll outside the anti-collision range, published as generated"
            );
        }
        trajectories.publish(&generated.trajectory)?;
        if let Some(timing) = &timing {
            timing.publish(&TrajectoryTiming {
                header: generated.trajectory.header.clone(),
                arm: generated.arm.code(),
                inference_secs: generated.inference_secs,
                frame_to_trajectory_secs: secs_since(&choice.header.stamp),
                clamped_values: generated.clamped_values as u32,
                projected_points: generated.projected_points as u32,
            })?;
        }
    }
    tracing::info!(projected, "trajectory_generator done (trajectories with an elbow outside its range)");
    Ok(())
}

fn secs_since(stamp: &Time) -> f64 {
    (Time::now().as_nanos() as f64 - stamp.as_nanos() as f64) * 1e-9
}

/// Every joint state waiting, into the generator.
fn take_states(joint_states: &mut graspflow_transport::Subscriber<JointState>, generator: &mut Generator) {
    while let Some(state) = receive(joint_states, Duration::ZERO) {
        generator.on_joint_state(state);
    }
}
