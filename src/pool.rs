//! Index-ordered parallel map: `threads` scoped workers take indices in order from one
//! counter, and results are stored by index, so the output never depends on the thread
//! count or on which worker ran what.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// `f(0), ..., f(n - 1)` over at most `threads` workers, in index order.
pub fn map<T: Send, F: Fn(usize) -> T + Sync>(n: usize, threads: usize, f: F) -> Vec<T> {
    let threads = threads.clamp(1, n.max(1));
    if threads == 1 {
        return (0..n).map(f).collect();
    }
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<T>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= n {
                        break;
                    }
                    let v = f(i);
                    out.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(v);
                })
            })
            .collect();
        for w in workers {
            w.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
        }
    });
    out.into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|v| v.expect("every index ran"))
        .collect()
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
}
