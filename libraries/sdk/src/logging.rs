//! Log lines of a node: `<node id> LEVEL message key=value`, on standard error, filtered by
//! `RUST_LOG` (default `info`, with zenoh's chatty connection warnings held back to errors).

use std::fmt;
use tracing::{Event, Subscriber};
use tracing_subscriber::fmt::format::Writer;
use tracing_subscriber::fmt::{FmtContext, FormatEvent, FormatFields};
use tracing_subscriber::registry::LookupSpan;
use tracing_subscriber::EnvFilter;

struct NodePrefix {
    id: Option<String>,
}

impl<S, N> FormatEvent<S, N> for NodePrefix
where
    S: Subscriber + for<'a> LookupSpan<'a>,
    N: for<'a> FormatFields<'a> + 'static,
{
    fn format_event(
        &self,
        ctx: &FmtContext<'_, S, N>,
        mut writer: Writer<'_>,
        event: &Event<'_>,
    ) -> fmt::Result {
        if let Some(id) = &self.id {
            write!(writer, "{id} ")?;
        }
        write!(writer, "{:>5} ", event.metadata().level())?;
        ctx.field_format().format_fields(writer.by_ref(), event)?;
        writeln!(writer)
    }
}

/// Installs the node's logger; a second call (tests running nodes in one process) is a no-op.
pub fn init(node_id: Option<&str>) {
    let filter = EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| EnvFilter::new("info,zenoh=error,zenoh_transport=error"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(false)
        .event_format(NodePrefix { id: node_id.map(str::to_string) })
        .try_init();
}
