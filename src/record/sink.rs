//! The file sink: rerun's own `FileSink`, with the one wall-clock value the
//! SDK writes by itself (the row id of each store-info message) replaced by
//! a fixed one, so identical runs give byte-identical files.

use rerun::external::re_tuid::Tuid;
use rerun::log::LogMsg;
use rerun::sink::{FileSink, LogSink, SinkFlushError};
use std::time::Duration;

/// A [`FileSink`] whose store-info messages carry a fixed id.
pub struct ReproducibleFileSink {
    inner: FileSink,
    store_info_id: Tuid,
}

impl ReproducibleFileSink {
    /// Wraps `inner`; every `SetStoreInfo` gets `store_info_id`.
    pub fn new(inner: FileSink, store_info_id: Tuid) -> Self {
        Self {
            inner,
            store_info_id,
        }
    }
}

impl LogSink for ReproducibleFileSink {
    fn send(&self, msg: LogMsg) {
        let msg = match msg {
            LogMsg::SetStoreInfo(mut info) => {
                info.row_id = self.store_info_id;
                LogMsg::SetStoreInfo(info)
            }
            other => other,
        };
        self.inner.send(msg);
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        LogSink::flush_blocking(&self.inner, timeout)
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}
