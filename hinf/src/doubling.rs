//! The structure-preserving doubling algorithm (SDA) for continuous-time algebraic
//! Riccati equations: the fast path of [`crate::riccati::care`].
//!
//! Depends on [`crate::error`] and [`crate::linalg`] (conversions); its dense kernels (LU with partial pivoting, matrix
//! products) are faer's, which are blocked and several times faster than nalgebra's at
//! the sizes of the H∞ equations (measured in the crate README).
//!
//! # References
//! E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, "A structure-preserving doubling algorithm for
//! continuous-time algebraic Riccati equations", Linear Algebra Appl. 396 (2005) 55–80;
//! T.-M. Huang, R.-C. Li, W.-W. Lin, *Structure-Preserving Doubling Algorithms for
//! Nonlinear Matrix Equations*, SIAM 2018, ch. 3 and 5.
use crate::error::HinfError;
use crate::linalg::{from_faer, to_faer};
use faer::solvers::SpSolver;
use faer::Mat;
use nalgebra::DMatrix;

/// Result of [`sda_care`].
#[derive(Debug, Clone)]
pub struct Doubling {
    /// The computed X (symmetrised).
    pub x: DMatrix<f64>,
    /// Doubling steps taken.
    pub steps: usize,
    /// The Cayley parameter τ used.
    pub tau: f64,
    /// ‖E_k‖_F at the end (→ 0 quadratically when X is the stabilizing solution).
    pub e_norm: f64,
}

fn sym(m: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| {
        0.5 * (m.read(i, j) + m.read(j, i))
    })
}

fn all_finite(m: &Mat<f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m.read(i, j).is_finite()))
}

/// Stabilizing solution of `A'X + XA − XGX + H = 0` (G, H symmetric) by the
/// structure-preserving doubling algorithm.
///
/// # Purpose
/// The fast path of [`crate::riccati::care`] (which calls it with G = −R): only n×n LU
/// factorizations and matrix products, no 2n×2n eigenvalue problem. The result is only a
/// candidate; the caller accepts it after checking the residual and that A − GX is
/// Hurwitz, and falls back to the ordered Schur method otherwise.
///
/// # Arguments
/// * `a`, `g`, `h` – n×n (G, H symmetric; G may be indefinite, as in the H∞ equations).
/// * `tau` – the Cayley parameter τ > 0 (must not be an eigenvalue of A).
/// * `max_steps` – cap on the doubling steps.
///
/// # Method
/// Cayley transform of the Hamiltonian `[A −G; −H −A']` with `A_τ = A − τI`,
/// `W = A_τ' + H A_τ⁻¹ G`: `E₀ = I + 2τ W⁻ᵀ`, `G₀ = 2τ A_τ⁻¹ G W⁻¹`, `H₀ = 2τ W⁻¹ H A_τ⁻¹`,
/// then the doubling steps
/// `E ← E (I + GH)⁻¹ E`, `G ← G + E (I + GH)⁻¹ G Eᵀ`, `H ← H + Eᵀ (I + HG)⁻¹ H E`
/// (`(I + HG)⁻¹ H E = H (I + GH)⁻¹ E`, one product with the solve already made for E).
/// H_k converges quadratically to
/// X, with error O(ρ^(2^k)), ρ = max |(λ + τ)/(λ − τ)| over the stable eigenvalues λ of
/// the Hamiltonian. Stops when ‖H_{k+1} − H_k‖_F ≤ 4·eps·‖H_{k+1}‖_F.
///
/// # References
/// Chu, Fan & Lin (2005), Algorithm SDA; Huang, Li & Lin (2018), §5.2.
///
/// # Errors
/// [`HinfError::NoConvergence`] with the reason: A − τI or W numerically singular, a
/// non-finite iterate (breakdown of I + G_k H_k), or no convergence in `max_steps`
/// (eigenvalues of the Hamiltonian on or close to the imaginary axis, or no stabilizing
/// solution).
pub fn sda_care(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    h: &DMatrix<f64>,
    tau: f64,
    max_steps: usize,
) -> Result<Doubling, HinfError> {
    let n = a.nrows();
    let fail = |why: String| HinfError::NoConvergence(format!("doubling (SDA): {why}"));
    if a.ncols() != n || g.shape() != (n, n) || h.shape() != (n, n) {
        return Err(HinfError::Dimension(
            "sda_care: A, G, H must be n x n".into(),
        ));
    }
    if !(tau.is_finite() && tau > 0.0) {
        return Err(HinfError::InvalidArgument(format!(
            "sda_care: Cayley parameter must be positive, got {tau}"
        )));
    }
    if n == 0 {
        return Ok(Doubling {
            x: DMatrix::zeros(0, 0),
            steps: 0,
            tau,
            e_norm: 0.0,
        });
    }
    let id = Mat::<f64>::identity(n, n);
    let fa = to_faer(a);
    let fg = to_faer(g);
    let fh = to_faer(h);
    let ar = &fa - &id * faer::scale(tau);
    let lu_ar = ar.partial_piv_lu();
    let ar_inv_g = lu_ar.solve(&fg); // A_τ⁻¹ G
    let h_ar_inv = lu_ar.solve_transpose(&fh).transpose().to_owned(); // H A_τ⁻¹
    if !all_finite(&ar_inv_g) || !all_finite(&h_ar_inv) {
        return Err(fail(format!("A - tau I singular (tau = {tau:.3e})")));
    }
    let w = ar.transpose() + &fh * &ar_inv_g;
    let lu_w = w.partial_piv_lu();
    let w_inv_t = lu_w.solve_transpose(&id);
    let mut e = &id + &w_inv_t * faer::scale(2.0 * tau);
    // G₀ = 2τ A_τ⁻¹ G W⁻¹ = 2τ (W⁻ᵀ (A_τ⁻¹ G)ᵀ)ᵀ
    let mut gk =
        sym(&(lu_w.solve_transpose(ar_inv_g.transpose()).transpose() * faer::scale(2.0 * tau)));
    let mut hk = sym(&(lu_w.solve(&h_ar_inv) * faer::scale(2.0 * tau)));
    if !all_finite(&e) || !all_finite(&gk) || !all_finite(&hk) {
        return Err(fail(format!(
            "A_tau' + H A_tau^-1 G singular (tau = {tau:.3e})"
        )));
    }
    for step in 1..=max_steps {
        let m = &id + &gk * &hk;
        let lu = m.partial_piv_lu();
        let z1 = lu.solve(&e); // (I + GH)⁻¹ E
        let z2 = lu.solve(&gk); // (I + GH)⁻¹ G
        let z3 = &hk * &z1; // (I + HG)⁻¹ H E = H (I + GH)⁻¹ E
        let e_new = &e * &z1;
        let g_new = sym(&(&gk + &e * &z2 * e.transpose()));
        let h_new = sym(&(&hk + e.transpose() * &z3));
        if !all_finite(&e_new) || !all_finite(&g_new) || !all_finite(&h_new) {
            return Err(fail(format!(
                "breakdown at step {step} (I + G_k H_k singular or overflow)"
            )));
        }
        let dh = (&h_new - &hk).norm_l2();
        let nh = h_new.norm_l2();
        e = e_new;
        gk = g_new;
        hk = h_new;
        if dh <= 4.0 * f64::EPSILON * nh {
            return Ok(Doubling {
                x: from_faer(hk.as_ref()),
                steps: step,
                tau,
                e_norm: e.norm_l2(),
            });
        }
        if nh.is_nan() || nh >= 1e150 {
            return Err(fail(format!("iterates diverge (step {step})")));
        }
    }
    Err(fail(format!(
        "no convergence in {max_steps} steps (|E| = {:.2e}): Hamiltonian eigenvalues on or near the imaginary axis, or no stabilizing solution",
        e.norm_l2()
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn scalar_and_lqr_residuals() {
        // 2x − x² + 3 = 0 → x = 3 (stabilizing: 1 − 3 < 0)
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        let d = sda_care(&one(1.0), &one(1.0), &one(3.0), 2.0, 60).unwrap();
        assert!((d.x[(0, 0)] - 3.0).abs() < 1e-14, "{d:?}");
        let mut seed = 5u64;
        for n in [2usize, 7, 30] {
            let a = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
            let b = DMatrix::from_fn(n, 2, |_, _| lcg(&mut seed));
            let c = DMatrix::from_fn(2, n, |_, _| lcg(&mut seed));
            let g = &b * b.transpose();
            let h = c.transpose() * &c;
            let d = sda_care(&a, &g, &h, 1.0, 80).unwrap();
            let x = &d.x;
            let f = a.transpose() * x + x * &a - x * &g * x + &h;
            assert!(
                f.norm() <= 1e-11 * (1.0 + x.norm() * x.norm()),
                "n={n} {}",
                f.norm()
            );
            assert!(d.e_norm < 1e-8, "{d:?}");
        }
    }

    #[test]
    fn imaginary_axis_eigenvalues_do_not_converge() {
        // H = [0 −1; −1 0]·... : a = 0, g = −1, h = 1 → Hamiltonian [0 1; −1 0], λ = ±j
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        match sda_care(&one(0.0), &one(-1.0), &one(1.0), 1.0, 40) {
            Err(HinfError::NoConvergence(m)) => assert!(m.contains("doubling"), "{m}"),
            other => panic!("expected no convergence, got {other:?}"),
        }
        assert!(matches!(
            sda_care(&one(0.0), &one(1.0), &one(1.0), -1.0, 40),
            Err(HinfError::InvalidArgument(_))
        ));
    }
}
