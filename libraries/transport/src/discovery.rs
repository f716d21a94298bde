//! Which topics live on the bus: publishers announce themselves with a zenoh liveliness token
//! (`graspflow-topics/<prefix>/<topic>/<type>/<backend>/<publisher id>`, `/` escaped as `%2F`),
//! iceoryx2 ones too, so that a listing knows their types; iceoryx2 services without a token
//! are listed from shared memory.

use crate::config::Backend;
use crate::error::{ListTopicsError, PublisherPortError};
use crate::iceoryx_link;
use crate::zenoh_link::Session;
use std::collections::BTreeMap;
use std::time::Duration;
use zenoh::Wait;

const ROOT: &str = "graspflow-topics";

/// One topic seen on the bus.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TopicListing {
    pub topic: String,
    pub backend: Backend,
    /// Known from the publishers' tokens; otherwise the samples tell it.
    pub msg_type: Option<String>,
    /// Live publishers with a token; `None` for an iceoryx2 service seen in shared memory alone.
    pub publishers: Option<usize>,
}

fn escape(text: &str) -> String {
    text.replace('%', "%25").replace('/', "%2F")
}

fn unescape(text: &str) -> String {
    text.replace("%2F", "/").replace("%25", "%")
}

pub(crate) fn token_key(
    prefix: &str,
    topic: &str,
    type_hash: u64,
    backend: Backend,
    publisher_id: u64,
) -> String {
    let type_name = graspflow_schemas::type_info_by_hash(type_hash).map_or("unknown", |t| t.name);
    let (prefix, topic, type_name) = (escape(prefix), escape(topic), escape(type_name));
    format!("{ROOT}/{prefix}/{topic}/{type_name}/{backend}/{publisher_id:016x}")
}

pub(crate) fn declare(
    session: &Session,
    key: String,
) -> Result<zenoh::liveliness::LivelinessToken, PublisherPortError> {
    session.liveliness().declare_token(key).wait().map_err(PublisherPortError::Token)
}

/// The zenoh topics under `prefix` that have a live publisher.
pub(crate) fn zenoh_topics(
    session: &Session,
    prefix: &str,
    timeout: Duration,
) -> Result<Vec<TopicListing>, ListTopicsError> {
    let query = format!("{ROOT}/{}/**", escape(prefix));
    let replies = session.liveliness().get(query).timeout(timeout).wait().map_err(ListTopicsError::Query)?;
    let mut found: BTreeMap<(String, String, Backend), usize> = BTreeMap::new();
    while let Ok(reply) = replies.recv() {
        let Ok(sample) = reply.result() else { continue };
        let parts: Vec<&str> = sample.key_expr().as_str().split('/').collect();
        if let [_, _, topic, msg_type, backend, _] = parts[..] {
            let backend = if backend == "iceoryx2" { Backend::Iceoryx2 } else { Backend::Zenoh };
            *found.entry((unescape(topic), unescape(msg_type), backend)).or_default() += 1;
        }
    }
    let listing = found.into_iter().map(|((topic, msg_type, backend), publishers)| TopicListing {
        topic,
        backend,
        msg_type: Some(msg_type),
        publishers: Some(publishers),
    });
    Ok(listing.collect())
}

/// The iceoryx2 publish-subscribe services under `prefix` on this host.
pub(crate) fn iceoryx2_topics(prefix: &str) -> Vec<TopicListing> {
    let start = format!("{}/", prefix.trim_matches('/'));
    iceoryx_link::service_names()
        .into_iter()
        .filter_map(|name| name.strip_prefix(&start).map(|topic| format!("/{topic}")))
        .map(|topic| TopicListing { topic, backend: Backend::Iceoryx2, msg_type: None, publishers: None })
        .collect()
}
