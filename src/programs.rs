//! The node programs built into the `graspflow` binary, run as `graspflow node <program>`.
//! Each is its own OS process when a pipeline runs; bundling them in one executable means
//! `cargo run` and `cargo install` always bring every node a pipeline can name.

use std::process::ExitCode;

#[derive(Debug)]
pub struct Program {
    pub name: &'static str,
    pub summary: &'static str,
    /// The parameters the program accepts.
    pub params: &'static [&'static str],
    pub run: fn(&[String]) -> ExitCode,
}

pub const PROGRAMS: &[Program] = &[Program {
    name: "echo",
    summary: "decode each input and republish it on the output of the same name",
    params: graspflow_echo::PARAMS,
    run: |args| graspflow_node::run(args, graspflow_echo::run),
}];

pub fn find(name: &str) -> Option<&'static Program> {
    PROGRAMS.iter().find(|program| program.name == name)
}
