//! **`sink`**, a test and example program: subscribes to input `in` (`std_msgs/msg/Header`),
//! counts what arrives and logs a summary (received, lost, bad) every `report_secs` (default 1)
//! and when it stops.

use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{
    Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger, POLL_INTERVAL,
};
use graspflow_transport::SubscriberStats;
use std::time::{Duration, Instant};

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "sink",
    summary: "count std_msgs/Header messages and report what arrived",
    params: &[ParamInfo {
        name: "report_secs",
        kind: ParamKind::PositiveNumber,
        doc: "seconds between reports (1)",
    }],
    inputs: Ports::Fixed(&[PortInfo { name: "in", msg_type: Some(Header::TYPE_NAME) }]),
    outputs: Ports::Fixed(&[]),
    trigger: Trigger::Inputs,
};

/// Runs `sink` until stopped.
pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let report_every = Duration::from_secs_f64(ctx.param_or("report_secs", 1.0)?);
    let mut input = ctx.input::<Header>("in")?;
    let mut last_report = Instant::now();
    let mut bad = 0u64;
    while !ctx.should_stop() {
        if let Err(err) = input.recv_timeout(POLL_INTERVAL) {
            bad += 1;
            tracing::warn!("{err}");
        }
        if last_report.elapsed() >= report_every {
            report(&input.stats(), bad);
            last_report = Instant::now();
        }
    }
    report(&input.stats(), bad);
    Ok(())
}

fn report(stats: &SubscriberStats, bad: u64) {
    tracing::info!(received = stats.received, lost = stats.dropped, bad, "sink");
}
