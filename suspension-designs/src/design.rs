//! One design end to end: synthesis at a given K_w1, the stationary statistics of its loop,
//! and the tuning of K_w1 to a target RMS force (paper §4.3).

use crate::analysis::{
    band_mean, continuous_stats, evaluation_system, sampled_spectral_radius, SampledLoop, Stats,
};
use crate::plant::{generalized_continuous, generalized_discrete_with_delay, Design, DESIGN_DELAY};
use crate::robustness::{
    corner_stats, dc_gain, delay_stats, grid_stability, CornerStats, DelayStats, GridStats, DELAYS,
};
use crate::weights::Weights;
use hinf::{balance_states, c2d_zoh, HinfError, HinfSolution, IterRecord, Options, StateSpace};
use serde::Serialize;
use vehicle_model::{PlantParams, Subject};

/// Continuous-time controller, or one for the sampled loop at a period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Kind {
    Continuous,
    Sampled { dt: f64 },
}

impl Kind {
    pub fn key(self) -> &'static str {
        match self {
            Kind::Continuous => "continuous",
            Kind::Sampled { .. } => "discrete",
        }
    }
}

/// The ISO 2631-1 Wk weighting as a state-space system.
pub fn wk() -> Result<StateSpace, HinfError> {
    let (a, b, c, d) = ride::iso2631::Weighting::Wk.state_space();
    StateSpace::new(a, b, c, d, None)
}

/// Everything a design records (weights, K_w1, γ_opt, γ, verified norm, order,
/// closed-loop poles, analytic RMS force).
#[derive(Debug, Clone, Serialize)]
pub struct DesignRecord {
    pub design: Design,
    pub kind: Kind,
    pub weights: Weights,
    pub kw1: f64,
    pub gamma_opt: f64,
    pub gamma: f64,
    /// ‖F_l(P, K)‖∞ recomputed from the closed loop (≤ γ·(1 + 1e-6)).
    pub closed_loop_norm: f64,
    pub peak_frequency_rad_s: f64,
    pub controller_order: usize,
    /// Continuous: largest real part of the poles of F_l(P, K) [1/s]; discrete: largest
    /// modulus.
    pub closed_loop_pole_bound: f64,
    /// The controller's own poles: largest real part (continuous) or modulus (discrete).
    /// H∞ central controllers may be open-loop unstable; then a broken measurement path makes
    /// the commanded forces grow without bound (use the FMU's force_limit on a rig).
    pub controller_pole_bound: f64,
    /// Spectral radius of the loop co-simulated at the sample period (discrete controller
    /// as is; a continuous controller discretized with zero-order hold at 1 ms).
    pub cosim_spectral_radius_1ms: f64,
    /// Stationary statistics on the ISO 8608 road of the evaluation plant (two passengers).
    pub stats: Stats,
    /// Mean one-sided PSD of head-1 vertical acceleration over 4–7 Hz [(m/s²)²/Hz]
    /// (sampled loop only).
    pub psd_head1_4_7hz: Option<f64>,
    /// Sampled loop only: Wk-weighted head-1 RMS with passenger 1 replaced by the subjects
    /// of Table 4 (nominal, subject1..3) [m/s²].
    pub robustness_head1_weighted_rms: Option<[f64; 4]>,
    /// The same with the subjects in seat 2 (passenger 1 nominal): head-2 Wk-weighted RMS
    /// (sampled loop) for passenger 2 = nominal, subject1..3 [m/s²].
    pub robustness_head2_weighted_rms: Option<[f64; 4]>,
    /// The controller's DC gain from each measurement (column) to each force (row)
    /// [N per m/s²] ([`crate::robustness::dc_gain`]).
    pub dc_gain_n_per_m_s2: Vec<Vec<f64>>,
    /// Sampled loop only: the loop at 0, 1 (nominal) and 2 samples of loop delay.
    pub loop_delays: Option<Vec<DelayStats>>,
    /// Sampled loop only: stability over [`crate::robustness::car_grid`] at each delay.
    pub car_grid: Option<Vec<GridStats>>,
    /// Sampled loop only: head-1 Wk RMS and RMS force at the 16 vehicle corners of the grid
    /// (nominal delay; None where unstable).
    pub car_corners: Option<Vec<CornerStats>>,
    pub synthesis_seconds: f64,
    /// The syntheses of the K_w1 tuning that produced this design (empty for a design at a
    /// fixed K_w1).
    pub tuning: Vec<TuningStep>,
    /// The controller on the raw measurements: what the FMU runs and the analysis closes
    /// the loop with ([`crate::plant::implemented_controller`]).
    #[serde(skip)]
    pub controller: StateSpace,
    /// The controller the synthesis returned for the generalized plant `plant` (its
    /// measurements are the filtered ones): `plant.lft(synthesized_controller)` is the loop
    /// whose norm is γ.
    #[serde(skip)]
    pub synthesized_controller: StateSpace,
    #[serde(skip)]
    pub plant: StateSpace,
    #[serde(skip)]
    pub iterations: Vec<IterRecord>,
}

/// The generalized plant of `design` for `kind` (balanced, as synthesized), the sampled one
/// with the design loop delay ([`DESIGN_DELAY`]).
pub fn generalized(
    design: Design,
    kind: Kind,
    w: &Weights,
    kw1: f64,
) -> Result<StateSpace, HinfError> {
    generalized_with_delay(design, kind, DESIGN_DELAY, w, kw1)
}

/// The generalized plant of `design` for `kind` (balanced, as synthesized); a sampled one
/// with `delay` samples of loop delay ([`generalized_discrete_with_delay`]). A continuous
/// plant has no loop delay: `delay` must be [`DESIGN_DELAY`] then.
pub fn generalized_with_delay(
    design: Design,
    kind: Kind,
    delay: usize,
    w: &Weights,
    kw1: f64,
) -> Result<StateSpace, HinfError> {
    let p = match kind {
        Kind::Continuous if delay != DESIGN_DELAY => {
            return Err(HinfError::InvalidArgument(format!(
                "a continuous design has no loop delay (asked for {delay} samples)"
            )))
        }
        Kind::Continuous => generalized_continuous(design, w, kw1)?,
        Kind::Sampled { dt } => generalized_discrete_with_delay(design, w, kw1, dt, delay)?,
    };
    // Balance here too: the plant's raw scaling (stiffness/mass entries ~1e5 times weight
    // gains ~1e4) makes even the bilinear map of the discrete plant look singular.
    Ok(balance_states(&p)?.0)
}

/// A synthesized design before its evaluation: the generalized plant at K_w1 and the
/// verified H∞ solution.
#[derive(Debug, Clone)]
pub struct Synthesized {
    pub design: Design,
    pub kind: Kind,
    pub kw1: f64,
    pub plant: StateSpace,
    pub solution: HinfSolution,
    /// The controller on the raw measurements ([`crate::plant::implemented_controller`]).
    pub implemented: StateSpace,
}

/// Synthesizes the controller of `design` at a fixed K_w1 (γ-iteration, verified closed
/// loop) for the design loop delay. `gamma_hint` is an estimate of γ_opt that shortens the γ
/// bracket (see [`hinf::Options::gamma_hint`]); it never changes the result beyond the
/// bisection tolerance.
pub fn synthesize_design(
    design: Design,
    kind: Kind,
    w: &Weights,
    kw1: f64,
    gamma_hint: Option<f64>,
) -> Result<Synthesized, HinfError> {
    synthesize_design_with_delay(design, kind, DESIGN_DELAY, w, kw1, gamma_hint)
}

/// [`synthesize_design`] for a loop with `delay` samples between the controller's reading
/// and the first step its command acts on ([`generalized_with_delay`]).
pub fn synthesize_design_with_delay(
    design: Design,
    kind: Kind,
    delay: usize,
    w: &Weights,
    kw1: f64,
    gamma_hint: Option<f64>,
) -> Result<Synthesized, HinfError> {
    synthesize_loop(design, kind, delay, w, kw1, gamma_hint, true)
}

/// [`synthesize_design_with_delay`], with the closed-loop verification of the synthesis
/// left to [`verify_design`] when `verify` is false (for candidates most of which are
/// rejected on other grounds).
pub fn synthesize_loop(
    design: Design,
    kind: Kind,
    delay: usize,
    w: &Weights,
    kw1: f64,
    gamma_hint: Option<f64>,
    verify: bool,
) -> Result<Synthesized, HinfError> {
    let plant = generalized_with_delay(design, kind, delay, w, kw1)?;
    let opts = Options {
        gamma_hint,
        verify,
        ..Options::default()
    };
    let solution = hinf::synthesize(&plant, 4, 4, &opts)?;
    let implemented = crate::plant::implemented_controller(&solution.controller, w, design)?;
    Ok(Synthesized {
        design,
        kind,
        kw1,
        plant,
        solution,
        implemented,
    })
}

/// Verifies a design synthesized by [`synthesize_loop`] without verification
/// ([`hinf::verify_solution`], certifying ‖F_l(P, K)‖∞ < γ(1 + 1e-6) by one level-set test
/// where it can, `hinf::Options::closed_loop_norm = false`: the solution's
/// `closed_loop_norm` is then NaN); the implemented controller is recomputed if the
/// verification had to raise γ. Returns whether it did (another controller).
pub fn verify_design(s: &mut Synthesized, w: &Weights) -> Result<bool, HinfError> {
    let gamma = s.solution.gamma;
    let opts = Options {
        closed_loop_norm: false,
        ..Options::default()
    };
    hinf::verify_solution(&s.plant, &mut s.solution, 4, 4, &opts)?;
    let changed = s.solution.gamma != gamma;
    if changed {
        s.implemented = crate::plant::implemented_controller(&s.solution.controller, w, s.design)?;
    }
    Ok(changed)
}

/// The analytic RMS force [N] of a synthesized design on the evaluation road (the quantity
/// K_w1 is tuned on). `eval` is [`evaluation_system`] without the Wk weighting (the force
/// does not depend on it, and the system is half the size).
pub fn rms_force(s: &Synthesized, eval: &StateSpace) -> Result<f64, HinfError> {
    let k = &s.implemented;
    Ok(match s.kind {
        Kind::Continuous => continuous_stats(eval, k, false)?.rms_force_n,
        Kind::Sampled { dt } => SampledLoop::new(eval, k, dt)?.stats(false)?.rms_force_n,
    })
}

/// Evaluates a synthesized design: closed-loop poles, the co-simulated loop at 1 ms, the
/// stationary statistics with ISO 2631-1 weighting, and (sampled loop) the head-1 PSD band
/// mean and the subjects of Table 4.
pub fn evaluate(s: Synthesized, w: &Weights) -> Result<DesignRecord, HinfError> {
    let Synthesized {
        design,
        kind,
        kw1,
        plant,
        solution: sol,
        implemented,
    } = s;
    let eval = evaluation_system(&PlantParams::default(), w, Some(&wk()?))?;
    let cl = plant.lft(&sol.controller, 4, 4)?;
    let mut psd = None;
    let mut robust = None;
    let mut robust2 = None;
    let mut delays = None;
    let mut grid = None;
    let mut corners = None;
    let (bound, stats, rho) = match kind {
        Kind::Continuous => {
            let b = hinf::linalg::spectral_abscissa(&cl.a)?;
            let st = continuous_stats(&eval, &implemented, true)?;
            let rho = sampled_spectral_radius(&eval, &c2d_zoh(&implemented, 1e-3)?, 1e-3)?;
            (b, st, rho)
        }
        Kind::Sampled { dt } => {
            let b = hinf::linalg::spectral_radius(&cl.a)?;
            let lp = SampledLoop::new(&eval, &implemented, dt)?;
            let st = lp.stats(true)?;
            let rho = lp.spectral_radius()?;
            psd = Some(band_mean(&lp, 3, 4.0, 7.0)?);
            // Wk-weighted RMS of the head `row` of SIGNALS with each subject in `seat`
            let subjects = |seat: usize, row: usize| -> Result<[f64; 4], HinfError> {
                let mut r = [0.0; 4];
                for (ri, s) in r.iter_mut().zip(Subject::ALL) {
                    let mut p = PlantParams::default();
                    p.seats[seat].passenger = s.passenger();
                    let ev = evaluation_system(&p, w, Some(&wk()?))?;
                    *ri = SampledLoop::new(&ev, &implemented, dt)?
                        .stats(true)?
                        .weighted_rms[row];
                }
                Ok(r)
            };
            robust = Some(subjects(0, 3)?);
            robust2 = Some(subjects(1, 6)?);
            delays = Some(delay_stats(&eval, &implemented, dt, &DELAYS)?);
            grid = Some(grid_stability(w, &implemented, dt, &DELAYS)?);
            corners = Some(corner_stats(w, &wk()?, &implemented, dt)?);
            (b, st, rho)
        }
    };
    Ok(DesignRecord {
        design,
        kind,
        weights: *w,
        kw1,
        gamma_opt: sol.gamma_opt,
        gamma: sol.gamma,
        closed_loop_norm: sol.closed_loop_norm,
        peak_frequency_rad_s: sol.peak_frequency,
        controller_order: implemented.nstates(),
        closed_loop_pole_bound: bound,
        controller_pole_bound: match kind {
            Kind::Continuous => hinf::linalg::spectral_abscissa(&implemented.a)?,
            Kind::Sampled { .. } => hinf::linalg::spectral_radius(&implemented.a)?,
        },
        cosim_spectral_radius_1ms: rho,
        stats,
        psd_head1_4_7hz: psd,
        robustness_head1_weighted_rms: robust,
        robustness_head2_weighted_rms: robust2,
        dc_gain_n_per_m_s2: {
            let g = dc_gain(&implemented)?;
            g.row_iter().map(|r| r.iter().copied().collect()).collect()
        },
        loop_delays: delays,
        car_grid: grid,
        car_corners: corners,
        synthesis_seconds: sol.elapsed.as_secs_f64(),
        tuning: vec![],
        controller: implemented,
        synthesized_controller: sol.controller,
        plant,
        iterations: sol.iterations,
    })
}

/// Synthesizes at a fixed K_w1 and evaluates the loop.
pub fn design_at(
    design: Design,
    kind: Kind,
    w: &Weights,
    kw1: f64,
) -> Result<DesignRecord, HinfError> {
    evaluate(synthesize_design(design, kind, w, kw1, None)?, w)
}

/// One synthesis of a K_w1 tuning.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TuningStep {
    pub kw1: f64,
    pub gamma_opt: f64,
    pub rms_force_n: f64,
    /// Number of γ tests of this synthesis.
    pub gamma_tests: usize,
}

/// Where a K_w1 tuning starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TuneStart {
    /// First K_w1 tried.
    pub kw1: f64,
    /// Expected slope d ln F / d ln K_w1 for the first step (any positive value works; a
    /// good one saves syntheses).
    pub slope: f64,
    /// Expected γ_opt / K_w1 for the first synthesis (γ bracket hint), if known.
    pub gamma_per_kw1: Option<f64>,
}

impl TuneStart {
    /// A start without prior knowledge: K_w1 = `kw1`, slope 0.3 (typical of these plants
    /// near 1000 N; the log-log curve is flatter below and steeper above).
    pub fn new(kw1: f64) -> Self {
        TuneStart {
            kw1,
            slope: 0.3,
            gamma_per_kw1: None,
        }
    }

    /// Start at the K_w1 of a tuned record (for instance the continuous design, for the
    /// sampled one), with the local slope and γ_opt/K_w1 ratio its tuning measured.
    pub fn from_record(r: &DesignRecord) -> Self {
        let mut st = TuneStart::new(r.kw1);
        st.gamma_per_kw1 = Some(r.gamma_opt / r.kw1);
        if let [.., p, q] = r.tuning.as_slice() {
            let s = (q.rms_force_n / p.rms_force_n).ln() / (q.kw1 / p.kw1).ln();
            if s.is_finite() && s > 0.0 {
                st.slope = s;
            }
        }
        st
    }
}

/// Tunes K_w1 so that the analytic RMS force is `target` [N] within `rel_tol` (paper §4.3:
/// equal actuator effort for every design).
///
/// # Method
/// Root of f(x) = ln(F(e^x)/target), x = ln K_w1 (F grows with K_w1): secant steps on the
/// two latest points (the first step with `start.slope`), each step limited to a factor 3
/// in K_w1 and slopes clamped to [0.05, 3]; once the root is bracketed, a step that leaves
/// the bracket is replaced by the regula falsi point of the bracket (bisection if that
/// repeats). During the search only the RMS force is evaluated (the Wk-free evaluation
/// system); the full evaluation ([`evaluate`]) runs once, on the accepted design. Each
/// synthesis gets a γ hint from the previous γ_opt/K_w1 ratio. `progress` receives one line
/// per synthesis.
///
/// # Errors
/// [`HinfError::InvalidArgument`] if K_w1 leaves [1e-3·start, 1e6·start] without reaching
/// the target or `target`/`rel_tol`/`start` are not positive and finite;
/// [`HinfError::NoConvergence`] after 30 syntheses; synthesis errors.
pub fn tune(
    design: Design,
    kind: Kind,
    w: &Weights,
    target: f64,
    rel_tol: f64,
    start: TuneStart,
    progress: &mut dyn FnMut(&str),
) -> Result<DesignRecord, HinfError> {
    let (s, steps) = tune_synthesis(design, kind, w, target, rel_tol, start, progress)?;
    let mut r = evaluate(s, w)?;
    r.tuning = steps;
    Ok(r)
}

/// The K_w1 search of [`tune`] without the evaluation: the synthesis whose RMS force is within
/// `rel_tol` of `target`, and the steps that led to it.
pub fn tune_synthesis(
    design: Design,
    kind: Kind,
    w: &Weights,
    target: f64,
    rel_tol: f64,
    start: TuneStart,
    progress: &mut dyn FnMut(&str),
) -> Result<(Synthesized, Vec<TuningStep>), HinfError> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(positive(target) && positive(rel_tol) && positive(start.kw1) && positive(start.slope)) {
        return Err(HinfError::InvalidArgument(format!(
            "tune: target {target}, rel_tol {rel_tol}, start K_w1 {} and slope {} must be positive and finite",
            start.kw1, start.slope
        )));
    }
    let eval_sys = evaluation_system(&PlantParams::default(), w, None)?;
    let mut ratio = start.gamma_per_kw1;
    let mut steps: Vec<TuningStep> = vec![];
    let mut run = |k: f64, ratio: Option<f64>, steps: &mut Vec<TuningStep>| {
        let s = synthesize_design(design, kind, w, k, ratio.map(|r| r * k))?;
        let f = rms_force(&s, &eval_sys)?;
        progress(&format!(
            "  {:<12} {:<10} K_w1 = {:>10.3}  γ_opt = {:>9.3}  RMS force = {:>7.1} N  ({} γ tests)",
            design.key(),
            kind.key(),
            k,
            s.solution.gamma_opt,
            f,
            s.solution.iterations.len()
        ));
        steps.push(TuningStep {
            kw1: k,
            gamma_opt: s.solution.gamma_opt,
            rms_force_n: f,
            gamma_tests: s.solution.iterations.len(),
        });
        Ok::<_, HinfError>((s, (f / target).ln()))
    };
    let (x_min, x_max) = ((start.kw1 * 1e-3).ln(), (start.kw1 * 1e6).ln());
    let max_step = 3f64.ln();
    // (x, f) of every synthesis; lo/hi: the bracket (largest x with f < 0, smallest with f > 0)
    let mut pts: Vec<(f64, f64)> = vec![];
    let mut x = start.kw1.ln();
    let mut last_bracket_side = 0i32;
    for _ in 0..30 {
        let (s, f) = run(x.exp(), ratio, &mut steps)?;
        ratio = Some(s.solution.gamma_opt / s.kw1);
        if f.abs() <= rel_tol {
            return Ok((s, steps));
        }
        pts.push((x, f));
        let slope = match pts.as_slice() {
            [.., (x0, f0), (x1, f1)] if x1 != x0 => (f1 - f0) / (x1 - x0),
            _ => start.slope,
        };
        let slope = if slope.is_finite() {
            slope.clamp(0.05, 3.0)
        } else {
            start.slope
        };
        let mut xn = x - (f / slope).clamp(-max_step, max_step);
        let lo = pts
            .iter()
            .filter(|p| p.1 < 0.0)
            .max_by(|a, b| a.0.total_cmp(&b.0));
        let hi = pts
            .iter()
            .filter(|p| p.1 > 0.0)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let (Some(&(xl, fl)), Some(&(xh, fh))) = (lo, hi) {
            if xl < xh {
                let margin = 0.02 * (xh - xl);
                if !(xn > xl + margin && xn < xh - margin) {
                    let side = if xn <= xl + margin { -1 } else { 1 };
                    xn = if side == last_bracket_side {
                        0.5 * (xl + xh)
                    } else {
                        xl - fl * (xh - xl) / (fh - fl)
                    };
                    last_bracket_side = side;
                } else {
                    last_bracket_side = 0;
                }
            }
        }
        if !(xn > x_min && xn < x_max) {
            return Err(HinfError::InvalidArgument(format!(
                "cannot reach an RMS force of {target} N by K_w1 (last K_w1 = {:.4e}, RMS force {:.1} N)",
                x.exp(),
                target * f.exp()
            )));
        }
        x = xn;
    }
    Err(HinfError::NoConvergence(format!(
        "K_w1 tuning to {target} N did not converge in 30 syntheses"
    )))
}

/// Analytic statistics of the passive car (F = 0) on the evaluation road, at the sample
/// instants of period `dt`, with the head-1 4–7 Hz PSD band mean and the subjects.
pub fn passive(w: &Weights, dt: f64) -> Result<(Stats, f64, [f64; 4]), HinfError> {
    let zero = StateSpace::new(
        nalgebra::DMatrix::zeros(1, 1),
        nalgebra::DMatrix::zeros(1, 4),
        nalgebra::DMatrix::zeros(4, 1),
        nalgebra::DMatrix::zeros(4, 4),
        Some(dt),
    )?;
    let eval = evaluation_system(&PlantParams::default(), w, Some(&wk()?))?;
    let lp = SampledLoop::new(&eval, &zero, dt)?;
    let psd = band_mean(&lp, 3, 4.0, 7.0)?;
    let mut r = [0.0; 4];
    for (i, s) in Subject::ALL.iter().enumerate() {
        let mut p = PlantParams::default();
        p.seats[0].passenger = s.passenger();
        let ev = evaluation_system(&p, w, Some(&wk()?))?;
        r[i] = SampledLoop::new(&ev, &zero, dt)?.stats(true)?.weighted_rms[3];
    }
    Ok((lp.stats(true)?, psd, r))
}
