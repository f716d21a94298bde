//! `graspflow record`, `mcap info` and `mcap recover`, and what `graspflow run --record` asks
//! launch to add: the recorder program and the recording's provenance.

use crate::running::Target;
use anyhow::{bail, Context as _, Result};
use graspflow_launch::provenance::{DefaultModel, Provenance};
use graspflow_launch::taps::{chosen_topics, queue_for, topic_config, Record};
use graspflow_launch::Graph;
use graspflow_recording::{Info, Recording, RecordingWriter};
use graspflow_transport::Bus;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Record the topics of a running pipeline to an MCAP file (all unless some are named).
#[derive(clap::Args, Debug)]
pub struct RecordArgs {
    #[command(flatten)]
    target: Target,
    #[arg(short, long, value_name = "FILE.mcap")]
    output: PathBuf,
    topics: Vec<String>,
    /// Stop after this many seconds (else at Ctrl-C).
    #[arg(long = "for", value_name = "SECONDS")]
    duration_secs: Option<f64>,
}

impl RecordArgs {
    pub fn run(self) -> Result<()> {
        let found = self.target.resolve_waiting(Duration::from_secs(20))?;
        let graph = match &found.running {
            Some(running) => crate::builtin::load(&running.file, &running.overrides)
                .with_context(|| format!("loading the running pipeline {:?} again", running.name))?,
            None => match self.target.pipeline_file() {
                Some(file) => crate::builtin::load(file, &[])?,
                None => bail!(
                    "with --connect, name the pipeline's file with --pipeline FILE: its topics and types"
                ),
            },
        };
        let duration = self.duration_secs.map(|secs| crate::args::seconds("--for", secs)).transpose()?;
        record(&graph, &found.bus("record"), &self.output, &self.topics, duration)
    }
}

/// Look into MCAP recordings.
#[derive(clap::Subcommand, Debug)]
pub enum McapCommand {
    /// Topics, types, message counts, time range, metadata, and whether the file is complete.
    Info {
        file: PathBuf,
        /// One JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Write what can be read of a damaged recording to a new, complete file.
    Recover { input: PathBuf, output: PathBuf },
    /// Draw one moment as a picture: the camera frame with the detection, and the arm, the
    /// planned hand path and the scene from the side and from above.
    Render(crate::render::RenderArgs),
}

impl McapCommand {
    pub fn run(self) -> Result<()> {
        match self {
            Self::Info { file, json } => info(&file, json),
            Self::Recover { input, output } => recover(&input, &output),
            Self::Render(args) => args.run(),
        }
    }
}

/// What a recording's metadata says produced it, besides the graph: this binary, and the model
/// the selector and the generator load when a node names none.
pub fn provenance() -> Provenance {
    let programs = [graspflow_arm_selector::PROGRAM.name, graspflow_trajectory_generator::PROGRAM.name];
    let default_model = graspflow_learn::store::default_model_dir()
        .ok()
        .map(|dir| DefaultModel { dir, programs: programs.map(String::from).to_vec() });
    Provenance { version: env!("CARGO_PKG_VERSION").to_string(), default_model }
}

/// `run --record FILE`: the recorder program writing `topics` (all when empty) to `file`.
pub fn record_tap(file: PathBuf, topics: Vec<String>) -> Record {
    Record { program: graspflow_recorder::PROGRAM.name.to_string(), file, topics, provenance: provenance() }
}

/// `graspflow record`: taps the topics of a running pipeline into `out` until Ctrl-C or `duration`.
fn record(graph: &Graph, bus: &Bus, out: &Path, topics: &[String], duration: Option<Duration>) -> Result<()> {
    let chosen = chosen_topics(graph, topics)?;
    let stop = graspflow_sdk::stop_on_signals()?;
    wait_for_rendezvous(bus, &stop);
    let mut subscribers = Vec::new();
    for name in &chosen {
        let config = topic_config(graph, name).with_context(|| format!("topic {name}"))?;
        subscribers.push(bus.raw_subscriber(&config, queue_for(config.backend, graph))?);
    }
    let metadata = provenance().metadata(graph);
    let mut writer = RecordingWriter::create(out, &metadata, graspflow_recording::DEFAULT_FLUSH_EVERY)?;
    if let Some(duration) = duration {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            std::thread::sleep(duration);
            stop.store(true, Ordering::Relaxed);
        });
    }
    eprintln!("recording {} topics of {:?} to {} (Ctrl-C to stop)", chosen.len(), graph.name, out.display());
    graspflow_recording::record(&mut subscribers, &mut writer, &stop)?;
    let messages = writer.finish()?;
    println!("{}: {messages} messages", out.display());
    Ok(())
}

fn info(file: &Path, json: bool) -> Result<()> {
    let recording = Recording::open(file)?;
    let info = Info::of(&recording);
    if json {
        println!("{}", serde_json::to_string(&info)?);
    } else {
        print!("{info}");
    }
    Ok(())
}

fn recover(input: &Path, output: &Path) -> Result<()> {
    let recording = Recording::open(input)?;
    for damage in &recording.damage {
        println!("{}: {damage}", input.display());
    }
    let (kept, dropped) = graspflow_recording::recover(&recording, output)?;
    for reason in dropped {
        println!("dropped: {reason}");
    }
    println!("{}: {kept} messages written (a complete file)", output.display());
    Ok(())
}

/// Until the launcher's zenoh rendezvous accepts this client (it may still be starting).
pub fn wait_for_rendezvous(bus: &Bus, stop: &AtomicBool) {
    let deadline = std::time::Instant::now() + Duration::from_secs(20);
    while bus.list_topics(Duration::from_millis(100)).is_err()
        && !stop.load(Ordering::Relaxed)
        && std::time::Instant::now() < deadline
    {
        std::thread::sleep(Duration::from_millis(50));
    }
}
