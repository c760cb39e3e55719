//! One design end to end: synthesis at a given K_w1, the stationary statistics of its loop,
//! and the tuning of K_w1 to a target RMS force (paper §4.3).

use crate::analysis::{
    band_mean, continuous_stats, evaluation_system, sampled_spectral_radius, SampledLoop,
    SampledPlant, Stats,
};
use crate::parallel::run_all;
use crate::plant::{generalized_continuous, generalized_discrete_with_delay, DESIGN_DELAY};
use crate::robustness::{
    car_grid, dc_gain, grid_from_radii, loop_radii, CornerStats, DelayStats, GridStats, CORNERS,
    DELAYS,
};
use crate::weights::{Design, Weights};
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
    let opts = Options {
        gamma_hint,
        ..Options::default()
    };
    synthesize_loop(design, kind, delay, w, kw1, &opts)
}

/// [`synthesize_design_with_delay`] with the synthesis options `opts` (`hinf::Options`):
/// for candidates most of which are rejected on other grounds, `verify: false` leaves the
/// closed-loop verification and the test of γ_opt that ends a search from the Parrott bound
/// to [`verify_design`]; a neighbouring problem's γ_opt, `gamma_lower` and Cayley parameters
/// go in `gamma_hint`, `gamma_floor` and `cayley`.
pub fn synthesize_loop(
    design: Design,
    kind: Kind,
    delay: usize,
    w: &Weights,
    kw1: f64,
    opts: &Options,
) -> Result<Synthesized, HinfError> {
    let plant = generalized_with_delay(design, kind, delay, w, kw1)?;
    let solution = hinf::synthesize(&plant, 4, 4, opts)?;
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

/// Verifies a design synthesized by [`synthesize_loop`] without verification: the test of
/// γ_opt it left ([`confirm_design`]) and the closed loop ([`verify_design_loop`], with the
/// closed-loop norm computed if `norm`). Returns whether the controller changed.
pub fn verify_design(s: &mut Synthesized, w: &Weights, norm: bool) -> Result<bool, HinfError> {
    let confirmed = confirm_design(s, w)?;
    Ok(verify_design_loop(s, w, norm)? || confirmed)
}

/// The test of γ_opt that [`synthesize_loop`] without verification left
/// ([`hinf::confirm_gamma_opt`]); the implemented controller is recomputed if the search had
/// to be redone. Returns whether it was (another controller).
pub fn confirm_design(s: &mut Synthesized, w: &Weights) -> Result<bool, HinfError> {
    let changed = hinf::confirm_gamma_opt(&s.plant, &mut s.solution, 4, 4, &Options::default())?;
    reimplement_if(s, w, changed)
}

/// Recomputes the implemented controller of `s` from its solution if `changed`; returns
/// `changed`.
fn reimplement_if(s: &mut Synthesized, w: &Weights, changed: bool) -> Result<bool, HinfError> {
    if changed {
        s.implemented = crate::plant::implemented_controller(&s.solution.controller, w, s.design)?;
    }
    Ok(changed)
}

/// The closed-loop verification of a design synthesized by [`synthesize_loop`] without
/// verification ([`hinf::verify_closed_loop`]: with `norm` the closed-loop norm computed as
/// in a verified synthesis, else ‖F_l(P, K)‖∞ < γ(1 + 1e-6) certified by one level-set test
/// where it can, `hinf::Options::closed_loop_norm = false`, and the solution's
/// `closed_loop_norm` NaN then); the implemented controller is recomputed if the
/// verification had to raise γ. Returns whether it did (another controller).
pub fn verify_design_loop(s: &mut Synthesized, w: &Weights, norm: bool) -> Result<bool, HinfError> {
    let gamma = s.solution.gamma;
    let opts = Options {
        closed_loop_norm: norm,
        ..Options::default()
    };
    hinf::verify_closed_loop(&s.plant, &mut s.solution, 4, 4, &opts)?;
    let changed = s.solution.gamma != gamma;
    reimplement_if(s, w, changed)
}

/// The analytic RMS force [N] of a synthesized design on the evaluation road (the quantity
/// K_w1 is tuned on). `eval` is [`evaluation_system`] without the Wk weighting (the force
/// does not depend on it, and the system is half the size).
pub fn rms_force(s: &Synthesized, eval: &StateSpace) -> Result<f64, HinfError> {
    let k = &s.implemented;
    Ok(match s.kind {
        Kind::Continuous => continuous_stats(eval, k, false)?.rms_force_n,
        Kind::Sampled { dt } => sampled_rms_force(&SampledPlant::new(eval, dt)?, k)?,
    })
}

/// The RMS force of the sampled loop of `k` on `plant` at the design delay.
fn sampled_rms_force(plant: &SampledPlant, k: &StateSpace) -> Result<f64, HinfError> {
    Ok(SampledLoop::close(plant, k, DESIGN_DELAY)?
        .stats(false)?
        .rms_force_n)
}

/// The sampled evaluation plants of [`evaluate_with`] for one weight set and sample period:
/// the nominal car and the Table 4 subjects in either front seat (with the Wk weighting),
/// the [`CORNERS`] vehicle corners (with Wk) and the cars of [`car_grid`] (dynamics only).
/// They do not depend on the controller, so one set serves every design evaluated with
/// these weights at this period; building them (two matrix exponentials per car) costs about
/// as much as the evaluation of one loop.
#[derive(Debug, Clone)]
pub struct EvaluationPlants {
    weights: Weights,
    dt: f64,
    /// Distinct sampled plants; the fields below index into it.
    plants: Vec<SampledPlant>,
    nominal: usize,
    /// `subjects[seat][i]`: [`Subject::ALL`]`[i]` in front seat `seat`.
    subjects: [[usize; 4]; 2],
    /// The first [`CORNERS`] cars of [`car_grid`].
    corners: Vec<(String, usize)>,
    /// Every car of [`car_grid`], dynamics only, with the index of the same car with Wk if
    /// it is one of the nominal, subject or corner plants.
    grid: Vec<(String, usize, Option<usize>)>,
    /// Spectral radius of the sampled Wk filters, `max exp(Re λ·dt)` over their poles: a
    /// loop with Wk has the eigenvalues of the loop without them and these poles.
    wk_radius: f64,
}

impl EvaluationPlants {
    /// Samples every evaluation plant at `dt` on up to `threads` threads.
    ///
    /// # Errors
    /// A plant that cannot be built or sampled (invalid weights or period).
    pub fn new(w: &Weights, dt: f64, threads: usize) -> Result<Self, HinfError> {
        // (car, with Wk and noise covariance); equal entries are sampled once
        let mut specs: Vec<(PlantParams, bool)> = vec![];
        let mut index = |p: PlantParams, full: bool| -> usize {
            specs
                .iter()
                .position(|s| *s == (p, full))
                .unwrap_or_else(|| {
                    specs.push((p, full));
                    specs.len() - 1
                })
        };
        let nominal = index(PlantParams::default(), true);
        let mut subjects = [[0usize; 4]; 2];
        for (seat, row) in subjects.iter_mut().enumerate() {
            for (slot, subj) in row.iter_mut().zip(Subject::ALL) {
                let mut p = PlantParams::default();
                p.seats[seat].passenger = subj.passenger();
                *slot = index(p, true);
            }
        }
        let cars = car_grid();
        let corners = cars
            .iter()
            .take(CORNERS)
            .map(|c| (c.name.clone(), index(c.params, true)))
            .collect();
        let grid: Vec<(String, usize, PlantParams)> = cars
            .iter()
            .map(|c| (c.name.clone(), index(c.params, false), c.params))
            .collect();
        let grid = grid
            .into_iter()
            .map(|(name, i, p)| (name, i, specs.iter().position(|s| *s == (p, true))))
            .collect();
        let wk = wk()?;
        let wk_radius = hinf::decomp::eigvals(&wk.a)?
            .iter()
            .map(|z| (z.re * dt).exp())
            .fold(0.0, f64::max);
        let plants = run_all(
            specs.len(),
            threads,
            &|i| {
                let (p, full) = &specs[i];
                if *full {
                    SampledPlant::new(&evaluation_system(p, w, Some(&wk))?, dt)
                } else {
                    SampledPlant::dynamics(&evaluation_system(p, w, None)?, dt)
                }
            },
            || {
                HinfError::InvalidArgument(
                    "evaluation plants: a plant was not sampled (worker thread failed)".into(),
                )
            },
        )?;
        Ok(EvaluationPlants {
            weights: *w,
            dt,
            plants,
            nominal,
            subjects,
            corners,
            grid,
            wk_radius,
        })
    }

    /// The nominal car with the Wk weighting, sampled.
    pub fn nominal(&self) -> &SampledPlant {
        &self.plants[self.nominal]
    }

    /// The weights the plants were built with.
    pub fn weights(&self) -> &Weights {
        &self.weights
    }

    /// The sample period [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }
}

/// Evaluates a synthesized design: closed-loop poles, the co-simulated loop at 1 ms, the
/// stationary statistics with ISO 2631-1 weighting, and (sampled loop) the head-1 PSD band
/// mean and the subjects of Table 4.
pub fn evaluate(s: Synthesized, w: &Weights) -> Result<DesignRecord, HinfError> {
    match s.kind {
        Kind::Sampled { dt } => {
            let plants = EvaluationPlants::new(w, dt, 1)?;
            evaluate_with(s, &plants, 1)
        }
        Kind::Continuous => evaluate_continuous(s, w),
    }
}

/// [`evaluate`] of a sampled design with evaluation plants sampled already (their weights and
/// period must be the design's), its loops on up to `threads` threads. A continuous design is
/// evaluated as by [`evaluate`] with the plants' weights.
///
/// # Errors
/// [`HinfError::InvalidArgument`] if the plants were sampled at another period; the errors of
/// [`evaluate`].
pub fn evaluate_with(
    s: Synthesized,
    plants: &EvaluationPlants,
    threads: usize,
) -> Result<DesignRecord, HinfError> {
    let w = &plants.weights;
    let Kind::Sampled { dt } = s.kind else {
        return evaluate_continuous(s, w);
    };
    if dt != plants.dt {
        return Err(HinfError::InvalidArgument(format!(
            "evaluate_with: the design is sampled at {dt} s, the evaluation plants at {} s",
            plants.dt
        )));
    }
    let k = &s.implemented;
    // every distinct loop with statistics once, as (plant, delay)
    let mut loops: Vec<(usize, usize)> = vec![];
    let mut job = |plant: usize, delay: usize| -> usize {
        loops
            .iter()
            .position(|&l| l == (plant, delay))
            .unwrap_or_else(|| {
                loops.push((plant, delay));
                loops.len() - 1
            })
    };
    let nominal = job(plants.nominal, DESIGN_DELAY);
    let subjects = plants.subjects.map(|row| row.map(|p| job(p, DESIGN_DELAY)));
    let delays: Vec<usize> = DELAYS.iter().map(|&d| job(plants.nominal, d)).collect();
    let corners: Vec<usize> = plants
        .corners
        .iter()
        .map(|(_, p)| job(*p, DESIGN_DELAY))
        .collect();
    let not_evaluated = || {
        HinfError::InvalidArgument(
            "evaluation: a loop was not evaluated (worker thread failed)".into(),
        )
    };
    let out = run_all(
        loops.len(),
        threads,
        &|i| {
            let (p, d) = loops[i];
            SampledLoop::close(&plants.plants[p], k, d)?.radius_and_stats(true)
        },
        not_evaluated,
    )?;
    // The grid's radii at every delay, dynamics only. A car with a statistics loop at the
    // design delay has its radius there when it exceeds the Wk filters' (the loop with Wk
    // has both loops' eigenvalues).
    let known: Vec<Option<f64>> = plants
        .grid
        .iter()
        .map(|&(_, _, with_wk)| {
            let j = loops
                .iter()
                .position(|&l| Some(l) == with_wk.map(|p| (p, DESIGN_DELAY)))?;
            let rho = out[j].0;
            (rho > plants.wk_radius * (1.0 + 1e-9)).then_some(rho)
        })
        .collect();
    let radii = run_all(
        plants.grid.len(),
        threads,
        &|i| {
            let plant = &plants.plants[plants.grid[i].1];
            match known[i] {
                None => loop_radii(plant, k, &DELAYS),
                Some(rho) => {
                    let rest: Vec<usize> =
                        DELAYS.into_iter().filter(|&d| d != DESIGN_DELAY).collect();
                    let mut r = loop_radii(plant, k, &rest)?.into_iter();
                    Ok(DELAYS
                        .iter()
                        .map(|&d| {
                            if d == DESIGN_DELAY {
                                rho
                            } else {
                                r.next().unwrap_or(f64::NAN)
                            }
                        })
                        .collect())
                }
            }
        },
        not_evaluated,
    )?;
    let stats = |i: usize| -> (f64, Option<&Stats>) { (out[i].0, out[i].1.as_ref()) };
    let (rho, nominal_stats) = stats(nominal);
    let Some(nominal_stats) = nominal_stats.cloned() else {
        return Err(HinfError::Unstable(format!(
            "the sampled loop has spectral radius {rho}: no stationary statistics"
        )));
    };
    // Wk-weighted RMS of the head `row` of SIGNALS with each subject in a seat
    let subject_rms = |seat: usize, row: usize| -> Result<[f64; 4], HinfError> {
        let mut r = [0.0; 4];
        for (ri, &j) in r.iter_mut().zip(&subjects[seat]) {
            let (rho, st) = stats(j);
            *ri = st
                .ok_or_else(|| {
                    HinfError::Unstable(format!(
                        "the loop with a Table 4 subject in seat {} has spectral radius {rho}",
                        seat + 1
                    ))
                })?
                .weighted_rms[row];
        }
        Ok(r)
    };
    let robust = subject_rms(0, 3)?;
    let robust2 = subject_rms(1, 6)?;
    let delay_records = DELAYS
        .iter()
        .zip(&delays)
        .map(|(&d, &j)| {
            let (rho, st) = stats(j);
            DelayStats::from_loop(d, rho, st)
        })
        .collect();
    let corner_records = plants
        .corners
        .iter()
        .zip(&corners)
        .map(|((name, _), &j)| {
            let (rho, st) = stats(j);
            CornerStats::from_loop(name, rho, st)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let names: Vec<&str> = plants.grid.iter().map(|(n, _, _)| n.as_str()).collect();
    let grid = grid_from_radii(&names, &radii, &DELAYS);
    let lp = SampledLoop::close(plants.nominal(), k, DESIGN_DELAY)?;
    let psd = band_mean(&lp, 3, 4.0, 7.0)?;
    let bound = hinf::linalg::spectral_radius(&s.plant.lft(&s.solution.controller, 4, 4)?.a)?;
    let mut r = record(s, w, bound, nominal_stats, rho)?;
    r.psd_head1_4_7hz = Some(psd);
    r.robustness_head1_weighted_rms = Some(robust);
    r.robustness_head2_weighted_rms = Some(robust2);
    r.loop_delays = Some(delay_records);
    r.car_grid = Some(grid);
    r.car_corners = Some(corner_records);
    Ok(r)
}

/// [`evaluate`] of a continuous design.
fn evaluate_continuous(s: Synthesized, w: &Weights) -> Result<DesignRecord, HinfError> {
    let eval = evaluation_system(&PlantParams::default(), w, Some(&wk()?))?;
    let bound = hinf::linalg::spectral_abscissa(&s.plant.lft(&s.solution.controller, 4, 4)?.a)?;
    let st = continuous_stats(&eval, &s.implemented, true)?;
    let rho = sampled_spectral_radius(&eval, &c2d_zoh(&s.implemented, 1e-3)?, 1e-3)?;
    record(s, w, bound, st, rho)
}

/// The record of a design with its loop's pole bound, nominal statistics and co-simulated
/// spectral radius; the sampled loop's robustness fields empty.
fn record(
    s: Synthesized,
    w: &Weights,
    bound: f64,
    stats: Stats,
    rho: f64,
) -> Result<DesignRecord, HinfError> {
    let Synthesized {
        design,
        kind,
        kw1,
        plant,
        solution: sol,
        implemented,
    } = s;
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
        psd_head1_4_7hz: None,
        robustness_head1_weighted_rms: None,
        robustness_head2_weighted_rms: None,
        dc_gain_n_per_m_s2: {
            let g = dc_gain(&implemented)?;
            g.row_iter().map(|r| r.iter().copied().collect()).collect()
        },
        loop_delays: None,
        car_grid: None,
        car_corners: None,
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

    /// Start at K_w1 = `kw1` of a tuning that ended with γ_opt = `gamma_opt` after `steps`
    /// (for instance the continuous design's, for the sampled one): the local slope from its
    /// last two steps and its γ_opt/K_w1 ratio.
    pub fn from_tuning(kw1: f64, gamma_opt: f64, steps: &[TuningStep]) -> Self {
        let mut st = TuneStart::new(kw1);
        st.gamma_per_kw1 = Some(gamma_opt / kw1);
        if let [.., p, q] = steps {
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
/// system); the full evaluation ([`evaluate`], [`evaluate_with`]) runs on the synthesis
/// returned, which comes with the steps that led to it. Each synthesis gets a γ hint from
/// the previous γ_opt/K_w1 ratio and runs without the closed-loop verification and with
/// its last γ test deferred (`hinf::Options::verify = false`); the one within the tolerance
/// is verified with its closed-loop norm ([`verify_design`]), and if that changes its
/// controller, its force is computed again and the search goes on while it is outside the
/// tolerance. `progress` receives one line per synthesis.
///
/// # Errors
/// [`HinfError::InvalidArgument`] if K_w1 leaves [1e-3·start, 1e6·start] without reaching
/// the target or `target`/`rel_tol`/`start` are not positive and finite;
/// [`HinfError::NoConvergence`] after 30 syntheses; synthesis errors.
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
    // sampled once for every step of a sampled tuning
    let sampled = match kind {
        Kind::Sampled { dt } => Some(SampledPlant::new(&eval_sys, dt)?),
        Kind::Continuous => None,
    };
    let mut ratio = start.gamma_per_kw1;
    let mut steps: Vec<TuningStep> = vec![];
    let force = |s: &Synthesized| match &sampled {
        Some(p) => sampled_rms_force(p, &s.implemented),
        None => rms_force(s, &eval_sys),
    };
    // each step's synthesis without the verification (`hinf::Options::verify`), which runs
    // on the one within the tolerance
    let mut run = |k: f64, ratio: Option<f64>, steps: &mut Vec<TuningStep>| {
        let opts = Options {
            gamma_hint: ratio.map(|r| r * k),
            verify: false,
            ..Options::default()
        };
        let s = synthesize_loop(design, kind, DESIGN_DELAY, w, k, &opts)?;
        let f = force(&s)?;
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
        let (mut s, mut f) = run(x.exp(), ratio, &mut steps)?;
        ratio = Some(s.solution.gamma_opt / s.kw1);
        if f.abs() <= rel_tol {
            // verified; a controller changed by it (the deferred γ test infeasible, or γ
            // raised) has its force computed again, and the tuning goes on if that is off
            if verify_design(&mut s, w, true)? {
                f = (force(&s)? / target).ln();
                if let Some(last) = steps.last_mut() {
                    last.gamma_opt = s.solution.gamma_opt;
                    last.rms_force_n = target * f.exp();
                    last.gamma_tests = s.solution.iterations.len();
                }
            }
            if f.abs() <= rel_tol {
                return Ok((s, steps));
            }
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
