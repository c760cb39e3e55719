//! Algebraic Riccati equations with indefinite quadratic term (H∞ Riccati equations).

use crate::error::HinfError;
use crate::linalg::{self, block, norm1, normf, EPS};
use crate::lyap::lyap;
use nalgebra::{DMatrix, SVD};

/// Options of [`care`].
#[derive(Debug, Clone)]
pub struct CareOptions {
    /// Relative margin of the imaginary-axis test: a Hamiltonian eigenvalue λ with
    /// `|Re λ| <= jw_tol * ||H||_1` is treated as lying on the imaginary axis.
    pub jw_tol: f64,
    /// Second (angular) condition of the imaginary-axis test: λ is only flagged if also
    /// `|Re λ| <= jw_tol_angle * |λ|`. This keeps genuinely slow real eigenvalues of a
    /// Hamiltonian with a huge norm (‖H‖ ~ 1e9, |λ| ~ 1e-2) from being mistaken for
    /// imaginary ones; true axis eigenvalues near ω = 0 are then caught by the
    /// sign-function iteration (singular iterate) and the stabilisation check.
    pub jw_tol_angle: f64,
    /// Maximum number of Newton (Kleinman) refinement steps on X.
    pub newton_steps: usize,
    /// Maximum number of sign-function iterations.
    pub max_sign_iter: usize,
    /// Compute the Hamiltonian eigenvalues for the imaginary-axis diagnostic.
    pub check_hamiltonian_eigs: bool,
    /// Use the scaled sign-function method below instead of the default ordered complex
    /// Schur method ([`crate::schur::care_schur_compat`], Laub 1979). The Schur method is the
    /// default: on the suspension plants (‖H‖ ≈ 1e9) the sign iteration fails to converge
    /// or meets numerically singular iterates at feasible γ, the Schur method does not.
    pub use_sign_function: bool,
}

impl Default for CareOptions {
    fn default() -> Self {
        CareOptions {
            jw_tol: 1e-10,
            jw_tol_angle: 1e-6,
            newton_steps: 6,
            max_sign_iter: 100,
            check_hamiltonian_eigs: true,
            use_sign_function: false,
        }
    }
}

/// Diagnostics of a Riccati solution.
#[derive(Debug, Clone, Default)]
pub struct CareDiagnostics {
    /// Hamiltonian scaling factor σ = sqrt(‖Q‖/‖R‖) (X = σ X̃).
    pub sigma: f64,
    /// ‖H_σ‖₁ of the scaled Hamiltonian [A σR; −Q/σ −A'] (similar to [A R; −Q −A']).
    pub norm_h: f64,
    /// min |Re λ(H)| / ‖H‖₁ (NaN if the eigenvalues were not computed).
    pub min_real_rel: f64,
    /// Relative residual ‖A'X + XA + XRX + Q‖_F / (2‖A‖‖X‖ + ‖X‖²‖R‖ + ‖Q‖).
    pub residual_rel: f64,
    /// ‖X − X'‖_F / ‖X‖_F before symmetrisation.
    pub symmetry_err: f64,
    /// Smallest eigenvalue of X.
    pub min_eig: f64,
    /// Largest eigenvalue of X.
    pub max_eig: f64,
    /// max Re λ(A + R X) (must be < 0 for the stabilising solution).
    pub closed_loop_abscissa: f64,
    /// Sign-function iterations used.
    pub sign_iterations: usize,
    /// Newton refinement steps accepted.
    pub newton_steps: usize,
}

/// Stabilising solution of `A'X + XA + X R X + Q = 0` (R, Q symmetric, R indefinite allowed).
///
/// # Purpose
/// Computes X = Ric(H) for the Hamiltonian `H = [A R; −Q −A']`, i.e. the symmetric
/// solution for which `A + R X` is Hurwitz, as needed by the H∞ X∞ / Y∞ equations
/// (R = γ⁻²B1B1' − B2B2' is indefinite).
///
/// # Arguments
/// * `a` – n x n; `r`, `q` – n x n symmetric.
/// * `opts` – tolerances (see [`CareOptions`]).
///
/// # Method
/// By default (`opts.use_sign_function == false`) the ordered complex Schur method of
/// [`crate::schur::care_schur_compat`]. Otherwise:
/// The Hamiltonian is first scaled as `[A σR; −Q/σ −A']`, σ = sqrt(‖Q‖/‖R‖) (a
/// similarity, X = σX̃), which balances the blocks for plants in physical units.
/// Choice (b) of the design: the **scaled matrix sign function** instead of an ordered
/// real Schur form. Newton's iteration `Z ← (cZ + (cZ)⁻¹)/2`, `Z₀ = H`, with
/// determinantal scaling `c = |det Z|^{-1/2n}` (Byers 1987) converges quadratically to
/// `W = sign(H)`; the stable invariant subspace is the null space of `W + I`, so X is the
/// least-squares (SVD) solution of `[W12; W22 + I] X = −[W11 + I; W21]` (Roberts 1971,
/// Byers 1987). Rationale: it needs only LU inversions (robust, no eigenvalue
/// reordering code which nalgebra lacks), its failure to converge is itself an
/// indicator of imaginary-axis eigenvalues, and the result is then polished by Newton's
/// method (Kleinman 1968 generalised to indefinite R: `(A+RX)'Δ + Δ(A+RX) = −F(X)`,
/// solved with [`lyap`]), which restores full accuracy even when X is very
/// ill-conditioned (rcond(X) ~ 1e-10 on the vehicle plants). Steps are accepted only
/// while the residual decreases.
///
/// The imaginary-axis test is relative: eigenvalues of H (computed by
/// [`linalg::eigvals`]) with `|Re λ| ≤ jw_tol·‖H‖₁` and `|Re λ| ≤ jw_tol_angle·|λ|`
/// are rejected.
///
/// # References
/// R. Byers, "Solving the algebraic Riccati equation with the matrix sign function",
/// Linear Algebra Appl. 85 (1987) 267–279; J. D. Roberts (1971/1980);
/// D. L. Kleinman, IEEE TAC 13 (1968) 114–115; SLICOT SB02MD/SB02RD (Schur alternative).
///
/// # Errors
/// [`HinfError::ImaginaryAxisEigenvalue`] (with ω and ‖H‖), [`HinfError::NoConvergence`],
/// [`HinfError::Singular`] if `[W12; W22+I]` is rank deficient (the stable subspace is
/// not a graph: no stabilising solution), [`HinfError::Dimension`].
/// A solution is returned even if `A + RX` turns out unstable; check
/// `closed_loop_abscissa` (the H∞ code does).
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
    if !opts.use_sign_function {
        return crate::schur::care_schur_compat(a, r, q, opts);
    }
    let mut diag = CareDiagnostics {
        min_real_rel: f64::NAN,
        ..Default::default()
    };
    if n == 0 {
        diag.closed_loop_abscissa = f64::NEG_INFINITY;
        return Ok((DMatrix::zeros(0, 0), diag));
    }
    // Hamiltonian scaling X = σ X̃: H_σ = [A σR; −Q/σ −A'] is similar to H (same
    // eigenvalues) but has balanced off-diagonal blocks when ‖R‖ and ‖Q‖ differ by
    // orders of magnitude (physical units), which helps the sign iteration.
    let (nr, nq) = (normf(r), normf(q));
    let sigma = if nr > 0.0 && nq > 0.0 {
        (nq / nr).sqrt()
    } else {
        1.0
    };
    diag.sigma = sigma;
    let h = block(&[&[a, &(r * sigma)], &[&(-q / sigma), &(-a.transpose())]])?;
    let nh = norm1(&h);
    diag.norm_h = nh;
    if opts.check_hamiltonian_eigs {
        let ev = linalg::eigvals(&h)?;
        let mut worst = (f64::INFINITY, 0.0);
        for z in &ev {
            if z.re.abs() < worst.0 {
                worst = (z.re.abs(), z.im.abs());
            }
            if z.re.abs() <= opts.jw_tol * nh && z.re.abs() <= opts.jw_tol_angle * z.norm() {
                return Err(HinfError::ImaginaryAxisEigenvalue {
                    omega: z.im.abs(),
                    re: z.re.abs(),
                    norm_h: nh,
                });
            }
        }
        diag.min_real_rel = worst.0 / nh.max(f64::MIN_POSITIVE);
    }
    // --- scaled Newton iteration for the sign function
    let nn = 2 * n;
    let mut z = h;
    let mut converged = false;
    let mut extra = 0;
    for it in 0..opts.max_sign_iter {
        diag.sign_iterations = it + 1;
        let lu = z.clone().lu();
        let zi = lu.try_inverse().ok_or(HinfError::ImaginaryAxisEigenvalue {
            omega: 0.0,
            re: 0.0,
            norm_h: nh,
        })?;
        let rc = 1.0 / (norm1(&z) * norm1(&zi));
        if rc.is_nan() || rc <= 1e-2 * EPS {
            return Err(HinfError::NoConvergence(format!(
                "sign function: iterate numerically singular (rcond {rc:.1e}); Hamiltonian eigenvalue near the imaginary axis"
            )));
        }
        let c = if it < 10 {
            let logdet: f64 = lu.u().diagonal().iter().map(|x| x.abs().ln()).sum();
            let c = (-logdet / nn as f64).exp();
            if c.is_finite() && c > 0.0 {
                c
            } else {
                1.0
            }
        } else {
            1.0
        };
        let zn = (&z * c + &zi * (1.0 / c)) * 0.5;
        let d = norm1(&(&zn - &z));
        let zn1 = norm1(&zn);
        z = zn;
        if !zn1.is_finite() {
            return Err(HinfError::NoConvergence("sign function diverged".into()));
        }
        if d <= 1e-12 * zn1 || converged {
            converged = true;
            extra += 1;
            if extra >= 2 || d <= 10.0 * nn as f64 * EPS * zn1 {
                break;
            }
        }
    }
    if !converged {
        return Err(HinfError::NoConvergence(format!(
            "matrix sign function did not converge in {} iterations (Hamiltonian eigenvalues near the imaginary axis?)",
            opts.max_sign_iter
        )));
    }
    let id = DMatrix::<f64>::identity(n, n);
    let w11 = z.view((0, 0), (n, n)).into_owned();
    let w12 = z.view((0, n), (n, n)).into_owned();
    let w21 = z.view((n, 0), (n, n)).into_owned();
    let w22 = z.view((n, n), (n, n)).into_owned();
    let lhs = linalg::vstack(&[&w12, &(&w22 + &id)])?;
    let rhs = -linalg::vstack(&[&(&w11 + &id), &w21])?;
    let svd = SVD::try_new(lhs, true, true, EPS, 10_000)
        .ok_or_else(|| HinfError::NoConvergence("SVD in Riccati least squares".into()))?;
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let smin = svd
        .singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if smin.is_nan() || smin <= 1e3 * EPS * smax {
        return Err(HinfError::Singular(format!(
            "stable invariant subspace of the Hamiltonian is not a graph [I; X] (sigma_min/sigma_max = {:.1e}): no stabilising solution",
            smin / smax
        )));
    }
    let x0 = svd
        .solve(&rhs, 0.0)
        .map_err(|e| HinfError::NoConvergence(format!("Riccati least squares: {e}")))?;
    let x0 = x0 * sigma;
    let xn = normf(&x0).max(f64::MIN_POSITIVE);
    diag.symmetry_err = normf(&(&x0 - x0.transpose())) / xn;
    let mut x = (&x0 + x0.transpose()) * 0.5;
    let resid = |x: &DMatrix<f64>| -> (DMatrix<f64>, f64) {
        let f = a.transpose() * x + x * a + x * r * x + q;
        let f = (&f + f.transpose()) * 0.5;
        let nx = normf(x);
        let scale = 2.0 * normf(a) * nx + nx * nx * normf(r) + normf(q);
        let rel = normf(&f) / scale.max(f64::MIN_POSITIVE);
        (f, rel)
    };
    let (mut f, mut rel) = resid(&x);
    for _ in 0..opts.newton_steps {
        if rel < 1e-15 {
            break;
        }
        let acl = a + r * &x;
        let delta = match lyap(&acl.transpose(), &f) {
            Ok(d) => d,
            Err(_) => break,
        };
        let xt = &x + (&delta + delta.transpose()) * 0.5;
        let (ft, relt) = resid(&xt);
        if relt < rel {
            x = xt;
            f = ft;
            rel = relt;
            diag.newton_steps += 1;
        } else {
            break;
        }
    }
    diag.residual_rel = rel;
    let (ev, _) = linalg::sym_eig(&x)?;
    diag.min_eig = ev.first().copied().unwrap_or(0.0);
    diag.max_eig = ev.last().copied().unwrap_or(0.0);
    let acl = a + r * &x;
    diag.closed_loop_abscissa = linalg::eigvals(&acl)?
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok((x, diag))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lyap::tests_support::lcg;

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

    /// X with eigenvalues spread over ~12 decades (rcond(X) ~ 3e-13), obtained from a
    /// well-conditioned CARE by a diagonal state similarity (‖H‖ ~ 3e6): the solution
    /// must still be stabilising, positive definite and have a rounding-level residual
    /// (Newton steps are taken only if the sign-function result is not already there).
    #[test]
    fn care_with_ill_conditioned_solution() {
        let n = 6;
        let a0 = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -1.0 - i as f64
            } else {
                0.3 * ((i * 3 + j * 5) % 7) as f64 / 7.0
            }
        });
        let b = DMatrix::from_fn(n, 2, |i, j| ((i + 2 * j) % 3) as f64 - 1.0 + 0.1);
        let c = DMatrix::from_fn(2, n, |i, j| ((2 * i + j) % 4) as f64 - 1.5);
        let t: Vec<f64> = (0..n).map(|i| 10f64.powf(i as f64 * 1.2 - 3.0)).collect();
        // A = T^-1 A0 T, B = T^-1 B, C = C T  => X = T X0 T
        let a = DMatrix::from_fn(n, n, |i, j| a0[(i, j)] * t[j] / t[i]);
        let bb = DMatrix::from_fn(n, 2, |i, j| b[(i, j)] / t[i]);
        let cc = DMatrix::from_fn(2, n, |i, j| c[(i, j)] * t[j]);
        let r = -(&bb * bb.transpose());
        let q = cc.transpose() * &cc;
        let (x, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
        let rc = crate::linalg::rcond(&x);
        println!("rcond(X) = {rc:.2e}, diagnostics {d:?}");
        assert!(rc < 1e-8);
        assert!(d.residual_rel < 1e-14, "{d:?}");
        assert!(d.closed_loop_abscissa < 0.0);
        assert!(d.min_eig > 0.0);
    }
}
