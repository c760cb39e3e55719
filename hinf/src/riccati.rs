//! Algebraic Riccati equations with indefinite quadratic term (H∞ Riccati equations):
//! the stabilizing solution of `A'X + XA + XRX + Q = 0` by Laub's Schur method with
//! Newton refinement.
//!
//! Depends on [`crate::decomp`] (balancing, complex Schur form, reordering) and
//! [`crate::lyap`](mod@crate::lyap) (Bartels–Stewart on a given Schur form for the Newton steps).

use crate::decomp::{balance, complex_schur_balanced, complex_schur_iters, eigvals, reorder_schur};
use crate::doubling::sda_care;
use crate::error::HinfError;
use crate::linalg::{norm1, norm1_c, C64, EPS};
use crate::schur::{
    lyapunov_quasi_triangular, real_schur, reorder_real_schur, schur_eigenvalues, RealSchur,
};
use nalgebra::DMatrix;

/// Default cap on the doubling steps: with the Cayley parameter chosen from the
/// Hamiltonian's stable eigenvalues, 40 steps reach eps for contraction factors up to
/// 1 − 2⁻³⁴ (eigenvalues 1e-10·|λ| from the axis).
const DOUBLING_STEPS: usize = 40;

/// Doubling steps that cost about as much as the ordered Schur method (with its Newton
/// step): with more expected ([`doubling_steps_expected`]) [`care`] goes to the Schur method
/// directly. Measured on the paper's plants (n = 57, 65, 73; `CareDiagnostics` timed per
/// call in `cargo run --release -p hinf --example paper_timing`, 2-vCPU AMD EPYC VM): the
/// Schur path took 6.3, 8.2–9.9 and 11–12 ms, the doubling path with 21 steps 6.0, 10.4 and
/// 10.7 ms. An equation whose Hamiltonian has an eigenvalue within ~1e-11·‖H‖ of the axis
/// (a γ test next to γ_opt) expects 35–38 steps and ran into the step cap.
const DOUBLING_WORTH: f64 = 24.0;

/// The number of doubling steps [`crate::doubling::sda_care`] needs with Cayley parameter
/// τ: its error is O(ρ^(2^k)) with ρ = max |(λ + τ)/(λ − τ)| over the stable eigenvalues λ
/// (taken with Re λ ≤ 0), and it stops at a relative change of 4·eps, so
/// k = log2(ln(4 eps)/ln ρ) (∞ for ρ ≥ 1). On the paper's plants it predicted the steps
/// taken to within one (20.4 for 21, 8.6 for 9), on small random equations to within 1.5.
pub fn doubling_steps_expected(ev: impl Iterator<Item = C64>, tau: f64) -> f64 {
    let ev: Vec<C64> = ev.map(|z| C64::new(-z.re.abs(), z.im)).collect();
    let ln_rho = 0.5 * contraction_squared(&ev, tau).ln();
    if ln_rho.is_nan() || ln_rho >= 0.0 {
        return f64::INFINITY;
    }
    if ln_rho == f64::NEG_INFINITY {
        return 1.0;
    }
    ((4.0 * f64::EPSILON).ln() / ln_rho).log2().max(1.0)
}

/// Options of [`care`].
#[derive(Debug, Clone)]
pub struct CareOptions {
    /// Relative imaginary-axis margin: the Hamiltonian is rejected if
    /// `min |Re λ| ≤ jw_tol·‖H_b‖₁` (H_b the scaled and balanced Hamiltonian) or if the
    /// number of eigenvalues with `Re λ < 0` is not n. Default 1e-12.
    pub jw_tol: f64,
    /// Maximum number of Newton (Kleinman) refinement steps. Default 6.
    pub newton_steps: usize,
    /// Balance the Hamiltonian before the QR iteration (default true).
    pub balance: bool,
    /// Singularity threshold for U1 ([U1; U2] an orthonormal basis of the stable
    /// subspace): both rcond₁(U1) and the estimate 1/‖U1⁻¹‖_F of σ_min(U1) must reach it. Default (value ≤ 0)
    /// `1e3·eps` ≈ 2.2e-13 (the valid H∞ equations of the vehicle plants have
    /// rcond(U1) ≥ 2e-10; a random nearly non-stabilizable problem with ‖X‖ ~ 2e12 gave
    /// 3.6e-14 and a non-stabilizing X).
    pub rcond_min: f64,
    /// Consistency tolerance (default 1e-3): the result is rejected with
    /// [`HinfError::ImaginaryAxisEigenvalue`] if the isotropy error ‖U1ᴴU2 − U2ᴴU1‖_F of
    /// the orthonormal stable-subspace basis, ‖Im X̃‖/‖Re X̃‖ or ‖X − X'‖/‖X‖ exceeds it.
    /// All three vanish in exact arithmetic; they become O(1) when eigenvalues on the
    /// imaginary axis (typically a defective pair ±jω perturbed to ±O(√eps), which the
    /// relative `jw_tol` test cannot see) were split between the "stable" and "unstable"
    /// sets. Measured on valid but ill-conditioned H∞ equations (rcond(U1) ~ 2e-10):
    /// up to 2e-7 / 3e-8 / 8e-7.
    pub consistency_tol: f64,
    /// Try the structure-preserving doubling algorithm first ([`crate::doubling`]); its
    /// result is accepted only if its residual is small and A + RX is Hurwitz with the
    /// stable eigenvalues clear of the axis (`jw_tol`), otherwise the ordered Schur method
    /// runs. Default true.
    pub doubling: bool,
    /// Cayley parameter τ for the doubling algorithm (None: chosen from the eigenvalues
    /// of A). [`CareDiagnostics::cayley_next`] is the best τ for the spectrum just found,
    /// the value to pass for a nearby equation (the next γ of an iteration).
    pub cayley: Option<f64>,
    /// Maximum number of doubling steps with the Cayley parameter of `cayley` (at least 40
    /// with the parameter chosen from the Hamiltonian's eigenvalues). Default 40.
    pub doubling_steps: usize,
}

impl Default for CareOptions {
    fn default() -> Self {
        CareOptions {
            jw_tol: 1e-12,
            newton_steps: 6,
            balance: true,
            rcond_min: 0.0,
            consistency_tol: 1e-3,
            doubling: true,
            cayley: None,
            doubling_steps: DOUBLING_STEPS,
        }
    }
}

/// Diagnostics of [`care`].
#[derive(Debug, Clone, Default)]
pub struct CareDiagnostics {
    /// Hamiltonian scaling σ = sqrt(‖Q‖_F/‖R‖_F) (H_σ = [A σR; −Q/σ −A'], X = σX̃).
    pub sigma: f64,
    /// ‖H‖₁ of the unscaled Hamiltonian [A R; −Q −A'].
    pub norm_h: f64,
    /// ‖H_b‖₁ of the σ-scaled and balanced Hamiltonian used in the QR iteration.
    pub norm_h_balanced: f64,
    /// min |Re λ(H)| / ‖H_b‖₁.
    pub min_real_rel: f64,
    /// |Im λ| of the eigenvalue closest to the imaginary axis.
    pub omega_min_real: f64,
    /// QR sweeps of the Hamiltonian Schur form.
    pub qr_sweeps: usize,
    /// Reciprocal 1-norm condition number of U1 ([U1; U2] orthonormal basis of the
    /// stable invariant subspace).
    pub rcond_u1: f64,
    /// Lower estimate 1/‖U1⁻¹‖_F of σ_min(U1) for the orthonormal basis [U1; U2]
    /// (σ_min(U1) = 1/sqrt(1 + ‖X̃‖₂²), X̃ = X/σ).
    pub sigma_min_u1: f64,
    /// ‖Im X̃‖_F / ‖Re X̃‖_F of X̃ = U2 U1⁻¹ (zero in exact arithmetic).
    pub imag_rel: f64,
    /// Isotropy (Lagrangian) error ‖U1ᴴU2 − U2ᴴU1‖_F of the orthonormal basis [U1; U2] of
    /// the computed stable subspace of H_σ (zero in exact arithmetic; O(1) when the
    /// selected subspace contains imaginary-axis eigenvectors).
    pub lagrangian_err: f64,
    /// ‖X − X'‖_F / ‖X‖_F before symmetrisation.
    pub symmetry_err: f64,
    /// Relative residual ‖A'X + XA + XRX + Q‖_F / (2‖A‖_F‖X‖_F + ‖X‖_F²‖R‖_F + ‖Q‖_F)
    /// of the returned X.
    pub residual_rel: f64,
    /// Relative residual of the Schur-method X before Newton refinement.
    pub residual_rel_schur: f64,
    /// Smallest eigenvalue of X.
    pub min_eig: f64,
    /// Largest eigenvalue of X.
    pub max_eig: f64,
    /// Newton refinement steps accepted.
    pub newton_steps: usize,
    /// max Re λ(A + R X) from the complex Schur form of A + RX (NaN if it failed).
    pub closed_loop_abscissa: f64,
    /// The method whose solution was returned: "doubling" or "schur".
    pub method: &'static str,
    /// Doubling steps taken (0 if the doubling algorithm did not run).
    pub doubling_steps: usize,
    /// Why the doubling result was not used (empty if it was, or if it did not run).
    pub doubling_rejected: String,
    /// The Cayley parameter minimizing max |(λ + τ)/(λ − τ)| over the stable eigenvalues λ
    /// of the Hamiltonian just computed (NaN if unknown): the τ for a nearby equation.
    pub cayley_next: f64,
}

/// Stabilizing solution of `A'X + XA + XRX + Q = 0` by Laub's Schur method.
///
/// # Purpose
/// Computes the symmetric X for which `A + RX` is Hurwitz (X = Ric(H) for the Hamiltonian
/// `H = [A R; −Q −A']`), R and Q symmetric, R indefinite allowed — the sign convention of
/// the H∞ Riccati equations (the X∞ equation has `R = γ⁻²B1B1' − B2B2'`).
///
/// # Arguments
/// * `a` – n×n; `r`, `q` – n×n symmetric (only their symmetric parts matter in theory;
///   they are used as given).
/// * `opts` – see [`CareOptions`].
///
/// # Method
/// 1. Scaling `H_σ = [A σR; −Q/σ −A']`, σ = sqrt(‖Q‖_F/‖R‖_F) (similar to H, X = σX̃),
///    then diagonal balancing `H_b = D⁻¹ H_σ D` ([`balance`]; not symplectic, which is
///    irrelevant since only the invariant subspace is used).
/// 2. With `opts.cayley` (a nearby equation's τ): the doubling algorithm
///    ([`crate::doubling::sda_care`]), accepted only after the residual, stability and
///    graph checks of the Schur path.
/// 3. The eigenvalues of H_b (no vectors): the imaginary-axis test, then the doubling
///    algorithm with the τ that is best for them ([`best_cayley`]) if it is expected to
///    take at most 24 steps ([`doubling_steps_expected`]; beyond that the Schur method is
///    cheaper).
/// 4. Otherwise the ordered Schur method: real Schur form `H_b = Z T Zᵀ`
///    ([`crate::schur::real_schur`]), reordered so that the n eigenvalues with Re λ < 0
///    lead ([`reorder_real_schur`]); the complex Schur form if the real QR iteration does
///    not converge or a block swap is refused.
/// 5. The stable invariant subspace of H_σ is spanned by `D Z[:, 0..n]`; an orthonormal
///    basis `[U1; U2]` is taken by QR, and `X̃ = U2 U1⁻¹` by an LU solve with U1ᵀ
///    (no explicit inverse). X = σ·Re X̃, symmetrised.
/// 6. Up to `opts.newton_steps` Newton (Kleinman) steps `X ← X + Δ` with
///    `(A+RX)'Δ + Δ(A+RX) + F(X) = 0`, `F(X) = A'X + XA + XRX + Q`, solved by
///    Bartels–Stewart on the real Schur form of A + RX; a step is accepted only if it
///    decreases the relative residual.
///
/// # References
/// A. J. Laub, IEEE TAC 24 (1979) 913–921; SLICOT SB02MD; D. L. Kleinman, IEEE TAC 13
/// (1968); Golub & Van Loan §7.6.
///
/// # Errors
/// * [`HinfError::Dimension`] — A, R, Q not n×n.
/// * [`HinfError::InvalidArgument`] — non-finite data.
/// * [`HinfError::ImaginaryAxisEigenvalue`] — the number of eigenvalues with Re λ < 0 is
///   not n, or `min |Re λ| ≤ jw_tol·‖H_b‖₁` (ω = |Im λ| of the offending eigenvalue,
///   `norm_h` = ‖H_b‖₁), or the computed stable subspace is not Lagrangian
///   (isotropy error, ‖Im X̃‖/‖Re X̃‖ or asymmetry above `opts.consistency_tol`:
///   defective axis eigenvalues split by rounding).
/// * [`HinfError::Singular`] — U1 numerically singular: the stable subspace is not a
///   graph, no stabilizing solution.
/// * [`HinfError::NoConvergence`] — the QR iteration failed.
///
/// A solution is returned even if A + RX is not Hurwitz; check
/// `closed_loop_abscissa`.
pub fn care(
    a: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
    opts: &CareOptions,
) -> Result<(DMatrix<f64>, CareDiagnostics), HinfError> {
    let n = a.nrows();
    if a.ncols() != n || r.shape() != (n, n) || q.shape() != (n, n) {
        return Err(HinfError::Dimension("care: A, R, Q must be n x n".into()));
    }
    if a.iter()
        .chain(r.iter())
        .chain(q.iter())
        .any(|x| !x.is_finite())
    {
        return Err(HinfError::InvalidArgument(
            "care: non-finite entries in A, R or Q".into(),
        ));
    }
    let mut diag = CareDiagnostics {
        min_real_rel: f64::NAN,
        closed_loop_abscissa: f64::NAN,
        ..Default::default()
    };
    if n == 0 {
        diag.closed_loop_abscissa = f64::NEG_INFINITY;
        return Ok((DMatrix::zeros(0, 0), diag));
    }
    let nn = 2 * n;
    let (nr, nq) = (r.norm(), q.norm());
    let sigma = if nr > 0.0 && nq > 0.0 {
        (nq / nr).sqrt()
    } else {
        1.0
    };
    diag.sigma = sigma;
    let mut h = DMatrix::<f64>::zeros(nn, nn);
    let mut hs = DMatrix::<f64>::zeros(nn, nn);
    for j in 0..n {
        for i in 0..n {
            h[(i, j)] = a[(i, j)];
            h[(i, j + n)] = r[(i, j)];
            h[(i + n, j)] = -q[(i, j)];
            h[(i + n, j + n)] = -a[(j, i)];
            hs[(i, j)] = a[(i, j)];
            hs[(i, j + n)] = sigma * r[(i, j)];
            hs[(i + n, j)] = -q[(i, j)] / sigma;
            hs[(i + n, j + n)] = -a[(j, i)];
        }
    }
    diag.norm_h = norm1(&h);
    let (hb, d) = if opts.balance {
        balance(&hs)
    } else {
        (hs.clone(), vec![1.0; nn])
    };
    let nhb = norm1(&hb);
    diag.norm_h_balanced = nhb;
    // 1. the doubling algorithm with the caller's Cayley parameter (a nearby equation's)
    let hinted = opts.cayley.filter(|t| t.is_finite() && *t > 0.0);
    if let (true, Some(tau)) = (opts.doubling, hinted) {
        match care_doubling(
            a,
            r,
            q,
            sigma,
            nhb,
            tau,
            opts.doubling_steps,
            opts,
            &mut diag,
        ) {
            Ok(x) => return Ok((x, diag)),
            Err(why) => diag.doubling_rejected = why,
        }
    }
    // 2. the eigenvalues of the Hamiltonian (no vectors): the imaginary-axis test, and
    //    the Cayley parameter of the doubling algorithm from its stable eigenvalues
    if let Ok(ev) = eigvals(&hb) {
        axis_test(&ev, n, nhb, opts.jw_tol, &mut diag)?;
        if opts.doubling {
            let stable = || ev.iter().copied().filter(|z| z.re < 0.0);
            let tau = best_cayley(stable());
            let expected = doubling_steps_expected(stable(), tau);
            if expected > DOUBLING_WORTH {
                diag.doubling_rejected = format!(
                    "doubling skipped: {expected:.1} steps expected at tau = {tau:.3e} \
                     (the Schur method costs about {DOUBLING_WORTH:.0})"
                );
            } else if hinted.is_none_or(|h| (tau / h - 1.0).abs() > 0.05) {
                let cap = opts.doubling_steps.max(DOUBLING_STEPS);
                match care_doubling(a, r, q, sigma, nhb, tau, cap, opts, &mut diag) {
                    Ok(x) => return Ok((x, diag)),
                    Err(why) => diag.doubling_rejected = why,
                }
            }
        }
    }
    // 3. the ordered Schur method: real Schur form and DTRSEN-style reordering; the
    //    complex Schur form if the real QR does not converge or a block swap is refused
    //    (eigenvalue pairs within ~1e-6 of each other)
    diag.method = "schur";
    let real = real_schur(&hb).and_then(|mut rs| {
        let ev = schur_eigenvalues(&rs.t);
        let worst = axis_test(&ev, n, nhb, opts.jw_tol, &mut diag)?;
        let k = reorder_real_schur(&mut rs.t, &mut rs.z, |z| z.re < 0.0)?;
        if k != n {
            return Err(HinfError::NoConvergence(format!(
                "care: {k} stable eigenvalues after reordering, expected {n}"
            )));
        }
        Ok((
            rs.z.columns(0, n).map(|x| C64::new(x, 0.0)),
            worst,
            rs.sweeps,
        ))
    });
    let (mut u, worst) = match real {
        Ok((u, worst, sweeps)) => {
            diag.qr_sweeps = sweeps;
            (u, worst)
        }
        Err(e @ HinfError::ImaginaryAxisEigenvalue { .. }) => return Err(e),
        Err(_) => {
            diag.method = "complex schur";
            let (mut t, mut w, sweeps) = complex_schur_iters(&hb)?;
            diag.qr_sweeps = sweeps;
            let ev: Vec<C64> = (0..nn).map(|i| t[(i, i)]).collect();
            let worst = axis_test(&ev, n, nhb, opts.jw_tol, &mut diag)?;
            let k = reorder_schur(&mut t, &mut w, |z| z.re < 0.0);
            debug_assert_eq!(k, n);
            (w.columns(0, n).into_owned(), worst)
        }
    };
    // basis of the stable subspace of H_σ: D W[:, 0..n], orthonormalised
    for i in 0..nn {
        let di = d[i];
        for j in 0..n {
            u[(i, j)] *= di;
        }
    }
    let u = u.qr().q();
    let u1 = u.rows(0, n).into_owned();
    let u2 = u.rows(n, n).into_owned();
    let iso = u1.adjoint() * &u2;
    diag.lagrangian_err = (&iso - iso.adjoint()).norm();
    let lu = u1.transpose().lu();
    let u1i = lu.try_inverse().ok_or_else(|| {
        HinfError::Singular(
            "care: U1 exactly singular: no stabilizing solution (stable subspace is not a graph)"
                .into(),
        )
    })?;
    let rc = 1.0 / (norm1_c(&u1) * norm1_c(&u1i));
    diag.rcond_u1 = if rc.is_finite() { rc } else { 0.0 };
    // σ_min(U1) of the orthonormal basis (= 1/sqrt(1 + ‖X̃‖₂²)), bracketed by
    // 1/‖U1⁻¹‖_F ≤ σ_min ≤ sqrt(n)/‖U1⁻¹‖_F; the lower estimate is reported.
    let sm = 1.0 / u1i.norm();
    diag.sigma_min_u1 = if sm.is_finite() { sm } else { 0.0 };
    let rmin = if opts.rcond_min > 0.0 {
        opts.rcond_min
    } else {
        1e3 * EPS
    };
    if !(diag.rcond_u1 >= rmin && diag.sigma_min_u1 >= rmin) {
        return Err(HinfError::Singular(format!(
            "care: U1 numerically singular (rcond {:.2e}, sigma_min >= {:.2e}): no stabilizing solution (stable subspace is not a graph)",
            diag.rcond_u1, diag.sigma_min_u1
        )));
    }
    // X̃ = U2 U1⁻¹  <=>  U1ᵀ X̃ᵀ = U2ᵀ
    let xt = u1.transpose().lu().solve(&u2.transpose()).ok_or_else(|| {
        HinfError::Singular("care: U1 singular in solve: no stabilizing solution".into())
    })?;
    let xre = xt.map(|z| z.re).transpose();
    let xim = xt.map(|z| z.im);
    let nxre = xre.norm().max(f64::MIN_POSITIVE);
    diag.imag_rel = xim.norm() / nxre;
    let x0 = xre * sigma;
    let nx0 = x0.norm().max(f64::MIN_POSITIVE);
    diag.symmetry_err = (&x0 - x0.transpose()).norm() / nx0;
    let inconsistency = diag
        .lagrangian_err
        .max(diag.imag_rel)
        .max(diag.symmetry_err);
    if inconsistency.is_nan() || inconsistency > opts.consistency_tol {
        return Err(HinfError::ImaginaryAxisEigenvalue {
            omega: worst.1,
            re: worst.0,
            norm_h: nhb,
        });
    }
    let x = (&x0 + x0.transpose()) * 0.5;
    let nr = newton_refine(a, r, q, x, opts.newton_steps);
    let (x, rel, acl, acl_schur) = (nr.x, nr.rel, nr.acl, nr.acl_schur);
    diag.residual_rel_schur = nr.rel0;
    diag.newton_steps = nr.steps;
    diag.residual_rel = rel;
    let ev = x.symmetric_eigenvalues(); // (no eigenvectors)
    diag.min_eig = ev.iter().copied().fold(f64::INFINITY, f64::min);
    diag.max_eig = ev.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ev = match acl_schur {
        Some(s) => Some(schur_eigenvalues(&s.t)),
        None => complex_schur_balanced(&acl)
            .ok()
            .map(|(t, _, _)| (0..n).map(|i| t[(i, i)]).collect()),
    };
    if let Some(ev) = ev {
        diag.closed_loop_abscissa = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    }
    Ok((x, diag))
}

/// The eigenvalue closest to the imaginary axis as (|Re λ|, |Im λ|), recorded in `diag`
/// (`min_real_rel` relative to ‖H_b‖₁, `omega_min_real`).
fn closest_to_axis(ev: &[C64], nhb: f64, diag: &mut CareDiagnostics) -> (f64, f64) {
    let worst = ev
        .iter()
        .map(|z| (z.re.abs(), z.im.abs()))
        .fold((f64::INFINITY, 0.0), |m, v| if v.0 < m.0 { v } else { m });
    diag.min_real_rel = worst.0 / nhb.max(f64::MIN_POSITIVE);
    diag.omega_min_real = worst.1;
    worst
}

/// The imaginary-axis test of [`care`] on the eigenvalues of the (scaled, balanced)
/// Hamiltonian: n of them with Re λ < 0 and min |Re λ| > `jw_tol`·‖H_b‖₁. Records
/// `min_real_rel` and `omega_min_real`; returns (min |Re λ|, its |Im λ|).
fn axis_test(
    ev: &[C64],
    n: usize,
    nhb: f64,
    jw_tol: f64,
    diag: &mut CareDiagnostics,
) -> Result<(f64, f64), HinfError> {
    let nstable = ev.iter().filter(|z| z.re < 0.0).count();
    let worst = closest_to_axis(ev, nhb, diag);
    if nstable != n || worst.0.is_nan() || worst.0 <= jw_tol * nhb {
        return Err(HinfError::ImaginaryAxisEigenvalue {
            omega: worst.1,
            re: worst.0,
            norm_h: nhb,
        });
    }
    Ok(worst)
}

/// The doubling fast path of [`care`]: the X̃ = X/σ equation
/// `A'X̃ + X̃A − X̃(−σR)X̃ + Q/σ = 0` by [`sda_care`], then the checks that make X the
/// stabilizing solution: relative residual ≤ 1e-11 (after Newton steps if it is above
/// 1e-14), A + RX Hurwitz with min |Re λ| > `jw_tol`·‖H_b‖₁ (the eigenvalues of A + RX
/// are the stable eigenvalues of the Hamiltonian), ‖X̃‖ within the graph condition of
/// the Schur path. `Err` says why the result was not accepted.
#[allow(clippy::too_many_arguments)]
fn care_doubling(
    a: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
    sigma: f64,
    nhb: f64,
    tau: f64,
    max_steps: usize,
    opts: &CareOptions,
    diag: &mut CareDiagnostics,
) -> Result<DMatrix<f64>, String> {
    let d = sda_care(a, &(r * -sigma), &(q / sigma), tau, max_steps).map_err(|e| e.to_string())?;
    diag.doubling_steps = d.steps;
    let x0 = d.x * sigma;
    let nx0 = x0.norm().max(f64::MIN_POSITIVE);
    diag.symmetry_err = (&x0 - x0.transpose()).norm() / nx0;
    let (_, rel0) = care_residual(a, r, q, &x0);
    diag.residual_rel_schur = rel0;
    let (x, rel) = if rel0 > 1e-14 {
        let nr = newton_refine(a, r, q, x0, opts.newton_steps);
        diag.newton_steps = nr.steps;
        (nr.x, nr.rel)
    } else {
        (x0, rel0)
    };
    diag.residual_rel = rel;
    if rel.is_nan() || rel > 1e-11 {
        return Err(format!("doubling: residual {rel:.2e} > 1e-11"));
    }
    let acl = a + r * &x;
    let ev = eigvals(&acl).map_err(|e| e.to_string())?;
    let abscissa = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    diag.closed_loop_abscissa = abscissa;
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Err(format!(
            "doubling: A + RX not Hurwitz (max Re = {abscissa:.3e})"
        ));
    }
    let worst = closest_to_axis(&ev, nhb, diag);
    if worst.0 <= opts.jw_tol * nhb {
        return Err(format!(
            "doubling: stable eigenvalue {:.3e} + {:.3e}i within jw_tol of the axis",
            -worst.0, worst.1
        ));
    }
    let sev = x.symmetric_eigenvalues(); // (no eigenvectors)
    diag.min_eig = sev.iter().copied().fold(f64::INFINITY, f64::min);
    diag.max_eig = sev.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // the orthonormal basis [I; X̃](I + X̃²)^(-1/2) has U1 = (I + X̃²)^(-1/2)
    let (lo, hi) = sev.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        let v = (v / sigma).abs();
        (lo.min(v), hi.max(v))
    });
    diag.sigma_min_u1 = 1.0 / (1.0 + hi * hi).sqrt();
    diag.rcond_u1 = ((1.0 + lo * lo) / (1.0 + hi * hi)).sqrt();
    let rmin = if opts.rcond_min > 0.0 {
        opts.rcond_min
    } else {
        1e3 * EPS
    };
    if diag.sigma_min_u1.is_nan() || diag.sigma_min_u1 < rmin {
        return Err(format!(
            "doubling: |X/sigma| = {hi:.2e} beyond the graph condition"
        ));
    }
    diag.lagrangian_err = 0.0;
    diag.imag_rel = 0.0;
    diag.method = "doubling";
    diag.cayley_next = best_cayley(ev.iter().copied());
    Ok(x)
}

/// The Cayley parameter τ > 0 minimizing `max |(λ + τ)/(λ − τ)|` over the given
/// eigenvalues (taken as stable, Re λ ≤ 0): the contraction factor of one doubling
/// step. A grid of 48 points per decade-spanning range of |λ| in log τ, then golden
/// section around the best grid point; 1 if there are no nonzero eigenvalues.
pub fn best_cayley(ev: impl Iterator<Item = C64>) -> f64 {
    let ev: Vec<C64> = ev
        .filter(|z| z.norm() > 0.0 && z.re.is_finite() && z.im.is_finite())
        .map(|z| C64::new(-z.re.abs(), z.im))
        .collect();
    if ev.is_empty() {
        return 1.0;
    }
    let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), z| {
        (lo.min(z.norm()), hi.max(z.norm()))
    });
    let f = |lt: f64| contraction_squared(&ev, lt.exp());
    let (a, b) = (lo.ln(), hi.ln().max(lo.ln() + 1e-12));
    let k = 48;
    let mut best = (f64::INFINITY, a);
    for i in 0..=k {
        let lt = a + (b - a) * i as f64 / k as f64;
        let v = f(lt);
        if v < best.0 {
            best = (v, lt);
        }
    }
    let h = (b - a) / k as f64;
    let (mut l, mut u) = (best.1 - h, best.1 + h);
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..30 {
        let m1 = u - gr * (u - l);
        let m2 = l + gr * (u - l);
        if f(m1) < f(m2) {
            u = m2;
        } else {
            l = m1;
        }
    }
    (0.5 * (l + u)).exp()
}

/// ρ² = max |(λ + τ)/(λ − τ)|² over `ev` (Re λ ≤ 0): the squared contraction factor of one
/// doubling step with Cayley parameter τ (0 for no eigenvalues).
fn contraction_squared(ev: &[C64], tau: f64) -> f64 {
    ev.iter()
        .map(|z| {
            let p = (z.re + tau) * (z.re + tau) + z.im * z.im;
            let m = (z.re - tau) * (z.re - tau) + z.im * z.im;
            p / m
        })
        .fold(0.0, f64::max)
}

struct Newton {
    x: DMatrix<f64>,
    rel0: f64,
    rel: f64,
    steps: usize,
    acl: DMatrix<f64>,
    acl_schur: Option<RealSchur>,
}

/// Relative residual `‖F‖_F / (2‖A‖‖X‖ + ‖X‖²‖R‖ + ‖Q‖)` and F = A'X + XA + XRX + Q.
fn care_residual(
    a: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> (DMatrix<f64>, f64) {
    let ax = a.transpose() * x;
    let f = &ax + ax.transpose() + x * r * x + q;
    let f = (&f + f.transpose()) * 0.5;
    let nx = x.norm();
    let scale = 2.0 * a.norm() * nx + nx * nx * r.norm() + q.norm();
    let rel = f.norm() / scale.max(f64::MIN_POSITIVE);
    (f, rel)
}

/// The Newton step's Lyapunov equation `S'Δ + ΔS + F = 0` for `S = Z T Zᵀ` (real Schur
/// form): `Tᵀ Y + Y T = −Zᵀ F Z` ([`lyapunov_quasi_triangular`]), `Δ = Z Y Zᵀ`, symmetrised.
fn lyap_real_schur(s: &RealSchur, f: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let mut c = -(s.z.transpose() * f * &s.z);
    lyapunov_quasi_triangular(&s.t, &mut c)?;
    let d = &s.z * c * s.z.transpose();
    Ok((&d + d.transpose()) * 0.5)
}

/// Newton (Kleinman) refinement of an approximate CARE solution: at most `steps` steps
/// `X ← X + Δ`, `(A+RX)'Δ + Δ(A+RX) + F(X) = 0`, each accepted only if it decreases the
/// relative residual (skipped once it is below 1e-16).
fn newton_refine(
    a: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
    mut x: DMatrix<f64>,
    steps: usize,
) -> Newton {
    let (mut f, mut rel) = care_residual(a, r, q, &x);
    let rel0 = rel;
    let mut acl = a + r * &x;
    let mut acl_schur = real_schur(&acl).ok();
    let mut taken = 0;
    for _ in 0..steps {
        if rel < 1e-16 {
            break;
        }
        let Some(sc) = &acl_schur else {
            break;
        };
        let delta = match lyap_real_schur(sc, &f) {
            Ok(dl) => dl,
            Err(_) => break,
        };
        let xt = &x + delta;
        let (ft, relt) = care_residual(a, r, q, &xt);
        if relt < rel {
            x = xt;
            f = ft;
            rel = relt;
            taken += 1;
            acl = a + r * &x;
            acl_schur = real_schur(&acl).ok();
        } else {
            break;
        }
    }
    Newton {
        x,
        rel0,
        rel,
        steps: taken,
        acl,
        acl_schur,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::tests_support::lcg;

    #[test]
    fn care_scalar() {
        // x² − 2x − 3 = 0 sign convention: 2 a x + r x² + q = 0, a=1, r=-1, q=3 -> x=3
        let a = DMatrix::from_element(1, 1, 1.0);
        let r = DMatrix::from_element(1, 1, -1.0);
        let q = DMatrix::from_element(1, 1, 3.0);
        let (x, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
        assert!((x[(0, 0)] - 3.0).abs() < 1e-14, "{x} {d:?}");
        assert!((d.closed_loop_abscissa + 2.0).abs() < 1e-13);
        // H = [0 1; -1 0]: eigenvalues ±j
        let a = DMatrix::from_element(1, 1, 0.0);
        let r = DMatrix::from_element(1, 1, 1.0);
        let q = DMatrix::from_element(1, 1, 1.0);
        match care(&a, &r, &q, &CareOptions::default()) {
            Err(HinfError::ImaginaryAxisEigenvalue { omega, .. }) => {
                assert!((omega - 1.0).abs() < 1e-8)
            }
            other => panic!("expected jw error, got {other:?}"),
        }
    }

    /// Random LQ-type data: A n×n, R = −BBᵀ, Q = CᵀC with m inputs and outputs.
    fn lq_data(n: usize, m: usize, seed: &mut u64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let a = DMatrix::from_fn(n, n, |_, _| lcg(seed));
        let b = DMatrix::from_fn(n, m, |_, _| lcg(seed));
        let c = DMatrix::from_fn(m, n, |_, _| lcg(seed));
        (a, -(&b * b.transpose()), c.transpose() * &c)
    }

    #[test]
    fn newton_repairs_perturbed_solution() {
        let mut seed = 21u64;
        let n = 12;
        let (a, r, q) = lq_data(n, 3, &mut seed);
        let (x, _) = care(&a, &r, &q, &CareOptions::default()).unwrap();
        let e = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
        let x0 = &x + (&e + e.transpose()) * (1e-4 * x.norm());
        let nr = newton_refine(&a, &r, &q, x0, 8);
        assert!(nr.rel0 > 1e-6, "{}", nr.rel0);
        assert!(nr.steps >= 3, "{}", nr.steps);
        assert!(nr.rel < 1e-15, "{}", nr.rel);
        assert!((&nr.x - &x).norm() < 1e-12 * x.norm());
    }

    #[test]
    fn care_random_residuals() {
        let mut seed = 3u64;
        for n in [1usize, 2, 5, 12, 30, 60] {
            for trial in 0..3 {
                let a = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
                let b2 = DMatrix::from_fn(n, 2, |_, _| lcg(&mut seed));
                let b1 = DMatrix::from_fn(n, 2, |_, _| lcg(&mut seed));
                let c = DMatrix::from_fn(2, n, |_, _| lcg(&mut seed));
                // indefinite R = γ^-2 B1 B1' - B2 B2' with a large γ keeps it solvable
                let g = 100.0;
                let r = &b1 * b1.transpose() / (g * g) - &b2 * b2.transpose();
                let q = c.transpose() * &c;
                let (x, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
                assert!(d.residual_rel < 1e-13, "n={n} t={trial} {d:?}");
                assert!(d.closed_loop_abscissa < 0.0);
                assert!(d.symmetry_err < 1e-6);
                let f = a.transpose() * &x + &x * &a + &x * &r * &x + &q;
                assert!(f.norm() <= 1e-10 * (1.0 + x.norm() * x.norm()));
            }
        }
    }

    /// The doubling path and the ordered Schur path give the same stabilizing X on
    /// H∞-type equations (indefinite R), and a Cayley parameter carried over from a nearby
    /// equation is used (the step count stays at or below the unhinted one).
    #[test]
    fn doubling_agrees_with_schur() {
        let mut seed = 78u64;
        for n in [3usize, 10, 40] {
            // spectral radius ~ 1: a well-conditioned equation (‖X‖ moderate)
            let a = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed) * 1.7 / (n as f64).sqrt());
            let b1 = DMatrix::from_fn(n, 3, |_, _| lcg(&mut seed));
            let b2 = DMatrix::from_fn(n, 2, |_, _| lcg(&mut seed));
            let c = DMatrix::from_fn(3, n, |_, _| lcg(&mut seed));
            let g = 100.0;
            let r = &b1 * b1.transpose() / (g * g) - &b2 * b2.transpose();
            let q = c.transpose() * &c;
            let auto = CareOptions::default();
            let schur = CareOptions {
                doubling: false,
                ..CareOptions::default()
            };
            let (xs, ds) = care(&a, &r, &q, &schur).unwrap();
            let (xd, dd) = care(&a, &r, &q, &auto).unwrap_or_else(|e| panic!("n={n} {e} {ds:?}"));
            assert_eq!(dd.method, "doubling", "n={n} {dd:?}");
            assert_eq!(ds.method, "schur");
            assert!(dd.residual_rel < 1e-13, "{dd:?}");
            // both residuals are ~1e-17; the solutions differ by the equation's conditioning
            // (measured 3.1e-9 at n = 40, where ‖X‖ ~ 3e5 with rcond(U1) ~ 2e-7)
            let dev = (&xd - &xs).norm() / xs.norm();
            assert!(dev <= 1e-7, "n={n} dev {dev:.2e} {dd:?} {ds:?}");
            assert!(dd.closed_loop_abscissa < 0.0);
            assert!((dd.min_real_rel / ds.min_real_rel - 1.0).abs() < 1e-6);
            assert!(dd.cayley_next > 0.0);
            let hinted = CareOptions {
                cayley: Some(dd.cayley_next),
                ..CareOptions::default()
            };
            let (xh, dh) = care(&a, &r, &q, &hinted).unwrap();
            assert_eq!(dh.method, "doubling");
            assert!(dh.doubling_steps <= dd.doubling_steps + 1, "{dh:?} {dd:?}");
            assert!((&xh - &xs).norm() <= 1e-7 * xs.norm());
        }
    }

    /// The expected step count matches the steps the doubling algorithm takes (within 1.5
    /// steps: 4.98 expected, 6 taken at n = 4) on random LQ equations, and an equation whose Hamiltonian has an eigenvalue
    /// 1e-7 from the axis (a lightly damped oscillator, nearly no weight on it) is solved
    /// by the Schur method without a doubling run: 28 steps are expected.
    #[test]
    fn doubling_is_skipped_when_it_would_take_long() {
        let mut seed = 5u64;
        for n in [4usize, 12, 30] {
            let (a, r, q) = lq_data(n, 2, &mut seed);
            let (_, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
            assert_eq!(d.method, "doubling", "n={n} {d:?}");
            let h = crate::linalg::block(&[&[&a, &r], &[&(-&q), &(-a.transpose())]]).unwrap();
            let ev = eigvals(&h).unwrap();
            let stable = || ev.iter().copied().filter(|z| z.re < 0.0);
            let expected = doubling_steps_expected(stable(), best_cayley(stable()));
            assert!(
                (expected - d.doubling_steps as f64).abs() <= 1.5,
                "n={n}: expected {expected:.2}, took {}",
                d.doubling_steps
            );
        }
        let zeta = 1e-7;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, -2.0 * zeta]);
        let r = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, -1.0]);
        let q = DMatrix::from_row_slice(2, 2, &[1e-20, 0.0, 0.0, 0.0]);
        let (x, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
        assert_eq!(d.method, "schur", "{d:?}");
        assert_eq!(d.doubling_steps, 0);
        assert!(
            d.doubling_rejected.starts_with("doubling skipped: 28."),
            "{d:?}"
        );
        assert!(
            d.residual_rel < 1e-14 && d.closed_loop_abscissa < 0.0,
            "{d:?} {x}"
        );
        // without eigenvalues there is nothing to converge, one step; a unit circle
        // contraction never converges
        assert_eq!(doubling_steps_expected(std::iter::empty(), 1.0), 1.0);
        let on_axis = [C64::new(0.0, 2.0)];
        assert_eq!(
            doubling_steps_expected(on_axis.into_iter(), 1.0),
            f64::INFINITY
        );
    }

    /// A hint that cannot converge in its step cap (τ far off, one step allowed) falls
    /// back to the eigenvalue-based parameter, and imaginary-axis eigenvalues still give
    /// the Schur path's error.
    #[test]
    fn doubling_falls_back() {
        let mut seed = 9u64;
        let (a, r, q) = lq_data(8, 2, &mut seed);
        let bad = CareOptions {
            cayley: Some(1e6),
            doubling_steps: 1,
            ..CareOptions::default()
        };
        let (x, d) = care(&a, &r, &q, &bad).unwrap();
        assert_eq!(d.method, "doubling", "{d:?}");
        assert!(d.doubling_rejected.contains("no convergence"), "{d:?}");
        assert!(d.residual_rel < 1e-13);
        let (xs, _) = care(
            &a,
            &r,
            &q,
            &CareOptions {
                doubling: false,
                ..CareOptions::default()
            },
        )
        .unwrap();
        assert!((&x - &xs).norm() <= 1e-10 * xs.norm());
        // ±j: both paths report the axis eigenvalue
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        for opts in [
            CareOptions::default(),
            CareOptions {
                cayley: Some(1.0),
                ..CareOptions::default()
            },
        ] {
            match care(&one(0.0), &one(1.0), &one(1.0), &opts) {
                Err(HinfError::ImaginaryAxisEigenvalue { omega, .. }) => {
                    assert!((omega - 1.0).abs() < 1e-8)
                }
                other => panic!("expected jw error, got {other:?}"),
            }
        }
    }

    /// The Cayley parameter that minimizes the contraction: √(ab) for real eigenvalues in
    /// [−b, −a], |λ| for a single complex pair.
    #[test]
    fn best_cayley_parameter() {
        let t = best_cayley([C64::new(-1.0, 0.0), C64::new(-100.0, 0.0)].into_iter());
        assert!((t / 10.0 - 1.0).abs() < 1e-6, "{t}");
        let t = best_cayley([C64::new(-0.3, 4.0)].into_iter());
        assert!((t / C64::new(-0.3, 4.0).norm() - 1.0).abs() < 1e-6, "{t}");
        assert_eq!(best_cayley(std::iter::empty()), 1.0);
    }

    #[test]
    fn care_scalar_and_jw_detection() {
        // a x + x a - b^2 x^2 + q = 0 with a = 1, b = 1, q = 3 : x = 1 + 2 = 3
        let a = DMatrix::from_element(1, 1, 1.0);
        let r = DMatrix::from_element(1, 1, -1.0);
        let q = DMatrix::from_element(1, 1, 3.0);
        let (x, _) = care(&a, &r, &q, &CareOptions::default()).unwrap();
        assert!((x[(0, 0)] - 3.0).abs() < 1e-13);
        // H = [0 1; -1 0] has eigenvalues ±j
        let a = DMatrix::from_element(1, 1, 0.0);
        let r = DMatrix::from_element(1, 1, 1.0);
        let q = DMatrix::from_element(1, 1, 1.0);
        match care(&a, &r, &q, &CareOptions::default()) {
            Err(HinfError::ImaginaryAxisEigenvalue { omega, .. }) => {
                assert!((omega - 1.0).abs() < 1e-8)
            }
            other => panic!("expected jw error, got {other:?}"),
        }
    }
}

#[cfg(test)]
mod ill_conditioned {
    use super::*;

    /// ‖H‖ ~ 1e6 with a genuinely slow stable mode (−1e-5): a purely ‖H‖-relative axis
    /// test would reject it; the angular condition keeps it.
    #[test]
    fn slow_mode_with_large_hamiltonian_norm() {
        let a = DMatrix::from_row_slice(2, 2, &[-1e-5, 0.0, 1.0, -1e6]);
        let r = DMatrix::from_row_slice(2, 2, &[-1e-6, 0.0, 0.0, -1.0]);
        let q = DMatrix::from_row_slice(2, 2, &[1e-12, 0.0, 0.0, 1.0]);
        let (_, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
        assert!(d.min_real_rel < 1e-10, "{d:?}");
        assert!(d.closed_loop_abscissa < 0.0);
        assert!(d.residual_rel < 1e-13, "{d:?}");
    }
}
