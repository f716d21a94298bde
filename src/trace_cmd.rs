//! `graspflow trace FILE.mcap`: the hop trace a recording holds (`/graspflow/trace`), as the
//! per-stage table `run` prints, and as a waterfall PNG.

use crate::learn::plots::{save_png, text, Area};
use anyhow::{bail, Context as _, Result};
use graspflow_launch::trace::{Stage, StageKind, StageTable, DEFAULT_END_TOPIC};
use graspflow_recording::Recording;
use graspflow_schemas::graspflow_msgs::TraceEvents;
use graspflow_schemas::Message;
use graspflow_transport::trace::TRACE_TOPIC;
use plotters::prelude::*;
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
            save_png(out, (1000, 90 + 34 * table.stages.len() as u32), |area| waterfall(area, &table))?;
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

fn color(stage: &Stage) -> RGBColor {
    match stage.kind {
        StageKind::Node => RGBColor(46, 125, 50),
        StageKind::Hop => RGBColor(21, 101, 192),
        StageKind::Total => RGBColor(120, 120, 120),
    }
}

/// One row per stage: a bar over its p50, a thin line on to its p99.
fn waterfall(area: &Area, table: &StageTable) -> Result<()> {
    let starts = starts_ms(table);
    let reach = |i: usize| starts[i] + table.stages[i].quantile_ms(0.99);
    let right = (0..table.stages.len()).map(reach).fold(0.1, f64::max) * 1.05;
    let rows = table.stages.len() as i32;
    let caption = format!("hop trace: {} frames to {} (bar p50, line p99)", table.frames, table.end_topic);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, text(20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(300)
        // A discrete range of plotters holds both ends: 0..rows - 1 is `rows` segments.
        .build_cartesian_2d(0.0..right, (0..(rows - 1).max(1)).into_segmented())?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(table.stages.len())
        .y_label_formatter(&|row| label(table, row))
        .x_desc("ms after the source published the frame")
        .label_style(text(14))
        .draw()?;
    for (i, stage) in table.stages.iter().enumerate() {
        // Rows from the top: stage 0 is drawn in the highest segment.
        let (row, start) = (rows - 1 - i as i32, starts[i]);
        let width = stage.quantile_ms(0.5).max(right * 0.002);
        let bar = [(start, SegmentValue::Exact(row)), (start + width, SegmentValue::Exact(row + 1))];
        chart.draw_series(std::iter::once(Rectangle::new(bar, color(stage).filled())))?;
        let line = vec![(start, SegmentValue::CenterOf(row)), (reach(i), SegmentValue::CenterOf(row))];
        chart.draw_series(std::iter::once(PathElement::new(line, BLACK.stroke_width(2))))?;
    }
    Ok(())
}

fn label(table: &StageTable, row: &SegmentValue<i32>) -> String {
    let SegmentValue::CenterOf(row) = row else { return String::new() };
    let index = table.stages.len() as i32 - 1 - row;
    let Some(stage) = usize::try_from(index).ok().and_then(|i| table.stages.get(i)) else {
        return String::new();
    };
    format!("{}  {:.3} / {:.3} ms", stage.name, stage.quantile_ms(0.5), stage.quantile_ms(0.99))
}
