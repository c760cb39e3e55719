//! H∞ norm of stable LTI systems.

use crate::convert::unit_bilinear_d2c;
use crate::error::HinfError;
use crate::freq::FreqResponse;
use crate::linalg::{self, block, norm1, sigma_max, sigma_max_c};
use crate::ss::StateSpace;
use nalgebra::DMatrix;

/// H∞ norm and peak frequency of a stable system.
///
/// # Purpose
/// Returns `(‖G‖∞, ω_peak)` with ω in rad/s (`f64::INFINITY` if the supremum is attained
/// only as ω → ∞, i.e. equals σ̄(D)). Discrete systems: ω ∈ [0, π/dt].
///
/// # Arguments
/// * `sys` – continuous or discrete system, must be stable.
/// * `tol` – relative tolerance; the result `g` satisfies `g ≤ ‖G‖∞ ≤ g(1 + 2 tol)`
///   (g is an attained value σ̄(G(jω_peak))). Values below 1e-12 are raised to 1e-12.
///
/// # Method
/// A badly scaled realization is balanced first ([`crate::balance::balance_states`], when
/// that lowers ‖[A B; C 0]‖₁ more than 1000-fold): without it the frequency responses of
/// states scaled over 1e±6 lose so many digits that the level-set iteration below stopped
/// at 8.6 for a 12-state loop of norm 15.2 (`tests/python/test_hinf_ill_conditioned.py`);
/// balancing a realization that is not badly scaled can cost digits instead (1e-5 against
/// 1e-8 on the loops of controllers within 1e-8 of γ_opt, poles near 5e7). Then the
/// Bruinsma & Steinbuch (1990) two-step level-set algorithm (quadratically convergent
/// Boyd–Balakrishnan variant): start with the lower bound from ω = 0, ∞, the poles'
/// natural frequencies and a coarse log grid, the best of them refined to the local
/// maximum between its neighbouring candidates (Brent's search in ln ω, [`brent_max`]; when that
/// is the peak, the first level-set test below confirms it); at `γ = (1+2tol)·γ_lb` compute the
/// eigenvalues of
/// `H(γ) = [A + B R⁻¹D'C, B R⁻¹B'; −C'(I + D R⁻¹D')C, −(A + B R⁻¹D'C)']`,
/// `R = γ²I − D'D`, whose imaginary eigenvalues jω are exactly the frequencies where γ is a
/// singular value of G(jω); evaluate σ̄ (through the Hessenberg form of A, see
/// [`FreqResponse`]) at the midpoints of consecutive such ω and update
/// the lower bound, refined to the local maximum between the two crossings around the best
/// point (Brent's search again, so that the next test usually confirms it), until no
/// imaginary eigenvalue remains (or no midpoint improves). The imaginary-axis test is
/// generous (`|Re λ| ≤ 1e-7‖H_b‖₁` or `≤ 1e-6|λ|`, `H_b` the balanced H, whose norm the QR
/// iteration's backward error is relative to): a false positive costs only an extra
/// evaluation, a false negative would under-estimate.
/// Discrete systems are mapped by `z = (1+s)/(1−s)` (norm preserving) and
/// `ω = 2·atan(ω_c)/dt`.
///
/// # References
/// N. A. Bruinsma, M. Steinbuch, "A fast algorithm to compute the H∞-norm of a transfer
/// function matrix", Systems & Control Letters 14 (1990) 287–293; S. Boyd,
/// V. Balakrishnan, Systems & Control Letters 15 (1990); SLICOT AB13DD.
///
/// # Errors
/// [`HinfError::Unstable`] if the system is not stable; [`HinfError::NoConvergence`].
pub fn hinf_norm(sys: &StateSpace, tol: f64) -> Result<(f64, f64), HinfError> {
    let tol = if tol.is_finite() && tol > 1e-12 {
        tol
    } else {
        1e-12
    };
    let (g, w) = on_continuous_image(sys, |c| hinf_norm_c(c, tol))?;
    Ok(match sys.dt {
        None => (g, w),
        Some(dt) => {
            let theta = if w.is_infinite() {
                std::f64::consts::PI
            } else {
                2.0 * w.atan()
            };
            (g, theta / dt)
        }
    })
}

/// Whether `‖G‖∞ < level` is certified by one level-set test: `sys` stable, `σ̄(D) < level`
/// and no eigenvalue of the Hamiltonian `H(level)` of [`hinf_norm`] near the imaginary axis
/// (its generous test). `Ok(false)` means "not certified" — the norm may still be below
/// `level` (a flagged eigenvalue is not always a crossing); [`hinf_norm`] decides then.
///
/// # Method
/// The bounded real lemma: for a stable G with σ̄(D) < γ, ‖G‖∞ < γ if and only if H(γ) has
/// no imaginary eigenvalue (Boyd, Balakrishnan & Kabamba 1989). It costs the poles and one
/// Hamiltonian eigenvalue problem, without the frequency evaluations and the refinement
/// of the norm itself (on the 146-state discrete Passenger loop, 31 ms against 40 ms for
/// [`hinf_norm`], `cargo run --release -p hinf --example verify_timing`, 2-vCPU AMD EPYC VM
/// at 2.25 GHz).
/// Realizations as in [`hinf_norm`] (balanced if badly scaled; discrete systems through
/// `z = (1+s)/(1−s)`).
///
/// # References
/// S. Boyd, V. Balakrishnan, P. Kabamba, "A bisection method for computing the H∞ norm of a
/// transfer matrix and related problems", Math. Control Signals Systems 2 (1989) 207–219.
///
/// # Errors
/// [`HinfError::Unstable`] if the system is not stable; [`HinfError::InvalidArgument`] for
/// a level that is not positive and finite.
pub fn hinf_norm_below(sys: &StateSpace, level: f64) -> Result<bool, HinfError> {
    if !(level.is_finite() && level > 0.0) {
        return Err(HinfError::InvalidArgument(format!(
            "hinf_norm_below: level must be positive and finite, got {level}"
        )));
    }
    on_continuous_image(sys, |c| {
        stable_poles(c)?;
        if sigma_max(&c.d)? >= level {
            return Ok(false);
        }
        if c.nstates() == 0 || c.ninputs() == 0 || c.noutputs() == 0 {
            return Ok(true);
        }
        Ok(level_crossings(c, level)?.is_empty())
    })
}

/// `f` on the continuous image of `sys`: the (balanced if badly scaled) realization itself,
/// or for a discrete one its image under `z = (1+s)/(1−s)` (norm preserving; the open unit
/// disk onto the open left half-plane, so `f`'s stability errors are the discrete ones,
/// reported in discrete terms).
fn on_continuous_image<T>(
    sys: &StateSpace,
    f: impl Fn(&StateSpace) -> Result<T, HinfError>,
) -> Result<T, HinfError> {
    sys.validate()?;
    // the norm is invariant under a state similarity; on the balanced realization the
    // frequency responses of a badly scaled one keep their accuracy
    let balanced = balanced_if_badly_scaled(sys)?;
    let sys = balanced.as_ref().unwrap_or(sys);
    if sys.dt.is_none() {
        return f(sys);
    }
    let unstable = || -> Result<HinfError, HinfError> {
        Ok(HinfError::Unstable(format!(
            "hinf_norm: discrete system has spectral radius {} >= 1",
            sys.stability_abscissa()?
        )))
    };
    // an eigenvalue at −1, where the map is singular, is unstable
    let c = match unit_bilinear_d2c(sys) {
        Ok(c) => c,
        Err(e) => return Err(if sys.is_stable()? { e } else { unstable()? }),
    };
    let c = balanced_if_badly_scaled(&c)?.unwrap_or(c);
    match f(&c) {
        Err(HinfError::Unstable(_)) => Err(unstable()?),
        r => r,
    }
}

/// The balanced realization ([`crate::balance::balance_states`]) if balancing reduces the
/// 1-norm of `[A B; C 0]` by more than `BADLY_SCALED`, else `None`.
fn balanced_if_badly_scaled(sys: &StateSpace) -> Result<Option<StateSpace>, HinfError> {
    let s_norm = |s: &StateSpace| -> Result<f64, HinfError> {
        let z = DMatrix::zeros(s.noutputs(), s.ninputs());
        Ok(norm1(&block(&[&[&s.a, &s.b], &[&s.c, &z]])?))
    };
    let (b, _) = crate::balance::balance_states(sys)?;
    Ok((s_norm(&b)? * BADLY_SCALED < s_norm(sys)?).then_some(b))
}

/// The reduction of ‖[A B; C 0]‖₁ by balancing above which [`hinf_norm`] works on the
/// balanced realization (1e3; the realizations of `test_hinf_ill_conditioned.py` scaled over
/// 1e±4 and more are reduced 1e5-fold and more, the near-optimal loops by 12 %).
const BADLY_SCALED: f64 = 1e3;

fn sv_at(fr: &FreqResponse, w: f64) -> Result<f64, HinfError> {
    sigma_max_c(&fr.freqresp(w)?)
}

/// Local maximum of `f(ω)` for ω in (`a`, `c`), `b` inside with value `fb` (the best
/// value known): Brent's method in ln ω (golden-section steps safeguarding parabolic
/// interpolation through the three best points; R. P. Brent, *Algorithms for Minimization
/// without Derivatives*, Prentice-Hall 1973, ch. 5; Press et al., *Numerical Recipes*,
/// §10.3, `brent`), keeping the best point found. Near a smooth peak the parabolic steps
/// converge superlinearly: on the passenger_discrete closed loop the refinements take 16
/// evaluations where golden section alone took 38 (`brent_max_finds_resonance_peaks`
/// bounds the count on resonances). Stops when the bracket is below 1e-7 in ln ω, or when
/// both ends are within 1e-11·fb of the best value, or after 60 evaluations. Returns the
/// best (f, ω) evaluated (at least `(fb, b)`); `f` returns −∞ where it cannot be evaluated
/// (the refinement only ever raises the bound; such a point is never interpolated).
pub(crate) fn brent_max(f: impl Fn(f64) -> f64, a: f64, b: f64, c: f64, fb: f64) -> (f64, f64) {
    // 2 − golden ratio
    const R: f64 = 0.381_966_011_250_105_1;
    // half the smallest step in ln ω; the bracket is never split finer than 1e-7
    const TOL: f64 = 2.5e-8;
    let (mut lo, x0, mut hi) = (a.ln(), b.ln(), c.ln());
    if !(lo < x0 && x0 < hi) {
        return (fb, b);
    }
    let (mut flo, mut fhi) = (f(a), f(c));
    // x the best point, w the second best, v the previous w (Brent's notation)
    let (mut x, mut w, mut v) = (x0, x0, x0);
    let (mut fx, mut fw, mut fv) = (fb, fb, fb);
    // the step before last (e) and the last step (d)
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..60 {
        if hi - lo <= 1e-7 || fx - flo.min(fhi) <= 1e-11 * fx {
            break;
        }
        let xm = 0.5 * (lo + hi);
        let golden = |x: f64, e: &mut f64| {
            *e = if x >= xm { lo - x } else { hi - x };
            R * *e
        };
        d = if e.abs() > TOL {
            // the parabola's vertex through (x, fx), (w, fw), (v, fv): x + p/q
            let r = (x - w) * (fx - fv);
            let q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = 2.0 * (q - r);
            // the offset is −p/q for a maximum as for a minimum: with q made positive, p/q
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_prev = e;
            e = d;
            // rejected unless it lies inside the bracket and moves less than half the step
            // before last (the safeguard that keeps the convergence at least linear)
            if !(p.is_finite() && q.is_finite())
                || p.abs() >= (0.5 * q * e_prev).abs()
                || p <= q * (lo - x)
                || p >= q * (hi - x)
            {
                golden(x, &mut e)
            } else {
                let d = p / q;
                let u = x + d;
                if u - lo < 2.0 * TOL || hi - u < 2.0 * TOL {
                    TOL.copysign(xm - x)
                } else {
                    d
                }
            }
        } else {
            golden(x, &mut e)
        };
        let u = if d.abs() >= TOL {
            x + d
        } else {
            x + TOL.copysign(d)
        };
        let fu = f(u.exp());
        if fu > fx {
            // u is the new best; x becomes a bracket end
            if u >= x {
                lo = x;
                flo = fx;
            } else {
                hi = x;
                fhi = fx;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                lo = u;
                flo = fu;
            } else {
                hi = u;
                fhi = fu;
            }
            if fu >= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu >= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (fx, x.exp())
}

/// Candidate peak frequencies of a transfer function with the given poles: 0, the natural
/// frequencies and imaginary parts of the 12 least damped poles (largest `|Im/Re|/|λ|`, ties
/// by modulus), and a 16-point log grid from a tenth of the smallest to ten times the
/// largest |λ|. The set depends on the poles only, not on the order they come in.
fn candidate_frequencies(poles: &[crate::linalg::C64]) -> Vec<f64> {
    let mut cands: Vec<f64> = vec![0.0];
    let mut pm: Vec<(f64, f64, f64)> = poles
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| {
            let r = z.norm();
            (
                if z.im == 0.0 {
                    0.0
                } else {
                    (z.im / z.re).abs() / r.max(1e-300)
                },
                r,
                z.im,
            )
        })
        .collect();
    pm.sort_by(|a, b| {
        b.0.total_cmp(&a.0)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.total_cmp(&b.2))
    });
    for &(_, r, im) in pm.iter().take(12) {
        cands.push(r);
        if im > 0.0 {
            cands.push(im);
        }
    }
    let rmin = poles
        .iter()
        .map(|z| z.norm())
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    let rmax = poles.iter().map(|z| z.norm()).fold(0.0, f64::max).max(rmin);
    let ng = 16;
    let (l0, l1) = ((rmin / 10.0).ln(), (rmax * 10.0).ln());
    for k in 0..ng {
        cands.push((l0 + (l1 - l0) * k as f64 / (ng - 1) as f64).exp());
    }
    cands
}

/// Relative distance below which two candidate frequencies count as one. The natural
/// frequency and the imaginary part of a nearly undamped pole differ by about ζ²/2 of it
/// (4e-14 for a pole of the controller-FMU's 2 ms Occupants plant): as neighbours they
/// would make a bracket that excludes the peak beside them.
const SAME_FREQUENCY: f64 = 1e-9;

/// The neighbours of `w` among `cands` (`w/2` and `2w` if there are none on a side),
/// candidates within [`SAME_FREQUENCY`] of `w` not counted.
fn neighbours(cands: &[f64], w: f64) -> (f64, f64) {
    let left = cands
        .iter()
        .copied()
        .filter(|&v| v > 0.0 && v < w * (1.0 - SAME_FREQUENCY))
        .fold(w / 2.0, f64::max);
    let right = cands
        .iter()
        .copied()
        .filter(|&v| v > w * (1.0 + SAME_FREQUENCY))
        .fold(w * 2.0, f64::min);
    (left, right)
}

/// The frequencies [`parrott_lower_bound`] samples: the candidates of [`hinf_norm`] and a
/// log grid of 8 points per decade over the same range, ascending, candidates within
/// [`SAME_FREQUENCY`] of each other as one (so that a peak's neighbours bracket it); empty
/// without poles.
fn bound_candidates(poles: &[crate::linalg::C64]) -> Vec<f64> {
    let mut cands = candidate_frequencies(poles);
    // the last 16 candidates are the log grid, ascending
    let grid = cands.len().checked_sub(16).and_then(|i| cands.get(i));
    let (Some(&lo), Some(&hi)) = (grid, cands.last()) else {
        return vec![];
    };
    let ng = ((hi / lo).log10() * 8.0).ceil().clamp(1.0, 200.0) as usize;
    for k in 0..=ng {
        cands.push(lo * (hi / lo).powf(k as f64 / ng as f64));
    }
    cands.retain(|w| w.is_finite() && *w >= 0.0);
    cands.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    cands.dedup_by(|a, b| *a - *b <= SAME_FREQUENCY * *b);
    cands
}

/// Lower bound on the optimal H∞ level of a generalized plant (Parrott's theorem, frequency
/// by frequency).
///
/// # Purpose
/// For `P = [P11 P12; P21 P22]` (first `p1` outputs z, first `m1` inputs w) every
/// controller gives `T_zw(jω) = P11 + P12 M P21` with `M = K(I − P22 K)⁻¹` at jω, so
/// `σ̄(T_zw(jω)) ≥ max(σ̄(Π₁₂ P11), σ̄(P11 Π₂₁))` with `Π₁₂` the orthogonal projector onto the
/// complement of the range of P12(jω) and `Π₂₁` that onto the complement of the row space
/// of P21(jω) (`Π₁₂ P12 = 0`, `P21 Π₂₁ = 0`); the maximum over ω bounds γ_opt from below.
///
/// # Method
/// The projectors from thin QR factorizations of P12 and P21ᴴ (their Q spans a space that
/// contains the range even if the factor is rank deficient, so the bound stays valid);
/// the frequency responses through the Hessenberg form ([`FreqResponse`]) at the
/// candidates of [`hinf_norm`] (poles' natural frequencies) and a log grid of 8 points per
/// decade (candidates closer than 1e-9 relative taken as one), the three best local maxima
/// refined by Brent's search ([`brent_max`]) between their neighbours. Frequencies that cannot be
/// evaluated (poles on the axis) are skipped.
///
/// # References
/// S. Parrott, "On a quotient norm and the Sz.-Nagy–Foiaş lifting theorem", J. Funct.
/// Anal. 30 (1978) 311–328; Zhou, Doyle & Glover, *Robust and Optimal Control* (1996),
/// §2.11 and §17.
///
/// Returns 0 if nothing can be evaluated (no information), never an error.
pub(crate) fn parrott_lower_bound(sys: &StateSpace, p1: usize, m1: usize) -> f64 {
    let (p, m) = (sys.noutputs(), sys.ninputs());
    if p1 == 0 || m1 == 0 || p1 > p || m1 > m || sys.nstates() == 0 {
        return 0.0;
    }
    let (Ok(fr), Ok(poles)) = (FreqResponse::new(sys), sys.poles()) else {
        return 0.0;
    };
    let bound_at = |w: f64| -> f64 {
        let Ok(g) = fr.freqresp(w) else {
            return f64::NEG_INFINITY;
        };
        let p11 = g.view((0, 0), (p1, m1)).into_owned();
        let mut b = 0.0f64;
        if p1 > m - m1 {
            let q = g.view((0, m1), (p1, m - m1)).into_owned().qr().q();
            let r = &p11 - &q * (q.adjoint() * &p11);
            b = b.max(sigma_max_c(&r).unwrap_or(0.0));
        }
        if m1 > p - p1 {
            let q = g.view((p1, 0), (p - p1, m1)).adjoint().qr().q();
            let r = &p11 - (&p11 * &q) * q.adjoint();
            b = b.max(sigma_max_c(&r).unwrap_or(0.0));
        }
        if b.is_finite() {
            b
        } else {
            f64::NEG_INFINITY
        }
    };
    let cands = bound_candidates(&poles);
    if cands.is_empty() {
        return 0.0;
    }
    let vals: Vec<f64> = cands.iter().map(|&w| bound_at(w)).collect();
    let mut peaks: Vec<usize> = (0..vals.len())
        .filter(|&i| {
            vals[i] > 0.0
                && (i == 0 || vals[i] >= vals[i - 1])
                && (i + 1 == vals.len() || vals[i] >= vals[i + 1])
        })
        .collect();
    peaks.sort_by(|&a, &b| {
        vals[b]
            .partial_cmp(&vals[a])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut best = vals.iter().copied().fold(0.0f64, f64::max);
    for &i in peaks.iter().take(3) {
        if cands[i] == 0.0 {
            continue; // the value at ω = 0 is the local maximum on the axis' end
        }
        let l = if i > 0 && cands[i - 1] > 0.0 {
            cands[i - 1]
        } else {
            cands[i] / 2.0
        };
        let r = cands.get(i + 1).copied().unwrap_or(cands[i] * 2.0);
        best = best.max(brent_max(bound_at, l, cands[i], r, vals[i]).0);
    }
    best
}

/// The frequencies ω ≥ 0 where `g` may be a singular value of the continuous `sys` at jω:
/// the imaginary parts of the eigenvalues of
/// `H(g) = [A + B R⁻¹D'C, B R⁻¹B'; −C'(I + D R⁻¹D')C, −(A + B R⁻¹D'C)']`, `R = g²I − D'D`
/// (g > σ̄(D)), that pass the generous near-axis test of [`hinf_norm`]
/// (`|Re λ| ≤ 1e-7‖H_b‖₁` or `≤ 1e-6|λ|`, `H_b` the balanced H), ascending, deduplicated.
fn level_crossings(sys: &StateSpace, g: f64) -> Result<Vec<f64>, HinfError> {
    let (m, p) = (sys.ninputs(), sys.noutputs());
    let dt_ = sys.d.transpose();
    let r = DMatrix::<f64>::identity(m, m) * (g * g) - &dt_ * &sys.d;
    let ri = linalg::inv_equilibrated(&r, "γ²I − D'D in hinf_norm")?;
    let a_ = &sys.a + &sys.b * &ri * &dt_ * &sys.c;
    let h12 = &sys.b * &ri * sys.b.transpose();
    let h21 =
        -(sys.c.transpose() * (DMatrix::<f64>::identity(p, p) + &sys.d * &ri * &dt_) * &sys.c);
    let h = block(&[&[&a_, &h12], &[&h21, &(-a_.transpose())]])?;
    // the QR iteration's backward error is relative to the balanced matrix (eigvals
    // balances it again, a no-op sweep), so the absolute part of the test uses its norm
    let (h, _) = crate::decomp::balance(&h);
    let nh = norm1(&h);
    let ev = crate::decomp::eigvals(&h)?;
    let mut ws: Vec<f64> = ev
        .iter()
        .filter(|z| z.im >= 0.0 && (z.re.abs() <= 1e-7 * nh || z.re.abs() <= 1e-6 * z.norm()))
        .map(|z| z.im)
        .collect();
    ws.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    ws.dedup_by(|a, b| (*a - *b).abs() <= 1e-14 * b.abs().max(1e-300));
    Ok(ws)
}

/// The poles of the continuous `sys`, or [`HinfError::Unstable`] if one has Re ≥ 0.
fn stable_poles(sys: &StateSpace) -> Result<Vec<crate::linalg::C64>, HinfError> {
    let poles = sys.poles()?;
    let amax = poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    if amax >= 0.0 {
        return Err(HinfError::Unstable(format!(
            "hinf_norm: continuous system has a pole with Re = {amax:.3e} >= 0"
        )));
    }
    Ok(poles)
}

fn hinf_norm_c(sys: &StateSpace, tol: f64) -> Result<(f64, f64), HinfError> {
    let n = sys.nstates();
    let sd = sigma_max(&sys.d)?;
    if n == 0 || sys.ninputs() == 0 || sys.noutputs() == 0 {
        return Ok((sd, if n == 0 { 0.0 } else { f64::INFINITY }));
    }
    let poles = stable_poles(sys)?;
    let fr = FreqResponse::new(sys)?;
    // --- initial lower bound
    let mut lb = sd;
    let mut wpk = f64::INFINITY;
    let cands = candidate_frequencies(&poles);
    for &w in &cands {
        let s = sv_at(&fr, w)?;
        if s > lb {
            lb = s;
            wpk = w;
        }
    }
    if lb == 0.0 {
        return Ok((0.0, 0.0));
    }
    // refine the best candidate to the local maximum between its neighbouring candidates:
    // when that is the global peak (the common case, a resonance near a pole's natural
    // frequency), the first level-set test below already finds no crossing
    let sv = |w: f64| sv_at(&fr, w).unwrap_or(f64::NEG_INFINITY);
    if wpk.is_finite() && wpk > 0.0 {
        let (left, right) = neighbours(&cands, wpk);
        let (s, w) = brent_max(sv, left, wpk, right, lb);
        if s > lb {
            lb = s;
            wpk = w;
        }
    }
    for _iter in 0..100 {
        let ws = level_crossings(sys, (1.0 + 2.0 * tol) * lb)?;
        if ws.is_empty() {
            break;
        }
        let mut pts: Vec<f64> = ws.clone();
        for k in 0..ws.len().saturating_sub(1) {
            pts.push(0.5 * (ws[k] + ws[k + 1]));
        }
        let mut improved = false;
        for &w in &pts {
            let s = sv_at(&fr, w)?;
            if s > lb * (1.0 + tol * 1e-3) {
                improved = true;
            }
            if s > lb {
                lb = s;
                wpk = w;
            }
        }
        if !improved {
            break;
        }
        // σ̄ exceeds the level between the two crossings around the best point: refine it
        // to the local maximum there, so that the next test is usually the confirming one
        let (left, right) = neighbours(&ws, wpk);
        let (s, w) = brent_max(sv, left, wpk, right, lb);
        if s > lb {
            lb = s;
            wpk = w;
        }
    }
    Ok((lb, wpk))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1/(s² + 2ζω s + ω²), peak 1/(2ζ√(1−ζ²) ω²) at ω√(1−2ζ²).
    fn resonance(z: f64, w: f64) -> StateSpace {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap()
    }

    /// One state: x' = a x + u (or x_{k+1} = a x_k + u_k with `dt`), y = c x + d u.
    fn first_order(a: f64, c: f64, d: f64, dt: Option<f64>) -> StateSpace {
        StateSpace::new(
            DMatrix::from_element(1, 1, a),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, c),
            DMatrix::from_element(1, 1, d),
            dt,
        )
        .unwrap()
    }

    /// |1/(1 − (ω/ω₀)² + 2jζω/ω₀)| peaks at ω₀√(1 − 2ζ²) with 1/(2ζ√(1 − ζ²)): Brent's search
    /// from a bracket of a factor 2 on either side finds it to 1e-11 relative in far fewer
    /// evaluations than golden section (which needs 33 to shrink ln 4 to 1e-7), also with
    /// points where `f` cannot be evaluated (−∞) in the bracket.
    #[test]
    fn brent_max_finds_resonance_peaks() {
        for &(w0, zeta) in &[(72.1, 0.3), (1.0, 0.05), (3.0e3, 0.01), (0.2, 0.6)] {
            let peak_w = w0 * (1.0f64 - 2.0 * zeta * zeta).sqrt();
            let peak = 1.0 / (2.0 * zeta * (1.0f64 - zeta * zeta).sqrt());
            let count = std::cell::Cell::new(0usize);
            let f = |w: f64| {
                count.set(count.get() + 1);
                let x = w / w0;
                1.0 / ((1.0 - x * x).powi(2) + (2.0 * zeta * x).powi(2)).sqrt()
            };
            // a start off the peak, as a candidate frequency is
            let b = peak_w * 1.3;
            let (fm, wm) = brent_max(f, peak_w / 2.0, b, peak_w * 2.0, f(b));
            assert!(
                (fm / peak - 1.0).abs() <= 1e-11,
                "{w0} {zeta}: {fm} vs {peak}"
            );
            assert!(
                (wm / peak_w - 1.0).abs() <= 1e-4,
                "{w0} {zeta}: {wm} vs {peak_w}"
            );
            assert!(
                count.get() <= 20,
                "{w0} {zeta}: {} evaluations",
                count.get()
            );
            // a band that cannot be evaluated below the peak is skipped, never returned
            let g = |w: f64| {
                if w < peak_w * 0.8 {
                    f64::NEG_INFINITY
                } else {
                    f(w)
                }
            };
            let (gm, _) = brent_max(g, peak_w / 2.0, b, peak_w * 2.0, g(b));
            assert!((gm / peak - 1.0).abs() <= 1e-11, "{w0} {zeta}: {gm}");
        }
        // a bracket that is not one, or a peak at its end: the start comes back
        assert_eq!(brent_max(|w| w, 2.0, 1.0, 3.0, 1.0), (1.0, 1.0));
        let (fm, _) = brent_max(|w| w, 1.0, 2.0, 3.0, 2.0);
        assert!((2.0..=3.0).contains(&fm), "{fm}");
    }

    /// The candidates are those of the 12 least damped poles whatever order the poles come
    /// in (an eigenvalue routine's order is arbitrary): 30 lightly damped pairs at 1..30 rad/s
    /// and 30 well damped ones, the lightest at 72 rad/s, shuffled.
    #[test]
    fn candidate_frequencies_do_not_depend_on_the_pole_order() {
        use crate::linalg::C64;
        let mut poles = vec![];
        for k in 1..=30 {
            let w = k as f64;
            for (zeta, w) in [(0.3, w), (0.9, 100.0 + w)] {
                let re = -zeta * w;
                let im = w * (1.0f64 - zeta * zeta).sqrt();
                poles.push(C64::new(re, im));
                poles.push(C64::new(re, -im));
            }
        }
        poles.push(C64::new(-1e-3, 72.0));
        poles.push(C64::new(-1e-3, -72.0));
        let sorted = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v
        };
        let want = sorted(candidate_frequencies(&poles));
        assert!(want.contains(&72.0), "the lightest pole's frequency");
        let mut shuffled = poles.clone();
        shuffled.reverse();
        shuffled.rotate_left(17);
        assert_eq!(sorted(candidate_frequencies(&shuffled)), want);
    }

    /// A nearly undamped pole gives two candidates 1e-14 apart (its natural frequency and
    /// its imaginary part): the bound samples them as one, and neither is the other's
    /// neighbour, so the bracket around a peak there reaches the next candidate.
    #[test]
    fn near_duplicate_candidates_are_one() {
        let (w0, zeta) = (0.0408, 3e-7);
        let pole = crate::linalg::C64::new(-zeta * w0, w0 * (1.0 - zeta * zeta).sqrt());
        let poles = [pole, pole.conj(), crate::linalg::C64::new(-0.3, 0.0)];
        let raw = candidate_frequencies(&poles);
        assert!(
            raw.iter()
                .any(|&a| raw.iter().any(|&b| a != b && (a - b).abs() <= 1e-12 * a)),
            "the test needs two candidates closer than 1e-12: {raw:?}"
        );
        let c = bound_candidates(&poles);
        assert!(
            c.windows(2).all(|p| p[1] > p[0] * (1.0 + SAME_FREQUENCY)),
            "{c:?}"
        );
        let (left, right) = neighbours(&raw, w0);
        assert!(
            left < w0 * (1.0 - 1e-6) && right > w0 * (1.0 + 1e-6),
            "{left} {right}"
        );
    }

    /// P11 = [a/(s+1); b], P12 = [0; 1], P21 = 1: z₁ = a/(s+1)·w is out of the
    /// controller's reach, so the bound is max_ω |a/(jω+1)| = a (at ω = 0); with z₂ alone
    /// (P12 and P21 square, everything reachable) there is no bound.
    #[test]
    fn parrott_bound_of_an_unreachable_output() {
        let (a, b) = (3.0, 0.5);
        let p = StateSpace::new(
            DMatrix::from_element(1, 1, -1.0),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::from_row_slice(3, 1, &[a, 0.0, 0.0]),
            DMatrix::from_row_slice(3, 2, &[0.0, 0.0, b, 1.0, 1.0, 0.0]),
            None,
        )
        .unwrap();
        let lb = parrott_lower_bound(&p, 2, 1);
        assert!((lb - a).abs() <= 1e-12 * a, "{lb}");
        let sq = StateSpace::new(
            p.a.clone(),
            p.b.clone(),
            p.c.rows(1, 2).into_owned(),
            p.d.rows(1, 2).into_owned(),
            None,
        )
        .unwrap();
        assert_eq!(parrott_lower_bound(&sq, 1, 1), 0.0);
    }

    /// The same random stable system in coordinates scaled over 1e±s: the same norm (on
    /// the unbalanced Hessenberg form it came out 7e-5 low at 1e±4 already, and 43 % low
    /// for a 12-state loop of tests/python/test_hinf_ill_conditioned.py).
    #[test]
    fn badly_scaled_realization() {
        use crate::linalg::tests_support::lcg;
        let mut seed = 11u64;
        let mut r = || lcg(&mut seed);
        let n = 12;
        let mut a = DMatrix::from_fn(n, n, |_, _| r());
        a -= DMatrix::identity(n, n) * 4.0;
        let b = DMatrix::from_fn(n, 3, |_, _| r());
        let c = DMatrix::from_fn(3, n, |_, _| r());
        let d = DMatrix::from_fn(3, 3, |_, _| 0.1 * r());
        let sys = StateSpace::new(a, b, c, d, None).unwrap();
        let (g0, w0) = hinf_norm(&sys, 1e-10).unwrap();
        for s in [4.0, 6.0, 8.0, 10.0] {
            let t: Vec<f64> = (0..n)
                .map(|i| 10f64.powf(-s + 2.0 * s * i as f64 / (n - 1) as f64))
                .collect();
            // x = D⁻¹ x̃, D = diag(t): D A D⁻¹, D B, C D⁻¹
            let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(t));
            let di = DMatrix::from_diagonal(&d.diagonal().map(|x| 1.0 / x));
            let scaled = sys.similarity(&di, &d);
            let (g, w) = hinf_norm(&scaled, 1e-10).unwrap();
            assert!((g - g0).abs() <= 1e-8 * g0, "1e±{s}: {g} against {g0}");
            assert!(
                (w - w0).abs() <= 1e-3 * w0.max(1.0),
                "1e±{s}: at {w} against {w0}"
            );
        }
    }

    #[test]
    fn second_order_peak() {
        // 1/(s² + 2ζω s + ω²): peak 1/(2ζ√(1−ζ²) ω²) at ω√(1−2ζ²)
        for &(z, w) in &[(0.05, 3.0), (0.2, 1.0), (0.5, 10.0), (0.01, 0.7)] {
            let s = resonance(z, w);
            let (g, wp) = hinf_norm(&s, 1e-9).unwrap();
            let gex = 1.0 / (2.0 * z * (1.0 - z * z).sqrt() * w * w);
            let wex = w * (1.0 - 2.0 * z * z).sqrt();
            assert!((g - gex).abs() < 1e-8 * gex, "z={z} g={g} gex={gex}");
            assert!((wp - wex).abs() < 1e-3 * wex, "wp={wp} wex={wex}");
        }
    }

    /// The level-set certificate agrees with the norm on either side of it: resonances of
    /// known peak (continuous), the discrete 1/(z − a), a feedthrough at or above the level,
    /// and it rejects unstable systems and levels that are not positive.
    #[test]
    fn norm_below_certifies_either_side_of_the_norm() {
        for &(z, w) in &[(0.05, 3.0), (0.2, 1.0), (0.01, 0.7)] {
            let s = resonance(z, w);
            let g = 1.0 / (2.0 * z * (1.0 - z * z).sqrt() * w * w);
            assert!(hinf_norm_below(&s, g * (1.0 + 1e-6)).unwrap(), "z={z}");
            assert!(!hinf_norm_below(&s, g * (1.0 - 1e-6)).unwrap(), "z={z}");
            assert!(!hinf_norm_below(&s, 0.5 * g).unwrap(), "z={z}");
        }
        for &a in &[0.9, -0.8] {
            let s = first_order(a, 1.0, 0.0, Some(0.01));
            let g = 1.0 / (1.0 - f64::abs(a));
            assert!(hinf_norm_below(&s, g * (1.0 + 1e-6)).unwrap(), "a={a}");
            assert!(!hinf_norm_below(&s, g * (1.0 - 1e-4)).unwrap(), "a={a}");
        }
        // G = 2 − 1/(s+1): the supremum 2 is the feedthrough's
        let s = first_order(-1.0, -1.0, 2.0, None);
        assert!(hinf_norm_below(&s, 2.0 * (1.0 + 1e-6)).unwrap());
        assert!(!hinf_norm_below(&s, 2.0).unwrap());
        for unstable in [
            first_order(0.5, 1.0, 0.0, None),
            first_order(1.5, 1.0, 0.0, Some(0.01)),
        ] {
            assert!(matches!(
                hinf_norm_below(&unstable, 10.0),
                Err(HinfError::Unstable(_))
            ));
        }
        for level in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                hinf_norm_below(&s, level),
                Err(HinfError::InvalidArgument(_))
            ));
        }
    }

    #[test]
    fn feedthrough_dominates_and_unstable() {
        // G = 2 - 1/(s+1): |G(jw)| increases from 1 to 2 at infinity
        let s = first_order(-1.0, -1.0, 2.0, None);
        let (g, w) = hinf_norm(&s, 1e-9).unwrap();
        assert!((g - 2.0).abs() < 1e-8 && w.is_infinite());
        let mut u = s.clone();
        u.a[(0, 0)] = 1.0;
        assert!(matches!(hinf_norm(&u, 1e-6), Err(HinfError::Unstable(_))));
    }

    #[test]
    fn discrete_norm() {
        // y_{k+1} = a y_k + u_k, G(z) = 1/(z-a): peak at z = 1 for a>0: 1/(1-a); at z=-1 for a<0
        for &a in &[0.9, -0.8] {
            let s = first_order(a, 1.0, 0.0, Some(0.01));
            let (g, w) = hinf_norm(&s, 1e-9).unwrap();
            assert!((g - 1.0 / (1.0 - a.abs())).abs() < 1e-7, "a={a} g={g}");
            let wex = if a > 0.0 {
                0.0
            } else {
                std::f64::consts::PI / 0.01
            };
            assert!((w - wex).abs() < 1e-3 * (1.0 + wex), "w={w}");
        }
        // discretised lightly damped mode: compare with dense grid
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.2]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let s = StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap();
        let d = crate::convert::c2d_zoh(&s, 0.1).unwrap();
        let (g, w) = hinf_norm(&d, 1e-10).unwrap();
        let mut best = 0.0;
        for k in 0..20000 {
            let wk = k as f64 * std::f64::consts::PI / 0.1 / 20000.0;
            best = f64::max(best, sigma_max_c(&d.freqresp(wk).unwrap()).unwrap());
        }
        assert!(
            g >= best * (1.0 - 1e-9) && g <= best * 1.001,
            "g={g} grid={best}"
        );
        assert!((w - 2.0).abs() < 0.05, "w={w}");
    }
}
