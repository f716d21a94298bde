//! What a router's access control refused, counted by zenoh itself: its `stats` feature counts
//! every message an access-control interceptor drops, and the router's admin space serves the
//! counts as OpenMetrics text on `@/ZID/router/metrics`. The totals cover every transport the
//! router has had, closed ones included, so an intruder that left is still counted.

use std::collections::BTreeMap;
use std::time::Duration;
use zenoh::Wait;

/// How long the router's own admin space is given to answer.
const METRICS_WAIT: Duration = Duration::from_secs(2);

/// The metric of dropped messages, one series per direction (`rx` in, `tx` out) and message kind.
const DROPPED: &str = "_network_message_dropped_payload_bytes_count{";

/// The label that marks a drop by the access control (others are congestion, downsampling...).
const BY_ACCESS_CONTROL: &str = "reason=\"access-control\"";

/// Messages the access control refused, by kind (`put`, `declare`, `query`, ...).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct AccessDenials {
    /// Refused on the way in: what another session sent (a publication, a declaration, a query).
    pub ingress: BTreeMap<String, u64>,
    /// Refused on the way out: what the router would have forwarded to a session not granted it.
    pub egress: BTreeMap<String, u64>,
}

impl AccessDenials {
    /// Reads the counts out of the router's OpenMetrics text.
    pub fn parse(metrics: &str) -> Self {
        let mut denials = Self::default();
        for line in metrics.lines() {
            let Some((direction, rest)) = line.strip_prefix("zenoh_").and_then(|l| l.split_once(DROPPED))
            else {
                continue;
            };
            let Some((labels, value)) = rest.rsplit_once("} ") else { continue };
            let (Some(kind), Ok(count)) = (label(labels, "message"), value.trim().parse::<f64>()) else {
                continue;
            };
            let counts = match direction {
                "rx" => &mut denials.ingress,
                "tx" => &mut denials.egress,
                _ => continue,
            };
            if labels.contains(BY_ACCESS_CONTROL) {
                *counts.entry(kind.to_string()).or_default() += count as u64;
            }
        }
        denials
    }

    pub fn total(&self) -> u64 {
        self.ingress.values().chain(self.egress.values()).sum()
    }

    /// `ingress put 3, declare 1; egress put 2`, or `none`.
    pub fn describe(&self) -> String {
        let side = |name: &str, counts: &BTreeMap<String, u64>| {
            (!counts.is_empty()).then(|| {
                let kinds: Vec<String> = counts.iter().map(|(kind, n)| format!("{kind} {n}")).collect();
                format!("{name} {}", kinds.join(", "))
            })
        };
        let sides: Vec<String> =
            [side("ingress", &self.ingress), side("egress", &self.egress)].into_iter().flatten().collect();
        if sides.is_empty() {
            "none".into()
        } else {
            sides.join("; ")
        }
    }
}

/// The value of label `name` in `a="x",b="y"`.
fn label<'a>(labels: &'a str, name: &str) -> Option<&'a str> {
    let start = labels.find(&format!("{name}=\""))? + name.len() + 2;
    labels[start..].split('"').next()
}

/// The router's counts could not be read.
#[derive(Debug, thiserror::Error)]
#[error("reading the router's access-control counts from {key}: {cause}")]
pub struct DenialsReadError {
    pub key: String,
    pub cause: MetricsQueryError,
}

/// What went wrong asking the router's admin space for its metrics.
#[derive(Debug, thiserror::Error)]
pub enum MetricsQueryError {
    #[error("{0}")]
    Query(zenoh::Error),
    #[error("no answer within {0:?}")]
    NoAnswer(Duration),
    #[error("the admin space answered with an error: {0}")]
    Refused(String),
    #[error("the metrics are not UTF-8 text: {0}")]
    NotText(std::str::Utf8Error),
}

/// Asks `session`'s own admin space (a router's) for its drop counts.
pub(crate) fn read(session: &zenoh::Session) -> Result<AccessDenials, DenialsReadError> {
    let key = format!("@/{}/router/metrics", session.zid());
    let text = metrics(session, &key).map_err(|cause| DenialsReadError { key, cause })?;
    Ok(AccessDenials::parse(&text))
}

fn metrics(session: &zenoh::Session, key: &str) -> Result<String, MetricsQueryError> {
    let selector = format!("{key}?disconnected=true;per_transport=false;per_link=false;per_key=false;compression=false;descriptors=false");
    let replies = session.get(selector).timeout(METRICS_WAIT).wait().map_err(MetricsQueryError::Query)?;
    let reply = replies.recv().map_err(|_| MetricsQueryError::NoAnswer(METRICS_WAIT))?;
    let sample = reply.result().map_err(|err| {
        MetricsQueryError::Refused(String::from_utf8_lossy(&err.payload().to_bytes()).into_owned())
    })?;
    let text = sample.payload().try_to_string().map_err(MetricsQueryError::NotText)?;
    Ok(text.into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    const METRICS: &str = "\
zenoh_rx_network_message_dropped_payload_bytes_count{local_id=\"a1\",local_whatami=\"router\",priority=\"data\",message=\"put\",protocol=\"quic\",reason=\"access-control\"} 3
zenoh_rx_network_message_dropped_payload_bytes_sum{local_id=\"a1\",local_whatami=\"router\",priority=\"data\",message=\"put\",protocol=\"quic\",reason=\"access-control\"} 312
zenoh_rx_network_message_dropped_payload_bytes_count{local_id=\"a1\",priority=\"control\",message=\"declare\",protocol=\"tcp\",reason=\"access-control\"} 1
zenoh_rx_network_message_dropped_payload_bytes_count{local_id=\"a1\",priority=\"data\",message=\"put\",protocol=\"tcp\",reason=\"access-control\"} 2
zenoh_tx_network_message_dropped_payload_bytes_count{local_id=\"a1\",priority=\"data\",message=\"put\",reason=\"congestion\"} 9
zenoh_tx_network_message_dropped_payload_bytes_count{local_id=\"a1\",priority=\"data\",message=\"query\",reason=\"access-control\"} 4
zenoh_rx_network_message_bytes_count{message=\"put\"} 100
# EOF
";

    #[test]
    fn counts_access_control_drops_by_direction_and_kind_across_protocols() {
        let denials = AccessDenials::parse(METRICS);
        assert_eq!(denials.ingress, BTreeMap::from([("declare".into(), 1), ("put".into(), 5)]));
        assert_eq!(denials.egress, BTreeMap::from([("query".into(), 4)]));
        assert_eq!(denials.total(), 10);
        assert_eq!(denials.describe(), "ingress declare 1, put 5; egress query 4");
    }

    #[test]
    fn nothing_refused_reads_as_none() {
        let denials = AccessDenials::parse("# EOF\n");
        assert_eq!(denials.total(), 0);
        assert_eq!(denials.describe(), "none");
    }
}
