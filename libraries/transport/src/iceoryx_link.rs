//! The iceoryx2 side: one node per process, a publish-subscribe service of byte slices with the
//! wire header as user header, and an event service beside it so that subscribers sleep until a
//! sample arrives instead of polling.

use crate::config::Iceoryx2Config;
use crate::error::{
    BackendStartError, Iceoryx2StartError, PublisherPortError, SendError, ServiceOpenError,
    SubscriberPortError, TakeError,
};
use crate::wire::WireHeader;
use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use iceoryx2::sample_mut_uninit::SampleMutUninit;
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
    let node = create_node(name).map_err(BackendStartError::Iceoryx2)?;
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

fn create_node(name: &str) -> Result<IoxNode, Iceoryx2StartError> {
    let node_name =
        NodeName::new(name).map_err(|cause| Iceoryx2StartError::NodeName { name: name.into(), cause })?;
    NodeBuilder::new()
        .name(&node_name)
        // Capacities come from our own configuration, not from iceoryx2's config files.
        .config(&Config::default())
        // The node SDK owns SIGINT/SIGTERM; iceoryx2 must not install its own handlers.
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|cause| Iceoryx2StartError::Node { name: name.into(), cause })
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

fn service_name(name: &str) -> Result<ServiceName, ServiceOpenError> {
    ServiceName::new(name).map_err(|cause| ServiceOpenError::Name { name: name.into(), cause })
}

fn pubsub(node: &IoxNode, name: &str, config: &Iceoryx2Config) -> Result<PubSub, ServiceOpenError> {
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
        .map_err(|cause| ServiceOpenError::PublishSubscribe { name: name.into(), cause })
}

fn event(node: &IoxNode, name: &str, config: &Iceoryx2Config) -> Result<Event, ServiceOpenError> {
    node.service_builder(&service_name(name)?)
        .event()
        .max_notifiers(config.max_publishers)
        .max_listeners(config.max_subscribers)
        .max_nodes(config.max_nodes)
        .open_or_create()
        .map_err(|cause| ServiceOpenError::Event { name: name.into(), cause })
}

impl IoxPublisher {
    pub fn create(node: &IoxNode, name: &str, config: &Iceoryx2Config) -> Result<Self, PublisherPortError> {
        let service = pubsub(node, name, config).map_err(PublisherPortError::Service)?;
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(INITIAL_SLICE_BYTES)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(PublisherPortError::Publisher)?;
        let notifier = event(node, name, config)
            .map_err(PublisherPortError::Service)?
            .notifier_builder()
            .create()
            .map_err(PublisherPortError::Notifier)?;
        Ok(Self { publisher, notifier, service })
    }

    pub fn send(&self, header: WireHeader, payload: &[u8]) -> Result<(), SendError> {
        let mut sample = self.publisher.loan_slice_uninit(payload.len()).map_err(SendError::Loan)?;
        *sample.user_header_mut() = header;
        sample.write_from_slice(payload).send().map_err(SendError::Send)?;
        self.notify()
    }

    /// A loan of `len` bytes of shared memory to write a sample into, sent by [`IoxLoan::send`].
    /// It is not zero-filled first: the writer fills it once.
    pub fn loan(&self, header: WireHeader, len: usize) -> Result<IoxLoan<'_>, SendError> {
        let mut sample = self.publisher.loan_slice_uninit(len).map_err(SendError::Loan)?;
        *sample.user_header_mut() = header;
        Ok(IoxLoan { publisher: self, sample, written: 0 })
    }

    fn notify(&self) -> Result<(), SendError> {
        self.notifier.notify().map(|_| ()).map_err(SendError::Notify)
    }

    pub fn has_subscribers(&self) -> bool {
        self.subscriber_count() > 0
    }

    pub fn subscriber_count(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }
}

/// A loan being written from the front, counting what it has initialised.
pub(crate) struct IoxLoan<'a> {
    publisher: &'a IoxPublisher,
    sample: SampleMutUninit<Svc, [MaybeUninit<u8>], WireHeader>,
    written: usize,
}

impl IoxLoan<'_> {
    /// Sends the sample, only if every one of its bytes was written.
    pub fn send(self) -> Result<(), SendError> {
        let len = self.sample.payload().len();
        if self.written != len {
            return Err(SendError::ShortWrite { written: self.written, len });
        }
        // SAFETY: `write` initialised bytes 0..written of the loan, and written == len.
        #[allow(unsafe_code)]
        let sample = unsafe { self.sample.assume_init() };
        sample.send().map_err(SendError::Send)?;
        self.publisher.notify()
    }
}

impl Write for IoxLoan<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let out = &mut self.sample.payload_mut()[self.written..];
        let n = buf.len().min(out.len());
        for (slot, byte) in out[..n].iter_mut().zip(buf) {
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
    pub fn create(
        node: &IoxNode,
        name: &str,
        config: &Iceoryx2Config,
        depth: usize,
    ) -> Result<Self, SubscriberPortError> {
        let subscriber = pubsub(node, name, config)
            .map_err(SubscriberPortError::Service)?
            .subscriber_builder()
            .buffer_size(depth.min(config.max_queue_depth))
            .create()
            .map_err(SubscriberPortError::Subscriber)?;
        let listener = event(node, name, config)
            .map_err(SubscriberPortError::Service)?
            .listener_builder()
            .create()
            .map_err(SubscriberPortError::Listener)?;
        Ok(Self { subscriber, listener })
    }

    /// The oldest waiting sample, left in shared memory.
    pub fn try_borrow(&self) -> Result<Option<IoxSample>, TakeError> {
        self.subscriber.receive().map_err(TakeError::Receive)
    }

    /// Takes the signals waiting in the listener, without waiting.
    pub fn spend_signals(&self) -> Result<(), TakeError> {
        self.listener.try_wait(|_| {}).map(|_| ()).map_err(TakeError::Wait)
    }

    /// The listener's socket, readable while a signal waits.
    pub fn listener_fd(&self) -> std::os::fd::RawFd {
        // SAFETY: only the number is read; the descriptor stays the listener's.
        #[allow(unsafe_code)]
        unsafe {
            self.listener.file_descriptor().native_handle()
        }
    }

    /// Sleeps until a publisher signals a new sample or `timeout` passes. A signal (SIGTERM to
    /// stop the node) only ends the wait early.
    pub fn wait(&self, timeout: Duration) -> Result<(), TakeError> {
        match self.listener.timed_wait(|_| {}, timeout) {
            Ok(_) | Err(ListenerWaitError::InterruptSignal) => Ok(()),
            Err(err) => Err(TakeError::Wait(err)),
        }
    }
}
