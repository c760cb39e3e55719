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

/// Synthesizes `design` for sample period `dt` and loop delay `delay` at `kw1` (the γ hint as
/// in [`crate::design::synthesize_design`]) and checks its loop on the nominal car at each of
/// `check` ([`crate::robustness::delay_radii`]), with the RMS force of the loop it is synthesized for. With the
/// design's sensor-noise weight times each of `scales` (ascending) it returns the smallest
/// scale whose controller is stable at every checked delay, or, if none is, the first one
/// (its radii say where it is unstable).
///
/// # Method
/// Synthesis against several delay models with a check on each (the sampled loops of
/// [`crate::analysis::loop_dynamics`]). The candidates are synthesized in rounds of two, on up to `threads`
/// threads (one round after the other; a round's two syntheses on two threads or one after
/// the other give the same controllers, so the result does not depend on `threads`). The
/// search opens with the first scale and `scales[start]`, a guess of the answer (the controller
/// FMU's, [`first_noise_scale`]: the smallest scale ≥ its sample period over the shipped
/// one's). Every round after that is the lowest two scales not tried between the largest scale
/// known unstable and the smallest known stable (or above the largest unstable if none is
/// stable). The search settles on the smallest stable scale whose neighbour below is
/// unstable: two rounds when the guess is right or one above it, instead of one synthesis
/// per scale up to the answer. This finds the smallest stable scale when the stability is
/// monotone in the scale (more noise, lower gain, more delay margin), as in every case
/// measured (`NOISE_SCALES`); `start = 0` is the plain ascending search. A scale whose
/// synthesis fails counts as unstable. Each synthesis is hinted with the γ_opt of the
/// nearest scale below it synthesized in a preceding round (the opening round with
/// `gamma_hint`) and starts from that scale's Cayley parameters (`hinf::Options::cayley`).
/// The candidates are synthesized without the closed-loop verification of
/// [`hinf::synthesize`] and without the test of γ_opt that ends a search from the Parrott
/// bound (`hinf::Options::verify`: each candidate's controller is computed straight away at
/// margin·γ_P(1 + tol/2), which the test confirms when the bound is attained, as on every
/// plant of the designs measured). Both run on the scale the search settles on, side by
/// side ([`verify_design_loop`], [`confirm_design`]); a
/// verification that fails or leaves the loop unstable makes that scale count as unstable,
/// and a test that redoes the search has its controller verified and checked in turn.
///
/// # Errors
/// The first synthesis error if no scale gives a controller; [`HinfError::Unstable`] if the
/// controller returned is unstable at its own `delay` (the synthesis' verification and the
/// evaluation plant disagree); [`HinfError::InvalidArgument`] for no scales or `start`
/// beyond them.
#[allow(clippy::too_many_arguments)]
pub fn synthesize_checked(
    design: Design,
    dt: f64,
    delay: usize,
    w: &Weights,
    kw1: f64,
    gamma_hint: Option<f64>,
    check: &[usize],
    scales: &[f64],
    start: usize,
    threads: usize,
) -> Result<Checked, HinfError> {
    if start >= scales.len() {
        return Err(HinfError::InvalidArgument(format!(
            "synthesize_checked: start {start} with {} noise scales",
            scales.len()
        )));
    }
    // the nominal car sampled once for every candidate's checks and the final statistics
    let plant = SampledPlant::new(&evaluation_system(&PlantParams::default(), w, None)?, dt)?;
    let radii = |k: &StateSpace| -> Result<Vec<(usize, f64)>, HinfError> {
        Ok(check
            .iter()
            .copied()
            .zip(loop_radii(&plant, k, check)?)
            .collect())
    };
    // the stationary RMS force of the loop the controller is synthesized for
    let rms_force = |k: &StateSpace| -> Result<f64, HinfError> {
        Ok(SampledLoop::close(&plant, k, delay)?
            .stats(false)?
            .rms_force_n)
    };
    // candidates are synthesized without the closed-loop verification and the test of
    // γ_opt (`hinf::Options::verify`), which run only on the one the search settles on and
    // on the one returned if none is stable: both, or the closed loop alone (`whole`
    // false, the test made beside it)
    let verified_with = |mut c: Checked, whole: bool| -> Result<Checked, HinfError> {
        let ws = w.with_sensor_noise_scaled(design, c.noise_scale);
        let changed = if whole {
            verify_design(&mut c.synthesized, &ws, false)?
        } else {
            verify_design_loop(&mut c.synthesized, &ws, false)?
        };
        if changed {
            // another controller (γ raised, or the search redone)
            c.radii = radii(&c.synthesized.implemented)?;
        }
        Ok(c)
    };
    let verified = |c: Checked| verified_with(c, true);
    // what is known of each scale: whether its candidate is stable at every checked delay
    // (None: not synthesized yet; a failed synthesis counts as unstable) and the candidate
    // itself, with whether it is verified. The candidates are synthesized in rounds of two
    // (on two threads if `threads` allows, one after the other otherwise: the same
    // syntheses with the same hints, so the same result), and a stable one is verified only
    // once the search settles on it; a verification that fails or gives an unstable
    // controller makes it count as unstable and the search goes on above it.
    let n = scales.len();
    let mut state: Vec<Option<bool>> = vec![None; n];
    let mut cand: Vec<Option<(Checked, bool)>> = (0..n).map(|_| None).collect();
    let mut error = None;
    // the opening round: the first scale (the design's own weight, and what is returned if no
    // scale is stable) and the guess
    let mut round: Vec<usize> = if start > 0 { vec![0, start] } else { vec![0] };
    let kept = loop {
        // each scale's γ hint: the γ_opt of the nearest scale below it synthesized in a
        // preceding round (γ_opt does not decrease with the noise weight, and it is often the
        // same from one scale to the next: 1614, 1614, 1614, 3092 for SeatPosition at 5 ms;
        // a hint from above is far off then, and its search took 15 tests instead of 2),
        // else `gamma_hint`; its floor: the largest `gamma_lower` below it (no γ at or below
        // it is feasible for the smaller scale, so none is for this one), with which a hint
        // from the scale below ends the search in one test when their γ_opt agree; and the Cayley
        // parameters of the nearest scale below, with which its Riccati equations start with
        // the doubling algorithm rather than the Hamiltonians' eigenvalues
        let starts: Vec<hinf::Options> = round
            .iter()
            .map(|&i| {
                let below = || {
                    cand[..i]
                        .iter()
                        .flatten()
                        .map(|(c, _)| &c.synthesized.solution)
                };
                hinf::Options {
                    gamma_hint: below().next_back().map(|s| s.gamma_opt).or(gamma_hint),
                    gamma_floor: below().map(|s| s.gamma_lower).reduce(f64::max),
                    cayley: below().next_back().map_or([None; 2], |s| s.cayley),
                    verify: false,
                    ..hinf::Options::default()
                }
            })
            .collect();
        let job = |k: usize| -> Result<Checked, HinfError> {
            let i = round[k];
            let ws = w.with_sensor_noise_scaled(design, scales[i]);
            let s = synthesize_loop(design, Kind::Sampled { dt }, delay, &ws, kw1, &starts[k])?;
            Ok(Checked {
                radii: radii(&s.implemented)?,
                synthesized: s,
                noise_scale: scales[i],
                rms_force_n: f64::NAN,
            })
        };
        let results = run_each(round.len(), threads, &job);
        for (&i, r) in round.iter().zip(results) {
            match r {
                Some(Ok(c)) => {
                    state[i] = Some(c.stable());
                    cand[i] = Some((c, false));
                }
                Some(Err(e)) => {
                    state[i] = Some(false);
                    error.get_or_insert(e);
                }
                None => {
                    state[i] = Some(false);
                    error.get_or_insert(HinfError::InvalidArgument(format!(
                        "synthesize_checked: the synthesis for noise scale {} did not finish",
                        scales[i]
                    )));
                }
            }
        }
        // the next round, or the scale settled on
        let settled = loop {
            // the smallest scale known stable, and the unknown ones between it and the
            // largest known unstable below it
            let stable = state.iter().position(|s| *s == Some(true));
            let top = stable.unwrap_or(n);
            let floor = state[..top].iter().rposition(|s| *s == Some(false));
            let open: Vec<usize> = (floor.map_or(0, |f| f + 1)..top)
                .filter(|&j| state[j].is_none())
                .collect();
            if !open.is_empty() {
                // the lowest two of them (the smallest stable scale is wanted)
                round = open.into_iter().take(2).collect();
                break None;
            }
            // none stable above the largest unstable scale: nothing left to try
            let Some(i) = stable else {
                break Some(None);
            };
            // settled on scale i: verify it (a verification that fails counts as a failed
            // synthesis, as with verify = true)
            if let Some((c, _)) = cand[i].take() {
                // the closed-loop verification beside the test of γ_opt and the RMS force of
                // the loop (the record of the controller if both leave it as it is)
                let gamma = c.synthesized.solution.gamma;
                let k = c.synthesized.implemented.clone();
                let mut pending = c.synthesized.clone();
                let ws = w.with_sensor_noise_scaled(design, c.noise_scale);
                // (the test's outcome: the redone synthesis if the bound is not attained,
                // else the force of the controller as it is)
                let (looped, confirmed) = join(
                    threads,
                    || verified_with(c, false),
                    || {
                        confirm_design(&mut pending, &ws).map(|redone| {
                            if redone {
                                (Some(pending), None)
                            } else {
                                (None, rms_force(&k).ok())
                            }
                        })
                    },
                );
                let (verified_c, force) = match confirmed {
                    // the search redone: its controller, verified
                    // (whatever the verification of the controller it replaces found)
                    Ok((Some(s), _)) => (
                        radii(&s.implemented).and_then(|r| {
                            verified(Checked {
                                radii: r,
                                synthesized: s,
                                noise_scale: scales[i],
                                rms_force_n: f64::NAN,
                            })
                        }),
                        None,
                    ),
                    Ok((None, force)) => (looped, force),
                    Err(e) => (Err(e), None),
                };
                match verified_c {
                    Ok(mut c) if c.stable() => {
                        if c.synthesized.solution.gamma == gamma {
                            if let Some(force) = force {
                                c.rms_force_n = force;
                            }
                        }
                        break Some(Some(c));
                    }
                    Ok(c) => cand[i] = Some((c, true)),
                    Err(e) => {
                        error.get_or_insert(e);
                    }
                }
            }
            state[i] = Some(false);
        };
        if let Some(kept) = settled {
            break kept;
        }
    };
    // no scale stable: the first one synthesized from the bottom that passes the
    // verification
    let first = kept.or_else(|| {
        cand.into_iter().flatten().find_map(|(c, done)| {
            if done {
                return Some(c);
            }
            verified(c).map_err(|e| error.get_or_insert(e).clone()).ok()
        })
    });
    let mut c = match (first, error) {
        (Some(c), _) => c,
        (None, Some(e)) => return Err(e),
        (None, None) => {
            return Err(HinfError::InvalidArgument(
                "synthesize_checked: no noise scale gave a controller".into(),
            ))
        }
    };
    if let Some((_, r)) = c.radii.iter().find(|(x, r)| *x == delay && *r >= 1.0) {
        return Err(HinfError::Unstable(format!(
            "the loop it was synthesized for (loop delay {delay}) has spectral radius {r}"
        )));
    }
    if c.rms_force_n.is_nan() {
        c.rms_force_n = rms_force(&c.synthesized.implemented)?;
    }
    Ok(c)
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
