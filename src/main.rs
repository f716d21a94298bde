//! `graspflow`: the command line. Each command's arguments live beside its code, in the module
//! that runs it; this file only names the commands.

mod args;
mod builtin;
mod catalog_cmds;
mod certs_cmd;
mod child;
mod doctor;
mod examples;
mod learn;
mod pipeline_cmds;
mod programs;
mod ps;
mod record_cmds;
mod render;
mod replay_cmd;
mod running;
mod shadow;
mod sim_cmds;
mod sim_collect;
mod topic;
mod trace_cmd;

use anyhow::Result;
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
    Run(pipeline_cmds::RunArgs),
    Validate(pipeline_cmds::ValidateArgs),
    Graph(pipeline_cmds::GraphArgs),
    Pipelines(builtin::PipelinesArgs),
    Ps(ps::PsArgs),
    #[command(subcommand)]
    Topic(topic::TopicCommand),
    Record(record_cmds::RecordArgs),
    Replay(replay_cmd::ReplayArgs),
    Trace(trace_cmd::TraceArgs),
    #[command(subcommand)]
    Mcap(record_cmds::McapCommand),
    Collect(learn::CollectArgs),
    Train(learn::TrainCli),
    Eval(learn::EvalArgs),
    #[command(subcommand)]
    Sim(sim_cmds::SimCommand),
    Doctor(doctor::DoctorArgs),
    #[command(subcommand)]
    Certs(certs_cmd::CertsCommand),
    Acl(certs_cmd::AclArgs),
    Schema(catalog_cmds::SchemaArgs),
    Types(catalog_cmds::TypesArgs),
    Nodes(catalog_cmds::NodesArgs),
    Node(catalog_cmds::NodeArgs),
}

fn main() -> ExitCode {
    let command = Cli::parse().command;
    if command.only_prints() {
        reset_sigpipe();
    }
    match run(command) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

impl Command {
    /// Commands that only print, and so may end as soon as their reader goes away
    /// (`graspflow topic echo /marker | head`); never one that runs nodes or writes a file.
    fn only_prints(&self) -> bool {
        matches!(
            self,
            Self::Topic(_)
                | Self::Ps(_)
                | Self::Pipelines(_)
                | Self::Types(_)
                | Self::Nodes(_)
                | Self::Schema(_)
                | Self::Graph(_)
                | Self::Validate(_)
                | Self::Acl(_)
                | Self::Mcap(record_cmds::McapCommand::Info { .. })
        )
    }
}

/// A write to a closed pipe then ends the process quietly, as it does for other command-line
/// tools, instead of `println!` panicking on the error.
#[allow(unsafe_code)]
fn reset_sigpipe() {
    use nix::sys::signal::{signal, SigHandler, Signal};
    // SAFETY: called first thing in main, before any thread starts; SIG_DFL runs no handler code.
    let _ = unsafe { signal(Signal::SIGPIPE, SigHandler::SigDfl) };
}

fn run(command: Command) -> Result<ExitCode> {
    match command {
        Command::Node(args) => return Ok(args.run()),
        Command::Run(args) => args.run()?,
        Command::Validate(args) => args.run()?,
        Command::Graph(args) => args.run()?,
        Command::Pipelines(args) => args.run()?,
        Command::Ps(args) => args.run()?,
        Command::Topic(command) => command.run()?,
        Command::Record(args) => args.run()?,
        Command::Replay(args) => args.run()?,
        Command::Trace(args) => args.run()?,
        Command::Mcap(command) => command.run()?,
        Command::Collect(args) => args.run()?,
        Command::Train(args) => args.run()?,
        Command::Eval(args) => args.run()?,
        Command::Sim(command) => command.run()?,
        Command::Doctor(args) => args.run()?,
        Command::Certs(command) => command.run()?,
        Command::Acl(args) => args.run()?,
        Command::Schema(args) => args.run(),
        Command::Types(args) => args.run()?,
        Command::Nodes(args) => args.run(),
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod docs_tests;
