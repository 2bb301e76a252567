//! Ctrl-C during a plan: the work runs on a thread of its own, with the GIL released,
//! while the calling thread checks Python's signals every [`POLL`]; on KeyboardInterrupt
//! (or any signal handler's exception) it sets the plan's cancel flag
//! ([`PlanConfig::cancel`](contact_rrt::PlanConfig)), waits for the work to stop at its
//! next clock check, and raises.
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Mutex;
use std::time::Duration;

/// How often the caller checks for Ctrl-C.
const POLL: Duration = Duration::from_millis(50);

/// Cleared flags ready for reuse: one is allocated per concurrent call ever made, so the
/// `'static` flags a [`Deadline`](contact_rrt::sim::Deadline) needs are never leaked twice.
static FREE: Mutex<Vec<&'static AtomicBool>> = Mutex::new(Vec::new());

/// A cleared cancel flag, returned to [`FREE`] on drop.
struct Flag(&'static AtomicBool);

impl Flag {
    fn take() -> Flag {
        let reused = FREE.lock().unwrap_or_else(|p| p.into_inner()).pop();
        Flag(reused.unwrap_or_else(|| Box::leak(Box::new(AtomicBool::new(false)))))
    }
}

impl Drop for Flag {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Relaxed);
        FREE.lock().unwrap_or_else(|p| p.into_inner()).push(self.0);
    }
}

/// Runs `work(cancel)` with the GIL released and returns its result, or the signal
/// handler's exception once `work` has stopped (it is given the flag to stop on).
pub fn run<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&'static AtomicBool) -> T + Send,
) -> PyResult<T> {
    let flag = Flag::take();
    let cancel = flag.0;
    std::thread::scope(|s| {
        let (tx, mut rx) = mpsc::channel();
        let worker = s.spawn(move || {
            let _ = tx.send(work(cancel));
        });
        let mut interrupted = None;
        loop {
            // The receiver moves in and out: `detach` needs a `Send` closure.
            let (got, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
            rx = back;
            match got {
                Ok(out) => {
                    let _ = worker.join();
                    return match interrupted {
                        Some(e) => Err(e),
                        None => Ok(out),
                    };
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if interrupted.is_none() {
                        if let Err(e) = py.check_signals() {
                            cancel.store(true, Ordering::Relaxed);
                            interrupted = Some(e);
                        }
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    // The work panicked: re-raise it on this thread, as without the poll.
                    if let Err(p) = worker.join() {
                        std::panic::resume_unwind(p);
                    }
                    unreachable!("the work ended without a result or a panic");
                }
            }
        }
    })
}
