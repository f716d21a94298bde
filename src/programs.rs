//! The node programs built into the `graspflow` binary, run as `graspflow node <program>`.
//! Each is its own OS process when a pipeline runs; bundling them in one executable means
//! `cargo run` and `cargo install` always bring every node a pipeline can name.

use graspflow_sdk::ProgramInfo;
use std::process::ExitCode;

#[derive(Debug)]
pub struct Program {
    pub info: ProgramInfo,
    pub run: fn(&[String]) -> ExitCode,
}

/// A built-in program: its declaration and the function its process runs.
macro_rules! program {
    ($info:path, $run:path) => {
        Program { info: $info, run: |args| graspflow_sdk::run(args, $run) }
    };
}

pub const PROGRAMS: &[Program] = &[
    program!(graspflow_echo::PROGRAM, graspflow_echo::run),
    program!(graspflow_counter::PROGRAM, graspflow_counter::run),
    program!(graspflow_sink::PROGRAM, graspflow_sink::run),
    program!(graspflow_pepper_sim::PROGRAM, graspflow_pepper_sim::run),
    program!(graspflow_qibullet::PROGRAM, graspflow_qibullet::run),
    program!(graspflow_camera::PROGRAM, graspflow_camera::run),
    program!(graspflow_marker_detector::PROGRAM, graspflow_marker_detector::run),
    program!(graspflow_arm_selector::PROGRAM, graspflow_arm_selector::run),
    program!(graspflow_gaze::PROGRAM, graspflow_gaze::run),
    program!(graspflow_trajectory_generator::PROGRAM, graspflow_trajectory_generator::run),
    program!(graspflow_executor::PROGRAM, graspflow_executor::run),
    program!(graspflow_naoqi_joint_states::PROGRAM, graspflow_naoqi_joint_states::run),
    program!(graspflow_trials::PROGRAM, graspflow_trials::run),
    program!(graspflow_recorder::PROGRAM, graspflow_recorder::run),
    program!(graspflow_robot_state_publisher::PROGRAM, graspflow_robot_state_publisher::run),
    program!(graspflow_grasp_markers::PROGRAM, graspflow_grasp_markers::run),
    program!(graspflow_foxglove_bridge::PROGRAM, graspflow_foxglove_bridge::run),
];

pub fn find(name: &str) -> Option<&'static Program> {
    PROGRAMS.iter().find(|program| program.info.name == name)
}

/// What the pipeline validator needs to know of the built-in programs.
pub fn catalog() -> Vec<ProgramInfo> {
    PROGRAMS.iter().map(|program| program.info).collect()
}
