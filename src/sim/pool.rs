//! Index-ordered parallel map on persistent workers: the caller and `threads - 1` pool
//! threads take indices in order from one counter, and results are stored by index, so the
//! output never depends on the thread count or on which worker ran what.
//!
//! The workers are rayon pools, one per thread count, made on first use and kept for the
//! process. Rayon's idle workers sleep within microseconds, and waking a sleeping thread on
//! a virtual machine was measured at 0.1-2.8 ms (a pendulum batch is about 1 ms of work):
//! so after each map the workers keep looking for work, yielding to the OS between looks,
//! for [`LINGER`] before they sleep. A planner's batches, and a benchmark's plans, follow
//! each other well within that.
use super::starvation::{Starvation, Tally};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// The most workers a map uses, whatever it is asked for: batches are 8 candidates and
/// ensembles at most 64 members, and each pool thread is kept for the process.
pub const MAX_WORKERS: usize = 64;

/// How long idle workers keep looking for work after their last job.
pub const LINGER: Duration = Duration::from_millis(50);

/// How long workers woken by [`prepare`] look for their first job: loading a scene (with
/// its contact region and an arm's reachability) can take longer than [`LINGER`].
const PREPARE_LINGER: Duration = Duration::from_secs(2);

/// A lingering worker yields to the OS once every this many looks, so that more threads
/// than cores still let the planner's own thread run. (Yielding at every look measured
/// about 5% slower whole-plan simulations on the other core, on a VM.)
const SPINS_PER_YIELD: u32 = 64;

/// The cores this process may use, read once: `available_parallelism` reads the cgroup
/// files on every call (about 0.1 ms, 1% of a pendulum plan called in a loop).
pub fn cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `f(0), ..., f(n - 1)` over at most `threads` workers, in index order.
pub fn map<T: Send, F: Fn(usize) -> T + Sync>(n: usize, threads: usize, f: F) -> Vec<T> {
    map_until(n, threads, f, |_: &[T]| false)
        .into_iter()
        .map(|v| v.expect("nothing stops, so every index ran"))
        .collect()
}

/// Like [`map`], but stops early: once `stop` holds for the finished prefix
/// `f(0), ..., f(i)` (every lower index done), higher indices are not started and any that
/// ran are dropped. The result is `Some` for exactly that prefix (all of them if `stop`
/// never holds), whatever the thread count.
pub fn map_until<T: Send, F, S>(n: usize, threads: usize, f: F, stop: S) -> Vec<Option<T>>
where
    F: Fn(usize) -> T + Sync,
    S: Fn(&[T]) -> bool + Sync,
{
    map_until_with(n, threads, || (), |_, i, _| f(i), stop)
}

/// Makes the pool for `threads` workers now and sets its workers lingering, so that the
/// first map finds them awake: a process that plans once (the CLI) would otherwise pay for
/// starting threads in its first batch. Call it before slow set-up work, such as loading a
/// scene.
pub fn prepare(threads: usize) {
    let threads = threads.min(MAX_WORKERS).min(cores());
    if threads > 1 {
        Pool::get(threads - 1).wake(PREPARE_LINGER);
    }
}

/// An index's view of the cut: whether its result will be dropped.
#[derive(Clone, Copy)]
pub struct Cut<'a> {
    cut: &'a AtomicUsize,
    index: usize,
}

impl Cut<'_> {
    /// True once a finished prefix below this index has stopped the map: this index's
    /// result will be dropped, so its work may stop.
    pub fn passed(&self) -> bool {
        self.cut.load(Ordering::SeqCst) <= self.index
    }
}

/// [`map_until`] with per-worker state: each worker makes its own with `init` (a MuJoCo
/// `Data`, say) and reuses it for every index it takes; `f` also gets the index's [`Cut`],
/// so that work past the cut can stop early.
pub fn map_until_with<T, W, I, F, S>(
    n: usize,
    threads: usize,
    init: I,
    f: F,
    stop: S,
) -> Vec<Option<T>>
where
    T: Send,
    I: Fn() -> W + Sync,
    F: Fn(&mut W, usize, Cut<'_>) -> T + Sync,
    S: Fn(&[T]) -> bool + Sync,
{
    // One pool per thread count asked for (capped), of which a short map uses a part.
    // Never more workers than cores: a worker waiting for a core holds up the batch it
    // owes a result to (on 2 cores, 4 threads measured 1.4x one thread's plan time quiet,
    // 2.0x beside a busy process; benches/python/scaling.py). Results do not depend on it.
    let asked = threads.clamp(1, MAX_WORKERS).min(cores());
    let pool = (asked > 1).then(|| Pool::get(asked - 1));
    // Workers that cannot get a core are not handed work (see `starvation`).
    let starved = pool.is_some_and(|p| p.starvation.now());
    let threads = if starved { 1 } else { asked.min(n.max(1)) };
    let tally = Tally::default();
    let _map = tracing::info_span!("map", jobs = n, threads).entered();
    let next = AtomicUsize::new(0);
    // The end of the finished prefix at which `stop` held (n: not yet).
    let cut = AtomicUsize::new(n);
    let out: Mutex<(Vec<Option<T>>, Vec<T>)> =
        Mutex::new(((0..n).map(|_| None).collect(), Vec::new()));
    let work = || {
        let mut state = None;
        loop {
            let i = next.fetch_add(1, Ordering::SeqCst);
            if i >= n || i >= cut.load(Ordering::SeqCst) {
                break;
            }
            let _job = tracing::info_span!("job", index = i).entered();
            let w = state.get_or_insert_with(&init);
            // Only a map that uses workers is judged.
            let timing = (threads > 1).then(|| tally.start());
            let v = f(
                w,
                i,
                Cut {
                    cut: &cut,
                    index: i,
                },
            );
            drop(timing);
            let mut guard = out.lock().unwrap_or_else(|e| e.into_inner());
            let (slots, prefix) = &mut *guard;
            slots[i] = Some(v);
            // Move the newly finished prefix over and test it one index at a time.
            while prefix.len() < n && cut.load(Ordering::SeqCst) == n {
                let k = prefix.len();
                match slots[k].take() {
                    Some(v) => {
                        prefix.push(v);
                        if stop(prefix) {
                            cut.store(k + 1, Ordering::SeqCst);
                        }
                    }
                    None => break,
                }
            }
        }
    };
    match pool {
        Some(pool) if threads > 1 => {
            // A worker asleep (no map for LINGER) joins late: the scope waits for it to wake.
            pool.wake(Duration::ZERO);
            pool.threads.in_place_scope(|s| {
                for _ in 1..threads {
                    s.spawn(|_| work());
                }
                work();
            });
            pool.wake(Duration::ZERO);
            if pool.starvation.judge(&tally) {
                // Lingering workers would take turns on the cores with the planner's thread.
                pool.dismissed.store(true, Ordering::SeqCst);
            }
        }
        _ => work(),
    }
    let (_, prefix) = out.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut result: Vec<Option<T>> = prefix.into_iter().map(Some).collect();
    result.truncate(cut.into_inner());
    result.resize_with(n, || None);
    result
}

/// A rayon pool whose workers linger (see the module's comment).
struct Pool {
    threads: rayon::ThreadPool,
    helpers: usize,
    /// Whether its maps' threads got their cores lately.
    starvation: Starvation,
    /// Which workers are lingering now.
    lingering: Arc<Vec<AtomicBool>>,
    /// Set when the workers were found starved: lingering workers go to sleep.
    dismissed: Arc<AtomicBool>,
}

impl Pool {
    /// The process's pool of `helpers` threads, made on first use.
    fn get(helpers: usize) -> &'static Pool {
        static POOLS: OnceLock<Mutex<Vec<&'static Pool>>> = OnceLock::new();
        let mut pools = POOLS
            .get_or_init(Default::default)
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if let Some(p) = pools.iter().find(|p| p.helpers == helpers) {
            return p;
        }
        let threads = rayon::ThreadPoolBuilder::new()
            .num_threads(helpers)
            .thread_name(|i| format!("contact-rrt-{i}"))
            .build()
            .expect("the OS can start threads");
        // Kept for the process, like rayon's global pool: at most one per thread count.
        let pool: &'static Pool = Box::leak(Box::new(Pool {
            threads,
            helpers,
            starvation: Starvation::default(),
            lingering: Arc::new((0..helpers).map(|_| AtomicBool::new(false)).collect()),
            dismissed: Arc::new(AtomicBool::new(false)),
        }));
        pools.push(pool);
        pool
    }

    /// Starts every worker that is not lingering yet on a linger: it runs whatever jobs
    /// arrive, and sleeps once none has for [`LINGER`] (and at least `first` has passed).
    fn wake(&self, first: Duration) {
        self.dismissed.store(false, Ordering::SeqCst);
        if self.lingering.iter().all(|l| l.load(Ordering::SeqCst)) {
            return;
        }
        let lingering = Arc::clone(&self.lingering);
        let dismissed = Arc::clone(&self.dismissed);
        self.threads.spawn_broadcast(move |ctx| {
            // A worker already lingering runs this job from inside its linger: leave.
            let me = &lingering[ctx.index()];
            if me.swap(true, Ordering::SeqCst) {
                return;
            }
            let start = Instant::now();
            let (mut last, mut spins) = (start, 0u32);
            while (last.elapsed() < LINGER || start.elapsed() < first)
                && !dismissed.load(Ordering::Relaxed)
            {
                match rayon::yield_now() {
                    Some(rayon::Yield::Executed) => last = Instant::now(),
                    _ => {
                        spins += 1;
                        if spins.is_multiple_of(SPINS_PER_YIELD) {
                            std::thread::yield_now();
                        } else {
                            std::hint::spin_loop();
                        }
                    }
                }
            }
            me.store(false, Ordering::SeqCst);
        });
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;
    use std::time::Duration;

    #[test]
    fn results_keep_index_order() {
        for threads in [1, 2, 5] {
            let v = super::map(17, threads, |i| i * i);
            assert_eq!(v, (0..17).map(|i| i * i).collect::<Vec<_>>());
        }
        assert!(super::map(0, 3, |i| i).is_empty());
    }

    #[test]
    fn map_until_cuts_the_same_prefix_at_any_thread_count() {
        // Stop once two odd squares are in the prefix: at index 3 (1 and 9).
        let stop = |p: &[usize]| p.iter().filter(|v| *v % 2 == 1).count() >= 2;
        for threads in [1, 2, 3, 8] {
            let v = super::map_until(10, threads, |i| i * i, stop);
            assert_eq!(v[..4], [Some(0), Some(1), Some(4), Some(9)]);
            assert!(v[4..].iter().all(Option::is_none), "{threads}: {v:?}");
            let all = super::map_until(5, threads, |i| i, |_: &[usize]| false);
            assert!(all.iter().all(Option::is_some));
        }
    }

    #[test]
    fn work_past_the_cut_sees_it_and_state_is_per_worker() {
        // Index 0 stops the map; index 1 (if it runs) spins until it sees the cut passed.
        for threads in [1, 2, 4] {
            let v = super::map_until_with(
                6,
                threads,
                || 0usize,
                |runs, i, cut| {
                    *runs += 1;
                    if i == 1 {
                        while !cut.passed() {
                            std::thread::yield_now();
                        }
                    }
                    (i, *runs)
                },
                |p: &[(usize, usize)]| p.len() == 1,
            );
            assert_eq!(v[0].map(|(i, _)| i), Some(0));
            assert!(v[1..].iter().all(Option::is_none), "{threads}: {v:?}");
        }
        // Nested maps (a job that maps) finish too.
        let v = super::map(4, 2, |i| {
            super::map(3, 2, |j| i * 3 + j).iter().sum::<usize>()
        });
        assert_eq!(v, vec![3, 12, 21, 30]);
    }

    #[test]
    fn after_a_map_whose_threads_were_off_their_cores_maps_run_on_the_caller_alone() {
        if super::cores() < 2 {
            return;
        }
        // Jobs off their cores for most of two maps in a row (here: asleep) starve them.
        let caller = std::thread::current().id();
        // Other tests' maps, fed, may come between (they end within a second): try again.
        for _ in 0..50 {
            for _ in 0..2 {
                super::map(2, 2, |_| std::thread::sleep(Duration::from_millis(30)));
            }
            let ran_on = super::map(8, 2, |i| {
                std::thread::sleep(Duration::from_micros(100));
                (i, std::thread::current().id())
            });
            assert_eq!(
                ran_on.iter().map(|r| r.0).collect::<Vec<_>>(),
                (0..8).collect::<Vec<_>>()
            );
            if ran_on.iter().all(|r| r.1 == caller) {
                return;
            }
        }
        panic!("a starved pool kept handing work to its workers");
    }

    #[test]
    fn uneven_jobs_keep_index_order_and_worker_state_is_made_once_per_worker() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        for threads in [1, 2, 4] {
            // Early indices are the slow ones, so later ones finish first.
            let v = super::map(12, threads, |i| {
                std::thread::sleep(Duration::from_micros(200 * (12 - i) as u64));
                3 * i + 1
            });
            assert_eq!(
                v,
                (0..12).map(|i| 3 * i + 1).collect::<Vec<_>>(),
                "{threads}"
            );
            let inits = AtomicUsize::new(0);
            let w = super::map_until_with(
                9,
                threads,
                || {
                    inits.fetch_add(1, Ordering::SeqCst);
                },
                |_, i, _| i * 10,
                |_: &[usize]| false,
            );
            assert_eq!(w, (0..9).map(|i| Some(i * 10)).collect::<Vec<_>>());
            let made = inits.load(Ordering::SeqCst);
            assert!(
                (1..=threads).contains(&made),
                "{threads} threads, {made} states"
            );
        }
        // No work: no state made; threads 0 counts as 1.
        let inits = AtomicUsize::new(0);
        let none = super::map_until_with(
            0,
            4,
            || {
                inits.fetch_add(1, Ordering::SeqCst);
            },
            |_, i, _| i,
            |_: &[usize]| true,
        );
        assert!(none.is_empty());
        assert_eq!(inits.load(Ordering::SeqCst), 0);
        assert_eq!(super::map(3, 0, |i| i), vec![0, 1, 2]);
    }

    #[test]
    fn the_cut_keeps_exactly_the_prefix_through_the_first_accepted_item() {
        // Items at or past index k are "accepted"; stop at the first one in the prefix.
        for threads in [1, 2, 4] {
            for k in 0..8 {
                let v = super::map_until(
                    8,
                    threads,
                    |i| (i, i >= k),
                    |p: &[(usize, bool)]| p.last().is_some_and(|&(_, ok)| ok),
                );
                assert_eq!(v.len(), 8);
                for (i, r) in v.iter().enumerate() {
                    if i <= k {
                        assert_eq!(*r, Some((i, i >= k)), "{threads} threads, k {k}");
                    } else {
                        assert_eq!(*r, None, "{threads} threads, k {k}, index {i}");
                    }
                }
            }
            // Nothing accepted: every item is kept.
            let v = super::map_until(8, threads, |i| i, |_: &[usize]| false);
            assert_eq!(v, (0..8).map(Some).collect::<Vec<_>>());
        }
    }

    #[test]
    fn the_stop_test_sees_each_prefix_once_in_order_and_later_jobs_are_dropped() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        for threads in [1, 2, 4] {
            let seen = Mutex::new(Vec::new());
            let runs = AtomicUsize::new(0);
            let v = super::map_until(
                10,
                threads,
                |i| {
                    runs.fetch_add(1, Ordering::SeqCst);
                    // Index 3 is slow: other workers run past it meanwhile.
                    if i == 3 {
                        std::thread::sleep(Duration::from_millis(20));
                    }
                    i
                },
                |p: &[usize]| {
                    seen.lock().unwrap().push(p.to_vec());
                    p.len() == 4
                },
            );
            let seen = seen.into_inner().unwrap();
            let want: Vec<Vec<usize>> = (1..=4).map(|n| (0..n).collect()).collect();
            assert_eq!(seen, want, "{threads} threads");
            assert_eq!(v[..4], [Some(0), Some(1), Some(2), Some(3)]);
            // Whatever ran past the cut while index 3 slept is dropped.
            assert!(v[4..].iter().all(Option::is_none), "{threads}: {v:?}");
            let runs = runs.load(Ordering::SeqCst);
            if threads == 1 {
                // One worker takes indices in order and stops at the cut.
                assert_eq!(runs, 4);
            } else {
                assert!((4..=10).contains(&runs), "{runs}");
            }
        }
    }

    #[test]
    fn one_worker_never_starts_a_job_past_the_cut() {
        for k in 0..6 {
            let started = Mutex::new(Vec::new());
            let v = super::map_until_with(
                6,
                1,
                || (),
                |_, i, cut| {
                    started.lock().unwrap().push(i);
                    assert!(!cut.passed(), "index {i} started past the cut");
                    i
                },
                |p: &[usize]| p.len() == k + 1,
            );
            assert_eq!(started.into_inner().unwrap(), (0..=k).collect::<Vec<_>>());
            assert_eq!(v.iter().filter(|r| r.is_some()).count(), k + 1);
        }
    }
}
