//! `graspflow schema`, `types`, `nodes` and `node`: what the binary knows of pipeline files,
//! message types and node programs.

use crate::programs;
use anyhow::{bail, Result};
use std::process::ExitCode;

/// Print the JSON schema of pipeline files (committed as pipelines/pipeline.schema.json).
#[derive(clap::Args, Debug)]
pub struct SchemaArgs {}

impl SchemaArgs {
    pub fn run(self) {
        print!("{}", graspflow_launch::json_schema());
    }
}

/// List the message types, or print the ROS 2 definition of one.
#[derive(clap::Args, Debug)]
pub struct TypesArgs {
    /// e.g. sensor_msgs/msg/Image.
    name: Option<String>,
}

impl TypesArgs {
    pub fn run(self) -> Result<()> {
        let Some(name) = self.name else {
            for info in &graspflow_schemas::ALL_TYPES {
                println!("{:<38} {:016x}", info.name, info.hash);
            }
            return Ok(());
        };
        match graspflow_schemas::type_info(&name) {
            Some(info) => print!("{}", info.definition),
            None => bail!("unknown message type {name:?}; `graspflow types` lists them"),
        }
        Ok(())
    }
}

/// List the built-in node programs.
#[derive(clap::Args, Debug)]
pub struct NodesArgs {}

impl NodesArgs {
    pub fn run(self) {
        for program in programs::PROGRAMS {
            let info = &program.info;
            println!("{:<10} {} (params: {})", info.name, info.summary, info.param_names().join(", "));
        }
    }
}

/// Run a built-in node program (the launcher does this; also handy by hand).
#[derive(clap::Args, Debug)]
pub struct NodeArgs {
    program: String,
    /// `--spec <node-spec.json>`, handed to the node.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
}

impl NodeArgs {
    pub fn run(self) -> ExitCode {
        match programs::find(&self.program) {
            Some(program) => (program.run)(&self.args),
            None => {
                let known: Vec<&str> = programs::PROGRAMS.iter().map(|p| p.info.name).collect();
                eprintln!(
                    "error: no node program {:?}; built-in programs: {}",
                    self.program,
                    known.join(", ")
                );
                ExitCode::FAILURE
            }
        }
    }
}
