//! `graspflow`: the command line. Subcommands stay thin; the work lives in the crates.

mod child;
mod doctor;
mod examples;
mod programs;

use anyhow::{bail, Result};
use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "graspflow",
    version,
    about = "Learn robotic grasps from demonstrations and run them as a graph of processes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check the bus on this machine: every message type through a node process, both backends.
    Doctor {
        /// Round trips timed per message type and backend.
        #[arg(long, default_value_t = 200)]
        rounds: usize,
        /// Print one JSON array instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// List the message types, or print the ROS 2 definition of one.
    Types { name: Option<String> },
    /// List the built-in node programs.
    Nodes,
    /// Run a built-in node program (the launcher does this; also handy by hand).
    Node {
        program: String,
        /// `--spec <node-spec.json>`, handed to the node.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse().command) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

fn run_node(program: &str, args: &[String]) -> ExitCode {
    match programs::find(program) {
        Some(program) => (program.run)(args),
        None => {
            let known: Vec<&str> = programs::PROGRAMS.iter().map(|p| p.name).collect();
            eprintln!("error: no node program {program:?}; built-in programs: {}", known.join(", "));
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command) -> Result<ExitCode> {
    match command {
        Command::Node { program, args } => return Ok(run_node(&program, &args)),
        Command::Doctor { rounds, json } => doctor::run(rounds, json)?,
        Command::Types { name: None } => {
            for info in &graspflow_schemas::ALL_TYPES {
                println!("{:<38} {:016x}", info.name, info.hash);
            }
        }
        Command::Types { name: Some(name) } => match graspflow_schemas::type_info(&name) {
            Some(info) => print!("{}", info.definition),
            None => bail!("unknown message type {name:?}; `graspflow types` lists them"),
        },
        Command::Nodes => {
            for program in programs::PROGRAMS {
                println!("{:<10} {} (params: {})", program.name, program.summary, program.params.join(", "));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
