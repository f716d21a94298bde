//! The thread that sends a bus's hop-trace notes ([`crate::trace`]) in batches over a publisher.

use crate::publisher::Publisher;
use crate::trace::{Tracer, FLUSH_INTERVAL};
use graspflow_schemas::graspflow_msgs::TraceEvents;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;

/// The tracer of a bus and the thread that sends its batches.
#[derive(Debug)]
pub(crate) struct TraceSender {
    tracer: Arc<Tracer>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl TraceSender {
    pub(crate) fn start(node: &str, publisher: Publisher<TraceEvents>) -> std::io::Result<Self> {
        let tracer = Arc::new(Tracer::new(node));
        let stop = Arc::new(AtomicBool::new(false));
        let (sending, stopping) = (Arc::clone(&tracer), Arc::clone(&stop));
        let thread = std::thread::Builder::new()
            .name("graspflow-trace".into())
            .spawn(move || send_until_stopped(&sending, &stopping, &publisher))?;
        Ok(Self { tracer, stop, thread: Some(thread) })
    }

    pub(crate) fn tracer(&self) -> Arc<Tracer> {
        Arc::clone(&self.tracer)
    }
}

impl Drop for TraceSender {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            thread.thread().unpark();
            let _ = thread.join();
        }
    }
}

/// Sends a batch every flush interval, and the last one once `stop` is set.
fn send_until_stopped(tracer: &Tracer, stop: &AtomicBool, publisher: &Publisher<TraceEvents>) {
    loop {
        let stopping = stop.load(Ordering::Relaxed);
        let batch = tracer.take();
        if !batch.kinds.is_empty() {
            if let Err(err) = publisher.publish(&batch) {
                tracing::debug!("hop trace: {err}");
            }
        }
        if stopping {
            return;
        }
        std::thread::park_timeout(FLUSH_INTERVAL);
    }
}
