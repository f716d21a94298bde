//! The zenoh side: one session per process, publishers that never drop, subscribers whose
//! callbacks never block.

use crate::config::{Backend, ZenohConfig, ZenohTls};
use crate::denials::{AccessDenials, DenialsReadError};
use crate::error::BackendStartError;
use crate::inbox::{Delivery, Inbox};
use std::sync::Arc;
use zenoh::qos::CongestionControl;
use zenoh::Wait;

pub(crate) type Session = zenoh::Session;
pub(crate) type ZenohPublisher = zenoh::pubsub::Publisher<'static>;
pub(crate) type ZenohSubscriber = zenoh::pubsub::Subscriber<()>;

fn start_error(reason: impl std::fmt::Display) -> BackendStartError {
    BackendStartError { backend: Backend::Zenoh, reason: reason.to_string() }
}

/// zenoh's own configuration built from ours; values are JSON5 strings.
fn zenoh_config(config: &ZenohConfig) -> Result<zenoh::Config, BackendStartError> {
    let mut zc = zenoh::Config::default();
    let settings = [
        ("mode", to_json5(config.mode.as_str())),
        ("listen/endpoints", to_json5(&config.listen)),
        ("connect/endpoints", to_json5(&config.connect)),
        ("scouting/multicast/enabled", to_json5(&config.multicast_scouting)),
    ];
    let mut settings = settings.to_vec();
    if let Some(id) = &config.session_id {
        settings.push(("id", to_json5(id)));
    }
    if let Some(tls) = &config.tls {
        settings.extend(tls_settings(tls)?);
    }
    if let Some(rules) = &config.access_control {
        settings.push(("access_control", rules.to_string()));
    }
    for (key, value) in settings {
        zc.insert_json5(key, &value).map_err(|err| start_error(format!("setting {key} = {value}: {err}")))?;
    }
    Ok(zc)
}

/// zenoh's TLS settings for `tls`: mutual authentication against the folder's CA. The peer's
/// name is not matched against the address it was reached at: the CA is the deployment's own,
/// and which certificate may do what is the access control's business (by common name).
fn tls_settings(tls: &ZenohTls) -> Result<Vec<(&'static str, String)>, BackendStartError> {
    let identity =
        tls.identity.as_deref().ok_or_else(|| start_error("TLS without an identity to present"))?;
    let (certificate, key) = tls.pair(identity);
    for file in [tls.ca(), certificate.clone(), key.clone()] {
        if !file.is_file() {
            return Err(start_error(format!(
                "TLS identity {identity}: {} is missing (make the folder with `graspflow certs init`)",
                file.display()
            )));
        }
    }
    let path = |p: &std::path::Path| to_json5(&p.display().to_string());
    Ok(vec![
        ("transport/link/tls/root_ca_certificate", path(&tls.ca())),
        ("transport/link/tls/listen_certificate", path(&certificate)),
        ("transport/link/tls/listen_private_key", path(&key)),
        ("transport/link/tls/connect_certificate", path(&certificate)),
        ("transport/link/tls/connect_private_key", path(&key)),
        ("transport/link/tls/enable_mtls", "true".into()),
        ("transport/link/tls/verify_name_on_connect", "false".into()),
    ])
}

/// JSON is valid JSON5; serialising strings, lists and booleans cannot fail.
fn to_json5<T: serde::Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

pub(crate) fn open(config: &ZenohConfig) -> Result<Session, BackendStartError> {
    let zc = zenoh_config(config)?;
    zenoh::open(zc).wait().map_err(|err| open_error(config, err))
}

fn open_error(config: &ZenohConfig, err: impl std::fmt::Display) -> BackendStartError {
    start_error(format!(
        "opening a {} session (listen {:?}, connect {:?}): {err}",
        config.mode.as_str(),
        config.listen,
        config.connect
    ))
}

/// A zenoh router session: the rendezvous that a launcher keeps while its nodes run, so that
/// nodes (and taps from other terminals) find each other without multicast.
pub struct ZenohRouter {
    session: Session,
    endpoints: Vec<String>,
}

impl std::fmt::Debug for ZenohRouter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ZenohRouter").field("endpoints", &self.endpoints).finish()
    }
}

impl ZenohRouter {
    /// Listens on `config.listen` and connects to `config.connect`, in router mode.
    /// Its admin space is on, for [`Self::access_denials`]; under access control nobody else
    /// is granted it.
    pub fn start(config: &ZenohConfig) -> Result<Self, BackendStartError> {
        let router = ZenohConfig { mode: crate::ZenohMode::Router, ..config.clone() };
        let mut zc = zenoh_config(&router)?;
        zc.insert_json5("adminspace/enabled", "true")
            .map_err(|err| start_error(format!("enabling the admin space: {err}")))?;
        let session = zenoh::open(zc).wait().map_err(|err| open_error(&router, err))?;
        Ok(Self { session, endpoints: config.listen.clone() })
    }

    /// What its access control has refused so far, as zenoh counted it.
    pub fn access_denials(&self) -> Result<AccessDenials, DenialsReadError> {
        crate::denials::read(&self.session)
    }

    /// Where nodes connect.
    pub fn endpoints(&self) -> &[String] {
        &self.endpoints
    }
}

pub(crate) fn publisher(session: &Session, key: &str) -> Result<ZenohPublisher, String> {
    session
        .declare_publisher(key.to_string())
        .congestion_control(CongestionControl::Block)
        .wait()
        .map_err(|err| err.to_string())
}

pub(crate) fn put(publisher: &ZenohPublisher, payload: Vec<u8>, header: &[u8]) -> Result<(), String> {
    publisher.put(payload).attachment(header.to_vec()).wait().map_err(|err| err.to_string())
}

pub(crate) fn has_subscribers(publisher: &ZenohPublisher) -> bool {
    publisher.matching_status().wait().map(|status| status.matching()).unwrap_or(false)
}

pub(crate) fn subscriber(
    session: &Session,
    key: &str,
    inbox: Arc<Inbox>,
    max_payload_bytes: usize,
) -> Result<ZenohSubscriber, String> {
    session
        .declare_subscriber(key.to_string())
        .callback(move |sample| {
            let header = sample.attachment().map(|bytes| bytes.to_bytes().into_owned());
            let len = sample.payload().len();
            if len > max_payload_bytes {
                inbox.push(Delivery::Oversized { header, len });
                return;
            }
            inbox.push(Delivery::Sample { header, payload: sample.payload().to_bytes().into_owned() });
        })
        .wait()
        .map_err(|err| err.to_string())
}
