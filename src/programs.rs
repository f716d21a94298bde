//! The node programs built into the `graspflow` binary, run as `graspflow node <program>`.
//! Each is its own OS process when a pipeline runs; bundling them in one executable means
//! `cargo run` and `cargo install` always bring every node a pipeline can name.

use graspflow_node::ProgramInfo;
use std::process::ExitCode;

#[derive(Debug)]
pub struct Program {
    pub info: ProgramInfo,
    pub run: fn(&[String]) -> ExitCode,
}

pub const PROGRAMS: &[Program] = &[
    Program { info: graspflow_echo::PROGRAM, run: |args| graspflow_node::run(args, graspflow_echo::run) },
    Program {
        info: graspflow_testkit::COUNTER,
        run: |args| graspflow_node::run(args, graspflow_testkit::run_counter),
    },
    Program {
        info: graspflow_testkit::SINK,
        run: |args| graspflow_node::run(args, graspflow_testkit::run_sink),
    },
    Program {
        info: graspflow_sim::node::PROGRAM,
        run: |args| graspflow_node::run(args, graspflow_sim::node::run),
    },
    Program {
        info: graspflow_camera::node::PROGRAM,
        run: |args| graspflow_node::run(args, graspflow_camera::node::run),
    },
    Program {
        info: graspflow_detector::node::PROGRAM,
        run: |args| graspflow_node::run(args, graspflow_detector::node::run),
    },
    Program {
        info: graspflow_selector::node::PROGRAM,
        run: |args| graspflow_node::run(args, graspflow_selector::node::run),
    },
    Program {
        info: graspflow_generator::node::PROGRAM,
        run: |args| graspflow_node::run(args, graspflow_generator::node::run),
    },
    Program {
        info: graspflow_executor::node::PROGRAM,
        run: |args| graspflow_node::run(args, graspflow_executor::node::run),
    },
    Program {
        info: graspflow_executor::naoqi_node::PROGRAM,
        run: |args| graspflow_node::run(args, graspflow_executor::naoqi_node::run),
    },
    Program {
        info: graspflow_trials::node::PROGRAM,
        run: |args| graspflow_node::run(args, graspflow_trials::node::run),
    },
];

pub fn find(name: &str) -> Option<&'static Program> {
    PROGRAMS.iter().find(|program| program.info.name == name)
}

/// What the pipeline validator needs to know of the built-in programs.
pub fn catalog() -> Vec<ProgramInfo> {
    PROGRAMS.iter().map(|program| program.info).collect()
}
