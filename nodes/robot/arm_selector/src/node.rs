//! The `arm_selector` node program (ports and parameters in the crate docs).

use crate::{Selector, SelectorConfig, Skip};
use graspflow_learn::store::{default_model_dir, svm_path};
use graspflow_learn::svm::ArmSelector;
use graspflow_schemas::graspflow_msgs::{ArmChoice, MarkerDetection};
use graspflow_schemas::sensor_msgs::JointState;
use graspflow_schemas::Message;
use graspflow_sdk::{
    receive, Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger,
};
use std::path::PathBuf;
use std::time::Duration;

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "arm_selector",
    summary: "choose the arm for a detected mark: RBF SVM on {Cx, Cy, HeadPitch, HeadYaw}",
    params: &[
        ParamInfo::new("model", ParamKind::String, "model folder holding svm.json (models/pepper-sim)"),
        ParamInfo::new("match_tolerance_secs", ParamKind::PositiveNumber, "frame to joint state (0.05)"),
        ParamInfo::new("max_head_speed_rad_per_s", ParamKind::PositiveNumber, "skip while turning (0.05)"),
    ],
    inputs: Ports::Fixed(&[
        PortInfo { name: "detection", msg_type: Some(MarkerDetection::TYPE_NAME) },
        PortInfo { name: "joint_states", msg_type: Some(JointState::TYPE_NAME) },
    ]),
    outputs: Ports::Fixed(&[PortInfo { name: "choice", msg_type: Some(ArmChoice::TYPE_NAME) }]),
    trigger: Trigger::Inputs,
};

/// How long the node waits on a detection before it takes in joint states again.
const WAIT: Duration = Duration::from_millis(5);

pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    // Subscribed before the SVM loads: a detection made meanwhile waits in the queue.
    let mut detections = ctx.input::<MarkerDetection>("detection")?;
    let mut joint_states = ctx.input::<JointState>("joint_states")?;
    let choices = ctx.output::<ArmChoice>("choice")?;
    let mut selector = selector(ctx)?;
    let (mut chosen, mut skipped) = (0u64, 0u64);
    while !ctx.should_stop() {
        // Taken in while waiting too, so that a detection never waits behind a queue of them.
        take_states(&mut joint_states, &mut selector);
        let Some(detection) = receive(&mut detections, WAIT) else { continue };
        // The states that came while waiting: the frame's may be among them.
        take_states(&mut joint_states, &mut selector);
        match selector.on_detection(&detection) {
            Ok(choice) => {
                chosen += 1;
                choices.publish(&choice)?;
            }
            Err(Skip::NoMark) => skipped += 1,
            Err(skip) => {
                skipped += 1;
                tracing::warn!(skipped, "no choice for a detection: {skip}");
            }
        }
    }
    tracing::info!(chosen, skipped, "arm_selector done");
    Ok(())
}

fn selector(ctx: &Context) -> Result<Selector, NodeError> {
    let model: PathBuf = ctx.param_or_else("model", default_model_dir)?;
    let svm = ArmSelector::load(&svm_path(&model)).map_err(|err| NodeError::Failed {
        node: ctx.id().to_string(),
        message: format!("parameter model: {err}"),
    })?;
    let defaults = SelectorConfig::default();
    let config = SelectorConfig {
        match_tolerance_secs: ctx.param_or("match_tolerance_secs", defaults.match_tolerance_secs)?,
        max_head_speed_rad_per_s: ctx
            .param_or("max_head_speed_rad_per_s", defaults.max_head_speed_rad_per_s)?,
    };
    tracing::info!(model = %model.display(), c = svm.config.c, gamma = svm.config.gamma, "SVM loaded");
    Ok(Selector::new(svm, config))
}

/// Every joint state waiting, into the selector.
fn take_states(joint_states: &mut graspflow_transport::Subscriber<JointState>, selector: &mut Selector) {
    while let Some(state) = receive(joint_states, Duration::ZERO) {
        selector.on_joint_state(&state);
    }
}
