//! Complex Schur decomposition, eigenvalue reordering, and the Schur-method Riccati solver.
//!
//! # Purpose
//! A robust alternative to the sign-function Riccati solver of [`crate::riccati`] and to
//! the real Hessenberg QR of [`crate::linalg::eigvals`] for the large, badly scaled,
//! strongly non-normal Hamiltonians of H∞ synthesis (‖H‖ ~ 1e9, rcond(X) ~ 1e-10):
//!
//! * [`complex_schur`] — `A = Q T Qᴴ`, Q unitary, T upper triangular (complex);
//! * [`complex_schur_balanced`] — the same after a diagonal (power-of-2) balancing
//!   similarity, `A = D Q T Qᴴ D⁻¹`;
//! * [`balance`] — LAPACK xGEBAL-style scaling (no permutations);
//! * [`reorder_schur`] — move selected eigenvalues to the leading block (LAPACK ZTRSEN /
//!   ZTREXC logic);
//! * [`eigvals_robust`] — eigenvalues from the balanced complex Schur form;
//! * [`care_schur`] / [`care_schur_with`] — stabilizing solution of
//!   `A'X + XA + XRX + Q = 0` by Laub's Schur method with Newton refinement;
//! * [`care_schur_compat`] — the same with the argument / diagnostics types of
//!   [`crate::riccati::care`] (drop-in replacement);
//! * [`lyap_schur`] — `AX + XA' + Q = 0` by Bartels–Stewart on the complex Schur form.
//!
//! # References
//! G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., Johns Hopkins 2013,
//! §7.4–7.6; LAPACK ZLAHQR, ZTREXC, ZTRSEN, xGEBAL; K. Braman, R. Byers, R. Mathias and
//! M. Ahues, F. Tisseur (deflation criterion of ZLAHQR); A. J. Laub, "A Schur method for
//! solving algebraic Riccati equations", IEEE TAC 24 (1979) 913–921; D. L. Kleinman,
//! IEEE TAC 13 (1968) 114–115; R. H. Bartels, G. W. Stewart, CACM 15 (1972) 820–826;
//! B. N. Parlett, C. Reinsch, Numer. Math. 13 (1969) 293–304; SLICOT SB02MD.

use crate::error::HinfError;
use crate::linalg::{C64, EPS};
use crate::riccati::{CareDiagnostics, CareOptions};
use nalgebra::{DMatrix, SymmetricEigen};

#[inline]
fn cabs1(z: C64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// Complex Givens rotation (LAPACK ZLARTG convention): returns real `c` and complex `s`
/// with `[c s; −s̄ c]·[f; g] = [r; 0]`.
#[inline]
fn lartg(f: C64, g: C64) -> (f64, C64) {
    let gn = g.norm();
    if gn == 0.0 {
        return (1.0, C64::new(0.0, 0.0));
    }
    let fnrm = f.norm();
    if fnrm == 0.0 {
        // [0 s; −s̄ 0][0; g] = [s g; 0] with s = ḡ/|g|
        return (0.0, g.conj() / gn);
    }
    let nrm = fnrm.hypot(gn);
    let c = fnrm / nrm;
    let s = (f / fnrm) * g.conj() / nrm;
    (c, s)
}

/// Column-major dense complex matrix helper on a slice (no bounds-check overhead in the
/// inner loops beyond the slice's own).
struct Cm<'a> {
    d: &'a mut [C64],
    ld: usize,
}

impl Cm<'_> {
    #[inline]
    fn g(&self, i: usize, j: usize) -> C64 {
        self.d[i + j * self.ld]
    }
    #[inline]
    fn s(&mut self, i: usize, j: usize, v: C64) {
        self.d[i + j * self.ld] = v;
    }
    /// rows (i, i+1) ← G · rows, G = [c s; −s̄ c], for columns j0..j1.
    #[inline]
    fn rot_rows(&mut self, i: usize, j0: usize, j1: usize, c: f64, s: C64) {
        let sc = s.conj();
        for j in j0..j1 {
            let p = i + j * self.ld;
            let x = self.d[p];
            let y = self.d[p + 1];
            self.d[p] = x * c + s * y;
            self.d[p + 1] = y * c - sc * x;
        }
    }
    /// columns (j, j+1) ← columns · Gᴴ, i.e. x' = c x + s̄ y, y' = c y − s x, rows i0..i1.
    #[inline]
    fn rot_cols(&mut self, j: usize, i0: usize, i1: usize, c: f64, s: C64) {
        let sc = s.conj();
        let ld = self.ld;
        let (left, right) = self.d.split_at_mut((j + 1) * ld);
        let x = &mut left[j * ld + i0..j * ld + i1];
        let y = &mut right[i0..i1];
        for (xi, yi) in x.iter_mut().zip(y.iter_mut()) {
            let a = *xi;
            let b = *yi;
            *xi = a * c + sc * b;
            *yi = b * c - s * a;
        }
    }
}

/// Diagonal balancing of a square matrix by powers of 2 (LAPACK xGEBAL, job = 'S').
///
/// # Purpose
/// Returns `(Ã, d)` with `Ã = D⁻¹ A D`, `D = diag(d)`, `d_i = 2^k`, so that the
/// off-diagonal row and column 2-norms of Ã are nearly equal. Eigenvalues are unchanged
/// and, since powers of 2 are exact, no rounding error is committed; the QR iteration on
/// Ã has backward error ~ eps·‖Ã‖, often orders of magnitude below eps·‖A‖.
///
/// # Method
/// Parlett–Reinsch sweeps (no permutation step): for each i the factor f = 2^k that
/// minimises `c f + r / f` (c, r off-diagonal column / row norms) is applied if it
/// reduces `c + r` by at least 5 %; at most 100 sweeps.
///
/// # Errors
/// None (non-square input returns the input unchanged with d = 1; call sites check).
pub fn balance(a: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut b = a.clone();
    let mut d = vec![1.0f64; n];
    if n != a.ncols() || n < 2 {
        return (b, d);
    }
    let radix = 2.0f64;
    let sfmin = f64::MIN_POSITIVE / EPS;
    let sfmax = 1.0 / sfmin;
    for _sweep in 0..100 {
        let mut noconv = false;
        for i in 0..n {
            let mut c = 0.0f64;
            let mut r = 0.0f64;
            for j in 0..n {
                if j != i {
                    c += b[(j, i)] * b[(j, i)];
                    r += b[(i, j)] * b[(i, j)];
                }
            }
            let (mut c, mut r) = (c.sqrt(), r.sqrt());
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0f64;
            let mut g = r / radix;
            while c < g && f < sfmax && r > sfmin {
                f *= radix;
                c *= radix;
                r /= radix;
                g /= radix;
            }
            g = c / radix;
            while g >= r && f > sfmin && r < sfmax {
                f /= radix;
                c /= radix;
                g /= radix;
                r *= radix;
            }
            if c + r >= 0.95 * s {
                continue;
            }
            if (f < 1.0 && d[i] < 1.0 && f * d[i] <= sfmin)
                || (f > 1.0 && d[i] > 1.0 && d[i] >= sfmax / f)
            {
                continue;
            }
            d[i] *= f;
            noconv = true;
            let gi = 1.0 / f;
            for j in 0..n {
                b[(i, j)] *= gi;
            }
            for j in 0..n {
                b[(j, i)] *= f;
            }
        }
        if !noconv {
            break;
        }
    }
    (b, d)
}

/// Shifted QR iteration on an upper Hessenberg matrix `h` (in place), accumulating the
/// rotations into `z` (`h_in = z_in·…`, i.e. `Z ← Z Gᴴ` for every `H ← G H Gᴴ`).
/// Returns the number of QR sweeps.
fn hessenberg_qr(h: &mut DMatrix<C64>, z: &mut DMatrix<C64>) -> Result<usize, HinfError> {
    let n = h.nrows();
    if n <= 1 {
        return Ok(0);
    }
    let nz = z.nrows();
    let mut hm = Cm {
        d: h.as_mut_slice(),
        ld: n,
    };
    let mut zm = Cm {
        d: z.as_mut_slice(),
        ld: nz,
    };
    let zero = C64::new(0.0, 0.0);
    // clean below the subdiagonal
    for j in 0..n {
        for i in (j + 2)..n {
            hm.s(i, j, zero);
        }
    }
    let ulp = EPS;
    let smlnum = f64::MIN_POSITIVE * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let mut total = 0usize;
    let mut ihi = n - 1; // active block is [ilo..=ihi] with ilo found by deflation
    let mut its = 0usize; // iterations since last deflation
    loop {
        // look for a single small subdiagonal element in rows ihi..1
        let mut l = 0usize;
        let mut k = ihi;
        while k > 0 {
            let hkk1 = hm.g(k, k - 1);
            if cabs1(hkk1) <= smlnum {
                l = k;
                break;
            }
            let mut tst = cabs1(hm.g(k - 1, k - 1)) + cabs1(hm.g(k, k));
            if tst == 0.0 {
                if k >= 2 {
                    tst += hm.g(k - 1, k - 2).re.abs();
                }
                if k + 1 < n {
                    tst += hm.g(k + 1, k).re.abs();
                }
            }
            if hkk1.re.abs() <= ulp * tst {
                // Ahues & Tisseur (LAWN 122) conservative small-subdiagonal test
                let ab = cabs1(hkk1).max(cabs1(hm.g(k - 1, k)));
                let ba = cabs1(hkk1).min(cabs1(hm.g(k - 1, k)));
                let d = hm.g(k - 1, k - 1) - hm.g(k, k);
                let aa = cabs1(hm.g(k, k)).max(cabs1(d));
                let bb = cabs1(hm.g(k, k)).min(cabs1(d));
                let s = aa + ab;
                if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                    l = k;
                    break;
                }
            }
            // the plain criterion |h(k,k-1)| <= eps (|h(k-1,k-1)| + |h(k,k)|)
            if hkk1.norm() <= ulp * (hm.g(k - 1, k - 1).norm() + hm.g(k, k).norm()) {
                l = k;
                break;
            }
            k -= 1;
        }
        if l > 0 {
            hm.s(l, l - 1, zero);
        }
        if l >= ihi {
            // 1x1 block deflated at ihi
            its = 0;
            if ihi == 0 {
                break;
            }
            ihi -= 1;
            if ihi == 0 {
                break;
            }
            continue;
        }
        total += 1;
        if total > itmax {
            return Err(HinfError::NoConvergence(format!(
                "complex Schur: QR iteration did not converge in {itmax} sweeps (n = {n}, {} eigenvalues not found)",
                ihi + 1
            )));
        }
        its += 1;
        // shift
        let s: C64 = if its % 20 == 10 {
            // exceptional shift at the top of the active block
            C64::new(0.75 * hm.g(l + 1, l).re.abs(), 0.0) + hm.g(l, l)
        } else if its.is_multiple_of(20) {
            // exceptional shift at the bottom
            C64::new(0.75 * hm.g(ihi, ihi - 1).re.abs(), 0.0) + hm.g(ihi, ihi)
        } else {
            // Wilkinson shift: eigenvalue of the trailing 2x2 block closer to h(ihi,ihi)
            let i = ihi;
            let mut t = hm.g(i, i);
            let u = hm.g(i - 1, i).sqrt() * hm.g(i, i - 1).sqrt();
            let su = cabs1(u);
            if su != 0.0 {
                let x = (hm.g(i - 1, i - 1) - t) * 0.5;
                let sx = cabs1(x);
                let sc = su.max(sx);
                let xs = x / sc;
                let us = u / sc;
                let mut y = (xs * xs + us * us).sqrt() * sc;
                if sx > 0.0 {
                    let xr = x / sx;
                    if xr.re * y.re + xr.im * y.im < 0.0 {
                        y = -y;
                    }
                }
                let den = x + y;
                if cabs1(den) > 0.0 {
                    t -= u * (u / den);
                }
            }
            t
        };
        // single-shift implicit QR sweep on rows/cols l..=ihi (T updated in full)
        for k in l..ihi {
            let (c, sn) = if k == l {
                lartg(hm.g(l, l) - s, hm.g(l + 1, l))
            } else {
                let (c, sn) = lartg(hm.g(k, k - 1), hm.g(k + 1, k - 1));
                // apply to the column k-1 exactly: h(k,k-1) = r, h(k+1,k-1) = 0
                let x = hm.g(k, k - 1);
                let y = hm.g(k + 1, k - 1);
                hm.s(k, k - 1, x * c + sn * y);
                hm.s(k + 1, k - 1, zero);
                (c, sn)
            };
            hm.rot_rows(k, k, n, c, sn);
            let imax = (k + 3).min(ihi + 1);
            hm.rot_cols(k, 0, imax, c, sn);
            zm.rot_cols(k, 0, nz, c, sn);
        }
    }
    Ok(total)
}

/// Complex Schur decomposition of a real square matrix (no balancing).
///
/// # Purpose
/// Computes `A = Q T Qᴴ` with Q unitary and T upper triangular; the diagonal of T holds
/// the eigenvalues of A.
///
/// # Method
/// Householder reduction to upper Hessenberg form (nalgebra `Hessenberg`, real
/// arithmetic), then the single-shift implicit complex QR algorithm with Givens
/// rotations (Golub & Van Loan §7.4–7.5, LAPACK ZLAHQR): Wilkinson shift, deflation when
/// `|h_{k,k−1}| ≤ eps(|h_{k−1,k−1}| + |h_kk|)` or by the Ahues–Tisseur test of ZLAHQR,
/// exceptional shifts after 10 and 20 iterations without deflation. The complex
/// single-shift iteration needs no 2×2 standardisation and handles complex-conjugate
/// pairs as two separate eigenvalues, which makes eigenvalue reordering trivial.
///
/// # Errors
/// [`HinfError::Dimension`] for non-square input, [`HinfError::InvalidArgument`] for
/// non-finite entries, [`HinfError::NoConvergence`] if more than `30·max(n, 10)` QR
/// sweeps are needed.
pub fn complex_schur(a: &DMatrix<f64>) -> Result<(DMatrix<C64>, DMatrix<C64>), HinfError> {
    complex_schur_iters(a).map(|(t, q, _)| (t, q))
}

/// As [`complex_schur`], also returning the number of QR sweeps.
pub fn complex_schur_iters(
    a: &DMatrix<f64>,
) -> Result<(DMatrix<C64>, DMatrix<C64>, usize), HinfError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(HinfError::Dimension(format!(
            "complex_schur: matrix is {} x {}, must be square",
            n,
            a.ncols()
        )));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(HinfError::InvalidArgument(
            "complex_schur: matrix has non-finite entries".into(),
        ));
    }
    if n == 0 {
        return Ok((DMatrix::zeros(0, 0), DMatrix::zeros(0, 0), 0));
    }
    let (q, h) = nalgebra::linalg::Hessenberg::new(a.clone()).unpack();
    let mut t = h.map(|x| C64::new(x, 0.0));
    let mut z = q.map(|x| C64::new(x, 0.0));
    let it = hessenberg_qr(&mut t, &mut z)?;
    Ok((t, z, it))
}

/// `(T, Q, d)` of [`complex_schur_balanced`]: `A = D Q T Qᴴ D⁻¹`, `D = diag(d)`.
pub type BalancedSchur = (DMatrix<C64>, DMatrix<C64>, Vec<f64>);

/// Complex Schur decomposition after balancing: `A = D Q T Qᴴ D⁻¹`.
///
/// # Purpose
/// Returns `(T, Q, d)`, `D = diag(d)` (powers of 2, see [`balance`]), Q unitary, T upper
/// triangular. `D Q` is not unitary; an invariant subspace of A belonging to the leading
/// k eigenvalues (after [`reorder_schur`]) is spanned by the first k columns of `D Q`.
///
/// # Errors
/// As [`complex_schur`].
pub fn complex_schur_balanced(a: &DMatrix<f64>) -> Result<BalancedSchur, HinfError> {
    if a.nrows() != a.ncols() {
        return Err(HinfError::Dimension(
            "complex_schur_balanced: matrix must be square".into(),
        ));
    }
    let (ab, d) = balance(a);
    let (t, q) = complex_schur(&ab)?;
    Ok((t, q, d))
}

/// Reorder a complex Schur form so that the selected eigenvalues lead.
///
/// # Purpose
/// Given `A = Q T Qᴴ` (T upper triangular), computes a unitary Z such that `T ← Zᴴ T Z`
/// is again upper triangular with the eigenvalues λ for which `select(λ)` is true in
/// `T[0..k, 0..k]`, and `Q ← Q Z`. Returns k, the number of selected eigenvalues.
/// The relative order of selected (and of unselected) eigenvalues is preserved.
/// `select` is evaluated once on each original diagonal entry.
///
/// # Method
/// LAPACK ZTRSEN/ZTREXC: adjacent diagonal entries are swapped by a Givens rotation.
/// For the 2×2 block `[t11 t12; 0 t22]` the rotation G with `G·[t12; t22 − t11] = [r; 0]`
/// maps the eigenvector of t22 to e1; applying it from both sides exchanges t11 and t22
/// and leaves t12 unchanged.
///
/// # Panics
/// Never; shapes are assumed consistent (T n×n, Q m×n); mismatched shapes return 0.
pub fn reorder_schur(
    t: &mut DMatrix<C64>,
    q: &mut DMatrix<C64>,
    select: impl Fn(C64) -> bool,
) -> usize {
    let n = t.nrows();
    if t.ncols() != n || q.ncols() != n {
        return 0;
    }
    let sel: Vec<bool> = (0..n).map(|k| select(t[(k, k)])).collect();
    let nq = q.nrows();
    let mut tm = Cm {
        d: t.as_mut_slice(),
        ld: n,
    };
    let mut qm = Cm {
        d: q.as_mut_slice(),
        ld: nq,
    };
    let mut ks = 0usize;
    for (k, &s) in sel.iter().enumerate() {
        if !s {
            continue;
        }
        // move entry k to position ks by swaps (k-1,k), (k-2,k-1), ..., (ks,ks+1)
        let mut j = k;
        while j > ks {
            let i = j - 1; // swap i, i+1
            let t11 = tm.g(i, i);
            let t22 = tm.g(i + 1, i + 1);
            let (c, sn) = lartg(tm.g(i, i + 1), t22 - t11);
            if i + 2 < n {
                tm.rot_rows(i, i + 2, n, c, sn);
            }
            tm.rot_cols(i, 0, i, c, sn);
            tm.s(i, i, t22);
            tm.s(i + 1, i + 1, t11);
            qm.rot_cols(i, 0, nq, c, sn);
            j -= 1;
        }
        ks += 1;
    }
    ks
}

/// Eigenvalues of a real square matrix from the balanced complex Schur form.
///
/// # Purpose
/// Robust replacement for [`crate::linalg::eigvals`] (which can fail to converge on large
/// badly scaled non-normal matrices). Eigenvalues are returned in the order of the
/// diagonal of T (not sorted; complex-conjugate pairs are not exactly conjugate).
///
/// # Errors
/// As [`complex_schur`].
pub fn eigvals_robust(a: &DMatrix<f64>) -> Result<Vec<C64>, HinfError> {
    let (t, _, _) = complex_schur_balanced(a)?;
    Ok((0..t.nrows()).map(|i| t[(i, i)]).collect())
}

/// Options of [`care_schur_with`].
#[derive(Debug, Clone)]
pub struct CareSchurOptions {
    /// Relative imaginary-axis margin: the Hamiltonian is rejected if
    /// `min |Re λ| ≤ jw_tol·‖H_b‖₁` (H_b the scaled and balanced Hamiltonian) or if the
    /// number of eigenvalues with `Re λ < 0` is not n. Default 1e-12.
    pub jw_tol: f64,
    /// Maximum number of Newton (Kleinman) refinement steps. Default 4.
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
}

impl Default for CareSchurOptions {
    fn default() -> Self {
        CareSchurOptions {
            jw_tol: 1e-12,
            newton_steps: 4,
            balance: true,
            rcond_min: 0.0,
            consistency_tol: 1e-3,
        }
    }
}

/// Diagnostics of [`care_schur`].
#[derive(Debug, Clone, Default)]
pub struct CareSchurDiagnostics {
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
}

/// Stabilizing solution of `A'X + XA + XRX + Q = 0` by the Schur method (default options).
///
/// See [`care_schur_with`].
pub fn care_schur(
    a: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, CareSchurDiagnostics), HinfError> {
    care_schur_with(a, r, q, &CareSchurOptions::default())
}

/// Drop-in replacement of [`crate::riccati::care`]: same arguments and diagnostics type.
///
/// `opts.newton_steps` is used; `opts.jw_tol` is used as the relative imaginary-axis
/// margin if it is smaller than 1e-10 (the sign-function default), otherwise 1e-12;
/// the angular test and the sign-function options do not apply. `sign_iterations`
/// reports the QR sweeps, `norm_h` the norm of the balanced Hamiltonian.
///
/// # Errors
/// As [`care_schur_with`].
pub fn care_schur_compat(
    a: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
    opts: &CareOptions,
) -> Result<(DMatrix<f64>, CareDiagnostics), HinfError> {
    let so = CareSchurOptions {
        jw_tol: if opts.jw_tol < 1e-10 {
            opts.jw_tol
        } else {
            1e-12
        },
        newton_steps: opts.newton_steps,
        ..Default::default()
    };
    let (x, d) = care_schur_with(a, r, q, &so)?;
    let cd = CareDiagnostics {
        sigma: d.sigma,
        norm_h: d.norm_h_balanced,
        min_real_rel: d.min_real_rel,
        residual_rel: d.residual_rel,
        symmetry_err: d.symmetry_err,
        min_eig: d.min_eig,
        max_eig: d.max_eig,
        closed_loop_abscissa: d.closed_loop_abscissa,
        sign_iterations: d.qr_sweeps,
        newton_steps: d.newton_steps,
    };
    Ok((x, cd))
}

fn norm1(a: &DMatrix<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

fn norm1_c(a: &DMatrix<C64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|x| x.norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Solve the continuous Lyapunov equation `S' Δ + Δ S + F = 0` for real S, F (F
/// symmetric), given the complex Schur form `S = V U Vᴴ` (Bartels–Stewart on the
/// triangular factor: `Uᴴ Z + Z U = −Vᴴ F V`, `Δ = Re(V Z Vᴴ)`).
fn lyap_from_schur(
    u: &DMatrix<C64>,
    v: &DMatrix<C64>,
    f: &DMatrix<f64>,
) -> Result<DMatrix<f64>, HinfError> {
    lyap_from_schur_general(u, v, f, true)
}

fn lyap_from_schur_general(
    u: &DMatrix<C64>,
    v: &DMatrix<C64>,
    f: &DMatrix<f64>,
    symmetrize: bool,
) -> Result<DMatrix<f64>, HinfError> {
    let n = u.nrows();
    let fc = f.map(|x| C64::new(-x, 0.0));
    let c = v.adjoint() * fc * v;
    let mut z = DMatrix::<C64>::zeros(n, n);
    let scale = norm1_c(u).max(f64::MIN_POSITIVE);
    let mut rhs = vec![C64::new(0.0, 0.0); n];
    for j in 0..n {
        // (Uᴴ + u_jj I) z_j = c_j − Σ_{k<j} z_k u_kj
        for i in 0..n {
            rhs[i] = c[(i, j)];
        }
        for k in 0..j {
            let ukj = u[(k, j)];
            if ukj != C64::new(0.0, 0.0) {
                for i in 0..n {
                    rhs[i] -= z[(i, k)] * ukj;
                }
            }
        }
        let ujj = u[(j, j)];
        for i in 0..n {
            let mut s = rhs[i];
            for l in 0..i {
                s -= u[(l, i)].conj() * z[(l, j)];
            }
            let den = u[(i, i)].conj() + ujj;
            if den.norm() <= EPS * scale {
                return Err(HinfError::Singular(format!(
                    "Lyapunov operator singular: λ_i + λ_j ≈ 0 ({:.3e})",
                    den.norm()
                )));
            }
            z[(i, j)] = s / den;
        }
    }
    let d = v * z * v.adjoint();
    let dr = d.map(|x| x.re);
    if symmetrize {
        Ok((&dr + dr.transpose()) * 0.5)
    } else {
        Ok(dr)
    }
}

struct Newton {
    x: DMatrix<f64>,
    rel0: f64,
    rel: f64,
    steps: usize,
    acl: DMatrix<f64>,
    acl_schur: Option<(DMatrix<C64>, DMatrix<C64>)>,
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
    let mut acl_schur = complex_schur(&acl).ok();
    let mut taken = 0;
    for _ in 0..steps {
        if rel < 1e-16 {
            break;
        }
        let (su, sv) = match &acl_schur {
            Some(s) => s,
            None => break,
        };
        let delta = match lyap_from_schur(su, sv, &f) {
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
            acl_schur = complex_schur(&acl).ok();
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

/// Continuous Lyapunov equation `A X + X A' + Q = 0` by Bartels–Stewart on the complex
/// Schur form (same convention as [`crate::lyap::lyap`]).
///
/// # Purpose
/// Lyapunov solver that does not depend on [`crate::linalg::eigvals`]; A need not be
/// Hurwitz, only `λ_i + λ̄_j ≠ 0` for all eigenvalue pairs.
///
/// # Method
/// `A' = V U Vᴴ` ([`complex_schur`]); `Uᴴ Z + Z U = −Vᴴ Q V` is solved column by column
/// (forward substitution with the lower-triangular Uᴴ), `X = Re(V Z Vᴴ)`, symmetrised if
/// Q is symmetric.
///
/// # Errors
/// [`HinfError::Dimension`], [`HinfError::Singular`] if `|λ_i + λ̄_j| ≤ eps‖A‖₁`,
/// errors of [`complex_schur`].
pub fn lyap_schur(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let n = a.nrows();
    if a.ncols() != n || q.shape() != (n, n) {
        return Err(HinfError::Dimension(
            "lyap_schur: A and Q must be n x n".into(),
        ));
    }
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    // A X + X A' = (A')' X + X (A') : the form solved by lyap_from_schur with S = A'
    let (u, v) = complex_schur(&a.transpose())?;
    let sym = (q - q.transpose()).norm() <= 1e-14 * q.norm();
    lyap_from_schur_general(&u, &v, q, sym)
}

/// Stabilizing solution of `A'X + XA + XRX + Q = 0` by Laub's Schur method.
///
/// # Purpose
/// Computes the symmetric X for which `A + RX` is Hurwitz (X = Ric(H) for the Hamiltonian
/// `H = [A R; −Q −A']`), R and Q symmetric, R indefinite allowed — the sign convention of
/// [`crate::riccati::care`] (the H∞ X∞ equation has `R = γ⁻²B1B1' − B2B2'`).
///
/// # Arguments
/// * `a` – n×n; `r`, `q` – n×n symmetric (only their symmetric parts matter in theory;
///   they are used as given).
/// * `opts` – see [`CareSchurOptions`].
///
/// # Method
/// 1. Scaling `H_σ = [A σR; −Q/σ −A']`, σ = sqrt(‖Q‖_F/‖R‖_F) (similar to H, X = σX̃),
///    then diagonal balancing `H_b = D⁻¹ H_σ D` ([`balance`]; not symplectic, which is
///    irrelevant since only the invariant subspace is used).
/// 2. Complex Schur form `H_b = W T Wᴴ` ([`complex_schur`]), reordered so that the n
///    eigenvalues with Re λ < 0 lead ([`reorder_schur`]).
/// 3. The stable invariant subspace of H_σ is spanned by `D W[:, 0..n]`; an orthonormal
///    basis `[U1; U2]` is taken by QR, and `X̃ = U2 U1⁻¹` by an LU solve with U1ᵀ
///    (no explicit inverse). X = σ·Re X̃, symmetrised.
/// 4. Up to `opts.newton_steps` Newton (Kleinman) steps `X ← X + Δ` with
///    `(A+RX)'Δ + Δ(A+RX) + F(X) = 0`, `F(X) = A'X + XA + XRX + Q`, solved by
///    Bartels–Stewart on the complex Schur form of A + RX; a step is accepted only if it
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
pub fn care_schur_with(
    a: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
    opts: &CareSchurOptions,
) -> Result<(DMatrix<f64>, CareSchurDiagnostics), HinfError> {
    let n = a.nrows();
    if a.ncols() != n || r.shape() != (n, n) || q.shape() != (n, n) {
        return Err(HinfError::Dimension(
            "care_schur: A, R, Q must be n x n".into(),
        ));
    }
    if a.iter()
        .chain(r.iter())
        .chain(q.iter())
        .any(|x| !x.is_finite())
    {
        return Err(HinfError::InvalidArgument(
            "care_schur: non-finite entries in A, R or Q".into(),
        ));
    }
    let mut diag = CareSchurDiagnostics {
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
    let (mut t, mut w, sweeps) = complex_schur_iters(&hb)?;
    diag.qr_sweeps = sweeps;
    // imaginary-axis test
    let mut nstable = 0usize;
    let mut worst = (f64::INFINITY, 0.0);
    for i in 0..nn {
        let z = t[(i, i)];
        if z.re < 0.0 {
            nstable += 1;
        }
        if z.re.abs() < worst.0 {
            worst = (z.re.abs(), z.im.abs());
        }
    }
    diag.min_real_rel = worst.0 / nhb.max(f64::MIN_POSITIVE);
    diag.omega_min_real = worst.1;
    if nstable != n || worst.0 <= opts.jw_tol * nhb {
        return Err(HinfError::ImaginaryAxisEigenvalue {
            omega: worst.1,
            re: worst.0,
            norm_h: nhb,
        });
    }
    let k = reorder_schur(&mut t, &mut w, |z| z.re < 0.0);
    debug_assert_eq!(k, n);
    // basis of the stable subspace of H_σ: D W[:, 0..n], orthonormalised
    let mut u = w.columns(0, n).into_owned();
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
            "care_schur: U1 exactly singular: no stabilizing solution (stable subspace is not a graph)".into(),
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
            "care_schur: U1 numerically singular (rcond {:.2e}, sigma_min >= {:.2e}): no stabilizing solution (stable subspace is not a graph)",
            diag.rcond_u1, diag.sigma_min_u1
        )));
    }
    // X̃ = U2 U1⁻¹  <=>  U1ᵀ X̃ᵀ = U2ᵀ
    let xt = u1.transpose().lu().solve(&u2.transpose()).ok_or_else(|| {
        HinfError::Singular("care_schur: U1 singular in solve: no stabilizing solution".into())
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
    let ev = SymmetricEigen::new(x.clone()).eigenvalues;
    diag.min_eig = ev.iter().copied().fold(f64::INFINITY, f64::min);
    diag.max_eig = ev.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let acl_schur = match acl_schur {
        Some(s) => Some(s),
        None => complex_schur_balanced(&acl).ok().map(|(t, q, _)| (t, q)),
    };
    if let Some((su, _)) = acl_schur {
        diag.closed_loop_abscissa = (0..n)
            .map(|i| su[(i, i)].re)
            .fold(f64::NEG_INFINITY, f64::max);
    }
    Ok((x, diag))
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

    fn check_schur(a: &DMatrix<f64>, t: &DMatrix<C64>, q: &DMatrix<C64>) -> (f64, f64) {
        let n = a.nrows();
        let ac = a.map(|x| C64::new(x, 0.0));
        let res = (&ac - q * t * q.adjoint()).norm() / a.norm().max(f64::MIN_POSITIVE);
        let orth = (q.adjoint() * q - DMatrix::<C64>::identity(n, n)).norm();
        for j in 0..n {
            for i in (j + 1)..n {
                assert_eq!(t[(i, j)], C64::new(0.0, 0.0));
            }
        }
        (res, orth)
    }

    #[test]
    fn schur_small_known() {
        // (s+1)(s+2)(s^2+2s+5) companion
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                -5.0, -13.0, -19.0, -10.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
                0.0,
            ],
        );
        let (t, q) = complex_schur(&a).unwrap();
        let (res, orth) = check_schur(&a, &t, &q);
        assert!(res < 1e-14 && orth < 1e-14, "{res} {orth}");
        let mut e = eigvals_robust(&a).unwrap();
        e.sort_by(|x, y| {
            x.re.partial_cmp(&y.re)
                .unwrap()
                .then(x.im.partial_cmp(&y.im).unwrap())
        });
        assert!((e[0] - C64::new(-2.0, 0.0)).norm() < 1e-12);
        assert!((e[1] - C64::new(-1.0, -2.0)).norm() < 1e-12);
        assert!((e[2] - C64::new(-1.0, 0.0)).norm() < 1e-12);
        assert!((e[3] - C64::new(-1.0, 2.0)).norm() < 1e-12);
        // 1x1, 0x0, zero matrix, rotation
        assert!(
            complex_schur(&DMatrix::from_element(1, 1, 3.0)).unwrap().0[(0, 0)]
                == C64::new(3.0, 0.0)
        );
        assert!(complex_schur(&DMatrix::zeros(0, 0)).unwrap().0.is_empty());
        let (t, _) = complex_schur(&DMatrix::zeros(5, 5)).unwrap();
        assert!(t.norm() == 0.0);
        let r = DMatrix::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]);
        let (t, q) = complex_schur(&r).unwrap();
        let (res, _) = check_schur(&r, &t, &q);
        assert!(res < 1e-15);
        assert!((t[(0, 0)].im.abs() - 1.0).abs() < 1e-15);
        assert!(complex_schur(&DMatrix::zeros(2, 3)).is_err());
    }

    #[test]
    fn reorder_and_balance() {
        let mut seed = 5u64;
        let n = 30;
        let a = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
        let (mut t, mut q) = complex_schur(&a).unwrap();
        let ev0: Vec<C64> = (0..n).map(|i| t[(i, i)]).collect();
        let k = reorder_schur(&mut t, &mut q, |z| z.re < 0.0);
        assert_eq!(k, ev0.iter().filter(|z| z.re < 0.0).count());
        for i in 0..n {
            assert_eq!(t[(i, i)].re < 0.0, i < k);
        }
        let (res, orth) = check_schur(&a, &t, &q);
        assert!(res < 1e-13 && orth < 1e-13, "{res} {orth}");
        // balancing is an exact similarity
        let dd: Vec<f64> = (0..n).map(|i| 10f64.powi(i as i32 % 7 - 3)).collect();
        let ab = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * dd[j] / dd[i]);
        let (b, d) = balance(&ab);
        let back = DMatrix::from_fn(n, n, |i, j| b[(i, j)] * d[i] / d[j]);
        assert!((back - &ab).norm() <= 1e-15 * ab.norm());
        assert!(b.norm() < 1e-2 * ab.norm());
    }

    #[test]
    fn care_scalar() {
        // x² − 2x − 3 = 0 sign convention: 2 a x + r x² + q = 0, a=1, r=-1, q=3 -> x=3
        let a = DMatrix::from_element(1, 1, 1.0);
        let r = DMatrix::from_element(1, 1, -1.0);
        let q = DMatrix::from_element(1, 1, 3.0);
        let (x, d) = care_schur(&a, &r, &q).unwrap();
        assert!((x[(0, 0)] - 3.0).abs() < 1e-14, "{x} {d:?}");
        assert!((d.closed_loop_abscissa + 2.0).abs() < 1e-13);
        // H = [0 1; -1 0]: eigenvalues ±j
        let a = DMatrix::from_element(1, 1, 0.0);
        let r = DMatrix::from_element(1, 1, 1.0);
        let q = DMatrix::from_element(1, 1, 1.0);
        match care_schur(&a, &r, &q) {
            Err(HinfError::ImaginaryAxisEigenvalue { omega, .. }) => {
                assert!((omega - 1.0).abs() < 1e-8)
            }
            other => panic!("expected jw error, got {other:?}"),
        }
    }

    #[test]
    fn lyap_schur_residual() {
        let mut seed = 9u64;
        for n in [1usize, 4, 20, 61] {
            let a = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed))
                - DMatrix::identity(n, n) * (n as f64).sqrt() * 1.5;
            let c = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
            let q = &c * c.transpose();
            let x = lyap_schur(&a, &q).unwrap();
            let res =
                (&a * &x + &x * a.transpose() + &q).norm() / (2.0 * a.norm() * x.norm() + q.norm());
            assert!(res < 1e-14, "n={n} {res}");
            // non-symmetric right-hand side, non-Hurwitz A (λi + λj != 0)
            let a2 = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed)) + DMatrix::identity(n, n) * 0.3;
            let x2 = lyap_schur(&a2, &c).unwrap();
            let res = (&a2 * &x2 + &x2 * a2.transpose() + &c).norm()
                / (2.0 * a2.norm() * x2.norm() + c.norm());
            assert!(res < 1e-12, "n={n} {res}");
        }
    }

    #[test]
    fn newton_repairs_perturbed_solution() {
        let mut seed = 21u64;
        let n = 12;
        let a = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
        let b = DMatrix::from_fn(n, 3, |_, _| lcg(&mut seed));
        let c = DMatrix::from_fn(3, n, |_, _| lcg(&mut seed));
        let r = -(&b * b.transpose());
        let q = c.transpose() * &c;
        let (x, _) = care_schur(&a, &r, &q).unwrap();
        let e = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
        let x0 = &x + (&e + e.transpose()) * (1e-4 * x.norm());
        let nr = newton_refine(&a, &r, &q, x0, 8);
        assert!(nr.rel0 > 1e-6, "{}", nr.rel0);
        assert!(nr.steps >= 3, "{}", nr.steps);
        assert!(nr.rel < 1e-15, "{}", nr.rel);
        assert!((&nr.x - &x).norm() < 1e-12 * x.norm());
    }
}
