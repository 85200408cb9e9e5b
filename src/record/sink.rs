//! The recording's sinks.
//!
//! - [`ReproducibleFileSink`]: rerun's own `FileSink`, with the one
//!   wall-clock value the SDK writes by itself (the row id of each
//!   store-info message) replaced by a fixed one, so identical runs give
//!   byte-identical files. The recorder keeps a handle ([`FileSlot`]) to
//!   close the file (footer written, writer thread joined) before renaming it.
//! - [`LiveSink`]: a gRPC stream to a viewer or server, fed through a
//!   bounded queue it never waits on, so a slow or lost viewer cannot stall
//!   the simulation (messages beyond the queue are dropped and counted).

use rerun::external::re_tuid::Tuid;
use rerun::log::LogMsg;
use rerun::sink::{FileSink, GrpcSink, LogSink, SinkFlushError};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

/// The file sink, shared between the recording stream and the recorder.
pub type FileSlot = Arc<Mutex<Option<FileSink>>>;

/// Closes the file of `slot` (writes rerun's footer); later messages are dropped.
pub fn close_file(slot: &FileSlot) {
    let file = slot.lock().unwrap_or_else(PoisonError::into_inner).take();
    drop(file);
}

/// A [`FileSink`] whose store-info messages carry a fixed id.
pub struct ReproducibleFileSink {
    inner: FileSlot,
    store_info_id: Tuid,
}

impl ReproducibleFileSink {
    /// Wraps `inner`; every `SetStoreInfo` gets `store_info_id`.
    pub fn new(inner: FileSlot, store_info_id: Tuid) -> Self {
        Self {
            inner,
            store_info_id,
        }
    }
}

/// Replaces the row id of a store-info message by `id`.
fn with_store_info_id(msg: LogMsg, id: Tuid) -> LogMsg {
    match msg {
        LogMsg::SetStoreInfo(mut info) => {
            info.row_id = id;
            LogMsg::SetStoreInfo(info)
        }
        other => other,
    }
}

impl LogSink for ReproducibleFileSink {
    fn send(&self, msg: LogMsg) {
        let msg = with_store_info_id(msg, self.store_info_id);
        if let Some(file) = self
            .inner
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .as_ref()
        {
            file.send(msg);
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        match self
            .inner
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .as_ref()
        {
            Some(file) => LogSink::flush_blocking(file, timeout),
            None => Ok(()),
        }
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

/// Messages the live queue holds before it drops new ones.
const LIVE_QUEUE_MESSAGES: usize = 4096;

enum LiveCommand {
    Send(LogMsg),
    Flush(SyncSender<()>),
}

/// A gRPC stream fed from a bounded queue by its own thread; clones share
/// the queue (the recorder keeps one to drain it on close).
#[derive(Clone)]
pub struct LiveSink {
    queue: SyncSender<LiveCommand>,
    /// Shared with the live thread, to ask the connection state while it
    /// may be blocked in a send (the gRPC client's queue is bounded).
    sink: Arc<GrpcSink>,
    dropped: Arc<AtomicU64>,
    store_info_id: Tuid,
}

impl LiveSink {
    /// Streams to `url` (a `rerun+http://HOST:PORT/proxy` address).
    pub fn connect(url: &str, store_info_id: Tuid) -> Result<Self, String> {
        let uri: rerun::external::re_uri::ProxyUri = url
            .parse()
            .map_err(|e| format!("{url:?} is not a rerun proxy address ({e}); expected e.g. rerun+http://127.0.0.1:9876/proxy"))?;
        let (queue, commands) = std::sync::mpsc::sync_channel(LIVE_QUEUE_MESSAGES);
        let sink = Arc::new(GrpcSink::new(uri));
        let forwarded = Arc::clone(&sink);
        std::thread::Builder::new()
            .name("live_stream".into())
            .spawn(move || forward(&forwarded, &commands))
            .map_err(|e| format!("cannot start the live-stream thread: {e}"))?;
        Ok(Self {
            queue,
            sink,
            dropped: Arc::new(AtomicU64::new(0)),
            store_info_id,
        })
    }

    /// Messages dropped so far because the viewer did not keep up.
    pub fn dropped(&self) -> Arc<AtomicU64> {
        Arc::clone(&self.dropped)
    }

    /// Waits at most `timeout` for the queued messages to reach the viewer;
    /// false at once (after at most 5 s of connecting) when no viewer is there.
    pub fn drain(&self, timeout: Duration) -> bool {
        if !wait_connected(&self.sink, Duration::from_secs(5)) {
            return false;
        }
        let (done, wait) = std::sync::mpsc::sync_channel(1);
        self.queue.try_send(LiveCommand::Flush(done)).is_ok() && wait.recv_timeout(timeout).is_ok()
    }
}

/// True once `sink` is connected, polling for at most `patience` while it
/// is still connecting (a spawned viewer takes seconds to start); false at
/// once when it gave up, so closing a run with no viewer does not wait.
fn wait_connected(sink: &GrpcSink, patience: Duration) -> bool {
    use rerun::external::re_grpc_client::write::ClientConnectionState as State;
    let start = std::time::Instant::now();
    loop {
        match sink.status() {
            State::Connected => return true,
            State::Disconnected(_) => return false,
            State::Connecting { .. } if start.elapsed() >= patience => return false,
            State::Connecting { .. } => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// The live thread: sends each queued message to `sink` (blocking only itself).
fn forward(sink: &GrpcSink, commands: &Receiver<LiveCommand>) {
    while let Ok(command) = commands.recv() {
        match command {
            LiveCommand::Send(msg) => sink.send(msg),
            LiveCommand::Flush(done) => {
                if wait_connected(sink, Duration::from_secs(5)) {
                    let _ = sink.flush_blocking(Duration::from_secs(10));
                }
                let _ = done.send(());
            }
        }
    }
}

impl LogSink for LiveSink {
    fn send(&self, msg: LogMsg) {
        let msg = with_store_info_id(msg, self.store_info_id);
        match self.queue.try_send(LiveCommand::Send(msg)) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    /// Never waits: the file is what a flush is for; see [`LiveSink::drain`].
    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        Ok(())
    }
}
