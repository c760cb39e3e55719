//! Controllers synthesized for a loop other than the shipped designs' (another sample period
//! or loop delay, as the controller FMU does at initialization) and checked on the nominal car
//! at the loop delays beside their own: the search for the smallest sensor-noise weight whose
//! controller is stable at all of them.

use crate::analysis::{evaluation_system, SampledLoop, SampledPlant};
use crate::design::{
    confirm_design, synthesize_loop, verify_design, verify_design_loop, Kind, Synthesized,
};
use crate::parallel::{join, run_each};
use crate::robustness::loop_radii;
use crate::weights::{Design, Weights};
use hinf::{HinfError, StateSpace};
use vehicle_model::PlantParams;

/// The sensor-noise weight factors [`synthesize_checked`] tries, in order: the design's own
/// weight, then up to 30 times it (more noise, lower gain, more delay margin). Measured at the
/// shipped K_w1 (`cargo run --release -p suspension-designs --example period_designs -- 2 5 10`,
/// spectral radius at delays 0, 1, 2, RMS force and head-1 Wk RMS at delay 1; 2-vCPU AMD EPYC
/// VM): at 2 ms every design is stable at delays 0–2 with 2×; at 5 ms Seat and CoG need 10×
/// (537 and 600 N, head-1 0.61 and 0.76 m/s²) and Passenger 30× (189 N, 0.87); at 10 ms Seat
/// and CoG 10×, Passenger 30×. A sample of 5–10 ms is that much delay: robustness to one
/// sample more or less costs nearly all the performance there, which a master that states its
/// delay (the FMU's `loop_delay`) does not pay.
pub const NOISE_SCALES: [f64; 5] = [1.0, 2.0, 3.0, 10.0, 30.0];

/// A controller synthesized for a loop and checked at the delays beside its own.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The synthesis: its generalized plant, H∞ solution and implemented controller.
    pub synthesized: Synthesized,
    /// The factor on the design's sensor-noise weight it was synthesized with.
    pub noise_scale: f64,
    /// Spectral radius of its sampled loop on the nominal car at each checked delay.
    pub radii: Vec<(usize, f64)>,
    /// Stationary RMS force [N] on the evaluation road in the loop it was synthesized for.
    pub rms_force_n: f64,
}

impl Checked {
    /// Stable at every checked delay.
    pub fn stable(&self) -> bool {
        self.radii.iter().all(|(_, r)| *r < 1.0)
    }
}

/// What [`synthesize_checked`] synthesizes, what it checks, and where its search starts.
///
/// [`CheckedRequest::new`] fills in the search's defaults; the FMU's request sets the rest
/// with struct update syntax (`CheckedRequest { gamma_hint, ..CheckedRequest::new(..) }`).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedRequest {
    /// The design whose controller is synthesized.
    pub design: Design,
    /// Sample period of the loop [s].
    pub dt: f64,
    /// Samples of loop delay the controller is synthesized for (the generalized plant of
    /// [`crate::plant::generalized_discrete_with_delay`]); its loop must be stable.
    pub delay: usize,
    /// The weights of the generalized plant; each candidate has the design's sensor-noise
    /// weight times one of `scales`.
    pub weights: Weights,
    /// K_w1 of every candidate.
    pub kw1: f64,
    /// An estimate of γ_opt for the opening round (as in [`crate::design::synthesize_design`],
    /// `hinf::Options::gamma_hint`); later rounds are hinted from the scale below.
    pub gamma_hint: Option<f64>,
    /// The loop delays [samples] at which each candidate's loop on the nominal car must be
    /// stable.
    pub check: Vec<usize>,
    /// Factors on the design's sensor-noise weight, ascending.
    pub scales: Vec<f64>,
    /// The index into `scales` of the guess the search opens with beside the first scale
    /// (0: the plain ascending search).
    pub start: usize,
    /// Threads for a round's two syntheses and for the settled scale's verification beside
    /// its test of γ_opt; the result does not depend on it.
    pub threads: usize,
}

impl CheckedRequest {
    /// `design` with the weights `weights` at `kw1` for the loop at period `dt` with `delay`
    /// samples of loop delay, checked at [`delays_beside`]`(delay)`, over every one of
    /// [`NOISE_SCALES`] from the first (`start` 0), without a γ hint, on one thread.
    pub fn new(design: Design, weights: Weights, kw1: f64, dt: f64, delay: usize) -> Self {
        CheckedRequest {
            design,
            dt,
            delay,
            weights,
            kw1,
            gamma_hint: None,
            check: delays_beside(delay),
            scales: NOISE_SCALES.to_vec(),
            start: 0,
            threads: 1,
        }
    }

    /// The weights of the candidate with the sensor-noise weight times `scale`.
    fn weights_at(&self, scale: f64) -> Weights {
        self.weights.with_sensor_noise_scaled(self.design, scale)
    }
}

/// The loop delays [samples] a controller synthesized for `delay` is checked at by default:
/// the one below (none below 0), its own and the one above (0, 1, 2 for the design delay of
/// one sample, the check the shipped designs' records carry).
pub fn delays_beside(delay: usize) -> Vec<usize> {
    (delay.saturating_sub(1)..=delay + 1).collect()
}

/// Synthesizes `req.design` for sample period `req.dt` and loop delay `req.delay` at
/// `req.kw1` and checks its loop on the nominal car at each of `req.check`
/// ([`crate::robustness::delay_radii`]), with the RMS force of the loop it is synthesized
/// for. With the design's sensor-noise weight times each of `req.scales` (ascending) it
/// returns the smallest scale whose controller is stable at every checked delay, or, if none
/// is, the first one (its radii say where it is unstable).
///
/// # Method
/// Synthesis against several delay models with a check on each (the sampled loops of
/// [`crate::analysis::loop_dynamics`]). The candidates are synthesized in rounds of two, on up
/// to `threads` threads (one round after the other; a round's two syntheses on two threads or
/// one after the other give the same controllers, so the result does not depend on
/// `threads`). The search opens with the first scale and `scales[start]`, a guess of the
/// answer (the controller FMU's, [`first_noise_scale`]: the smallest scale ≥ its sample
/// period over the shipped one's). Every round after that is the lowest two scales not tried
/// between the largest scale known unstable and the smallest known stable (or above the
/// largest unstable if none is stable). The search settles on the smallest stable scale whose
/// neighbour below is unstable: two rounds when the guess is right or one above it, instead
/// of one synthesis per scale up to the answer. This finds the smallest stable scale when the
/// stability is monotone in the scale (more noise, lower gain, more delay margin), as in every
/// case measured (`NOISE_SCALES`); `start = 0` is the plain ascending search. A scale whose
/// synthesis fails counts as unstable. Each synthesis is hinted with the γ_opt of the nearest
/// scale below it synthesized in a preceding round (the opening round with `gamma_hint`) and
/// starts from that scale's Cayley parameters (`hinf::Options::cayley`). The candidates are
/// synthesized without the closed-loop verification of [`hinf::synthesize`] and without the
/// test of γ_opt that ends a search from the Parrott bound (`hinf::Options::verify`: each
/// candidate's controller is computed straight away at margin·γ_P(1 + tol/2), which the test
/// confirms when the bound is attained, as on every plant of the designs measured). Both run
/// on the scale the search settles on, side by side ([`verify_design_loop`],
/// [`confirm_design`]); a verification that fails or leaves the loop unstable makes that
/// scale count as unstable, and a test that redoes the search has its controller verified and
/// checked in turn.
///
/// The steps (private): `Search::run_round` synthesizes a round, `Search::next_step` picks the
/// next round or settles on a scale (`Search::settle`, with `NominalLoop::verify_settled`);
/// if no scale is stable, `Search::fallback` returns the first candidate that passes its
/// verification; `Search::finish` checks the loop at `delay` and adds its RMS force.
///
/// # Errors
/// The first synthesis error if no scale gives a controller; [`HinfError::Unstable`] if the
/// controller returned is unstable at its own `delay` (the synthesis' verification and the
/// evaluation plant disagree); [`HinfError::InvalidArgument`] for no scales or `start`
/// beyond them.
pub fn synthesize_checked(req: &CheckedRequest) -> Result<Checked, HinfError> {
    if req.start >= req.scales.len() {
        return Err(HinfError::InvalidArgument(format!(
            "synthesize_checked: start {} with {} noise scales",
            req.start,
            req.scales.len()
        )));
    }
    let mut search = Search::new(req)?;
    // the opening round: the first scale (the design's own weight, and what is returned if no
    // scale is stable) and the guess
    let mut round: Vec<usize> = if req.start > 0 {
        vec![0, req.start]
    } else {
        vec![0]
    };
    let settled = loop {
        search.run_round(&round);
        match search.next_step() {
            Next::Round(next) => round = next,
            Next::Settled(c) => break Some(*c),
            Next::NoneStable => break None,
        }
    };
    let c = match settled {
        Some(c) => c,
        None => search.fallback()?,
    };
    search.finish(c)
}

/// The loop of a [`CheckedRequest`] on the nominal car, sampled once for every candidate's
/// checks and the final statistics.
struct NominalLoop<'r> {
    req: &'r CheckedRequest,
    plant: SampledPlant,
}

impl<'r> NominalLoop<'r> {
    fn new(req: &'r CheckedRequest) -> Result<Self, HinfError> {
        let eval = evaluation_system(&PlantParams::default(), &req.weights, None)?;
        Ok(NominalLoop {
            req,
            plant: SampledPlant::new(&eval, req.dt)?,
        })
    }

    /// The spectral radius of the loop of `k` at each checked delay.
    fn radii(&self, k: &StateSpace) -> Result<Vec<(usize, f64)>, HinfError> {
        let check = &self.req.check;
        Ok(check
            .iter()
            .copied()
            .zip(loop_radii(&self.plant, k, check)?)
            .collect())
    }

    /// The stationary RMS force of the loop of `k` at the delay it is synthesized for.
    fn rms_force(&self, k: &StateSpace) -> Result<f64, HinfError> {
        Ok(SampledLoop::close(&self.plant, k, self.req.delay)?
            .stats(false)?
            .rms_force_n)
    }

    /// The candidate of the synthesis `s` with the sensor-noise weight times `scale`: its
    /// radii at the checked delays, its RMS force not computed yet (NaN).
    fn candidate(&self, s: Synthesized, scale: f64) -> Result<Checked, HinfError> {
        Ok(Checked {
            radii: self.radii(&s.implemented)?,
            synthesized: s,
            noise_scale: scale,
            rms_force_n: f64::NAN,
        })
    }

    /// The candidate of `scale`, synthesized without verification with the options `opts`.
    fn synthesize(&self, scale: f64, opts: &hinf::Options) -> Result<Checked, HinfError> {
        let req = self.req;
        let s = synthesize_loop(
            req.design,
            Kind::Sampled { dt: req.dt },
            req.delay,
            &req.weights_at(scale),
            req.kw1,
            opts,
        )?;
        self.candidate(s, scale)
    }

    /// The candidate `c` verified: the test of γ_opt and the closed loop ([`verify_design`])
    /// if `whole`, else the closed loop alone ([`verify_design_loop`]); its radii checked
    /// again if that changed its controller.
    fn verified(&self, mut c: Checked, whole: bool) -> Result<Checked, HinfError> {
        let ws = self.req.weights_at(c.noise_scale);
        let changed = if whole {
            verify_design(&mut c.synthesized, &ws, false)?
        } else {
            verify_design_loop(&mut c.synthesized, &ws, false)?
        };
        if changed {
            // another controller (γ raised, or the search redone)
            c.radii = self.radii(&c.synthesized.implemented)?;
        }
        Ok(c)
    }

    /// The verification of the scale the search settled on: the closed loop verified beside
    /// the test of γ_opt (on two threads if `threads` allows) and the RMS force of the loop.
    /// If the test redoes the search, the controller it gives is checked and verified in turn
    /// (whatever the verification of the one it replaces found), and no force comes back;
    /// else the candidate as its loop verification left it, with the force of the controller
    /// as it was before the verification.
    fn verify_settled(&self, c: Checked) -> (Result<Checked, HinfError>, Option<f64>) {
        let scale = c.noise_scale;
        let k = c.synthesized.implemented.clone();
        let mut pending = c.synthesized.clone();
        let ws = self.req.weights_at(scale);
        // (the test's outcome: the redone synthesis if the bound is not attained, else the
        // force of the controller as it is)
        let (looped, confirmed) = join(
            self.req.threads,
            || self.verified(c, false),
            || {
                confirm_design(&mut pending, &ws).map(|redone| {
                    if redone {
                        (Some(pending), None)
                    } else {
                        (None, self.rms_force(&k).ok())
                    }
                })
            },
        );
        match confirmed {
            Ok((Some(s), _)) => (
                self.candidate(s, scale)
                    .and_then(|c| self.verified(c, true)),
                None,
            ),
            Ok((None, force)) => (looped, force),
            Err(e) => (Err(e), None),
        }
    }
}

/// What the search does after a round.
enum Next {
    /// Synthesize these scales (indices into the request's `scales`).
    Round(Vec<usize>),
    /// The smallest stable scale, verified.
    Settled(Box<Checked>),
    /// No scale left that could be stable.
    NoneStable,
}

/// What [`synthesize_checked`] knows of each scale while it searches.
struct Search<'r> {
    lp: NominalLoop<'r>,
    /// Per scale: whether its candidate is stable at every checked delay (None: not
    /// synthesized yet; a failed synthesis or verification counts as unstable).
    state: Vec<Option<bool>>,
    /// Per scale: its candidate, with whether it is verified (a stable one is verified only
    /// once the search settles on it).
    cand: Vec<Option<(Checked, bool)>>,
    /// The first error met.
    error: Option<HinfError>,
}

impl<'r> Search<'r> {
    fn new(req: &'r CheckedRequest) -> Result<Self, HinfError> {
        let n = req.scales.len();
        Ok(Search {
            lp: NominalLoop::new(req)?,
            state: vec![None; n],
            cand: (0..n).map(|_| None).collect(),
            error: None,
        })
    }

    /// The synthesis options of scale `i`: its γ hint, the γ_opt of the nearest scale below
    /// it synthesized in a preceding round (γ_opt does not decrease with the noise weight,
    /// and it is often the same from one scale to the next: 1614, 1614, 1614, 3092 for
    /// SeatPosition at 5 ms; a hint from above is far off then, and its search took 15 tests
    /// instead of 2), else the request's `gamma_hint`; its floor, the largest `gamma_lower`
    /// below it (no γ at or below it is feasible for the smaller scale, so none is for this
    /// one), with which a hint from the scale below ends the search in one test when their
    /// γ_opt agree; and the Cayley parameters of the nearest scale below, with which its
    /// Riccati equations start with the doubling algorithm rather than the Hamiltonians'
    /// eigenvalues. Without verification (`verify: false`).
    fn options_for(&self, i: usize) -> hinf::Options {
        let below = || {
            self.cand[..i]
                .iter()
                .flatten()
                .map(|(c, _)| &c.synthesized.solution)
        };
        hinf::Options {
            gamma_hint: below()
                .next_back()
                .map(|s| s.gamma_opt)
                .or(self.lp.req.gamma_hint),
            gamma_floor: below().map(|s| s.gamma_lower).reduce(f64::max),
            cayley: below().next_back().map_or([None; 2], |s| s.cayley),
            verify: false,
            ..hinf::Options::default()
        }
    }

    /// Synthesizes the scales of `round` (on two threads if `threads` allows, one after the
    /// other otherwise: the same syntheses with the same hints, so the same result) and
    /// records each: stable or not, its candidate, the first error.
    fn run_round(&mut self, round: &[usize]) {
        let scales = &self.lp.req.scales;
        let starts: Vec<hinf::Options> = round.iter().map(|&i| self.options_for(i)).collect();
        let lp = &self.lp;
        let job = |k: usize| lp.synthesize(scales[round[k]], &starts[k]);
        let results = run_each(round.len(), lp.req.threads, &job);
        for (&i, r) in round.iter().zip(results) {
            match r {
                Some(Ok(c)) => {
                    self.state[i] = Some(c.stable());
                    self.cand[i] = Some((c, false));
                }
                Some(Err(e)) => {
                    self.state[i] = Some(false);
                    self.error.get_or_insert(e);
                }
                None => {
                    self.state[i] = Some(false);
                    self.error.get_or_insert(HinfError::InvalidArgument(format!(
                        "synthesize_checked: the synthesis for noise scale {} did not finish",
                        scales[i]
                    )));
                }
            }
        }
    }

    /// The next round, or the scale settled on: the lowest two unknown scales between the
    /// largest known unstable one and the smallest known stable one; if there are none, the
    /// smallest stable scale verified ([`Self::settle`]; one that fails it counts as unstable
    /// and the search goes on above it).
    fn next_step(&mut self) -> Next {
        let n = self.state.len();
        loop {
            let stable = self.state.iter().position(|s| *s == Some(true));
            let top = stable.unwrap_or(n);
            let floor = self.state[..top].iter().rposition(|s| *s == Some(false));
            let open: Vec<usize> = (floor.map_or(0, |f| f + 1)..top)
                .filter(|&j| self.state[j].is_none())
                .collect();
            if !open.is_empty() {
                // the lowest two of them (the smallest stable scale is wanted)
                return Next::Round(open.into_iter().take(2).collect());
            }
            // none stable above the largest unstable scale: nothing left to try
            let Some(i) = stable else {
                return Next::NoneStable;
            };
            if let Some(c) = self.settle(i) {
                return Next::Settled(Box::new(c));
            }
            self.state[i] = Some(false);
        }
    }

    /// Verifies the candidate of scale `i` ([`NominalLoop::verify_settled`]; a verification
    /// that fails counts as a failed synthesis, as with `verify = true`): the candidate if it
    /// is still stable, with the RMS force of its loop if the verification left its γ as it
    /// was; None if it is not (it is kept, verified, for [`Self::fallback`]) or the
    /// verification failed (its error recorded).
    fn settle(&mut self, i: usize) -> Option<Checked> {
        let (c, _) = self.cand[i].take()?;
        let gamma = c.synthesized.solution.gamma;
        let (verified, force) = self.lp.verify_settled(c);
        match verified {
            Ok(mut c) if c.stable() => {
                if c.synthesized.solution.gamma == gamma {
                    if let Some(force) = force {
                        c.rms_force_n = force;
                    }
                }
                Some(c)
            }
            Ok(c) => {
                self.cand[i] = Some((c, true));
                None
            }
            Err(e) => {
                self.error.get_or_insert(e);
                None
            }
        }
    }

    /// No scale stable: the first candidate from the bottom that passes the verification
    /// ([`NominalLoop::verified`], test of γ_opt and closed loop), or the first error.
    fn fallback(&mut self) -> Result<Checked, HinfError> {
        for (c, done) in std::mem::take(&mut self.cand).into_iter().flatten() {
            if done {
                return Ok(c);
            }
            match self.lp.verified(c, true) {
                Ok(c) => return Ok(c),
                Err(e) => {
                    self.error.get_or_insert(e);
                }
            }
        }
        Err(self.error.take().unwrap_or_else(|| {
            HinfError::InvalidArgument(
                "synthesize_checked: no noise scale gave a controller".into(),
            )
        }))
    }

    /// The controller returned: an error if its loop at the request's `delay` is unstable,
    /// else with the RMS force of that loop (computed here unless the verification did).
    fn finish(&self, mut c: Checked) -> Result<Checked, HinfError> {
        let delay = self.lp.req.delay;
        if let Some((_, r)) = c.radii.iter().find(|(x, r)| *x == delay && *r >= 1.0) {
            return Err(HinfError::Unstable(format!(
                "the loop it was synthesized for (loop delay {delay}) has spectral radius {r}"
            )));
        }
        if c.rms_force_n.is_nan() {
            c.rms_force_n = self.lp.rms_force(&c.synthesized.implemented)?;
        }
        Ok(c)
    }
}

/// The index of the first of `scales` (ascending) that [`synthesize_checked`] tries for
/// sample period `dt` when the shipped controllers are for `shipped_dt`: the smallest scale
/// ≥ dt/shipped_dt (the last if none is). A loop delay of one sample is dt of dead time, and
/// the measured answers grow with it (`NOISE_SCALES`: 2 at 2 ms, 3–30 at 5 ms, 10–30 at
/// 10 ms).
pub fn first_noise_scale(scales: &[f64], dt: f64, shipped_dt: f64) -> usize {
    let ratio = dt / shipped_dt;
    scales
        .iter()
        .position(|&s| s >= ratio * (1.0 - 1e-9))
        .unwrap_or(scales.len().saturating_sub(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The request's defaults: the delays beside its own, every noise scale from the first,
    /// no hint, one thread.
    #[test]
    fn a_new_request_checks_the_delays_beside_its_own() {
        let w = Weights::default();
        let r = CheckedRequest::new(Design::Passenger, w, 1e5, 2e-3, 1);
        assert_eq!(r.check, vec![0, 1, 2]);
        assert_eq!(r.scales, NOISE_SCALES.to_vec());
        assert_eq!((r.start, r.threads, r.gamma_hint), (0, 1, None));
        assert_eq!((r.delay, r.dt, r.kw1), (1, 2e-3, 1e5));
        assert_eq!(delays_beside(0), vec![0, 1]);
        assert_eq!(delays_beside(4), vec![3, 4, 5]);
    }

    /// A start beyond the scales, or no scales, is an error before any synthesis.
    #[test]
    fn a_start_beyond_the_scales_is_an_error() {
        let base = CheckedRequest::new(Design::Passenger, Weights::default(), 1e5, 2e-3, 1);
        for r in [
            CheckedRequest {
                start: NOISE_SCALES.len(),
                ..base.clone()
            },
            CheckedRequest {
                scales: vec![],
                ..base.clone()
            },
        ] {
            let e = synthesize_checked(&r).unwrap_err();
            assert!(matches!(e, HinfError::InvalidArgument(_)), "{e}");
        }
    }

    /// The guess is the smallest scale at or above the ratio of the periods, the last one
    /// beyond them, the first at or below the shipped period.
    #[test]
    fn first_noise_scale_follows_the_sample_period() {
        let at = |dt: f64| NOISE_SCALES[first_noise_scale(&NOISE_SCALES, dt, 1e-3)];
        assert_eq!(at(1e-3), 1.0);
        assert_eq!(at(0.5e-3), 1.0);
        assert_eq!(at(2e-3), 2.0);
        assert_eq!(at(2.5e-3), 3.0);
        assert_eq!(at(5e-3), 10.0);
        assert_eq!(at(10e-3), 10.0);
        assert_eq!(at(0.1), 30.0);
        assert_eq!(first_noise_scale(&[], 1e-3, 1e-3), 0);
    }
}
