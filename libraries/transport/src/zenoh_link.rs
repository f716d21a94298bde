//! The zenoh side: one session per process, publishers that never drop, subscribers whose
//! callbacks never block.

use crate::config::{ZenohConfig, ZenohMode, ZenohTls};
use crate::denials::{AccessDenials, DenialsReadError};
use crate::error::{BackendStartError, PublisherPortError, SendError, SubscriberPortError, ZenohStartError};
use crate::inbox::{Delivery, Inbox};
use std::sync::Arc;
use zenoh::qos::CongestionControl;
use zenoh::Wait;

pub(crate) type Session = zenoh::Session;
pub(crate) type ZenohPublisher = zenoh::pubsub::Publisher<'static>;
pub(crate) type ZenohSubscriber = zenoh::pubsub::Subscriber<()>;

/// zenoh's own configuration built from ours; values are JSON5 strings.
fn zenoh_config(config: &ZenohConfig) -> Result<zenoh::Config, ZenohStartError> {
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
        insert(&mut zc, key, value)?;
    }
    Ok(zc)
}

fn insert(zc: &mut zenoh::Config, key: &'static str, value: String) -> Result<(), ZenohStartError> {
    zc.insert_json5(key, &value).map_err(|cause| ZenohStartError::Setting { key, value, cause })
}

/// zenoh's TLS settings for `tls`: mutual authentication against the folder's CA. The peer's
/// name is not matched against the address it was reached at: the CA is the deployment's own,
/// and which certificate may do what is the access control's business (by common name).
fn tls_settings(tls: &ZenohTls) -> Result<Vec<(&'static str, String)>, ZenohStartError> {
    let identity = tls.identity.as_deref().ok_or(ZenohStartError::NoIdentity)?;
    let (certificate, key) = tls.pair(identity);
    for file in [tls.ca(), certificate.clone(), key.clone()] {
        if !file.is_file() {
            return Err(ZenohStartError::MissingFile { identity: identity.into(), file });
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
    zenoh_config(config).and_then(|zc| open_session(config, zc)).map_err(BackendStartError::Zenoh)
}

fn open_session(config: &ZenohConfig, zc: zenoh::Config) -> Result<Session, ZenohStartError> {
    zenoh::open(zc).wait().map_err(|cause| ZenohStartError::Open {
        mode: config.mode.as_str(),
        listen: config.listen.clone(),
        connect: config.connect.clone(),
        cause,
    })
}

fn open_router(router: &ZenohConfig) -> Result<Session, ZenohStartError> {
    let mut zc = zenoh_config(router)?;
    insert(&mut zc, "adminspace/enabled", "true".into())?;
    open_session(router, zc)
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
        let router = ZenohConfig { mode: ZenohMode::Router, ..config.clone() };
        let session = open_router(&router).map_err(BackendStartError::Zenoh)?;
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

pub(crate) fn publisher(session: &Session, key: &str) -> Result<ZenohPublisher, PublisherPortError> {
    session
        .declare_publisher(key.to_string())
        .congestion_control(CongestionControl::Block)
        .wait()
        .map_err(PublisherPortError::Zenoh)
}

pub(crate) fn put(publisher: &ZenohPublisher, payload: Vec<u8>, header: &[u8]) -> Result<(), SendError> {
    publisher.put(payload).attachment(header.to_vec()).wait().map_err(SendError::Zenoh)
}

pub(crate) fn has_subscribers(publisher: &ZenohPublisher) -> bool {
    publisher.matching_status().wait().map(|status| status.matching()).unwrap_or(false)
}

pub(crate) fn subscriber(
    session: &Session,
    key: &str,
    inbox: Arc<Inbox>,
    max_payload_bytes: usize,
) -> Result<ZenohSubscriber, SubscriberPortError> {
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
        .map_err(SubscriberPortError::Zenoh)
}
