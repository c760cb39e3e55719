//! The design pipeline: every design, each tuned to the target RMS force in continuous time
//! and then for the sampled loop, on all cores; and the Occupants design's trade-off between
//! the two front heads.

use crate::analysis::{evaluation_system, SampledLoop, SIGNALS};
use crate::design::{
    evaluate_with, synthesize_design, tune_synthesis, wk, DesignRecord, EvaluationPlants, Kind,
    Synthesized, TuneStart, TuningStep,
};
use crate::parallel::{run_all, run_indexed};
use crate::weights::{Design, Weights};

/// The paper's equal actuator effort: 1000 N RMS force (§4.3).
pub const TARGET_RMS_FORCE_N: f64 = 1000.0;
/// Relative tolerance on the RMS force of a tuned design.
pub const FORCE_REL_TOL: f64 = 0.005;
/// First K_w1 of the continuous tunings. Any positive value works (the tuning brackets
/// the root from anywhere in 1e-3..1e6 times it); this one lies in the range of the tuned
/// values of the four designs with the default weights (1.7e4..1.4e5). Starting from 4e4,
/// 5e4 or 6e4 instead saves one or two of the 29 syntheses (measured with the binary).
pub const KW1_START: f64 = 20000.0;

/// A design's two syntheses tuned to the target force, not evaluated yet.
pub struct Tuned {
    pub design: Design,
    pub continuous: (Synthesized, Vec<TuningStep>),
    pub sampled: (Synthesized, Vec<TuningStep>),
}

/// Tunes one design ([`tune_synthesis`]): continuous from [`KW1_START`], then the sampled
/// loop at `dt` starting from the continuous result (its K_w1, local slope and γ_opt/K_w1);
/// [`evaluate_tuned`] evaluates the two.
pub fn tune_design_syntheses(
    design: Design,
    w: &Weights,
    dt: f64,
    progress: &mut dyn FnMut(&str),
) -> Result<Tuned, String> {
    let c = tune_synthesis(
        design,
        Kind::Continuous,
        w,
        TARGET_RMS_FORCE_N,
        FORCE_REL_TOL,
        TuneStart::new(KW1_START),
        progress,
    )
    .map_err(|e| format!("{} continuous: {e}", design.key()))?;
    let start = TuneStart::from_tuning(c.0.kw1, c.0.solution.gamma_opt, &c.1);
    let s = tune_synthesis(
        design,
        Kind::Sampled { dt },
        w,
        TARGET_RMS_FORCE_N,
        FORCE_REL_TOL,
        start,
        progress,
    )
    .map_err(|e| format!("{} discrete: {e}", design.key()))?;
    Ok(Tuned {
        design,
        continuous: c,
        sampled: s,
    })
}

/// Evaluates both syntheses of a tuned design ([`evaluate_with`], the loops on `threads`
/// threads), each record with the steps of its tuning.
pub fn evaluate_tuned(
    t: Tuned,
    plants: &EvaluationPlants,
    threads: usize,
) -> Result<(DesignRecord, DesignRecord), String> {
    let key = t.design.key();
    let one = |(s, steps): (Synthesized, Vec<TuningStep>), kind: &str| {
        let mut r = evaluate_with(s, plants, threads).map_err(|e| format!("{key} {kind}: {e}"))?;
        r.tuning = steps;
        Ok::<_, String>(r)
    };
    Ok((
        one(t.continuous, "continuous")?,
        one(t.sampled, "discrete")?,
    ))
}

/// How long the phases of [`build_designs`] took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineTimes {
    /// The K_w1 tunings (or the syntheses at a fixed K_w1), with the evaluation plants
    /// sampled beside them.
    pub tuning: std::time::Duration,
    /// Evaluating every design.
    pub evaluation: std::time::Duration,
    /// Number of syntheses.
    pub syntheses: usize,
}

/// Every design of `designs` tuned to [`TARGET_RMS_FORCE_N`] (or synthesized at `fixed_kw1`)
/// and evaluated, on `threads` threads: first the tunings, one design per thread, with the
/// evaluation plants ([`EvaluationPlants`], shared by every design) sampled as one more job
/// beside them; then the evaluation of each design with its loops spread over all threads.
pub fn build_designs(
    designs: &[Design],
    w: &Weights,
    dt: f64,
    threads: usize,
    fixed_kw1: Option<f64>,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<(Vec<(DesignRecord, DesignRecord)>, PipelineTimes), String> {
    /// A result of the first phase.
    enum Built {
        Tuned(Box<Tuned>),
        Plants(Box<EvaluationPlants>),
    }
    let t0 = std::time::Instant::now();
    let tune = |d: Design| -> Result<Tuned, String> {
        let mut pr = |s: &str| progress(s);
        match fixed_kw1 {
            None => tune_design_syntheses(d, w, dt, &mut pr),
            Some(k) => {
                let syn = |kind: Kind| {
                    synthesize_design(d, kind, w, k, None)
                        .map(|s| (s, vec![]))
                        .map_err(|e| format!("{} {}: {e}", d.key(), kind.key()))
                };
                Ok(Tuned {
                    design: d,
                    continuous: syn(Kind::Continuous)?,
                    sampled: syn(Kind::Sampled { dt })?,
                })
            }
        }
    };
    // the plants' job last: it is shorter than a tuning
    let n = designs.len();
    let first = run_indexed(n + 1, threads, &|i| match designs.get(i) {
        Some(&d) => tune(d).map(|t| Built::Tuned(Box::new(t))),
        None => EvaluationPlants::new(w, dt, 1)
            .map(|p| Built::Plants(Box::new(p)))
            .map_err(|e| e.to_string()),
    });
    let mut tuned = Vec::with_capacity(n);
    let mut plants = None;
    for (i, r) in first.into_iter().enumerate() {
        let what = || match designs.get(i) {
            Some(d) => d.key().to_string(),
            None => "the evaluation plants".to_string(),
        };
        match r {
            Some(Ok(Built::Tuned(t))) => tuned.push(*t),
            Some(Ok(Built::Plants(p))) => plants = Some(*p),
            Some(Err(e)) => return Err(e),
            None => return Err(format!("{}: not built (worker thread failed)", what())),
        }
    }
    let plants = plants.ok_or("the evaluation plants: not sampled")?;
    let tuning = t0.elapsed();
    let syntheses = tuned
        .iter()
        .map(|t| t.continuous.1.len().max(1) + t.sampled.1.len().max(1))
        .sum();
    let t1 = std::time::Instant::now();
    let records = tuned
        .into_iter()
        .map(|t| evaluate_tuned(t, &plants, threads))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((
        records,
        PipelineTimes {
            tuning,
            evaluation: t1.elapsed(),
            syntheses,
        },
    ))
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
    let results = run_indexed(designs.len(), threads, &|i| {
        job(designs[i], &mut |s: &str| progress(s))
    });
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

/// The full pipeline: every design of `designs` tuned and evaluated ([`build_designs`]) on
/// `std::thread::available_parallelism()` threads.
pub fn tune_designs(
    designs: &[Design],
    w: &Weights,
    dt: f64,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<(DesignRecord, DesignRecord)>, String> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    Ok(build_designs(designs, w, dt, threads, None, progress)?.0)
}

/// Number of points of [`occupants_tradeoff`].
pub const TRADEOFF_POINTS: usize = 12;

/// One point of the Occupants design's trade-off between the heads of seats 1 and 2.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TradeoffPoint {
    /// θ of the head weights (cos θ, sin θ) [degrees]: 0 weighs head 1 only, 90 head 2 only.
    pub angle_deg: f64,
    pub head1_weight: f64,
    pub head2_weight: f64,
    /// K_w1 tuned to the target RMS force.
    pub kw1: f64,
    pub rms_force_n: f64,
    /// Wk-weighted RMS of the heads of seats 1 and 2 [m/s²].
    pub head1_weighted_rms: f64,
    pub head2_weighted_rms: f64,
    /// Spectral radius of the sampled loop (the design delay).
    pub spectral_radius: f64,
}

/// The trade-off curve of the Occupants design between the two front heads: for
/// [`TRADEOFF_POINTS`] angles θ evenly from 0° to 90°, head weights (cos θ, sin θ)
/// (`occupants_head1/2` of `w`; the rear seats as in `w`), the sampled loop at `dt` tuned to
/// [`TARGET_RMS_FORCE_N`] from `kw1_start` (the shipped Occupants K_w1 is a good start), and
/// the analytic head-1 and head-2 Wk RMS of the evaluation loop. On `threads` threads.
pub fn occupants_tradeoff(
    w: &Weights,
    dt: f64,
    kw1_start: f64,
    threads: usize,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<TradeoffPoint>, String> {
    let eval = evaluation_system(
        &vehicle_model::PlantParams::default(),
        w,
        Some(&wk().map_err(|e| e.to_string())?),
    )
    .map_err(|e| e.to_string())?;
    let head = |name: &str| {
        SIGNALS
            .iter()
            .position(|s| *s == name)
            .ok_or(format!("{name} not evaluated"))
    };
    let (h1, h2) = (head("head1.az")?, head("head2.az")?);
    let point = |k: usize| -> Result<TradeoffPoint, String> {
        let theta = 90.0 * k as f64 / (TRADEOFF_POINTS - 1) as f64;
        let (c, s) = (theta.to_radians().cos(), theta.to_radians().sin());
        let mut wt = *w;
        // exact zeros at the ends (cos 90° is 6e-17): that head is left out of z1
        wt.occupants_head1 = if k == TRADEOFF_POINTS - 1 { 0.0 } else { c };
        wt.occupants_head2 = if k == 0 { 0.0 } else { s };
        let (syn, _) = tune_synthesis(
            Design::Occupants,
            Kind::Sampled { dt },
            &wt,
            TARGET_RMS_FORCE_N,
            FORCE_REL_TOL,
            TuneStart::new(kw1_start),
            &mut |_| {},
        )
        .map_err(|e| format!("occupants trade-off at {theta:.1} degrees: {e}"))?;
        let lp = SampledLoop::new(&eval, &syn.implemented, dt).map_err(|e| e.to_string())?;
        let st = lp.stats(true).map_err(|e| e.to_string())?;
        let p = TradeoffPoint {
            angle_deg: theta,
            head1_weight: wt.occupants_head1,
            head2_weight: wt.occupants_head2,
            kw1: syn.kw1,
            rms_force_n: st.rms_force_n,
            head1_weighted_rms: st.weighted_rms[h1],
            head2_weighted_rms: st.weighted_rms[h2],
            spectral_radius: lp.spectral_radius().map_err(|e| e.to_string())?,
        };
        progress(&format!(
            "  occupants trade-off {theta:5.1} deg: K_w1 = {:.1}, head 1 {:.4}, head 2 {:.4} m/s2, {:.1} N",
            p.kw1, p.head1_weighted_rms, p.head2_weighted_rms, p.rms_force_n
        ));
        Ok(p)
    };
    run_all(TRADEOFF_POINTS, threads, &point, || {
        "occupants trade-off: a point was not computed".into()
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
