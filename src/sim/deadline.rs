//! When a run must stop: a wall-clock instant, a caller's cancel flag (Ctrl-C in the
//! Python package), or both. `Copy`, so every rollout, batch and simulation of a plan
//! carries the same one and checks it where it checks the clock.
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// A wall-clock instant and a cancel flag; [`Deadline::passed`] once either fires.
#[derive(Debug, Clone, Copy, Default)]
pub struct Deadline {
    at: Option<Instant>,
    cancel: Option<&'static AtomicBool>,
}

impl Deadline {
    /// Never passes.
    pub const NONE: Deadline = Deadline {
        at: None,
        cancel: None,
    };

    /// Passes at `at`.
    pub fn at(at: Instant) -> Self {
        Deadline {
            at: Some(at),
            cancel: None,
        }
    }

    /// Also passes once `flag` is set. The flag is `'static` so the deadline stays `Copy`:
    /// a caller keeps one flag per concurrent plan and clears it before reuse.
    pub fn cancelled_by(mut self, flag: Option<&'static AtomicBool>) -> Self {
        self.cancel = flag;
        self
    }

    /// True once the instant is reached or the flag is set.
    pub fn passed(&self) -> bool {
        self.cancelled() || self.at.is_some_and(|d| Instant::now() >= d)
    }

    /// True once the flag is set.
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

impl From<Option<Instant>> for Deadline {
    fn from(at: Option<Instant>) -> Self {
        Deadline { at, cancel: None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn passes_at_its_instant_or_once_cancelled() {
        static FLAG: AtomicBool = AtomicBool::new(false);
        let later =
            Deadline::at(Instant::now() + Duration::from_secs(3600)).cancelled_by(Some(&FLAG));
        assert!(!later.passed());
        FLAG.store(true, Ordering::Relaxed);
        assert!(later.passed() && later.cancelled());
        assert!(Deadline::at(Instant::now()).passed());
        assert!(!Deadline::NONE.passed());
    }
}
