//! The controls of a simulation as it runs, for others to replay while it goes on: the
//! robust check's members replay the nominal contact phase step for step behind it,
//! instead of after it (on 2 threads the other core would idle meanwhile).
use std::sync::{Condvar, Mutex, MutexGuard};

/// Readers are woken once per this many steps (and at the end): a wake-up costs a
/// system call, a pendulum step about 2 us.
const WAKE_EVERY: usize = 32;

/// Every step's controls, in order, until closed.
#[derive(Default)]
pub struct Tape {
    steps: Mutex<Steps>,
    grew: Condvar,
}

#[derive(Default)]
struct Steps {
    ctrl: Vec<Vec<f64>>,
    closed: bool,
}

/// Closes its tape when dropped: a writer that stops for any reason (a panic too)
/// never leaves a reader waiting.
pub struct Writing<'t>(&'t Tape);

impl Drop for Writing<'_> {
    fn drop(&mut self) {
        self.0.close();
    }
}

impl Tape {
    fn lock(&self) -> MutexGuard<'_, Steps> {
        self.steps.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Starts writing: the tape closes when the returned guard drops.
    pub fn writing(&self) -> Writing<'_> {
        Writing(self)
    }

    /// Appends one step's controls.
    pub fn push(&self, ctrl: &[f64]) {
        let mut s = self.lock();
        s.ctrl.push(ctrl.to_vec());
        if s.ctrl.len().is_multiple_of(WAKE_EVERY) {
            self.grew.notify_all();
        }
    }

    /// No more steps come.
    pub fn close(&self) {
        self.lock().closed = true;
        self.grew.notify_all();
    }

    /// The steps from `from` on, once there are any (waiting for the writer), and whether
    /// the tape is closed: an empty result means it ended before `from`.
    pub fn read_from(&self, from: usize) -> (Vec<Vec<f64>>, bool) {
        let mut s = self.lock();
        while s.ctrl.len() <= from && !s.closed {
            s = super::starvation::waiting(|| self.grew.wait(s)).unwrap_or_else(|e| e.into_inner());
        }
        let steps = s.ctrl.get(from..).map(<[_]>::to_vec).unwrap_or_default();
        (steps, s.closed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reader_behind_a_writer_gets_every_step_in_order_then_the_end() {
        let tape = Tape::default();
        let read = std::thread::scope(|s| {
            let reader = s.spawn(|| {
                let mut got = Vec::new();
                loop {
                    let (steps, closed) = tape.read_from(got.len());
                    got.extend(steps);
                    if closed && tape.read_from(got.len()).0.is_empty() {
                        return got;
                    }
                }
            });
            let _w = tape.writing();
            for k in 0..100 {
                tape.push(&[k as f64]);
            }
            drop(_w);
            reader.join().unwrap()
        });
        assert_eq!(read, (0..100).map(|k| vec![k as f64]).collect::<Vec<_>>());
    }
}
