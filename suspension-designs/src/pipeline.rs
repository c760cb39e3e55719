//! The design pipeline: the three designs, each tuned to the target RMS force in
//! continuous time and then for the sampled loop, on all cores.

use crate::design::{tune, DesignRecord, Kind, TuneStart};
use crate::plant::Design;
use crate::weights::Weights;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// The paper's equal actuator effort: 1000 N RMS force (§4.3).
pub const TARGET_RMS_FORCE_N: f64 = 1000.0;
/// Relative tolerance on the RMS force of a tuned design.
pub const FORCE_REL_TOL: f64 = 0.005;
/// First K_w1 of the continuous tunings. Any positive value works (the tuning brackets
/// the root from anywhere in 1e-3..1e6 times it); this one lies between the tuned values
/// of the three designs with the default weights (1.3e4..5.6e4), which saves syntheses.
pub const KW1_START: f64 = 20000.0;

/// Tunes one design: continuous from [`KW1_START`], then the sampled loop at `dt` starting
/// from the continuous result (its K_w1, local slope and γ_opt/K_w1).
pub fn tune_design(
    design: Design,
    w: &Weights,
    dt: f64,
    progress: &mut dyn FnMut(&str),
) -> Result<(DesignRecord, DesignRecord), String> {
    let c = tune(
        design,
        Kind::Continuous,
        w,
        TARGET_RMS_FORCE_N,
        FORCE_REL_TOL,
        TuneStart::new(KW1_START),
        progress,
    )
    .map_err(|e| format!("{} continuous: {e}", design.key()))?;
    let s = tune(
        design,
        Kind::Sampled { dt },
        w,
        TARGET_RMS_FORCE_N,
        FORCE_REL_TOL,
        TuneStart::from_record(&c),
        progress,
    )
    .map_err(|e| format!("{} discrete: {e}", design.key()))?;
    Ok((c, s))
}

/// A job of [`run_designs`]: builds one design, reporting progress lines.
pub type DesignJob<'a, T> = dyn Fn(Design, &mut dyn FnMut(&str)) -> Result<T, String> + Sync + 'a;

/// Runs `job` for every design on up to `threads` worker threads (the designs are
/// independent), returning the results in the order of `designs`. `progress` lines of
/// different designs may interleave; each names its design. After a failure no further
/// design is started.
pub fn run_designs<T: Send>(
    designs: &[Design],
    threads: usize,
    progress: &(dyn Fn(&str) + Sync),
    job: &DesignJob<'_, T>,
) -> Result<Vec<T>, String> {
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let slots: Vec<Mutex<Option<Result<T, String>>>> =
        designs.iter().map(|_| Mutex::new(None)).collect();
    let worker = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        let Some(&d) = designs.get(i) else { break };
        if failed.load(Ordering::Relaxed) {
            break;
        }
        let r = job(d, &mut |s: &str| progress(s));
        if r.is_err() {
            failed.store(true, Ordering::Relaxed);
        }
        if let Ok(mut slot) = slots[i].lock() {
            *slot = Some(r);
        }
    };
    let n = threads.clamp(1, designs.len().max(1));
    std::thread::scope(|sc| {
        for _ in 1..n {
            sc.spawn(worker);
        }
        worker();
    });
    let results: Vec<Option<Result<T, String>>> = slots
        .into_iter()
        .map(|m| m.into_inner().ok().flatten())
        .collect();
    // the first error in design order; a design not run (after a failure) is no error
    let mut out = Vec::with_capacity(designs.len());
    let mut missing = None;
    for (r, d) in results.into_iter().zip(designs) {
        match r {
            Some(Ok(v)) => out.push(v),
            Some(Err(e)) => return Err(e),
            None => missing = missing.or(Some(*d)),
        }
    }
    match missing {
        None => Ok(out),
        Some(d) => Err(format!("{}: not built (worker thread failed)", d.key())),
    }
}

/// The full pipeline: every design of `designs` tuned ([`tune_design`]) on
/// `std::thread::available_parallelism()` threads.
pub fn tune_designs(
    designs: &[Design],
    w: &Weights,
    dt: f64,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<(DesignRecord, DesignRecord)>, String> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    run_designs(designs, threads, progress, &|d, pr| {
        tune_design(d, w, dt, pr)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_designs_keeps_order_and_errors() {
        let ds = Design::ALL;
        for threads in [1, 2, 8] {
            let r = run_designs(&ds, threads, &|_| {}, &|d, pr| {
                pr(d.key());
                Ok(d.key().len())
            })
            .unwrap();
            assert_eq!(r, ds.iter().map(|d| d.key().len()).collect::<Vec<_>>());
            let e = run_designs(&ds, threads, &|_| {}, &|d, _| {
                if d == Design::SeatPosition {
                    Err("boom".to_string())
                } else {
                    Ok(1)
                }
            });
            assert_eq!(e, Err("boom".to_string()));
        }
    }
}
