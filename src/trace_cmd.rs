//! `graspflow trace FILE.mcap`: the hop trace a recording holds (`/graspflow/trace`), as the
//! per-stage table `run` prints, and as a waterfall PNG.

use anyhow::{bail, Context as _, Result};
use graspflow_figures::waterfall::{self, Row, RowKind};
use graspflow_launch::trace::{Stage, StageKind, StageTable, DEFAULT_END_TOPIC};
use graspflow_recording::Recording;
use graspflow_schemas::graspflow_msgs::TraceEvents;
use graspflow_schemas::Message;
use graspflow_transport::trace::TRACE_TOPIC;
use std::path::{Path, PathBuf};

/// Per stage of the frames' way to a trajectory, p50 and p99, from a recording's hop trace.
#[derive(clap::Args, Debug)]
pub struct TraceArgs {
    /// A recording made with `graspflow run ... --record` (it holds the trace unless
    /// `--record-topics` leaves `/graspflow/trace` out).
    file: PathBuf,
    /// The topic a frame's chain ends on.
    #[arg(long = "end", default_value = DEFAULT_END_TOPIC, value_name = "TOPIC")]
    end_topic: String,
    /// Draw the stages as a waterfall PNG here.
    #[arg(short = 'o', long = "output", value_name = "FILE.png")]
    output: Option<PathBuf>,
    /// Also print the stages as one JSON line (as `run --json`'s `latency_stages_ms`).
    #[arg(long)]
    json: bool,
}

impl TraceArgs {
    pub fn run(self) -> Result<()> {
        let batches = read_batches(&self.file)?;
        let table = StageTable::from_batches(&batches, &self.end_topic);
        if table.frames == 0 {
            bail!(
                "{}: no traced frame reached {} ({} trace batches; is that the topic the chain ends on?)",
                self.file.display(),
                self.end_topic,
                batches.len()
            );
        }
        print!("{}", table.render());
        if self.json {
            println!("{}", table.to_json());
        }
        if let Some(out) = &self.output {
            let caption =
                format!("hop trace: {} frames to {} (bar p50, line p99)", table.frames, table.end_topic);
            waterfall::write(out, &caption, &rows(&table))?;
            println!("wrote {}", out.display());
        }
        Ok(())
    }
}

/// Every trace batch in `file`, in file order.
fn read_batches(file: &Path) -> Result<Vec<TraceEvents>> {
    let recording = Recording::open(file)?;
    let Some(channel) = recording.channel_of(TRACE_TOPIC) else {
        bail!(
            "{}: no {TRACE_TOPIC} channel; record with `graspflow run FILE --record OUT.mcap` on a bus \
             with `trace: true` (the default), and without a --record-topics list that leaves it out",
            file.display()
        );
    };
    if channel.schema_name != TraceEvents::TYPE_NAME {
        bail!(
            "{}: {TRACE_TOPIC} holds {}, not {}",
            file.display(),
            channel.schema_name,
            TraceEvents::TYPE_NAME
        );
    }
    let id = channel.id;
    let on_trace = recording.messages.iter().filter(|m| m.channel_id == id);
    on_trace
        .enumerate()
        .map(|(i, message)| {
            TraceEvents::decode(&message.data)
                .with_context(|| format!("{}: {TRACE_TOPIC} message {i}", file.display()))
        })
        .collect()
}

/// Where each stage's bar starts (ms after the source's publication): the chain's stages one
/// after another, the end topic's hops all from the end's publication, the total from 0.
fn starts_ms(table: &StageTable) -> Vec<f64> {
    let mut cursor = 0.0;
    let mut end_ms = None;
    table
        .stages
        .iter()
        .map(|stage| match (stage.kind, stage.topic.as_deref()) {
            (StageKind::Total, _) => 0.0,
            (StageKind::Hop, Some(topic)) if topic == table.end_topic => *end_ms.get_or_insert(cursor),
            _ => {
                let start = cursor;
                cursor += stage.quantile_ms(0.5);
                start
            }
        })
        .collect()
}

/// The table's stages as the waterfall's rows, each labelled with its p50 and p99.
fn rows(table: &StageTable) -> Vec<Row> {
    let kind = |stage: &Stage| match stage.kind {
        StageKind::Node => RowKind::Node,
        StageKind::Hop => RowKind::Hop,
        StageKind::Total => RowKind::Total,
    };
    let starts = starts_ms(table);
    let row = |(stage, start_ms): (&Stage, f64)| Row {
        label: format!("{}  {:.3} / {:.3} ms", stage.name, stage.quantile_ms(0.5), stage.quantile_ms(0.99)),
        kind: kind(stage),
        start_ms,
        p50_ms: stage.quantile_ms(0.5),
        p99_ms: stage.quantile_ms(0.99),
    };
    table.stages.iter().zip(starts).map(row).collect()
}
