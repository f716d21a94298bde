//! The bridge itself, without a transport: channels for topics, samples in, clients served.

use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{
    ChannelBuilder, ChannelId, Context, RawChannel, Schema, WebSocketServer, WebSocketServerHandle,
};
use graspflow_schemas::TypeInfo;
use std::collections::{BTreeSet, HashMap};
use std::sync::{Arc, Mutex};

#[derive(Debug, thiserror::Error)]
#[error("parameter address: {address:?} is not HOST:PORT ({reason})")]
pub struct AddressError {
    address: String,
    reason: String,
}

#[derive(Debug, thiserror::Error)]
pub enum BridgeError {
    #[error("topic {topic}: the Foxglove channel could not be made: {message}")]
    Channel { topic: String, message: String },
    #[error("the Foxglove WebSocket server could not start on {address}: {message}")]
    Start { address: String, message: String },
}

/// `HOST:PORT` (the port may be 0).
pub fn parse_address(address: &str) -> Result<(String, u16), AddressError> {
    let bad = |reason: &str| AddressError { address: address.into(), reason: reason.into() };
    let (host, port) = address.rsplit_once(':').ok_or_else(|| bad("no port"))?;
    let port = port.parse().map_err(|_| bad("the port is not a number from 0 to 65535"))?;
    let host = host.trim_start_matches('[').trim_end_matches(']');
    if host.is_empty() {
        return Err(bad("no host"));
    }
    Ok((host.to_string(), port))
}

/// The last message of each latched channel, replayed to each client that subscribes.
#[derive(Default)]
struct Latch {
    channels: HashMap<ChannelId, Arc<RawChannel>>,
    last: Mutex<HashMap<ChannelId, Vec<u8>>>,
}

impl ServerListener for Latch {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        let Some(raw) = self.channels.get(&channel.id()) else { return };
        let last = self.last.lock().map(|last| last.get(&channel.id()).cloned());
        if let Ok(Some(message)) = last {
            raw.log_to_sink(&message, client.sink_id());
        }
    }
}

/// A running Foxglove WebSocket server with one channel per topic.
pub struct Bridge {
    /// Held for as long as the bridge runs: channels and the server only refer to it weakly.
    _context: Arc<Context>,
    channels: Vec<Arc<RawChannel>>,
    latch: Arc<Latch>,
    server: Option<WebSocketServerHandle>,
}

impl std::fmt::Debug for Bridge {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bridge").field("channels", &self.channels.len()).finish_non_exhaustive()
    }
}

/// What a server is started with.
#[derive(Clone, Debug)]
pub struct BridgeConfig {
    pub name: String,
    pub host: String,
    pub port: u16,
    pub backlog: usize,
    pub latched: BTreeSet<String>,
}

impl Bridge {
    /// Channels for `topics` (in order, each with its type) and the server, started.
    pub fn start(topics: &[(String, &'static TypeInfo)], config: &BridgeConfig) -> Result<Self, BridgeError> {
        let context = Context::new();
        let channels = topics
            .iter()
            .map(|(topic, info)| channel(&context, topic, info))
            .collect::<Result<Vec<_>, _>>()?;
        let latched =
            channels.iter().filter(|c| config.latched.contains(c.topic())).map(|c| (c.id(), Arc::clone(c)));
        let latch = Arc::new(Latch { channels: latched.collect(), last: Mutex::default() });
        let server = WebSocketServer::new()
            .name(config.name.clone())
            .bind(config.host.clone(), config.port)
            .message_backlog_size(config.backlog)
            .context(&context)
            .listener(Arc::clone(&latch) as Arc<dyn ServerListener>)
            .start_blocking()
            .map_err(|err| BridgeError::Start {
                address: format!("{}:{}", config.host, config.port),
                message: err.to_string(),
            })?;
        Ok(Self { _context: context, channels, latch, server: Some(server) })
    }

    /// The port the server listens on.
    pub fn port(&self) -> u16 {
        self.server.as_ref().map_or(0, WebSocketServerHandle::port)
    }

    pub fn clients(&self) -> usize {
        self.server.as_ref().map_or(0, WebSocketServerHandle::client_count)
    }

    /// Relays one CDR payload of topic `index` to its subscribed clients (and keeps it, if the
    /// topic is latched).
    pub fn relay(&self, index: usize, payload: &[u8]) {
        let Some(channel) = self.channels.get(index) else { return };
        if self.latch.channels.contains_key(&channel.id()) {
            if let Ok(mut last) = self.latch.last.lock() {
                last.insert(channel.id(), payload.to_vec());
            }
        }
        channel.log(payload);
    }

    /// Stops the server, closing every client's connection.
    pub fn stop(mut self) {
        if let Some(server) = self.server.take() {
            server.stop().wait_blocking();
        }
    }
}

fn channel(context: &Arc<Context>, topic: &str, info: &TypeInfo) -> Result<Arc<RawChannel>, BridgeError> {
    ChannelBuilder::new(topic)
        .context(context)
        .message_encoding("cdr")
        .schema(Schema::new(info.name, "ros2msg", info.definition.as_bytes().to_vec()))
        .build_raw()
        .map_err(|err| BridgeError::Channel { topic: topic.into(), message: err.to_string() })
}
