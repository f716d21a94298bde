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
    program!(graspflow_testkit::COUNTER, graspflow_testkit::run_counter),
    program!(graspflow_testkit::SINK, graspflow_testkit::run_sink),
    program!(graspflow_sim::node::PROGRAM, graspflow_sim::node::run),
    program!(graspflow_camera::node::PROGRAM, graspflow_camera::node::run),
    program!(graspflow_detector::node::PROGRAM, graspflow_detector::node::run),
    program!(graspflow_selector::node::PROGRAM, graspflow_selector::node::run),
    program!(graspflow_gaze::node::PROGRAM, graspflow_gaze::node::run),
    program!(graspflow_generator::node::PROGRAM, graspflow_generator::node::run),
    program!(graspflow_executor::node::PROGRAM, graspflow_executor::node::run),
    program!(graspflow_executor::naoqi_node::PROGRAM, graspflow_executor::naoqi_node::run),
    program!(graspflow_trials::node::PROGRAM, graspflow_trials::node::run),
    program!(graspflow_recorder::PROGRAM, graspflow_recorder::run),
    program!(graspflow_visualizer::state_node::PROGRAM, graspflow_visualizer::state_node::run),
    program!(graspflow_visualizer::markers_node::PROGRAM, graspflow_visualizer::markers_node::run),
    program!(graspflow_foxglove::node::PROGRAM, graspflow_foxglove::node::run),
];

pub fn find(name: &str) -> Option<&'static Program> {
    PROGRAMS.iter().find(|program| program.info.name == name)
}

/// What the pipeline validator needs to know of the built-in programs.
pub fn catalog() -> Vec<ProgramInfo> {
    PROGRAMS.iter().map(|program| program.info).collect()
}
