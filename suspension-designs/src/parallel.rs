//! Independent jobs on a few scoped worker threads.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// Runs `job(i)` for i in 0..n on up to `threads` worker threads (scoped), returning each
/// result at its index; after a failure no further index is started (those stay `None`, as
/// does one whose worker panicked).
pub fn run_indexed<T: Send, E: Send>(
    n: usize,
    threads: usize,
    job: &(dyn Fn(usize) -> Result<T, E> + Sync),
) -> Vec<Option<Result<T, E>>> {
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let slots: Vec<Mutex<Option<Result<T, E>>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let worker = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        if i >= n || failed.load(Ordering::Relaxed) {
            break;
        }
        let r = job(i);
        if r.is_err() {
            failed.store(true, Ordering::Relaxed);
        }
        if let Ok(mut slot) = slots[i].lock() {
            *slot = Some(r);
        }
    };
    std::thread::scope(|sc| {
        for _ in 1..threads.clamp(1, n.max(1)) {
            // a thread the system cannot create leaves its jobs to the others (this one
            // runs them all if need be)
            if std::thread::Builder::new()
                .spawn_scoped(sc, worker)
                .is_err()
            {
                break;
            }
        }
        worker();
    });
    slots
        .into_iter()
        .map(|m| m.into_inner().ok().flatten())
        .collect()
}

/// `job(i)` for every i in 0..n on up to `threads` worker threads (scoped), failures or
/// not, each result at its index (`None` for one whose worker panicked).
pub fn run_each<T: Send, E: Send>(
    n: usize,
    threads: usize,
    job: &(dyn Fn(usize) -> Result<T, E> + Sync),
) -> Vec<Option<Result<T, E>>> {
    run_indexed(n, threads, &|i| Ok::<_, ()>(job(i)))
        .into_iter()
        .map(|r| r.and_then(Result::ok))
        .collect()
}

/// [`run_indexed`] when every result is needed: the results in index order, or the first
/// error in index order. An index that did not run (its worker panicked) gives `missing()`;
/// the indices not started after a failure all come after the failed one, so its error is
/// the one returned.
pub fn run_all<T: Send, E: Send>(
    n: usize,
    threads: usize,
    job: &(dyn Fn(usize) -> Result<T, E> + Sync),
    missing: impl Fn() -> E,
) -> Result<Vec<T>, E> {
    run_indexed(n, threads, job)
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err(missing())))
        .collect()
}
