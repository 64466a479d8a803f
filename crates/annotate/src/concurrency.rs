//! A bounded pool of worker threads (std only): at most `limit` jobs run at once.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs `f(i, &items[i])` for every item on at most `limit` threads (`limit` ≥ 1; 0 is taken
/// as 1) and returns the results in item order. Jobs are taken in index order; results do
/// not depend on the number of threads when `f` is deterministic per item.
pub fn run_concurrent<T: Sync, R: Send>(
    items: &[T],
    limit: usize,
    f: impl Fn(usize, &T) -> R + Sync,
) -> Vec<R> {
    let limit = limit.max(1).min(items.len().max(1));
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..limit {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    if i >= items.len() {
                        break;
                    }
                    let r = f(i, &items[i]);
                    results
                        .lock()
                        .expect("a worker panicked while holding the results")[i] = Some(r);
                }
            });
        }
    });
    results
        .into_inner()
        .expect("a worker panicked while holding the results")
        .into_iter()
        .map(|r| r.expect("every index below len was taken by a worker"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_most_limit_jobs_run_at_once_and_order_is_kept() {
        let running = AtomicUsize::new(0);
        let peak = AtomicUsize::new(0);
        let items: Vec<usize> = (0..12).collect();
        let out = run_concurrent(&items, 3, |_, &x| {
            let now = running.fetch_add(1, Ordering::SeqCst) + 1;
            peak.fetch_max(now, Ordering::SeqCst);
            std::thread::sleep(std::time::Duration::from_millis(15));
            running.fetch_sub(1, Ordering::SeqCst);
            x * 2
        });
        assert_eq!(out, items.iter().map(|x| x * 2).collect::<Vec<_>>());
        let p = peak.load(Ordering::SeqCst);
        assert!(p <= 3 && p >= 2, "peak concurrency {p}, limit 3");
        assert!(run_concurrent(&[] as &[u8], 4, |_, _| 0).is_empty());
    }
}
