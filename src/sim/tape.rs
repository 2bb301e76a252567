//! The controls of a simulation as it runs, for others to replay while it goes on: the
//! robust check's members replay the nominal way to p and contact phase step for step
//! behind it, instead of after it (on 2 threads the other core would idle meanwhile).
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

    /// Appends steps already known, moved rather than copied.
    pub fn append(&self, steps: Vec<Vec<f64>>) {
        self.lock().ctrl.extend(steps);
        self.grew.notify_all();
    }

    /// No more steps come.
    pub fn close(&self) {
        self.lock().closed = true;
        self.grew.notify_all();
    }

    /// The steps from `from` on, once there are any (waiting for the writer), and whether
    /// the tape is closed: an empty result means it ended before `from`.
    fn read_from(&self, from: usize) -> (Vec<Vec<f64>>, bool) {
        let mut s = self.lock();
        while s.ctrl.len() <= from && !s.closed {
            s = super::starvation::waiting(|| self.grew.wait(s)).unwrap_or_else(|e| e.into_inner());
        }
        let steps = s.ctrl.get(from..).map(<[_]>::to_vec).unwrap_or_default();
        (steps, s.closed)
    }

    /// Every step's controls from the first, in runs as they come, until the tape closes.
    pub fn chunks(&self) -> Chunks<'_> {
        Chunks {
            tape: self,
            done: 0,
            ended: false,
        }
    }
}

/// The runs of a tape's steps as a reader gets them (see [`Tape::chunks`]).
pub struct Chunks<'t> {
    tape: &'t Tape,
    done: usize,
    ended: bool,
}

impl Iterator for Chunks<'_> {
    type Item = Vec<Vec<f64>>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.ended {
            return None;
        }
        let (steps, closed) = self.tape.read_from(self.done);
        self.done += steps.len();
        // Closed, the read got everything left: the next would be empty.
        self.ended = closed;
        (!steps.is_empty()).then_some(steps)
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

    #[test]
    fn chunks_behind_a_writer_are_every_step_in_order_then_none() {
        let tape = Tape::default();
        let read = std::thread::scope(|s| {
            let reader = s.spawn(|| tape.chunks().flatten().collect::<Vec<_>>());
            let _w = tape.writing();
            for k in 0..1000 {
                tape.push(&[k as f64]);
            }
            drop(_w);
            reader.join().unwrap()
        });
        assert_eq!(read, (0..1000).map(|k| vec![k as f64]).collect::<Vec<_>>());
        let closed_empty = Tape::default();
        closed_empty.close();
        assert_eq!(closed_empty.chunks().count(), 0);
    }
}
