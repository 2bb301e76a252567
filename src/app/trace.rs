//! `plan --trace`: the planner's spans (the plan, each batch, each pool job, each rollout,
//! the RRT, the whole-plan simulation's parts, the ensemble's checks) on every thread, as
//! a Chrome trace (`trace.json`: open it in Perfetto or `chrome://tracing`;
//! `benches/python/timeline.py` draws it as an SVG). Without a recording the spans cost
//! one relaxed load each: `tracing` sees no subscriber.
use std::io::{self, Write};
use std::sync::{Arc, Mutex};

/// A recording in progress: every span of every thread, from [`Recording::start`] to
/// [`Recording::finish`].
pub struct Recording {
    buffer: Buffer,
    guard: tracing_chrome::FlushGuard,
}

/// The trace's bytes, shared with the writer thread of `tracing_chrome`.
#[derive(Clone, Default)]
struct Buffer(Arc<Mutex<Vec<u8>>>);

impl Write for Buffer {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        let mut b = self.0.lock().unwrap_or_else(|e| e.into_inner());
        b.extend_from_slice(bytes);
        Ok(bytes.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Recording {
    /// Starts recording the process's spans; an error if a recording (or another
    /// subscriber) was started before: a process records once.
    pub fn start() -> anyhow::Result<Recording> {
        use tracing_subscriber::layer::SubscriberExt;
        let buffer = Buffer::default();
        let (layer, guard) = tracing_chrome::ChromeLayerBuilder::new()
            .writer(buffer.clone())
            .include_args(true)
            .build();
        let subscriber = tracing_subscriber::registry().with(layer);
        tracing::subscriber::set_global_default(subscriber)
            .map_err(|_| anyhow::anyhow!("--trace: this process records its spans once"))?;
        Ok(Recording { buffer, guard })
    }

    /// Ends the recording: the Chrome trace's JSON.
    pub fn finish(self) -> Vec<u8> {
        // Dropping the guard writes the rest and ends the writer thread.
        drop(self.guard);
        let mut b = self.buffer.0.lock().unwrap_or_else(|e| e.into_inner());
        std::mem::take(&mut *b)
    }
}
