//! Index-ordered parallel map: `threads` scoped workers take indices in order from one
//! counter, and results are stored by index, so the output never depends on the thread
//! count or on which worker ran what.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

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
    let threads = threads.clamp(1, n.max(1));
    let next = AtomicUsize::new(0);
    // The end of the finished prefix at which `stop` held (n: not yet).
    let cut = AtomicUsize::new(n);
    let out: Mutex<(Vec<Option<T>>, Vec<T>)> =
        Mutex::new(((0..n).map(|_| None).collect(), Vec::new()));
    let work = || loop {
        let i = next.fetch_add(1, Ordering::SeqCst);
        if i >= n || i >= cut.load(Ordering::SeqCst) {
            break;
        }
        let v = f(i);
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
    };
    if threads == 1 {
        work();
    } else {
        std::thread::scope(|s| {
            let workers: Vec<_> = (0..threads).map(|_| s.spawn(work)).collect();
            for w in workers {
                w.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
            }
        });
    }
    let (_, prefix) = out.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut result: Vec<Option<T>> = prefix.into_iter().map(Some).collect();
    result.truncate(cut.into_inner());
    result.resize_with(n, || None);
    result
}

#[cfg(test)]
mod tests {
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
}
