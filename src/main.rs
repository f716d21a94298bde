//! `graspflow`: the command line. Subcommands stay thin; the work lives in the crates.

mod child;
mod doctor;
mod examples;
mod learn;
mod pipeline_cmds;
mod programs;
mod record_cmds;
mod sim_cmds;
mod topic;

use anyhow::{bail, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand, Debug)]
enum TopicCommand {
    /// The topics with a live publisher, their types and backends.
    List {
        #[command(flatten)]
        target: topic::Target,
    },
    /// Print the messages of a topic, decoded (images summarised).
    Echo {
        topic: String,
        /// Stop after this many messages.
        #[arg(long)]
        count: Option<u64>,
        /// One JSON object per line.
        #[arg(long)]
        json: bool,
        /// Stop after this many seconds.
        #[arg(long = "for", value_name = "SECONDS")]
        duration_secs: Option<f64>,
        #[command(flatten)]
        target: topic::Target,
    },
    /// Publish a message given as JSON (unset fields keep their defaults; a zero header stamp is now).
    Pub {
        topic: String,
        /// ROS 2 type name, e.g. std_msgs/msg/Bool.
        msg_type: String,
        /// e.g. '{"data": true}'.
        fields: String,
        /// How many times to publish it.
        #[arg(long, default_value_t = 1)]
        times: u64,
        /// Messages per second when publishing more than once.
        #[arg(long, default_value_t = 1.0)]
        rate: f64,
        #[command(flatten)]
        target: topic::Target,
    },
    /// The rate of a topic: mean, min, max and std dev of the period.
    Hz(RateArgs),
    /// The bandwidth of a topic.
    Bw(RateArgs),
}

/// What `topic hz` and `topic bw` watch, and for how long.
#[derive(clap::Args, Debug)]
struct RateArgs {
    topic: String,
    /// Messages the statistics are taken over.
    #[arg(long, default_value_t = 100)]
    window: usize,
    /// Stop after this many seconds.
    #[arg(long = "for", value_name = "SECONDS")]
    duration_secs: Option<f64>,
    #[command(flatten)]
    target: topic::Target,
}

#[derive(Subcommand, Debug)]
enum SimCommand {
    /// Render one bottom-camera frame of the simulated scene to a PNG.
    Snapshot {
        #[command(flatten)]
        cube: sim_cmds::CubeArgs,
        /// Head yaw and pitch, radians.
        #[arg(long, value_name = "YAW,PITCH", default_value = "0,0.2", value_parser = sim_cmds::parse_pair)]
        head: (f64, f64),
        /// Sensor noise, standard deviation in 8-bit steps.
        #[arg(long, default_value_t = 0.0)]
        noise: f64,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[arg(short, long, default_value = "frame.png")]
        output: PathBuf,
    },
    /// The scripted demonstrator's grasps at the 24 marked positions.
    Demonstrations {
        /// Images over all positions (the paper's 574).
        #[arg(long, default_value_t = 574)]
        images: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
}

#[derive(Subcommand, Debug)]
enum McapCommand {
    /// Topics, types, message counts, time range, metadata, and whether the file is complete.
    Info {
        file: PathBuf,
        /// One JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Write what can be read of a damaged recording to a new, complete file.
    Recover { input: PathBuf, output: PathBuf },
}

/// `graspflow replay`'s options.
#[derive(clap::Args, Debug)]
struct ReplayCli {
    recording: PathBuf,
    /// The pipeline the recording is replayed into.
    #[arg(long)]
    pipeline: PathBuf,
    #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
    overrides: Vec<String>,
    /// Nodes the recording stands in for (not started; their recorded outputs are replayed).
    #[arg(long, value_delimiter = ',')]
    replace: Vec<String>,
    /// Or: the only nodes to start; the recording stands in for all the others.
    #[arg(long, value_delimiter = ',')]
    keep: Vec<String>,
    /// Replay only these recorded topics.
    #[arg(long, value_delimiter = ',')]
    topics: Vec<String>,
    /// Scale the recorded clock (2 = twice as fast).
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    #[arg(long, conflicts_with = "lockstep")]
    as_fast_as_possible: bool,
    /// Each input only after the outputs recorded before it came back: deterministic.
    #[arg(long)]
    lockstep: bool,
    /// How long lockstep waits for one output.
    #[arg(long, default_value_t = 2.0)]
    timeout_secs: f64,
    /// Compare the replayed outputs with the recorded ones; exit 1 on a difference.
    #[arg(long)]
    check: bool,
    /// Compare against this recording's messages instead (e.g. an earlier replay's --output).
    #[arg(long, requires = "check")]
    against: Option<PathBuf>,
    /// Write the replayed outputs to this MCAP file.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Numbers closer than this are equal in --check.
    #[arg(long, default_value_t = 1e-9)]
    tolerance: f64,
    #[arg(long, default_value = "runs")]
    run_dir: PathBuf,
    /// End with a JSON summary on the last line.
    #[arg(long)]
    json: bool,
}

impl ReplayCli {
    fn into_args(self) -> Result<record_cmds::ReplayArgs> {
        use graspflow_recording::Pace;
        if !(self.speed.is_finite() && self.speed > 0.0) {
            bail!("--speed must be a number above 0, not {}", self.speed);
        }
        if !(self.timeout_secs.is_finite() && self.timeout_secs > 0.0) {
            bail!("--timeout-secs must be a number of seconds above 0, not {}", self.timeout_secs);
        }
        let pace = match (self.lockstep, self.as_fast_as_possible) {
            (true, _) => {
                Pace::Lockstep { output_timeout: std::time::Duration::from_secs_f64(self.timeout_secs) }
            }
            (false, true) => Pace::AsFastAsPossible,
            (false, false) => Pace::Recorded { speed: self.speed },
        };
        Ok(record_cmds::ReplayArgs {
            recording: self.recording,
            pipeline: self.pipeline,
            overrides: self.overrides,
            replace: self.replace,
            keep: self.keep,
            topics: self.topics,
            pace,
            check: self.check,
            against: self.against,
            output: self.output,
            tolerance: self.tolerance,
            run_root: self.run_dir,
            json: self.json,
        })
    }
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum GraphFormat {
    Mermaid,
    Dot,
}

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
    /// Check a pipeline file: exit 0 with a summary, or 1 with every error as file:line:column.
    Validate {
        pipeline: PathBuf,
        /// Override a parameter: `node.param=value`.
        #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
        overrides: Vec<String>,
    },
    /// Print the graph of a pipeline with its topics and types.
    Graph {
        pipeline: PathBuf,
        #[arg(long, value_enum, default_value_t = GraphFormat::Mermaid)]
        format: GraphFormat,
    },
    /// Run a pipeline: every node its own process, supervised.
    Run {
        pipeline: PathBuf,
        #[arg(long = "set", value_name = "NODE.PARAM=VALUE")]
        overrides: Vec<String>,
        /// Stop after this many seconds.
        #[arg(long = "for", value_name = "SECONDS")]
        duration_secs: Option<f64>,
        /// Start only the nodes assigned to this host.
        #[arg(long)]
        host: Option<String>,
        /// Folder under which each run keeps its node specs and logs.
        #[arg(long, default_value = "runs")]
        run_dir: PathBuf,
        /// Seconds between SIGTERM and SIGKILL when stopping nodes.
        #[arg(long, default_value_t = 5.0)]
        grace: f64,
        /// End with the nodes' reports as one JSON object on the last line of standard output.
        #[arg(long)]
        json: bool,
        /// Record the graph's topics to this MCAP file (a `recorder` node is added).
        #[arg(long, value_name = "FILE.mcap")]
        record: Option<PathBuf>,
        /// With --record: only these topics.
        #[arg(long, value_delimiter = ',', requires = "record")]
        record_topics: Vec<String>,
    },
    /// Record the topics of a running pipeline to an MCAP file (all unless some are named).
    Record {
        /// The pipeline that is running (its topics, types, backends and rendezvous).
        #[arg(long)]
        pipeline: PathBuf,
        #[arg(short, long, value_name = "FILE.mcap")]
        output: PathBuf,
        topics: Vec<String>,
        /// Stop after this many seconds (else at Ctrl-C).
        #[arg(long = "for", value_name = "SECONDS")]
        duration_secs: Option<f64>,
    },
    /// Replay a recording into a pipeline in place of some of its nodes.
    Replay(ReplayCli),
    /// Look into MCAP recordings.
    Mcap {
        #[command(subcommand)]
        command: McapCommand,
    },
    /// Watch the topics of a running graph.
    Topic {
        #[command(subcommand)]
        command: TopicCommand,
    },
    /// Record demonstrations from the simulator into an MCAP file (images, head states, grasps).
    Collect {
        #[arg(short, long, default_value = "recordings/demonstrations.mcap")]
        output: PathBuf,
        /// Demonstration images over the 24 positions (the paper's 574).
        #[arg(long, default_value_t = 574)]
        images: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Learn from demonstrations: collect them from the simulator (or read a recording), train the
    /// SVM and the GRUs.
    Train {
        /// Folder the model is written to.
        #[arg(long, default_value = "models/pepper-sim")]
        out: PathBuf,
        /// Learn from this demonstrations recording (`graspflow collect`) instead of the simulator.
        #[arg(long)]
        demos: Option<PathBuf>,
        /// Demonstration images over the 24 positions (the paper's 574).
        #[arg(long, default_value_t = 574)]
        images: usize,
        /// Mini-batch steps per network (the paper's iterations).
        #[arg(long, default_value_t = 2000)]
        iterations: usize,
        #[arg(long, default_value_t = 256)]
        batch: usize,
        #[arg(long, default_value_t = 0.001)]
        learning_rate: f64,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Share of the images held out for evaluation.
        #[arg(long, default_value_t = 0.2)]
        test_fraction: f64,
        /// SVM C.
        #[arg(long, default_value_t = 100.0)]
        svm_c: f64,
        /// SVM RBF gamma.
        #[arg(long, default_value_t = 0.1)]
        svm_gamma: f64,
        /// Skip the comparison networks of `eval` (un-augmented data, sequence-to-sequence,
        /// held-out positions).
        #[arg(long)]
        no_baselines: bool,
        /// Keep the SVM and the main networks of `--out` and train only the comparison networks it
        /// lacks, on the demonstrations its dataset.json holds.
        #[arg(long, conflicts_with = "no_baselines")]
        add_comparisons: bool,
    },
    /// Evaluate a trained model on its held-out images by forward kinematics.
    Eval {
        #[arg(long, default_value = "models/pepper-sim")]
        model: PathBuf,
        /// Evaluate on every demonstration of this recording instead of the held-out images
        /// (the model folder's metrics.json is then left alone).
        #[arg(long)]
        demos: Option<PathBuf>,
        /// Also write the paper's figures (PNG) and report.md into this folder.
        #[arg(long)]
        report: Option<PathBuf>,
        /// Also print metrics.json as the last line of standard output.
        #[arg(long)]
        json: bool,
    },
    /// Look at the simulated Pepper without running a graph.
    Sim {
        #[command(subcommand)]
        command: SimCommand,
    },
    /// Print the JSON schema of pipeline files (committed as pipelines/pipeline.schema.json).
    Schema,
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
            let known: Vec<&str> = programs::PROGRAMS.iter().map(|p| p.info.name).collect();
            eprintln!("error: no node program {program:?}; built-in programs: {}", known.join(", "));
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command) -> Result<ExitCode> {
    match command {
        Command::Node { program, args } => return Ok(run_node(&program, &args)),
        Command::Doctor { rounds, json } => doctor::run(rounds, json)?,
        Command::Validate { pipeline, overrides } => pipeline_cmds::validate(&pipeline, &overrides)?,
        Command::Graph { pipeline, format } => {
            let graph = pipeline_cmds::load(&pipeline, &[])?;
            match format {
                GraphFormat::Mermaid => print!("{}", pipeline_cmds::mermaid(&graph)),
                GraphFormat::Dot => print!("{}", pipeline_cmds::dot(&graph)),
            }
        }
        Command::Run {
            pipeline,
            overrides,
            duration_secs,
            host,
            run_dir,
            grace,
            json,
            record,
            record_topics,
        } => {
            let args = pipeline_cmds::RunArgs {
                file: pipeline,
                overrides,
                duration_secs,
                host,
                run_root: run_dir,
                grace_secs: grace,
                json,
                record: record.map(|file| (file, record_topics)),
            };
            pipeline_cmds::run(args)?
        }
        Command::Record { pipeline, output, topics, duration_secs } => {
            let graph = pipeline_cmds::load(&pipeline, &[])?;
            record_cmds::record(&graph, &output, &topics, duration_secs)?
        }
        Command::Replay(cli) => record_cmds::replay(&cli.into_args()?)?,
        Command::Mcap { command: McapCommand::Info { file, json } } => record_cmds::info(&file, json)?,
        Command::Mcap { command: McapCommand::Recover { input, output } } => {
            record_cmds::recover(&input, &output)?
        }
        Command::Topic { command } => match command {
            TopicCommand::List { target } => topic::list(&target)?,
            TopicCommand::Echo { topic, count, json, duration_secs, target } => {
                topic::echo(&target, &topic, count, duration_secs, json)?
            }
            TopicCommand::Hz(a) => topic::hz(&a.target, &a.topic, a.window, a.duration_secs)?,
            TopicCommand::Bw(a) => topic::bw(&a.target, &a.topic, a.window, a.duration_secs)?,
            TopicCommand::Pub { topic, msg_type, fields, times, rate, target } => {
                let args = topic::PubArgs {
                    topic: &topic,
                    msg_type: &msg_type,
                    fields: &fields,
                    times,
                    rate_hz: rate,
                };
                topic::publish(&target, &args)?
            }
        },
        Command::Sim { command: SimCommand::Snapshot { cube, head, noise, seed, output } } => {
            sim_cmds::snapshot(&cube, head, noise, seed, &output)?
        }
        Command::Sim { command: SimCommand::Demonstrations { images, seed } } => {
            sim_cmds::demonstrations(images, seed)?
        }
        Command::Collect { output, images, seed } => learn::collect_cmd(&output, images, seed)?,
        Command::Train {
            out,
            demos,
            images,
            iterations,
            batch,
            learning_rate,
            seed,
            test_fraction,
            svm_c,
            svm_gamma,
            no_baselines,
            add_comparisons,
        } => {
            let config = graspflow_learn::train::TrainConfig {
                iterations,
                batch,
                learning_rate,
                seed,
                ..Default::default()
            };
            let svm = graspflow_learn::svm::SvmConfig { c: svm_c, gamma: svm_gamma };
            let args = learn::TrainArgs {
                out,
                demos,
                images,
                seed,
                test_fraction,
                config,
                svm,
                baselines: !no_baselines,
            };
            if add_comparisons {
                learn::add_comparisons_cmd(&args)?
            } else {
                learn::train_cmd(&args)?
            }
        }
        Command::Eval { model, demos, report, json } => {
            learn::eval_cmd(&model, demos.as_deref(), report.as_deref(), json)?
        }
        Command::Schema => print!("{}", graspflow_launch::json_schema()),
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
                let info = &program.info;
                println!("{:<10} {} (params: {})", info.name, info.summary, info.param_names().join(", "));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
