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

/// `(a(), b())`, with `b` on a second scoped thread when `threads` ≥ 2 and the system can
/// create one (else one after the other); a panic in `b` is resumed here.
pub fn join<A, B: Send>(
    threads: usize,
    a: impl FnOnce() -> A,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    if threads < 2 {
        return (a(), b());
    }
    let b = Mutex::new(Some(b));
    let run_b = || b.lock().ok().and_then(|mut f| f.take()).map(|f| f());
    std::thread::scope(|sc| {
        let handle = std::thread::Builder::new().spawn_scoped(sc, run_b).ok();
        let ra = a();
        let rb = match handle.map(|h| h.join()) {
            Some(Ok(Some(rb))) => rb,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
            // not spawned: `b` is still in its slot
            _ => match b.lock().ok().and_then(|mut f| f.take()) {
                Some(f) => f(),
                None => unreachable_b(),
            },
        };
        (ra, rb)
    })
}

/// The slot of [`join`]'s `b` is empty only once `b` has run on the spawned thread.
fn unreachable_b() -> ! {
    std::panic::resume_unwind(Box::new("parallel::join: b neither ran nor waits"))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Both results come back, on one thread and on two, with a value moved into `b`.
    #[test]
    fn join_runs_both() {
        for threads in [1, 2] {
            let v = [1, 2, 3];
            let (a, b) = join(threads, || 40 + 2, move || v.iter().sum::<i32>());
            assert_eq!((a, b), (42, 6));
        }
    }
}
