//! **`counter`**, a test and example program: publishes `std_msgs/msg/Header` on output `count`,
//! stamped with the wall clock, `frame_id` the running count from 0. Parameters: `rate_hz`
//! (default 10), `count` (default unlimited: stop after this many; a source that stops ends the
//! run). It starts counting once a subscriber is there (or after 10 s).

use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::std_msgs::Header;
use graspflow_schemas::Message;
use graspflow_sdk::{Context, NodeError, ParamInfo, ParamKind, PortInfo, Ports, ProgramInfo, Trigger};
use std::time::{Duration, Instant};

const SUBSCRIBER_WAIT: Duration = Duration::from_secs(10);

pub const PROGRAM: ProgramInfo = ProgramInfo {
    name: "counter",
    summary: "publish a counting std_msgs/Header at a fixed rate",
    params: &[
        ParamInfo { name: "rate_hz", kind: ParamKind::PositiveNumber, doc: "messages per second (10)" },
        ParamInfo { name: "count", kind: ParamKind::Count, doc: "stop after this many (unlimited)" },
    ],
    inputs: Ports::Fixed(&[]),
    outputs: Ports::Fixed(&[PortInfo { name: "count", msg_type: Some(Header::TYPE_NAME) }]),
    trigger: Trigger::Clock,
};

/// The n-th message of a counter.
pub fn count_message(n: u64) -> Header {
    Header::new(Time::now(), n.to_string())
}

/// Runs `counter` until stopped or `count` messages are out.
pub fn run(ctx: &Context) -> Result<(), NodeError> {
    ctx.accept_params(&PROGRAM)?;
    let rate_hz: f64 = ctx.param_or("rate_hz", 10.0)?;
    let limit: Option<u64> = ctx.param_or("count", None)?;
    let output = ctx.output::<Header>("count")?;
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    wait_for_subscribers(ctx, &output);
    let mut next = Instant::now();
    let mut n = 0;
    while !ctx.should_stop() && limit.is_none_or(|limit| n < limit) {
        output.publish(&count_message(n))?;
        n += 1;
        next += period;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    tracing::info!(published = n, "counter done");
    Ok(())
}

/// Counting into the void helps nobody: wait (up to `SUBSCRIBER_WAIT`) for a subscriber.
fn wait_for_subscribers(ctx: &Context, output: &graspflow_transport::Publisher<Header>) {
    let deadline = Instant::now() + SUBSCRIBER_WAIT;
    while !ctx.should_stop() && !output.raw().has_subscribers() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    // Discovery tells a publisher of a subscriber slightly before its route is ready.
    std::thread::sleep(Duration::from_millis(100));
}
