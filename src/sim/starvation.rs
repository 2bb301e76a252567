//! Whether the pool's threads get the cores they are given. Beside another busy process
//! a 2-core machine has 3 runnable threads for 2 cores, the OS takes turns in slices of
//! milliseconds, and a batch waits for whichever of its threads is off a core: measured
//! on the pendulum, the pool's threads then spent 17-32% of their jobs' wall time off a
//! core (0.1-4% on a quiet machine), and 2 threads took 1.5x one thread's plan time. So
//! each map measures its jobs' time off a core (wall time less the thread's CPU time);
//! after [`STRIKES`] maps in a row whose threads lost more than [`STARVED`] of it, maps run
//! on the calling thread alone for a backoff (doubling while it lasts), then try the
//! workers again.
//! Results never depend on it: maps give the same results at any thread count.
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The share of a map's job time its threads may spend off a core before the pool stops
/// handing work to workers.
pub const STARVED: f64 = 0.12;

/// Time off a core below this, per map, never counts: a page fault or an interrupt.
const NOISE: Duration = Duration::from_micros(300);

/// The first backoff, and the longest.
const BACKOFF: [Duration; 2] = [Duration::from_millis(250), Duration::from_secs(4)];

thread_local! {
    /// Time this thread spent blocked on purpose (waiting for another job's result) in
    /// [`waiting`]: off a core, but not for want of one.
    static BLOCKED: std::cell::Cell<Duration> = const { std::cell::Cell::new(Duration::ZERO) };
}

/// Runs `f`, a wait for another job's result, so that its time does not count as
/// starvation.
pub fn waiting<T>(f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let r = f();
    BLOCKED.with(|b| b.set(b.get() + t.elapsed()));
    r
}

/// The calling thread's CPU time (None where the OS does not tell).
fn thread_cpu() -> Option<Duration> {
    nix::time::clock_gettime(nix::time::ClockId::CLOCK_THREAD_CPUTIME_ID)
        .ok()
        .map(Duration::from)
}

/// One map's job time and time off a core, summed over its threads.
#[derive(Default)]
pub struct Tally {
    wall_ns: AtomicU64,
    off_ns: AtomicU64,
}

/// One job being timed on the thread that runs it.
pub struct Timing<'t> {
    tally: &'t Tally,
    wall: Instant,
    cpu: Option<Duration>,
    blocked: Duration,
}

impl Tally {
    /// Starts timing a job on this thread.
    pub fn start(&self) -> Timing<'_> {
        Timing {
            tally: self,
            cpu: thread_cpu(),
            blocked: BLOCKED.with(|b| b.get()),
            wall: Instant::now(),
        }
    }

    /// The share of the job time spent off a core, once it is more than noise.
    pub fn off_share(&self) -> f64 {
        let (wall, off) = (
            self.wall_ns.load(Ordering::Relaxed),
            self.off_ns.load(Ordering::Relaxed),
        );
        if wall == 0 || off < NOISE.as_nanos() as u64 {
            return 0.0;
        }
        off as f64 / wall as f64
    }
}

impl Drop for Timing<'_> {
    fn drop(&mut self) {
        let wall = self.wall.elapsed();
        let (Some(before), Some(after)) = (self.cpu, thread_cpu()) else {
            return;
        };
        let blocked = BLOCKED.with(|b| b.get()).saturating_sub(self.blocked);
        let off = wall
            .saturating_sub(after.saturating_sub(before))
            .saturating_sub(blocked);
        let ns = |d: Duration| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX);
        self.tally.wall_ns.fetch_add(ns(wall), Ordering::Relaxed);
        self.tally.off_ns.fetch_add(ns(off), Ordering::Relaxed);
    }
}

/// A pool's record of its threads' starvation: until when maps keep off the workers, and
/// the next backoff.
#[derive(Default)]
pub struct Starvation {
    state: Mutex<Backoff>,
}

#[derive(Default)]
struct Backoff {
    until: Option<Instant>,
    next: Option<Duration>,
    /// Starved maps in a row.
    strikes: u32,
}

/// Starved maps in a row before the workers are kept off: a process's first map, and a
/// rare one later, measured 20-36% off a core on a quiet machine (page faults, the OS
/// moving a thread); beside a busy process every map was.
const STRIKES: u32 = 2;

impl Starvation {
    /// True while maps should run on the calling thread alone.
    pub fn now(&self) -> bool {
        let s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        s.until.is_some_and(|t| Instant::now() < t)
    }

    /// Judges a map that used the workers by its tally. Starved for the [`STRIKES`]th time
    /// in a row (or again after a backoff): the next maps keep off the workers for the
    /// backoff, which then doubles, and this returns true. Fed: it all starts over.
    pub fn judge(&self, tally: &Tally) -> bool {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if tally.off_share() <= STARVED {
            *s = Backoff::default();
            return false;
        }
        s.strikes += 1;
        if s.strikes < STRIKES {
            return false;
        }
        let wait = s.next.unwrap_or(BACKOFF[0]);
        s.until = Some(Instant::now() + wait);
        s.next = Some((wait * 2).min(BACKOFF[1]));
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tally(wall_us: u64, off_us: u64) -> Tally {
        Tally {
            wall_ns: AtomicU64::new(wall_us * 1000),
            off_ns: AtomicU64::new(off_us * 1000),
        }
    }

    #[test]
    fn a_map_whose_threads_were_off_their_cores_backs_off_doubling_and_a_fed_one_resets() {
        let s = Starvation::default();
        assert!(!s.now());
        // 4% off a core (quiet), and 100 us off (noise): fed.
        assert!(!s.judge(&tally(10_000, 400)));
        assert!(!s.judge(&tally(500, 100)));
        assert!(!s.now());
        // One starved map is a strike; a fed one clears it.
        assert!(!s.judge(&tally(10_000, 3_000)));
        assert!(!s.now());
        assert!(!s.judge(&tally(10_000, 0)));
        assert!(!s.judge(&tally(10_000, 3_000)));
        assert!(s.judge(&tally(10_000, 3_000)));
        assert!(s.now());
        assert_eq!(s.state.lock().unwrap().next, Some(2 * BACKOFF[0]));
        // Starved again after a backoff: a longer one at once.
        assert!(s.judge(&tally(10_000, 3_000)));
        assert_eq!(s.state.lock().unwrap().next, Some(4 * BACKOFF[0]));
        assert!(!s.judge(&tally(10_000, 0)));
        assert!(!s.now());
        assert_eq!(s.state.lock().unwrap().next, None);
    }

    #[test]
    fn a_busy_job_is_on_its_core_and_a_sleeping_one_is_not() {
        // Other tests share the cores: a busy loop is on its core most of the time in one
        // try of ten at least.
        let busy_share = || {
            let busy = Tally::default();
            {
                let _t = busy.start();
                let t0 = Instant::now();
                let mut x = 0u64;
                while t0.elapsed() < Duration::from_millis(20) {
                    x = std::hint::black_box(x.wrapping_add(1));
                }
            }
            busy.off_share()
        };
        let on_core = (0..10).any(|_| busy_share() < 0.5);
        let asleep = Tally::default();
        {
            let _t = asleep.start();
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(
            on_core,
            "a busy loop was off its core most of the time in 10 tries"
        );
        assert!(asleep.off_share() > 0.9, "{}", asleep.off_share());
        // A wait for another job's result is off a core on purpose.
        let waits = Tally::default();
        {
            let _t = waits.start();
            waiting(|| std::thread::sleep(Duration::from_millis(20)));
        }
        assert!(waits.off_share() < 0.5, "{}", waits.off_share());
    }
}
