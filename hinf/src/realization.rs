//! Realizations for running a discrete controller: the balanced real Schur coordinates in
//! which one sample costs about half the multiplications of the dense form, and the check that
//! a change of coordinates kept the controller.

use crate::ss::StateSpace;
use nalgebra::DVector;

/// Deflation tolerance of the real Schur iteration of [`schur_coordinates`]: nalgebra's
/// criterion with ε = f64::EPSILON did not converge in 10 000 iterations on the 69- and
/// 85-state suspension controllers (their eigenvalues cluster near z = 1); 1e-14 converges
/// in 1.5–3 ms after balancing, with ‖Q T Qᵀ − Ã‖_F / ‖Ã‖_F ≈ 3e-14 (2-vCPU AMD EPYC VM).
pub const SCHUR_EPS: f64 = 1e-14;
/// Iteration cap of that Schur iteration.
pub const SCHUR_MAX_ITER: usize = 1000;
/// Number of Markov parameters [`same_markov_parameters`] compares.
pub const MARKOV_SAMPLES: usize = 200;

/// The system `k` in balanced real Schur coordinates x = D Q x̃: `(T, QᵀD⁻¹B, C D Q, D)`.
///
/// # Method
/// `Ã = D⁻¹ A D` balanced by powers of 2 ([`crate::decomp::balance`], exact in floating
/// point), `T = Qᵀ Ã Q` quasi-upper-triangular with Q orthogonal (nalgebra's real Schur form,
/// Francis double-shift QR, [`SCHUR_EPS`], [`SCHUR_MAX_ITER`]). The entries of T below the
/// first subdiagonal, rounding residue, must be below 1e-13·‖Ã‖_F and are set to zero.
///
/// Returns `None` if the Schur iteration does not converge, the residue is larger, an entry
/// is not finite, or the impulse response changed ([`same_markov_parameters`]): a Schur form
/// with a small backward error can still move an ill-conditioned eigenvalue (the 85-state
/// Passenger controller, an unstable pair at |z| = 1.024 among eigenvalues clustered near
/// z = 1, is refused for that reason).
///
/// # References
/// G. H. Golub, C. F. Van Loan, Matrix Computations, 4th ed., §7.5 (the Francis QR step) and
/// §7.5.7 (balancing); LAPACK DGEBAL, DHSEQR.
pub fn schur_coordinates(k: &StateSpace) -> Option<StateSpace> {
    let n = k.a.nrows();
    let (ab, d) = crate::decomp::balance(&k.a);
    if d.len() != n {
        return None;
    }
    let tol = 1e-13 * ab.norm();
    let (q, mut t) = nalgebra::linalg::Schur::try_new(ab, SCHUR_EPS, SCHUR_MAX_ITER)?.unpack();
    for j in 0..n {
        for i in j + 2..n {
            if t[(i, j)].abs() > tol {
                return None;
            }
            t[(i, j)] = 0.0;
        }
    }
    if t.iter().chain(q.iter()).any(|v| !v.is_finite()) {
        return None;
    }
    // D⁻¹ B and C D: rows / columns scaled by powers of 2
    let mut db = k.b.clone();
    let mut cd = k.c.clone();
    for (i, di) in d.iter().enumerate() {
        db.row_mut(i).unscale_mut(*di);
        cd.column_mut(i).scale_mut(*di);
    }
    let m = StateSpace {
        a: t,
        b: q.transpose() * db,
        c: cd * &q,
        d: k.d.clone(),
        dt: k.dt,
    };
    same_markov_parameters(k, &m).then_some(m)
}

/// Whether `a` is quasi-upper-triangular: every entry below the first subdiagonal is exactly
/// zero (the structure the triangular sample kernel relies on).
pub fn is_quasi_triangular(a: &nalgebra::DMatrix<f64>) -> bool {
    let n = a.nrows();
    a.ncols() == n && (0..n).all(|j| (j + 2..n).all(|i| a[(i, j)] == 0.0))
}

/// Whether the realizations `k` and `m` have the same first [`MARKOV_SAMPLES`] Markov
/// parameters applied to one input direction, C Aʲ B w with wᵢ = 2⁻ⁱ (the impulse response;
/// matrix–vector products only), within 1e-10 of their largest entry: the check that a change
/// of coordinates kept the system. Systems of other input or output sizes are not the same.
pub fn same_markov_parameters(k: &StateSpace, m: &StateSpace) -> bool {
    let (ni, no) = (k.b.ncols(), k.c.nrows());
    if m.b.ncols() != ni || m.c.nrows() != no || k.d != m.d {
        return false;
    }
    let w = DVector::from_fn(ni, |i, _| 0.5_f64.powi(i as i32));
    let (mut xk, mut xm) = (&k.b * &w, &m.b * &w);
    let (mut nk, mut nm) = (xk.clone(), xm.clone());
    let (mut hk, mut hm) = (DVector::zeros(no), DVector::zeros(no));
    let (mut err, mut peak) = (0.0_f64, 0.0_f64);
    for _ in 0..MARKOV_SAMPLES {
        hk.gemv(1.0, &k.c, &xk, 0.0);
        hm.gemv(1.0, &m.c, &xm, 0.0);
        for (a, b) in hk.iter().zip(hm.iter()) {
            err = err.max((a - b).abs());
            peak = peak.max(a.abs());
        }
        nk.gemv(1.0, &k.a, &xk, 0.0);
        nm.gemv(1.0, &m.a, &xm, 0.0);
        std::mem::swap(&mut xk, &mut nk);
        std::mem::swap(&mut xm, &mut nm);
    }
    err.is_finite() && err <= 1e-10 * peak
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn sys() -> StateSpace {
        StateSpace::new(
            DMatrix::from_row_slice(3, 3, &[0.9, 0.2, 0.0, -0.3, 0.8, 0.1, 0.05, 0.0, 0.5]),
            DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 2.0, 1.0, 1.0]),
            DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 3.0, 0.0]),
            DMatrix::from_row_slice(2, 2, &[0.0, 0.1, 0.0, 0.0]),
            Some(1e-3),
        )
        .unwrap()
    }

    #[test]
    fn schur_coordinates_keep_the_impulse_response_and_the_check_sees_a_change() {
        let k = sys();
        let m = schur_coordinates(&k).unwrap();
        assert_eq!(m.a[(2, 0)], 0.0, "quasi-upper-triangular");
        assert!(is_quasi_triangular(&m.a));
        assert!(!is_quasi_triangular(&k.a));
        assert!(same_markov_parameters(&k, &m));
        let mut changed = m.clone();
        changed.a[(0, 0)] += 1e-6;
        assert!(!same_markov_parameters(&k, &changed));
        let mut other_d = m.clone();
        other_d.d[(0, 0)] = 1.0;
        assert!(!same_markov_parameters(&k, &other_d));
    }
}
