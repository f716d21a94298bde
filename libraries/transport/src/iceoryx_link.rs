//! The iceoryx2 side: one node per process, a publish-subscribe service of byte slices with the
//! wire header as user header, and an event service beside it so that subscribers sleep until a
//! sample arrives instead of polling.

use crate::config::{Backend, Iceoryx2Config};
use crate::error::BackendStartError;
use crate::wire::WireHeader;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use iceoryx2::service::ipc_threadsafe::Service as Svc;
use std::io::Write;
use std::mem::MaybeUninit;
use std::time::Duration;

pub(crate) type IoxNode = Node<Svc>;
type PubSub = iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, [u8], WireHeader>;
type Event = iceoryx2::service::port_factory::event::PortFactory<Svc>;
/// A received sample, still in shared memory until dropped.
pub(crate) type IoxSample = iceoryx2::sample::Sample<Svc, [u8], WireHeader>;

/// Starting size of a publisher's shared-memory samples; larger payloads make it reallocate.
const INITIAL_SLICE_BYTES: usize = 4096;

pub(crate) struct IoxPublisher {
    publisher: iceoryx2::port::publisher::Publisher<Svc, [u8], WireHeader>,
    notifier: Notifier<Svc>,
    service: PubSub,
}

pub(crate) struct IoxSubscriber {
    subscriber: iceoryx2::port::subscriber::Subscriber<Svc, [u8], WireHeader>,
    listener: Listener<Svc>,
}

impl std::fmt::Debug for IoxPublisher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IoxPublisher").finish_non_exhaustive()
    }
}

impl std::fmt::Debug for IoxSubscriber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IoxSubscriber").finish_non_exhaustive()
    }
}

/// Creates this process's iceoryx2 node and removes what dead processes left behind.
pub(crate) fn open_node(name: &str) -> Result<IoxNode, BackendStartError> {
    let start_error = |reason: String| BackendStartError { backend: Backend::Iceoryx2, reason };
    let node_name = NodeName::new(name).map_err(|err| start_error(format!("node name {name:?}: {err:?}")))?;
    let node = NodeBuilder::new()
        .name(&node_name)
        // Capacities come from our own configuration, not from iceoryx2's config files.
        .config(&Config::default())
        // The node SDK owns SIGINT/SIGTERM; iceoryx2 must not install its own handlers.
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|err| start_error(format!("creating node {name:?}: {err:?}")))?;
    let cleanup = node.try_cleanup_dead_nodes();
    if cleanup.cleanups > 0 || cleanup.failed_cleanups > 0 {
        tracing::info!(
            removed = cleanup.cleanups,
            failed = cleanup.failed_cleanups,
            "iceoryx2: cleaned up dead nodes"
        );
    }
    Ok(node)
}

/// Removes the shared memory of iceoryx2 nodes whose processes died (after SIGKILL, say);
/// returns how many were removed.
pub fn cleanup_dead_nodes() -> u64 {
    let config = Config::default();
    let mut removed = 0;
    let _ = Node::<Svc>::list(&config, |state| {
        if let NodeState::Dead(view) = state {
            if view.try_remove_stale_resources().is_ok() {
                removed += 1;
            }
        }
        CallbackProgression::Continue
    });
    removed
}

/// The names of all publish-subscribe services on this host.
pub(crate) fn service_names() -> Vec<String> {
    use iceoryx2::service::static_config::messaging_pattern::MessagingPattern as StaticPattern;
    use iceoryx2::service::Service as _;
    let mut names = Vec::new();
    let _ = Svc::list(&Config::default(), |details| {
        if matches!(details.static_details.messaging_pattern(), StaticPattern::PublishSubscribe(_)) {
            names.push(details.static_details.name().to_string());
        }
        CallbackProgression::Continue
    });
    names
}

fn service_name(name: &str) -> Result<ServiceName, String> {
    ServiceName::new(name).map_err(|err| format!("service name {name:?}: {err:?}"))
}

fn pubsub(node: &IoxNode, name: &str, config: &Iceoryx2Config) -> Result<PubSub, String> {
    node.service_builder(&service_name(name)?)
        .publish_subscribe::<[u8]>()
        .user_header::<WireHeader>()
        // Overflow drops a slow subscriber's oldest sample instead of blocking the publisher;
        // subscribers count the loss from the sequence numbers, so it is never silent.
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(config.max_queue_depth)
        .history_size(0)
        .max_publishers(config.max_publishers)
        .max_subscribers(config.max_subscribers)
        .max_nodes(config.max_nodes)
        .open_or_create()
        .map_err(|err| format!("opening publish-subscribe service {name:?}: {err:?}"))
}

fn event(node: &IoxNode, name: &str, config: &Iceoryx2Config) -> Result<Event, String> {
    node.service_builder(&service_name(name)?)
        .event()
        .max_notifiers(config.max_publishers)
        .max_listeners(config.max_subscribers)
        .max_nodes(config.max_nodes)
        .open_or_create()
        .map_err(|err| format!("opening event service {name:?}: {err:?}"))
}

impl IoxPublisher {
    pub fn create(node: &IoxNode, name: &str, config: &Iceoryx2Config) -> Result<Self, String> {
        let service = pubsub(node, name, config)?;
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(INITIAL_SLICE_BYTES)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(|err| format!("creating publisher: {err:?}"))?;
        let notifier = event(node, name, config)?
            .notifier_builder()
            .create()
            .map_err(|err| format!("creating notifier: {err:?}"))?;
        Ok(Self { publisher, notifier, service })
    }

    pub fn send(&self, header: WireHeader, payload: &[u8]) -> Result<(), String> {
        let mut sample =
            self.publisher.loan_slice_uninit(payload.len()).map_err(|err| format!("loan: {err:?}"))?;
        *sample.user_header_mut() = header;
        sample.write_from_slice(payload).send().map_err(|err| format!("send: {err:?}"))?;
        self.notify()
    }

    /// Sends `len` bytes that `fill` writes straight into shared memory, once: the loan is not
    /// zero-filled first, and is sent only when `fill` wrote every one of its bytes.
    pub fn send_with(
        &self,
        header: WireHeader,
        len: usize,
        fill: &mut dyn FnMut(&mut dyn Write) -> Result<(), String>,
    ) -> Result<(), String> {
        let mut sample = self.publisher.loan_slice_uninit(len).map_err(|err| format!("loan: {err:?}"))?;
        *sample.user_header_mut() = header;
        let mut writer = UninitWriter { out: sample.payload_mut(), written: 0 };
        fill(&mut writer)?;
        if writer.written != len {
            return Err(format!("the encoder wrote {} of the {len} bytes it announced", writer.written));
        }
        // SAFETY: `UninitWriter` initialised bytes 0..written of the loan, and written == len.
        #[allow(unsafe_code)]
        let sample = unsafe { sample.assume_init() };
        sample.send().map_err(|err| format!("send: {err:?}"))?;
        self.notify()
    }

    fn notify(&self) -> Result<(), String> {
        self.notifier.notify().map(|_| ()).map_err(|err| format!("notify: {err:?}"))
    }

    pub fn has_subscribers(&self) -> bool {
        self.service.dynamic_config().number_of_subscribers() > 0
    }
}

/// Writes into a loan's uninitialised bytes from the front, counting what it has initialised.
struct UninitWriter<'a> {
    out: &'a mut [MaybeUninit<u8>],
    written: usize,
}

impl Write for UninitWriter<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = buf.len().min(self.out.len() - self.written);
        for (slot, byte) in self.out[self.written..self.written + n].iter_mut().zip(buf) {
            slot.write(*byte);
        }
        self.written += n;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl IoxSubscriber {
    pub fn create(node: &IoxNode, name: &str, config: &Iceoryx2Config, depth: usize) -> Result<Self, String> {
        let subscriber = pubsub(node, name, config)?
            .subscriber_builder()
            .buffer_size(depth.min(config.max_queue_depth))
            .create()
            .map_err(|err| format!("creating subscriber: {err:?}"))?;
        let listener = event(node, name, config)?
            .listener_builder()
            .create()
            .map_err(|err| format!("creating listener: {err:?}"))?;
        Ok(Self { subscriber, listener })
    }

    /// The oldest waiting sample, left in shared memory.
    pub fn try_borrow(&self) -> Result<Option<IoxSample>, String> {
        self.subscriber.receive().map_err(|err| format!("{err:?}"))
    }

    /// Sleeps until a publisher signals a new sample or `timeout` passes. A signal (SIGTERM to
    /// stop the node) only ends the wait early.
    pub fn wait(&self, timeout: Duration) -> Result<(), String> {
        match self.listener.timed_wait(|_| {}, timeout) {
            Ok(_) | Err(iceoryx2::port::listener::ListenerWaitError::InterruptSignal) => Ok(()),
            Err(err) => Err(format!("wait: {err:?}")),
        }
    }
}
