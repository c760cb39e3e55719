//! H∞ output-feedback synthesis (general Glover–Doyle central controller).

use crate::balance::balance_states;
use crate::convert::{unit_bilinear_c2d, unit_bilinear_d2c};
use crate::error::HinfError;
use crate::linalg::{self, hstack, inv, orth_complement, sigma_max, svd, vstack, C64};
use crate::norm::hinf_norm;
use crate::riccati::{care, CareDiagnostics, CareOptions};
use crate::ss::StateSpace;
use nalgebra::DMatrix;
use serde::Serialize;
use std::cell::Cell;
use std::time::{Duration, Instant};

/// Options of [`synthesize`].
#[derive(Debug, Clone)]
pub struct Options {
    /// Relative tolerance of the γ bisection (default 1e-4).
    pub tol: f64,
    /// The returned controller is computed at `margin · γ_opt` (default 1.01).
    pub margin: f64,
    /// Relative PSD tolerance: X ≥ 0 is accepted if `λmin(X) ≥ −psd_tol·max(λmax(X), s)`
    /// with `s = ‖Q‖/(2‖A‖)` the natural scale of the Riccati solution (so that an X that
    /// is zero up to rounding is accepted); likewise for Y.
    pub psd_tol: f64,
    /// Riccati options (imaginary-axis margin, Newton refinement).
    pub care: CareOptions,
    /// Balance the plant states (TB01ID style) before synthesis (default true).
    pub balance: bool,
    /// Relative tolerance of the closed-loop H∞ norm verification (default 1e-8).
    pub norm_tol: f64,
    /// Upper limit of the γ search (default 1e12).
    pub gamma_max: f64,
    /// Relative tolerance of the rank / PBH / jω-zero tests (default 1e-9).
    pub rank_tol: f64,
    /// An estimate of γ_opt (for instance from a neighbouring design: γ_opt grows almost in
    /// proportion to a performance weight). The bracket then starts at the hint and widens
    /// geometrically from a factor 1.01 (squared at each step) instead of doubling from 1;
    /// a wrong hint costs a few extra tests, never a wrong result. Default `None`.
    pub gamma_hint: Option<f64>,
    /// A γ at or below which the problem is known to be infeasible (γ_opt ≥ it), for
    /// instance the `gamma_lower` of a problem that this one is at least as hard as (the
    /// controller FMU's sensor-noise scales: a disturbance input scaled up cannot lower
    /// γ_opt). The search makes no test at or below it, so with a hint just above it one
    /// feasible test can end the search. A floor that is too high costs optimality (γ_opt is
    /// then the smallest feasible γ tested above it), never feasibility. Default `None`.
    pub gamma_floor: Option<f64>,
    /// Cayley parameters τ and doubling step counts of the X and Y equations from a nearby
    /// synthesis (its [`HinfSolution::cayley`]; the controller FMU's sensor-noise scales):
    /// every γ test expected to be feasible then starts with the doubling algorithm at τ,
    /// capped a few steps above the count, instead of with the Hamiltonian's eigenvalues
    /// (stage 2 of [`care`]), as the tests after the first feasible one of a search do. The
    /// doubling result is accepted only after the checks of the Schur path; otherwise the
    /// eigenvalues decide as without it, so a τ that does not fit costs time, never the
    /// result. Default none.
    pub cayley: [Option<(f64, usize)>; 2],
    /// Verify the returned controller's closed loop (default true). With `false` the
    /// closed loop is not formed: `closed_loop_norm` and `peak_frequency` are NaN and the
    /// controller is unchecked until [`verify_solution`] has run on it — for callers that
    /// try several plants and reject most on other grounds before using one. A first test
    /// that ends the search if it is feasible (step 5 of [`synthesize`]: γ_P(1 + tol/2)
    /// above the Parrott bound γ_P, or a hint within tol above `gamma_floor`) is left to
    /// [`verify_solution`] as well: the controller is computed at `margin` times that γ
    /// straight away, which saves one solution of the two Riccati equations (about a third
    /// of a synthesis of the paper's plants), and `gamma_opt_tested` is false. When that γ
    /// is feasible (the bound attained, as on the paper's plants) this is the controller and
    /// γ_opt of the search with `true`; when it is not, [`confirm_gamma_opt`] redoes the
    /// search and replaces the controller. Other searches and their controllers are those
    /// of `true`.
    pub verify: bool,
    /// Compute the closed loop's H∞ norm in the verification (default true). With `false`
    /// the verification certifies `‖F_l(P, K)‖∞ < γ(1 + 1e-6)` by one level-set test
    /// ([`crate::norm::hinf_norm_below`]) and computes the norm only when that test cannot
    /// certify it; a certified solution has `closed_loop_norm` and `peak_frequency` NaN —
    /// for callers that need a verified controller, not the number.
    pub closed_loop_norm: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tol: 1e-4,
            margin: 1.01,
            psd_tol: 1e-8,
            care: CareOptions::default(),
            balance: true,
            norm_tol: 1e-8,
            gamma_max: 1e12,
            rank_tol: 1e-9,
            gamma_hint: None,
            gamma_floor: None,
            cayley: [None; 2],
            verify: true,
            closed_loop_norm: true,
        }
    }
}

/// One step of the γ-iteration.
#[derive(Debug, Clone, Serialize)]
pub struct IterRecord {
    /// γ tested.
    pub gamma: f64,
    /// Whether a controller achieving ‖T_zw‖∞ < γ exists (by the Riccati tests).
    pub feasible: bool,
    /// Why it is infeasible (or "ok").
    pub reason: String,
}

/// Result of [`synthesize`].
#[derive(Debug, Clone)]
pub struct HinfSolution {
    /// Central controller u = K y (same time domain as the plant).
    pub controller: StateSpace,
    /// Smallest feasible γ found by the bisection (within `tol`).
    pub gamma_opt: f64,
    /// The largest γ known to be infeasible: the largest infeasible test, or the Parrott
    /// lower bound when the search ended at a feasible test just above it (step 5 of
    /// [`synthesize`]); γ_opt lies in `(gamma_lower, gamma_opt]`.
    pub gamma_lower: f64,
    /// γ at which the returned controller was computed (`margin · gamma_opt`).
    pub gamma: f64,
    /// Whether `gamma_opt` is a tested γ. False only with `Options::verify = false` when the
    /// test that would have ended the search was left to [`confirm_gamma_opt`]
    /// ([`Options::verify`]): `gamma_opt` is then the γ of that test (γ_P(1 + tol/2) above
    /// the Parrott bound, or the hint), the controller computed at `margin · gamma_opt` (the
    /// result of the search when that γ is feasible), and the test has not been made.
    pub gamma_opt_tested: bool,
    /// The Cayley parameters and doubling step counts of the last γ tests whose X and Y
    /// equations were solved by doubling, for [`Options::cayley`] of a nearby synthesis.
    pub cayley: [Option<(f64, usize)>; 2],
    /// Verified closed-loop H∞ norm ‖F_l(P, K)‖∞.
    pub closed_loop_norm: f64,
    /// Frequency (rad/s) of the closed-loop peak.
    pub peak_frequency: f64,
    /// The γ-iteration history.
    pub iterations: Vec<IterRecord>,
    /// Wall-clock time of the synthesis.
    pub elapsed: Duration,
}

/// Normalised continuous plant with D22 removed and the data to undo the scaling.
#[derive(Debug, Clone)]
struct Normalized {
    a: DMatrix<f64>,
    b1: DMatrix<f64>,
    b2: DMatrix<f64>,
    c1: DMatrix<f64>,
    c2: DMatrix<f64>,
    d11: DMatrix<f64>,
    /// u = tu · ũ
    tu: DMatrix<f64>,
    /// ỹ = ty · y
    ty: DMatrix<f64>,
    m1: usize,
    m2: usize,
    p1: usize,
    p2: usize,
}

struct Parts {
    a: DMatrix<f64>,
    b1: DMatrix<f64>,
    b2: DMatrix<f64>,
    c1: DMatrix<f64>,
    c2: DMatrix<f64>,
    d11: DMatrix<f64>,
    d12: DMatrix<f64>,
    d21: DMatrix<f64>,
    d22: DMatrix<f64>,
}

fn partition(p: &StateSpace, nmeas: usize, ncon: usize) -> Result<Parts, HinfError> {
    p.validate()?;
    let (pp, mm) = (p.noutputs(), p.ninputs());
    if ncon == 0 || nmeas == 0 || ncon > mm || nmeas > pp {
        return Err(HinfError::Dimension(format!(
            "need 1 <= ncon <= {mm} inputs and 1 <= nmeas <= {pp} outputs (got ncon={ncon}, nmeas={nmeas})"
        )));
    }
    let (m1, p1) = (mm - ncon, pp - nmeas);
    Ok(Parts {
        a: p.a.clone(),
        b1: p.b.columns(0, m1).into_owned(),
        b2: p.b.columns(m1, ncon).into_owned(),
        c1: p.c.rows(0, p1).into_owned(),
        c2: p.c.rows(p1, nmeas).into_owned(),
        d11: p.d.view((0, 0), (p1, m1)).into_owned(),
        d12: p.d.view((0, m1), (p1, ncon)).into_owned(),
        d21: p.d.view((p1, 0), (nmeas, m1)).into_owned(),
        d22: p.d.view((p1, m1), (nmeas, ncon)).into_owned(),
    })
}

fn pbh_uncontrollable(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    lam: C64,
    rtol: f64,
) -> Result<bool, HinfError> {
    let n = a.nrows();
    let mut m = DMatrix::<C64>::zeros(n, n + b.ncols());
    for i in 0..n {
        for j in 0..n {
            m[(i, j)] = C64::new(a[(i, j)], 0.0);
        }
        m[(i, i)] -= lam;
        for j in 0..b.ncols() {
            m[(i, n + j)] = C64::new(b[(i, j)], 0.0);
        }
    }
    let scale = a.norm() + b.norm() + lam.norm();
    let s = nalgebra::SVD::try_new(m, false, false, linalg::EPS, 10_000)
        .ok_or_else(|| HinfError::NoConvergence("SVD in PBH test".into()))?;
    let smin = s
        .singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    Ok(smin <= rtol.sqrt() * 1e-2 * scale.max(f64::MIN_POSITIVE))
}

/// Frequencies ω of invariant zeros on the imaginary axis of (A, B, C, D) with D of full
/// column rank: the zeros are the eigenvalues of `A − B D⁺ C` that are unobservable
/// through `(I − D D⁺) C`.
fn jw_zeros_full_column(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    rtol: f64,
) -> Result<Option<f64>, HinfError> {
    let (u, s, vt) = svd(d)?;
    // D⁺ = V S⁻¹ U'
    let sinv = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        s.len(),
        s.iter().map(|x| 1.0 / x),
    ));
    let dp = vt.transpose() * sinv * u.transpose();
    let at = a - b * &dp * c;
    let ct = (DMatrix::<f64>::identity(d.nrows(), d.nrows()) - d * &dp) * c;
    let ev = crate::decomp::eigvals(&at)?;
    let na = linalg::norm1(&at).max(1e-300);
    for lam in ev {
        if lam.re.abs() <= 1e-8 * (lam.norm() + 1e-3 * na) {
            // unobservable through ct?  (dual PBH)
            if pbh_uncontrollable(&at.transpose(), &ct.transpose(), lam, rtol)? {
                return Ok(Some(lam.im.abs()));
            }
        }
    }
    Ok(None)
}

/// Check the standing assumptions of H∞ output-feedback synthesis.
///
/// # Purpose
/// For the (continuous) plant `P = [A B1 B2; C1 D11 D12; C2 D21 D22]` partitioned with the
/// last `ncon` inputs as controls and the last `nmeas` outputs as measurements, verify
/// 1. (A, B2) stabilizable and (C2, A) detectable — PBH rank test at every eigenvalue of A
///    with `Re λ ≥ −1e-8·max(1, |λ|)`;
/// 2. D12 full column rank, D21 full row rank (SVD, relative tolerance `rank_tol`);
/// 3. `[A − jωI, B2; C1, D12]` full column rank for all ω (no jω-axis invariant zero of
///    P12) and `[A − jωI, B1; C2, D21]` full row rank for all ω (P21). Since D12 has full
///    column rank, every finite invariant zero of P12 is an eigenvalue of
///    `A − B2 D12⁺ C1` unobservable through `(I − D12 D12⁺) C1`; those on the imaginary
///    axis are reported with their ω (dually for P21 by transposition).
///
/// # Errors
/// [`HinfError::NotStabilizable`], [`HinfError::NotDetectable`],
/// [`HinfError::D12RankDeficient`], [`HinfError::D21RankDeficient`],
/// [`HinfError::JwZeroP12`] / [`HinfError::JwZeroP21`] (with ω in rad/s), or
/// [`HinfError::Dimension`]. Discrete plants are checked after the bilinear map
/// (see [`synthesize`]), and the reported eigenvalue / frequency is mapped back
/// (z = (1+w)/(1−w), ω = 2·atan(ω_w)/dt in rad/s).
pub fn check_assumptions(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    rank_tol: f64,
) -> Result<(), HinfError> {
    let p = partition(plant, nmeas, ncon)?;
    let ev = crate::decomp::eigvals(&p.a)?;
    for &lam in &ev {
        if lam.re >= -1e-8 * lam.norm().max(1.0) {
            if pbh_uncontrollable(&p.a, &p.b2, lam, rank_tol)? {
                return Err(HinfError::NotStabilizable {
                    re: lam.re,
                    im: lam.im,
                });
            }
            if pbh_uncontrollable(&p.a.transpose(), &p.c2.transpose(), lam, rank_tol)? {
                return Err(HinfError::NotDetectable {
                    re: lam.re,
                    im: lam.im,
                });
            }
        }
    }
    let r12 = linalg::rank(&p.d12, rank_tol)?;
    if r12 < ncon || p.d12.iter().all(|&x| x == 0.0) {
        return Err(HinfError::D12RankDeficient {
            rank: if p.d12.iter().all(|&x| x == 0.0) {
                0
            } else {
                r12
            },
            cols: ncon,
        });
    }
    let r21 = linalg::rank(&p.d21, rank_tol)?;
    if r21 < nmeas || p.d21.iter().all(|&x| x == 0.0) {
        return Err(HinfError::D21RankDeficient {
            rank: if p.d21.iter().all(|&x| x == 0.0) {
                0
            } else {
                r21
            },
            rows: nmeas,
        });
    }
    if let Some(w) = jw_zeros_full_column(&p.a, &p.b2, &p.c1, &p.d12, rank_tol)? {
        return Err(HinfError::JwZeroP12 { omega: w });
    }
    if let Some(w) = jw_zeros_full_column(
        &p.a.transpose(),
        &p.c2.transpose(),
        &p.b1.transpose(),
        &p.d21.transpose(),
        rank_tol,
    )? {
        return Err(HinfError::JwZeroP21 { omega: w });
    }
    Ok(())
}

/// Express an assumption error found on the bilinear (w-domain) image of a discrete plant
/// in discrete terms: eigenvalues z = (1+w)/(1−w), frequencies ω = 2·atan(ω_w)/dt rad/s.
fn to_discrete_terms(e: HinfError, dt: f64) -> HinfError {
    let zmap = |re: f64, im: f64| {
        let w = C64::new(re, im);
        let z = (C64::new(1.0, 0.0) + w) / (C64::new(1.0, 0.0) - w);
        (z.re, z.im)
    };
    match e {
        HinfError::NotStabilizable { re, im } => {
            let (re, im) = zmap(re, im);
            HinfError::NotStabilizable { re, im }
        }
        HinfError::NotDetectable { re, im } => {
            let (re, im) = zmap(re, im);
            HinfError::NotDetectable { re, im }
        }
        HinfError::JwZeroP12 { omega } => HinfError::JwZeroP12 {
            omega: 2.0 * omega.atan() / dt,
        },
        HinfError::JwZeroP21 { omega } => HinfError::JwZeroP21 {
            omega: 2.0 * omega.atan() / dt,
        },
        other => other,
    }
}

/// Normalise D12 = [0; I], D21 = [0 I] by orthogonal transforms of w and z and
/// invertible transforms of u and y (SLICOT SB10PD).
fn normalize(p: &Parts) -> Result<Normalized, HinfError> {
    let (p1, m2) = p.d12.shape();
    let (p2, m1) = p.d21.shape();
    // D12 = U S V'
    let (u12, s12, vt12) = svd(&p.d12)?;
    let uperp = orth_complement(&u12)?;
    let u1 = hstack(&[&uperp, &u12])?; // p1 x p1 orthogonal, U1' D12 = [0; S V']
    let s12i = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        m2,
        s12.iter().map(|x| 1.0 / x),
    ));
    let tu = vt12.transpose() * &s12i; // u = tu ũ
                                       // D21 = U S V'
    let (u21, s21, vt21) = svd(&p.d21)?;
    let v21 = vt21.transpose(); // m1 x p2
    let vperp = orth_complement(&v21)?;
    let v2 = hstack(&[&vperp, &v21])?; // m1 x m1 orthogonal, w = V2 w̃
    let s21i = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        p2,
        s21.iter().map(|x| 1.0 / x),
    ));
    let ty = &s21i * u21.transpose(); // ỹ = ty y
    Ok(Normalized {
        a: p.a.clone(),
        b1: &p.b1 * &v2,
        b2: &p.b2 * &tu,
        c1: u1.transpose() * &p.c1,
        c2: &ty * &p.c2,
        d11: u1.transpose() * &p.d11 * &v2,
        tu,
        ty,
        m1,
        m2,
        p1,
        p2,
    })
}

/// The frequency-wise lower bound of [`crate::norm::parrott_lower_bound`] on γ_opt of the
/// normalised plant (D22 removed, so P = [A, [B1 B2]; [C1; C2], [D11 D12; D21 0]] with
/// D12 = [0; I], D21 = [0 I]); 0 if the plant cannot be formed.
fn parrott_bound(nz: &Normalized) -> f64 {
    let mut d = DMatrix::<f64>::zeros(nz.p1 + nz.p2, nz.m1 + nz.m2);
    d.view_mut((0, 0), (nz.p1, nz.m1)).copy_from(&nz.d11);
    for i in 0..nz.m2 {
        d[(nz.p1 - nz.m2 + i, nz.m1 + i)] = 1.0;
    }
    for i in 0..nz.p2 {
        d[(nz.p1 + i, nz.m1 - nz.p2 + i)] = 1.0;
    }
    let sys = match (hstack(&[&nz.b1, &nz.b2]), vstack(&[&nz.c1, &nz.c2])) {
        (Ok(b), Ok(c)) => StateSpace::new(nz.a.clone(), b, c, d, None),
        _ => return 0.0,
    };
    match sys {
        Ok(sys) => crate::norm::parrott_lower_bound(&sys, nz.p1, nz.m1),
        Err(_) => 0.0,
    }
}

/// D11 lower bound γ₀ = max(σ̄[D1111 D1112], σ̄[D1111; D1121]) in normalised coordinates.
fn d11_bound(nz: &Normalized) -> Result<f64, HinfError> {
    let (r0, c0) = (nz.p1 - nz.m2, nz.m1 - nz.p2);
    let top = nz.d11.rows(0, r0).into_owned(); // [D1111 D1112]
    let left = nz.d11.columns(0, c0).into_owned(); // [D1111; D1121]
    Ok(sigma_max(&top)?.max(sigma_max(&left)?))
}

/// The record of the γ test at `g` with outcome `r` ([`feasible_at`]).
fn test_record(g: f64, r: &Result<Feasible, String>) -> IterRecord {
    IterRecord {
        gamma: g,
        feasible: r.is_ok(),
        reason: match r {
                Ok(fe) => format!(
                    "ok: rho(XY)/gamma^2 = {:.4}, Riccati X by {} ({} steps) Y by {} ({} steps), residuals X {:.1e} Y {:.1e}, eig X [{:.2e}, {:.2e}], eig Y [{:.2e}, {:.2e}], min|Re lambda(H)|/||H|| X {:.1e} Y {:.1e}",
                    fe.rho / (g * g),
                    fe.dx.method,
                    fe.dx.doubling_steps,
                    fe.dy.method,
                    fe.dy.doubling_steps,
                    fe.dx.residual_rel,
                    fe.dy.residual_rel,
                    fe.dx.min_eig,
                    fe.dx.max_eig,
                    fe.dy.min_eig,
                    fe.dy.max_eig,
                    fe.dx.min_real_rel,
                    fe.dy.min_real_rel
                ),
                Err(s) => s.clone(),
            },
    }
}

struct Feasible {
    rho: f64,
    x: DMatrix<f64>,
    y: DMatrix<f64>,
    f: DMatrix<f64>,
    l: DMatrix<f64>,
    dx: CareDiagnostics,
    dy: CareDiagnostics,
}

/// The acceptance tests of a Riccati solution of the γ test (`which` = "X" or "Y"):
/// stabilising (max Re of the closed-loop matrix < 0), relative residual ≤ 1e-6, and
/// positive semidefinite up to `psd_tol` times max(|λ_max(X)|, ‖Q‖_F / (2‖A‖_F)).
fn accept_riccati(
    which: &str,
    d: &CareDiagnostics,
    q: &DMatrix<f64>,
    a: &DMatrix<f64>,
    psd_tol: f64,
) -> Result<(), String> {
    if d.closed_loop_abscissa.is_nan() || d.closed_loop_abscissa >= 0.0 {
        return Err(format!(
            "{which} Riccati solution not stabilising (max Re = {:.3e})",
            d.closed_loop_abscissa
        ));
    }
    if d.residual_rel > 1e-6 {
        return Err(format!(
            "{which} Riccati residual too large ({:.2e})",
            d.residual_rel
        ));
    }
    let scale = linalg::normf(q) / (2.0 * linalg::normf(a)).max(f64::MIN_POSITIVE);
    if d.min_eig < -psd_tol * d.max_eig.abs().max(scale) {
        return Err(format!(
            "{which} not PSD (min eig {:.3e}, max eig {:.3e})",
            d.min_eig, d.max_eig
        ));
    }
    Ok(())
}

/// Riccati-based feasibility test at γ (Glover & Doyle 1988, general D11).
///
/// `cayley` carries the doubling algorithm's Cayley parameters of the X and Y equations
/// from one γ test to the next ([`CareDiagnostics::cayley_next`]): the closed-loop spectra,
/// and so the best parameters, change little between nearby γ.
fn feasible_at(
    nz: &Normalized,
    gamma: f64,
    opts: &Options,
    cayley: &Cell<[Option<(f64, usize)>; 2]>,
    expect_feasible: bool,
) -> Result<Feasible, String> {
    // a nearby γ's parameter, and a step cap a few steps above its count (a γ beyond the
    // feasibility boundary does not converge; the eigenvalue test then decides). A test
    // expected to be infeasible starts with the Hamiltonian's eigenvalues instead: their
    // imaginary-axis test is the usual outcome there, and it costs less than running the
    // doubling algorithm to its step cap first.
    let care_opts = |k: usize| match (opts.care.cayley, cayley.get()[k], expect_feasible) {
        (None, Some((tau, steps)), true) => CareOptions {
            cayley: Some(tau),
            doubling_steps: steps + 6,
            ..opts.care.clone()
        },
        _ => opts.care.clone(),
    };
    let keep = |k: usize, d: &CareDiagnostics| {
        if d.method == "doubling" && d.cayley_next.is_finite() && d.cayley_next > 0.0 {
            let mut c = cayley.get();
            c[k] = Some((d.cayley_next, d.doubling_steps));
            cayley.set(c);
        }
    };
    let n = nz.a.nrows();
    let (m1, m2, p1, p2) = (nz.m1, nz.m2, nz.p1, nz.p2);
    let g2 = gamma * gamma;
    let bound = d11_bound(nz).map_err(|e| e.to_string())?;
    if gamma <= bound * (1.0 + 1e-12) {
        return Err(format!("gamma <= D11 bound {bound:.6e}"));
    }
    // X equation
    let mut d12n = DMatrix::<f64>::zeros(p1, m2);
    for i in 0..m2 {
        d12n[(p1 - m2 + i, i)] = 1.0;
    }
    let d1dot = hstack(&[&nz.d11, &d12n]).map_err(|e| e.to_string())?; // p1 x (m1+m2)
    let bb = hstack(&[&nz.b1, &nz.b2]).map_err(|e| e.to_string())?;
    let mut rx = d1dot.transpose() * &d1dot;
    for i in 0..m1 {
        rx[(i, i)] -= g2;
    }
    let rxi =
        linalg::inv_equilibrated(&rx, "R = D1.'D1. - diag(γ²I, 0)").map_err(|e| e.to_string())?;
    let ax = &nz.a - &bb * &rxi * d1dot.transpose() * &nz.c1;
    let rr = -(&bb * &rxi * bb.transpose());
    let qx = nz.c1.transpose()
        * (DMatrix::<f64>::identity(p1, p1) - &d1dot * &rxi * d1dot.transpose())
        * &nz.c1;
    let sym = |m: DMatrix<f64>| (&m + m.transpose()) * 0.5;
    let (x, dx) = care(&ax, &sym(rr), &sym(qx.clone()), &care_opts(0))
        .map_err(|e| format!("X Riccati: {e}"))?;
    keep(0, &dx);
    accept_riccati("X", &dx, &qx, &ax, opts.psd_tol)?;
    // Y equation
    let mut d21n = DMatrix::<f64>::zeros(p2, m1);
    for i in 0..p2 {
        d21n[(i, m1 - p2 + i)] = 1.0;
    }
    let ddot1 = vstack(&[&nz.d11, &d21n]).map_err(|e| e.to_string())?; // (p1+p2) x m1
    let cc = vstack(&[&nz.c1, &nz.c2]).map_err(|e| e.to_string())?;
    let mut ry = &ddot1 * ddot1.transpose();
    for i in 0..p1 {
        ry[(i, i)] -= g2;
    }
    let ryi =
        linalg::inv_equilibrated(&ry, "R~ = D.1 D.1' - diag(γ²I, 0)").map_err(|e| e.to_string())?;
    let ay = &nz.a - &nz.b1 * ddot1.transpose() * &ryi * &cc;
    let ry_ = -(cc.transpose() * &ryi * &cc);
    let qy = &nz.b1
        * (DMatrix::<f64>::identity(m1, m1) - ddot1.transpose() * &ryi * &ddot1)
        * nz.b1.transpose();
    let (y, dy) = care(&ay.transpose(), &sym(ry_), &sym(qy.clone()), &care_opts(1))
        .map_err(|e| format!("Y Riccati: {e}"))?;
    keep(1, &dy);
    accept_riccati("Y", &dy, &qy, &ay, opts.psd_tol)?;
    // spectral radius condition
    let rho = if n == 0 {
        0.0
    } else {
        crate::decomp::eigvals(&(&x * &y))
            .map_err(|e| e.to_string())?
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    };
    if rho.is_nan() || rho >= g2 {
        return Err(format!("rho(XY) = {rho:.6e} >= gamma^2 = {g2:.6e}"));
    }
    let f = -(&rxi * (d1dot.transpose() * &nz.c1 + bb.transpose() * &x));
    let l = -((&nz.b1 * ddot1.transpose() + &y * cc.transpose()) * &ryi);
    Ok(Feasible {
        rho,
        x,
        y,
        f,
        l,
        dx,
        dy,
    })
}

/// Margins of a feasible γ test that vanish at the boundary of feasibility, each close to
/// linear in γ there: γ − √ρ(XY) (the coupling condition; ρ changes slowly with γ),
/// 1/λmax(X)² and 1/λmax(Y)² (X or Y growing without bound as 1/√(γ − γ*) when a pair of
/// Hamiltonian eigenvalues meets on the imaginary axis), and δ_X², δ_Y², δ the distance
/// of the Hamiltonians' eigenvalues from the axis (such a pair moves as √(γ − γ*)).
fn margins(fe: &Feasible, g: f64) -> [f64; 5] {
    let inv2 = |v: f64| 1.0 / (v * v).max(f64::MIN_POSITIVE);
    let delta = |d: &CareDiagnostics| {
        let v = d.min_real_rel * d.norm_h_balanced;
        v * v
    };
    [
        g - fe.rho.max(0.0).sqrt(),
        inv2(fe.dx.max_eig),
        inv2(fe.dy.max_eig),
        delta(&fe.dx),
        delta(&fe.dy),
    ]
}

/// The boundary of feasibility estimated from the feasible tests closest to it: each
/// margin of [`margins`] interpolated in γ through the three smallest feasible γ
/// (quadratic, Newton form; linear through two when only two are known or the quadratic
/// has no root below them) and extrapolated to its zero; the largest of those zeros (the
/// first condition to fail as γ decreases) if it lies inside (lo, hi), with the smallest
/// feasible γ it was extrapolated from and the index of that margin in [`margins`].
fn boundary_estimate(points: &[(f64, [f64; 5])], lo: f64, hi: f64) -> Option<(f64, f64, usize)> {
    let mut p: Vec<&(f64, [f64; 5])> = points.iter().collect();
    p.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
    let (b, a) = (p.first()?, p.get(1)?); // γ_b < γ_a < γ_c
    let c = p.get(2);
    let (gb, ga) = (b.0, a.0);
    if ga.is_nan() || gb.is_nan() || ga <= gb {
        return None;
    }
    let mut best: Option<(f64, usize)> = None;
    for i in 0..5 {
        let (mb, ma) = (b.1[i], a.1[i]);
        // decreasing towards smaller γ, still positive at γ_b
        if !(mb.is_finite() && ma.is_finite() && mb > 0.0 && ma > mb) {
            continue;
        }
        let s1 = (ma - mb) / (ga - gb);
        let linear = gb - mb / s1;
        // m(γ_b + x) = m_b + s1 x + s2 x (x − h), h = γ_a − γ_b: the root x < 0 nearest 0
        let quadratic = c.filter(|c| c.0 > ga && c.1[i].is_finite()).and_then(|c| {
            let h = ga - gb;
            let s2 = ((c.1[i] - ma) / (c.0 - ga) - s1) / (c.0 - gb);
            let (qa, qb, qc) = (s2, s1 - s2 * h, mb);
            let disc = qb * qb - 4.0 * qa * qc;
            if qa == 0.0 || disc.is_nan() || disc < 0.0 {
                return None;
            }
            let sq = disc.sqrt();
            // numerically stable roots
            let q = -0.5 * (qb + qb.signum() * sq);
            let roots = [q / qa, if q != 0.0 { qc / q } else { f64::NAN }];
            roots
                .into_iter()
                .filter(|x| x.is_finite() && *x < 0.0)
                .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |v| v.max(x))))
                .map(|x| gb + x)
        });
        let z = quadratic.unwrap_or(linear);
        if z.is_finite() && z < gb && best.is_none_or(|(v, _)| z > v) {
            best = Some((z, i));
        }
    }
    best.filter(|&(z, _)| z > lo && z < hi)
        .map(|(z, i)| (z, gb, i))
}

/// Central controller for the normalised plant (Zhou, Doyle & Glover 1996, Thm 17.?/
/// Glover & Doyle 1988 Thm 3; SLICOT SB10RD), in the normalised u/y coordinates.
fn central_controller(nz: &Normalized, gamma: f64, fe: &Feasible) -> Result<StateSpace, HinfError> {
    let n = nz.a.nrows();
    let (m1, m2, p1, p2) = (nz.m1, nz.m2, nz.p1, nz.p2);
    let g2 = gamma * gamma;
    let (r0, c0) = (p1 - m2, m1 - p2);
    let d1111 = nz.d11.view((0, 0), (r0, c0)).into_owned();
    let d1112 = nz.d11.view((0, c0), (r0, p2)).into_owned();
    let d1121 = nz.d11.view((r0, 0), (m2, c0)).into_owned();
    let d1122 = nz.d11.view((r0, c0), (m2, p2)).into_owned();
    let mut gi = -(&d1111 * d1111.transpose());
    for i in 0..r0 {
        gi[(i, i)] += g2;
    }
    let gii = inv(&gi, "γ²I − D1111 D1111'")?;
    let dh11 = -(&d1121 * d1111.transpose() * &gii * &d1112) - &d1122; // m2 x p2
    let f12 = fe.f.rows(c0, p2).into_owned();
    let f2 = fe.f.rows(m1, m2).into_owned();
    let l12 = fe.l.columns(r0, m2).into_owned();
    let l2 = fe.l.columns(p1, p2).into_owned();
    let zz = inv(
        &(DMatrix::<f64>::identity(n, n) - &fe.y * &fe.x / g2),
        "I − γ⁻²YX",
    )?;
    let bb = hstack(&[&nz.b1, &nz.b2])?;
    let c2f = &nz.c2 + &f12;
    let bh1 = -(&zz * &l2) + &zz * (&nz.b2 + &l12) * &dh11;
    let ch1 = &f2 - &dh11 * &c2f;
    let ah = &nz.a + &bb * &fe.f - &bh1 * &c2f;
    StateSpace::new(ah, bh1, ch1, dh11, None)
}

/// Un-normalise (u = tu ũ, ỹ = ty y) and undo the D22 loop shift:
/// K = K0 (I + D22 K0)⁻¹.
fn finish_controller(
    k0: &StateSpace,
    nz: &Normalized,
    d22: &DMatrix<f64>,
) -> Result<StateSpace, HinfError> {
    let k = StateSpace::new(
        k0.a.clone(),
        &k0.b * &nz.ty,
        &nz.tu * &k0.c,
        &nz.tu * &k0.d * &nz.ty,
        k0.dt,
    )?;
    if d22.iter().all(|&x| x == 0.0) {
        return Ok(k);
    }
    let nu = k.noutputs();
    let m = DMatrix::<f64>::identity(nu, nu) + &k.d * d22;
    let mi = inv(&m, "I + DK·D22 (loop shifting)")
        .map_err(|e| HinfError::IllPosed(format!("loop shift for D22: {e}")))?;
    let a = &k.a - &k.b * d22 * &mi * &k.c;
    let b = &k.b - &k.b * d22 * &mi * &k.d;
    let c = &mi * &k.c;
    let d = &mi * &k.d;
    StateSpace::new(a, b, c, d, k.dt)
}

struct Prepared {
    nz: Normalized,
    d22: DMatrix<f64>,
}

fn prepare(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    opts: &Options,
) -> Result<Prepared, HinfError> {
    let cplant = match plant.dt {
        None => plant.clone(),
        Some(_) => unit_bilinear_d2c(plant)?,
    };
    let design = if opts.balance {
        balance_states(&cplant)?.0
    } else {
        cplant
    };
    let parts = partition(&design, nmeas, ncon)?;
    check_assumptions(&design, nmeas, ncon, opts.rank_tol).map_err(|e| match plant.dt {
        None => e,
        Some(dt) => to_discrete_terms(e, dt),
    })?;
    let nz = normalize(&parts)?;
    Ok(Prepared { nz, d22: parts.d22 })
}

/// Test whether `‖F_l(P,K)‖∞ < γ` is achievable (after the standing-assumption checks).
/// Returns `Ok(Ok(()))` if feasible, `Ok(Err(reason))` if infeasible.
pub fn hinf_feasible(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    gamma: f64,
    opts: &Options,
) -> Result<Result<(), String>, HinfError> {
    let pr = prepare(plant, nmeas, ncon, opts)?;
    Ok(feasible_at(&pr.nz, gamma, opts, &Cell::new(opts.cayley), true).map(|_| ()))
}

fn controller_at(
    pr: &Prepared,
    gamma: f64,
    opts: &Options,
    dt: Option<f64>,
    cayley: &Cell<[Option<(f64, usize)>; 2]>,
) -> Result<StateSpace, HinfError> {
    let fe = feasible_at(&pr.nz, gamma, opts, cayley, true).map_err(HinfError::Infeasible)?;
    controller_from(pr, gamma, &fe, dt)
}

/// The central controller at `gamma` from the Riccati solutions `fe` of the test at it, in
/// the plant's coordinates and time domain.
fn controller_from(
    pr: &Prepared,
    gamma: f64,
    fe: &Feasible,
    dt: Option<f64>,
) -> Result<StateSpace, HinfError> {
    let k0 = central_controller(&pr.nz, gamma, fe)?;
    let kc = finish_controller(&k0, &pr.nz, &pr.d22)?;
    let kc = balance_states(&kc)?.0;
    match dt {
        None => Ok(kc),
        Some(t) => unit_bilinear_c2d(&kc, t),
    }
}

fn verify(
    plant: &StateSpace,
    k: &StateSpace,
    nmeas: usize,
    ncon: usize,
    gamma: f64,
    opts: &Options,
) -> Result<(f64, f64), HinfError> {
    let cl = plant.lft(k, nmeas, ncon)?;
    let unstable = |cl: &StateSpace| -> Result<HinfError, HinfError> {
        Ok(HinfError::VerificationFailed(format!(
            "closed loop is unstable (stability abscissa / spectral radius {:.6e}) at gamma = {gamma:.6e}",
            cl.stability_abscissa()?
        )))
    };
    if !opts.closed_loop_norm {
        // certified below the level, or the norm decides (a flagged eigenvalue)
        match crate::norm::hinf_norm_below(&cl, gamma * (1.0 + 1e-6)) {
            Ok(true) => return Ok((f64::NAN, f64::NAN)),
            Err(HinfError::Unstable(_)) => return Err(unstable(&cl)?),
            _ => {}
        }
    }
    // hinf_norm tests stability first (one eigenvalue computation for both)
    let (g, w) = match hinf_norm(&cl, opts.norm_tol) {
        Err(HinfError::Unstable(_)) => return Err(unstable(&cl)?),
        r => r?,
    };
    if g.is_nan() || g > gamma * (1.0 + 1e-6) {
        return Err(HinfError::VerificationFailed(format!(
            "closed-loop norm {g:.9e} exceeds gamma = {gamma:.9e}"
        )));
    }
    Ok((g, w))
}

/// Central H∞ controller at a fixed γ, verified on the closed loop.
/// Returns `(K, ‖F_l(P,K)‖∞, ω_peak)`.
pub fn synthesize_at(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    gamma: f64,
    opts: &Options,
) -> Result<(StateSpace, f64, f64), HinfError> {
    let pr = prepare(plant, nmeas, ncon, opts)?;
    let k = controller_at(&pr, gamma, opts, plant.dt, &Cell::new(opts.cayley))?;
    let (g, w) = verify(plant, &k, nmeas, ncon, gamma, opts)?;
    Ok((k, g, w))
}

/// H∞ optimal output-feedback synthesis by γ-iteration.
///
/// # Purpose
/// Finds (within `opts.tol`) the smallest γ for which a stabilising controller
/// `u = K y` with `‖F_l(P, K)‖∞ < γ` exists, and returns the central controller at
/// `opts.margin · γ_opt`. The plant is partitioned as in python-control / MATLAB
/// `hinfsyn`: the last `ncon` inputs are controls, the last `nmeas` outputs measurements.
/// D11 ≠ 0 and D22 ≠ 0 are allowed. Discrete plants (dt = Some) are handled through the
/// bilinear map `z = (1+s)/(1−s)`, which preserves stability and H∞ norms; the
/// continuous controller is mapped back and the closed loop verified in discrete time.
///
/// # Method
/// 1. Bilinear map (discrete only), TB01ID-style state balancing.
/// 2. Standing assumptions ([`check_assumptions`]).
/// 3. Normalisation D12 = [0; I], D21 = [0 I] by SVD (SB10PD); D22 removed by loop
///    shifting (Safonov, Limebeer & Chiang 1989).
/// 4. Feasibility at γ (Glover & Doyle 1988; Zhou, Doyle & Glover 1996 ch. 17):
///    γ > max(σ̄[D1111 D1112], σ̄[D1111' D1121']); X∞ = Ric(H∞) and Y∞ = Ric(J∞)
///    exist (no jω Hamiltonian eigenvalues, relative test) and are stabilising, X ≥ 0,
///    Y ≥ 0 (relative PSD test), ρ(XY) < γ². Riccati equations by [`care`].
/// 5. Bracket: the frequency-wise Parrott lower bound γ_P of the normalised plant
///    ([`crate::norm::parrott_lower_bound`]: every controller has
///    σ̄(T_zw(jω)) ≥ max(σ̄(Π₁₂P11), σ̄(P11Π₂₁)), the projectors onto the complements of the
///    range of P12 and the row space of P21); if it is above max(2γ₀, 1) (γ₀ the D11
///    bound) and, with `opts.gamma_hint`, at least a quarter of the hint: test
///    γ_P(1 + tol/2); if it is feasible, γ_opt ∈ [γ_P, γ_P(1 + tol/2)] and the search ends
///    (the bound is the lower end: no γ ≤ γ_P is feasible, so no test is made below it; on
///    the paper's plants the bound is attained within 1e-5 and this one test is the whole
///    search, `gamma_lower` = γ_P; with `opts.verify = false` this test, and a first test at a
///    hint within tol above `opts.gamma_floor`, are left to [`verify_solution`],
///    [`Options::verify`]); if it is infeasible, test the hint γ_h next (if it
///    is feasible, then just below it, γ_h(1 − tol/2), and down from it by 1.01, 1.01², …;
///    if not, up from it by 1.01, 1.01², 1.01⁴, …; without a hint by 2, 2², 2⁴, …). Without
///    a usable bound, start at max(2γ₀, 1) and multiply up / divide down by 10 to get an
///    infeasible/feasible pair (or start at the hint, and if it is feasible test
///    γ_h(1 − tol/2) next; widen by 1.01, 1.01², 1.01⁴, …).
///    Apart from that lower end and `opts.gamma_floor` (a γ the caller knows infeasible:
///    no test is made at or below it, and it is the lower end until a test above it is
///    infeasible) the bound only places tests; every other bracket end is a tested γ.
///    Then, until `(γ_hi − γ_lo) ≤ tol·γ_hi`: tests just above the
///    boundary estimated by extrapolating the margins of the feasible tests closest to it
///    (γ − √ρ(XY), 1/λmax(X)², 1/λmax(Y)², and the squared distances of the Hamiltonians'
///    eigenvalues from the axis, each nearly linear in γ at the boundary) by a fraction
///    of the extrapolation distance (3 % close in, up to a half far out),
///    then just below the new γ_hi (that test, expected infeasible, starts with the
///    Hamiltonians' eigenvalues rather than the doubling algorithm); an estimate at or
///    below γ_lo makes the next tests creep up from γ_lo by tol, 4·tol, 16·tol, … of γ_lo;
///    after any test that proves the estimate wrong, one
///    bisection step (geometric while γ_hi > 2γ_lo).
/// 6. Central controller (D11 ≠ 0 formulas, SB10RD) at `margin·γ_opt`, un-normalised,
///    `K = K0 (I + D22 K0)⁻¹`.
/// 7. Verification: F_l(P, K) must be stable with `‖·‖∞ ≤ γ(1 + 1e-6)` (computed with
///    [`hinf_norm`], or with `opts.closed_loop_norm = false` certified by one level-set
///    test, [`crate::norm::hinf_norm_below`]); otherwise γ is raised by 5 % (recorded in `iterations`) up to three
///    times, then [`HinfError::VerificationFailed`]. With `opts.verify = false` this step
///    is left to [`verify_solution`].
///
/// # References
/// K. Glover, J. C. Doyle, Systems & Control Letters 11 (1988) 167–172; J. C. Doyle,
/// K. Glover, P. Khargonekar, B. Francis, IEEE TAC 34 (1989); K. Zhou, J. C. Doyle,
/// K. Glover, "Robust and Optimal Control", Prentice Hall 1996, ch. 16–17; M. G. Safonov,
/// D. J. N. Limebeer, R. Y. Chiang, Int. J. Control 50 (1989); SLICOT SB10FD/SB10PD/
/// SB10QD/SB10RD, SB10DD (discrete).
///
/// # Errors
/// Assumption violations ([`check_assumptions`]), [`HinfError::Infeasible`] if no γ up
/// to `opts.gamma_max` is feasible, [`HinfError::IllPosed`] (loop shift / LFT),
/// [`HinfError::VerificationFailed`].
pub fn synthesize(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    opts: &Options,
) -> Result<HinfSolution, HinfError> {
    synthesize_deferring(plant, nmeas, ncon, opts, !opts.verify)
}

/// [`synthesize`], with `defer`: the test that would end a search from the Parrott bound
/// left to [`confirm_gamma_opt`] (see [`Options::verify`]).
fn synthesize_deferring(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    opts: &Options,
    defer: bool,
) -> Result<HinfSolution, HinfError> {
    let t0 = Instant::now();
    if !(opts.tol > 0.0 && opts.margin >= 1.0) {
        return Err(HinfError::InvalidArgument(format!(
            "need tol > 0 and margin >= 1 (tol = {}, margin = {})",
            opts.tol, opts.margin
        )));
    }
    let pr = prepare(plant, nmeas, ncon, opts)?;
    let g0 = d11_bound(&pr.nz)?;
    let mut iters = Vec::new();
    let cayley = Cell::new(opts.cayley);
    // the margins of the feasible tests, for the boundary estimate
    let feasible_points = std::cell::RefCell::new(Vec::<(f64, [f64; 5])>::new());
    let test_expecting = |g: f64, expect_feasible: bool, iters: &mut Vec<IterRecord>| -> bool {
        let r = feasible_at(&pr.nz, g, opts, &cayley, expect_feasible);
        if let Ok(fe) = &r {
            feasible_points.borrow_mut().push((g, margins(fe, g)));
        }
        iters.push(test_record(g, &r));
        r.is_ok()
    };
    let test = |g: f64, iters: &mut Vec<IterRecord>| -> bool { test_expecting(g, true, iters) };
    // bracket
    let infeasible_up_to_max = |iters: &Vec<IterRecord>| {
        HinfError::Infeasible(format!(
            "no feasible gamma up to {:.3e}; last reason: {}",
            opts.gamma_max,
            iters.last().map(|r| r.reason.clone()).unwrap_or_default()
        ))
    };
    let floor = opts
        .gamma_floor
        .filter(|f| f.is_finite() && *f > g0 && *f < opts.gamma_max);
    let hint = opts.gamma_hint.filter(|h| {
        h.is_finite()
            && *h > g0 * (1.0 + opts.tol)
            && *h <= opts.gamma_max
            && floor.is_none_or(|f| *h > f)
    });
    // from the start, divide (feasible) or multiply (infeasible) by f until the feasibility
    // changes: without a hint from max(2γ₀, 1) by 2, with one from the hint by 1.01, 1.01²,
    // 1.01⁴, ... (f squared after every step)
    // without a hint, from the frequency-wise (Parrott) lower bound γ_P when that is above
    // max(2γ₀, 1): first γ_P(1 + tol/2); if that is feasible, γ_opt lies in
    // [γ_P, γ_P(1 + tol/2)] and the search ends with that one test (on the paper's plants the
    // bound is attained within 1e-5); otherwise on by 2, 2², 2⁴, ... (on random plants the
    // bound was 0.03–0.5 of γ_opt). The bound is a theorem (σ̄ of the projected P11 at
    // frequencies, each a value no controller can go below), so it stands in for an
    // infeasible test at the lower end; evaluated in floating point it is accurate to far
    // better than tol/2 (the frequency responses are backward stable), while a Riccati test
    // just below γ_opt has Hamiltonian eigenvalues within rounding of the axis and cost up to
    // 50 ms on the paper's discrete Passenger plant (a doubling run to its step cap, then
    // the Schur method). Away from that one end the bound only chooses the test points.
    // With a hint the bound is used as well when it is at least a quarter of the hint (a
    // bound further below would be loose; a tight one ends the search in one test, as
    // without a hint); if the test at the bound is infeasible, the hint is tested next.
    // A hint can be far off: the controller FMU's SeatPosition synthesis at 5 ms (the
    // design's own sensor-noise weight) has γ_opt = 0.41 times its hint (the 1 ms design's
    // γ_opt) and a bound attained to 1e-5; from the hint it took 13 tests, from the bound 1.
    let parrott = parrott_bound(&pr.nz);
    let from_bound = parrott.is_finite()
        && parrott * (1.0 + 0.5 * opts.tol) > (2.0 * g0).max(1.0)
        && parrott * (1.0 + 0.5 * opts.tol) <= opts.gamma_max
        && hint.is_none_or(|h| parrott >= 0.25 * h)
        // (a floor above the test point makes that test infeasible for certain)
        && floor.is_none_or(|fl| parrott * (1.0 + 0.5 * opts.tol) > fl);
    let (start, mut f, square) = match hint {
        _ if from_bound => (parrott * (1.0 + 0.5 * opts.tol), 2.0, true),
        Some(h) => (h, 1.01_f64, true),
        None => (
            (2.0 * g0)
                .max(1.0)
                .max(floor.map_or(0.0, |fl| fl * (1.0 + opts.tol))),
            10.0,
            false,
        ),
    };
    // the lower end of the bracket if the test at `start` is feasible and ends the search:
    // the Parrott bound, or a floor within tol below a hint
    let ending = if from_bound {
        Some(parrott)
    } else {
        floor
            .map(|fl| fl.max(g0))
            .filter(|lo| hint == Some(start) && start - lo <= opts.tol * start)
    };
    // that test deferred: the controller's γ, margin·start, first; feasible there, its
    // controller is the one returned when `start` is feasible
    let deferred = ending.filter(|_| defer);
    if let Some(lower) = deferred {
        let gc = opts.margin * start;
        let r = feasible_at(&pr.nz, gc, opts, &cayley, true);
        iters.push(test_record(gc, &r));
        if let Ok(controller) =
            r.and_then(|fe| controller_from(&pr, gc, &fe, plant.dt).map_err(|e| e.to_string()))
        {
            return Ok(HinfSolution {
                controller,
                gamma_opt: start,
                gamma_lower: lower,
                gamma: gc,
                gamma_opt_tested: false,
                cayley: cayley.get(),
                closed_loop_norm: f64::NAN,
                peak_frequency: f64::NAN,
                iterations: iters,
                elapsed: t0.elapsed(),
            });
        }
        // infeasible at gc, so at `start`: on as after that test (the same search as
        // without the deferral)
    }
    let (mut lo, mut hi);
    if deferred.is_none() && test(start, &mut iters) {
        hi = start;
        lo = floor.map_or(g0, |fl| fl.max(g0));
        if from_bound {
            // feasible just above the Parrott bound: the bound is the lower end, without a
            // test below it (every controller has ‖T_zw‖∞ ≥ γ_P, so no γ ≤ γ_P is feasible),
            // and γ_P(1 + tol/2) − γ_P ≤ tol·γ_P(1 + tol/2) ends the search
            lo = parrott;
        } else {
            // from a hint: first just below it (a hint can be a neighbouring problem's γ_opt
            // to a few digits), then down by 1.01, 1.01², …
            let from_hint = hint.is_some();
            for step in 0..200 {
                // (a floor within tol below the hint ends the search at the hint)
                if hi - lo <= opts.tol * hi {
                    break;
                }
                // down by f, or, once two feasible tests estimate the boundary, to just
                // below it (from a hint: first just below it)
                let first_below = from_hint && step == 0;
                let gn = match boundary_estimate(&feasible_points.borrow(), g0, hi) {
                    _ if first_below => start * (1.0 - 0.5 * opts.tol),
                    Some((e, _, _)) => e * (1.0 - 0.4 * opts.tol),
                    None => hi / f,
                };
                if gn <= g0 * (1.0 + opts.tol) || gn <= lo || gn < 1e-12 {
                    break;
                }
                // (just below a hint the test is expected to be infeasible)
                if !test_expecting(gn, !first_below, &mut iters) {
                    lo = gn;
                    break;
                }
                hi = gn;
                if square && !first_below {
                    f *= f;
                }
            }
        }
    } else {
        lo = floor.map_or(start, |fl| fl.max(start));
        // infeasible at the bound: the hint next (then widening from it as from a hint)
        let mut hint_next = hint.filter(|&h| from_bound && h > lo * (1.0 + opts.tol));
        let mut at_hint;
        loop {
            let gn = match hint_next.take() {
                Some(h) => {
                    f = 1.01;
                    at_hint = true;
                    h
                }
                None => {
                    at_hint = false;
                    (lo * f).min(opts.gamma_max)
                }
            };
            if gn <= lo {
                return Err(infeasible_up_to_max(&iters));
            }
            if test(gn, &mut iters) {
                hi = gn;
                break;
            }
            lo = gn;
            if square {
                f *= f;
            }
        }
        // feasible at the hint: just below it (a hint from a neighbouring problem can be its
        // γ_opt to a few digits: the controller FMU's noise scales 1, 2 and 3 of
        // SeatPosition at 5 ms have the same γ_opt), then down from it by 1.01, 1.01², …
        if at_hint {
            let mut gn = hi * (1.0 - 0.5 * opts.tol);
            let mut f = 1.01_f64;
            while gn > lo * (1.0 + opts.tol) && gn < hi {
                if !test_expecting(gn, false, &mut iters) {
                    lo = gn;
                    break;
                }
                hi = gn;
                gn = (hi / f).max(lo * (1.0 + 2.0 * opts.tol));
                f *= f;
            }
        }
    }
    // narrowing: steps aimed at the boundary estimated from the feasible tests' margins,
    // a bisection step (geometric while the bracket spans more than a factor 2) after
    // every step whose estimate proved wrong
    let mut guard = 0;
    // the number of feasible points behind the last estimate that proved wrong: the same
    // points give the same estimate, so a new feasible point is needed first
    let mut wrong_with: Option<usize> = None;
    // consecutive tests creeping up from lo (see below)
    let mut creep = 0i32;
    while hi - lo > opts.tol * hi && guard < 200 {
        guard += 1;
        let npts = feasible_points.borrow().len();
        let est = if wrong_with != Some(npts) {
            boundary_estimate(&feasible_points.borrow(), g0, hi)
        } else {
            None
        };
        match est {
            // The extrapolation puts the boundary at or below lo, which is infeasible: it
            // errs low, and the boundary is just above lo (a bound or a hint that fell just
            // short). Creep up from lo by tol, 4·tol, 16·tol, … of lo while that stays
            // below hi; a feasible test there makes the next estimate nearly exact.
            Some((e, _, _))
                if e <= lo
                    && lo * (1.0 + opts.tol * 4f64.powi(creep)) < hi * (1.0 - 0.5 * opts.tol) =>
            {
                let t = lo * (1.0 + opts.tol * 4f64.powi(creep));
                creep += 1;
                if test_expecting(t, false, &mut iters) {
                    hi = t;
                    creep = 0;
                } else {
                    lo = t;
                }
            }
            Some((e, from, which)) if e > lo => {
                // above the estimate by a fraction of the extrapolation distance
                // d = from − e (an extrapolation errs low more often than not: a feasible
                // test there makes the next estimate nearly exact), at least by 0.4·tol;
                // when hi is there already, just below hi (a test expected to be
                // infeasible). The fraction follows the errors of the estimates measured
                // on the paper's six plants, where the X Hamiltonian sets the boundary:
                // over d = 20 % of e they fell short of the boundary by 11–31 % of d,
                // over 5 % by 2–7 %, below 1 % by at most 1.6 %; so 2·d/e within
                // [0.1, 0.5] above d = 1 % of e for the Hamiltonian margins (concave far
                // from the boundary), a tenth for γ − √ρ(XY) (nearly linear over a wide
                // range: on random plants set by ρ(XY) a half cost two extra tests), and
                // 0.03 below d = 1 % of e.
                let d_rel = (from - e) / e;
                let frac = if d_rel <= 1e-2 {
                    0.03
                } else if which == 0 {
                    0.1
                } else {
                    (2.0 * d_rel).clamp(0.1, 0.5)
                };
                let above = (e * (1.0 + 0.4 * opts.tol)).max(e + frac * (from - e));
                let t = if above < hi * (1.0 - 0.5 * opts.tol) {
                    above
                } else {
                    hi * (1.0 - 0.9 * opts.tol)
                };
                let t = if t > lo { t } else { 0.5 * (lo + hi) };
                let ok = test_expecting(t, t == above, &mut iters);
                if ok {
                    hi = t;
                } else {
                    lo = t;
                }
                // wrong: infeasible above the estimate, or feasible below hi's neighbourhood
                let right = if t == above { ok } else { !ok };
                if !right {
                    wrong_with = Some(npts + usize::from(ok));
                }
            }
            _ => {
                let mid = if lo > 0.0 && hi > 2.0 * lo {
                    (lo * hi).sqrt()
                } else {
                    0.5 * (lo + hi)
                };
                if test(mid, &mut iters) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
        }
    }
    let (gamma_opt, gamma_lower) = (hi, lo);
    let (controller, gamma, closed_loop_norm, peak_frequency) = final_controller(
        plant,
        nmeas,
        ncon,
        opts,
        opts.margin * gamma_opt,
        None,
        &mut iters,
        |g| controller_at(&pr, g, opts, plant.dt, &cayley),
    )?;
    Ok(HinfSolution {
        controller,
        gamma_opt,
        gamma_lower,
        gamma,
        gamma_opt_tested: true,
        cayley: cayley.get(),
        closed_loop_norm,
        peak_frequency,
        iterations: iters,
        elapsed: t0.elapsed(),
    })
}

/// Completes a solution of [`synthesize`] computed with `verify: false`: the test of
/// `gamma_opt` if it was left ([`confirm_gamma_opt`]), then step 7 of the method, the
/// closed-loop verification ([`verify_closed_loop`]). `plant`, `nmeas`, `ncon` and `opts`
/// must be those of the synthesis (`verify` aside). A solution already verified is checked
/// again.
///
/// # Errors
/// Those of [`confirm_gamma_opt`] and [`verify_closed_loop`].
pub fn verify_solution(
    plant: &StateSpace,
    sol: &mut HinfSolution,
    nmeas: usize,
    ncon: usize,
    opts: &Options,
) -> Result<(), HinfError> {
    confirm_gamma_opt(plant, sol, nmeas, ncon, opts)?;
    verify_closed_loop(plant, sol, nmeas, ncon, opts)
}

/// Makes the test of `gamma_opt` that a synthesis with `verify: false` left
/// (`gamma_opt_tested` false; see [`Options::verify`]). Feasible: `gamma_opt` and the
/// controller stand, and `gamma_opt_tested` becomes true. Infeasible (the Parrott bound not
/// attained within tol/2, or the hint too low): the search of [`synthesize`] is made
/// without the deferral and without the closed-loop verification, and its solution
/// replaces `sol` (the iterations appended to `sol`'s). Returns whether the controller was
/// replaced; a solution with `gamma_opt_tested` true is left as it is. `plant`, `nmeas`,
/// `ncon` and `opts` must be those of the synthesis (`verify` aside).
///
/// # Errors
/// Those of [`synthesize`] for the search that replaces the solution.
pub fn confirm_gamma_opt(
    plant: &StateSpace,
    sol: &mut HinfSolution,
    nmeas: usize,
    ncon: usize,
    opts: &Options,
) -> Result<bool, HinfError> {
    if sol.gamma_opt_tested {
        return Ok(false);
    }
    let t0 = Instant::now();
    let pr = prepare(plant, nmeas, ncon, opts)?;
    let cayley = Cell::new(sol.cayley);
    let r = feasible_at(&pr.nz, sol.gamma_opt, opts, &cayley, true);
    sol.iterations.push(test_record(sol.gamma_opt, &r));
    sol.cayley = cayley.get();
    if r.is_ok() {
        sol.gamma_opt_tested = true;
        sol.elapsed += t0.elapsed();
        return Ok(false);
    }
    let opts = &Options {
        verify: false,
        ..opts.clone()
    };
    let mut full = synthesize_deferring(plant, nmeas, ncon, opts, false)?;
    let mut iters = std::mem::take(&mut sol.iterations);
    iters.append(&mut full.iterations);
    full.iterations = iters;
    full.elapsed += sol.elapsed + t0.elapsed();
    *sol = full;
    Ok(true)
}

/// Step 7 of [`synthesize`] for a solution computed with `verify: false`: the closed loop
/// `F_l(plant, K)` must be stable with `‖·‖∞ ≤ γ(1 + 1e-6)`; otherwise the controller is
/// recomputed at 1.05·γ (recorded in `iterations`), up to three times. Fills in
/// `closed_loop_norm` and `peak_frequency` (NaN if certified without the norm,
/// `opts.closed_loop_norm = false`; and `controller`, `gamma` after a retry). It does not
/// test an untested `gamma_opt` ([`verify_solution`] does both); `plant`, `nmeas`, `ncon`
/// and `opts` must be those of the synthesis (`verify` aside).
///
/// # Errors
/// [`HinfError::VerificationFailed`] if no attempt passes; the errors of the Riccati
/// solutions for a retry.
pub fn verify_closed_loop(
    plant: &StateSpace,
    sol: &mut HinfSolution,
    nmeas: usize,
    ncon: usize,
    opts: &Options,
) -> Result<(), HinfError> {
    let t0 = Instant::now();
    let opts = &Options {
        verify: true,
        ..opts.clone()
    };
    // the plant prepared for a retry only
    let pr = std::cell::RefCell::new(None);
    let cayley = Cell::new(sol.cayley);
    let (k, gamma, gn, w) = final_controller(
        plant,
        nmeas,
        ncon,
        opts,
        sol.gamma,
        Some(sol.controller.clone()),
        &mut sol.iterations,
        |g| {
            let mut pr = pr.borrow_mut();
            if pr.is_none() {
                *pr = Some(prepare(plant, nmeas, ncon, opts)?);
            }
            match pr.as_ref() {
                Some(p) => controller_at(p, g, opts, plant.dt, &cayley),
                None => Err(HinfError::InvalidArgument("plant not prepared".into())),
            }
        },
    )?;
    sol.controller = k;
    sol.gamma = gamma;
    sol.closed_loop_norm = gn;
    sol.peak_frequency = w;
    sol.elapsed += t0.elapsed();
    Ok(())
}

/// Step 7 of [`synthesize`]: the controller at `gamma` (`first`, or `controller_at(γ)`),
/// verified if `opts.verify`; a failure raises γ by 5 % (recorded in `iters`), up to three
/// times. Returns (K, γ, ‖F_l(P, K)‖∞, ω_peak), the last two NaN without verification.
#[allow(clippy::too_many_arguments)]
fn final_controller(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    opts: &Options,
    mut gamma: f64,
    mut first: Option<StateSpace>,
    iters: &mut Vec<IterRecord>,
    controller_at: impl Fn(f64) -> Result<StateSpace, HinfError>,
) -> Result<(StateSpace, f64, f64, f64), HinfError> {
    let mut last_err = None;
    for attempt in 0..4 {
        let res = match first.take() {
            Some(k) => Ok(k),
            None => controller_at(gamma),
        }
        .and_then(|k| {
            if opts.verify {
                verify(plant, &k, nmeas, ncon, gamma, opts).map(|v| (k, v))
            } else {
                Ok((k, (f64::NAN, f64::NAN)))
            }
        });
        match res {
            Ok((k, (gn, w))) => return Ok((k, gamma, gn, w)),
            Err(e) => {
                iters.push(IterRecord {
                    gamma,
                    feasible: false,
                    reason: format!("final controller rejected (attempt {}): {e}", attempt + 1),
                });
                last_err = Some(e);
                gamma *= 1.05;
            }
        }
    }
    Err(last_err.unwrap_or_else(|| HinfError::VerificationFailed("no controller".into())))
}
