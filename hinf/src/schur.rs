//! Real Schur decomposition, reordering of the real Schur form, and the Lyapunov equation
//! on a quasi-triangular matrix.
//!
//! This module depends only on [`crate::error`], [`crate::decomp`] (for the Hessenberg
//! reduction), `francis` (the QR kernel, crate-private) and nalgebra. All arithmetic is
//! real: complex-conjugate eigenvalue pairs live in standardized 2×2 diagonal blocks.
//!
//! * [`real_schur`] — `A = Z T Zᵀ`, Z orthogonal, T quasi-upper-triangular in standard
//!   form (Hessenberg form by [`crate::decomp::hessenberg`], then LAPACK DLAHQR + DLANV2);
//! * [`schur_eigenvalues`] — the eigenvalues read from the diagonal blocks of T;
//! * [`reorder_real_schur`] — move selected eigenvalues to the leading block (LAPACK
//!   DTRSEN / DTREXC / DLAEXC);
//! * [`lyapunov_quasi_triangular`] — `Tᵀ Y + Y T = C` by block back-substitution (LAPACK
//!   DTRSYL / DLASY2).
//!
//! # Standard form
//! T is upper quasi-triangular: `t_ij = 0` (exactly) for `i > j + 1`, no two consecutive
//! subdiagonal entries are nonzero, and every 2×2 diagonal block `[a b; c d]` (c ≠ 0) has
//! `a = d` and `b·c < 0`; its eigenvalues are `a ± i·sqrt(|b c|)`. A 2×2 block with real
//! eigenvalues is always split into two 1×1 blocks.
//!
//! # References
//! G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., Johns Hopkins 2013,
//! §7.4–7.6; E. Anderson et al., *LAPACK Users' Guide*, 3rd ed., SIAM 1999 (DGEHRD,
//! DLAHQR, DLANV2, DTREXC, DLAEXC, DTRSEN, DLASY2, DTRSYL); Z. Bai, J. W. Demmel, On
//! swapping diagonal blocks in real Schur form, Linear Algebra Appl. 186 (1993) 73–95;
//! M. Ahues, F. Tisseur, A new deflation criterion for the QR algorithm, LAPACK Working
//! Note 122 (1997); B. Kågström, P. Poromaa, Computing eigenspaces with specified
//! eigenvalues of a regular matrix pair (A, B), Numer. Algorithms 12 (1996) 369–407 (the
//! strong stability test of the swap).
use crate::error::HinfError;
use crate::francis::*;
use nalgebra::{Complex, DMatrix};

/// Complex scalar.
type C64 = Complex<f64>;
/// Relative machine precision (LAPACK DLAMCH('P') = 2⁻⁵²).
const EPS: f64 = f64::EPSILON;
/// Safe minimum (LAPACK DLAMCH('S')).
const SAFMIN: f64 = f64::MIN_POSITIVE;
/// LAPACK's SMLNUM of DLAEXC / DLASY2 / DTRSYL: DLAMCH('S') / DLAMCH('P').
const SMLNUM: f64 = SAFMIN / EPS;

/// Real Schur decomposition `A = Z T Zᵀ` returned by [`real_schur`].
///
/// Z is orthogonal and T is upper quasi-triangular in standard form (module
/// documentation); `sweeps` is the number of Francis double-shift QR sweeps performed.
#[derive(Debug, Clone, PartialEq)]
pub struct RealSchur {
    /// Quasi-upper-triangular Schur factor in standard form.
    pub t: DMatrix<f64>,
    /// Orthogonal Schur vectors (`A = Z T Zᵀ`).
    pub z: DMatrix<f64>,
    /// Number of double-shift QR sweeps.
    pub sweeps: usize,
}

/// Real Schur decomposition of a real square matrix (no balancing).
///
/// # Purpose
/// Computes `A = Z T Zᵀ` with Z orthogonal and T upper quasi-triangular in standard form:
/// 1×1 diagonal blocks hold the real eigenvalues, standardized 2×2 blocks `[a b; c a]`
/// (b·c < 0) the complex-conjugate pairs `a ± i·sqrt(|b c|)`; entries below the first
/// subdiagonal are exactly zero. No balancing is done: the caller balances (e.g.
/// [`crate::decomp::balance`]) if needed.
///
/// # Method
/// 1. Householder reduction to upper Hessenberg form `A = Q H Qᵀ` with Q formed
///    explicitly, by [`crate::decomp::hessenberg`] (LAPACK DGEHRD / DORGHR: faer's
///    blocked reduction from 64 rows, nalgebra's `Hessenberg` below); Z starts as Q.
/// 2. Francis implicit double-shift QR iteration as in LAPACK DLAHQR (Golub & Van Loan
///    §7.5): 3×3 Householder reflectors chase a small bulge; a sweep starts at the row
///    where two consecutive subdiagonal entries are small; subdiagonal entries are set to
///    zero by the conservative Ahues–Tisseur deflation test; exceptional shifts are used
///    at the 10th and 20th iteration of an active block (and every 10 iterations after);
///    every transformation is also applied to the whole of T (WANTT) and accumulated into
///    Z (WANTZ). Each converged 2×2 block is put into standard form by LAPACK DLANV2 and
///    the rotation is applied to the rest of T and to Z; a 2×2 block with real
///    eigenvalues is split into two 1×1 blocks. All inner loops run over column-major
///    slices; the left updates of the columns right of the bulge are applied 32 steps at a
///    time in column tiles and the accumulation into Z two steps at a time, which gives
///    the same arithmetic in the same order with less memory traffic.
///
/// Backward error: the computed T and Z satisfy `‖A − Z T Zᵀ‖_F ≈ O(n)·eps·‖A‖_F` and
/// `‖ZᵀZ − I‖ ≈ O(n)·eps`.
///
/// # References
/// LAPACK DGEHRD, DORGHR, DLAHQR, DLANV2; Golub & Van Loan, *Matrix Computations*, 4th
/// ed., §7.4–7.5; M. Ahues, F. Tisseur, LAWN 122 (1997).
///
/// # Errors
/// [`HinfError::Dimension`] for non-square input, [`HinfError::InvalidArgument`] for
/// non-finite entries, [`HinfError::NoConvergence`] if more than `30·max(n, 10)` QR
/// sweeps are needed in total (the iteration never loops endlessly).
pub fn real_schur(a: &DMatrix<f64>) -> Result<RealSchur, HinfError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(HinfError::Dimension(format!(
            "real_schur: matrix is {} x {}, must be square",
            n,
            a.ncols()
        )));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(HinfError::InvalidArgument(
            "real_schur: matrix has non-finite entries".into(),
        ));
    }
    if n <= 1 {
        return Ok(RealSchur {
            t: a.clone(),
            z: DMatrix::identity(n, n),
            sweeps: 0,
        });
    }
    let (mut t, z) = crate::decomp::hessenberg(a, true);
    let mut z = z.unwrap_or_else(|| DMatrix::identity(n, n));
    let sweeps = hessenberg_qr_real(t.as_mut_slice(), n, z.as_mut_slice(), n, true)?;
    Ok(RealSchur { t, z, sweeps })
}

/// Real Schur decomposition `A = Z T Zᵀ` as [`real_schur`] computes it, through the block
/// upper triangular form of A by a symmetric permutation ([`crate::decomp::triangular_blocks`]) when A is
/// reducible: each diagonal block gets its own real Schur form, and T is assembled from
/// them, so the QR iteration runs on the blocks only (the sampled Passenger loop with the
/// ISO 2631-1 Wk filters of its outputs: 199 states, the largest block 151; its
/// `SteinSchur::new` takes 6.6 ms instead of 9.8 ms, `cargo run --release -p
/// suspension-designs --example eval_parts`, 2-vCPU AMD EPYC VM).
///
/// # Method
/// With the permutation P of the blocks, `M = Pᵀ A P` is block upper triangular; with
/// `M_II = U_I T_I U_Iᵀ` ([`real_schur`]; a 1×1 block as it is) and `U = diag(U_I)`,
/// `T = Uᵀ M U` (blocks `T_IJ = U_Iᵀ M_IJ U_J`, I ≤ J, exact zeros below) is upper
/// quasi-triangular in standard form and `Z = P U`. The eigenvalues come in the block
/// order, each block's in its own Schur order.
///
/// # Errors
/// Those of [`real_schur`], on A or on a block.
pub fn real_schur_blocks(a: &DMatrix<f64>) -> Result<RealSchur, HinfError> {
    let n = a.nrows();
    if n != a.ncols() || n <= 2 || a.iter().any(|x| !x.is_finite()) {
        return real_schur(a);
    }
    let blocks = crate::decomp::triangular_blocks(a);
    if blocks.len() == 1 {
        return real_schur(a);
    }
    let p: Vec<usize> = blocks.iter().flatten().copied().collect();
    let m = DMatrix::from_fn(n, n, |i, j| a[(p[i], p[j])]);
    let mut starts = Vec::with_capacity(blocks.len());
    let mut u = DMatrix::<f64>::zeros(n, n);
    let mut t = m.clone();
    let mut diag = Vec::with_capacity(blocks.len());
    let mut sweeps = 0;
    let mut k0 = 0;
    for b in &blocks {
        let nb = b.len();
        starts.push((k0, nb));
        if nb == 1 {
            u[(k0, k0)] = 1.0;
            diag.push(None);
        } else {
            let s = real_schur(&m.view((k0, k0), (nb, nb)).into_owned())?;
            sweeps += s.sweeps;
            u.view_mut((k0, k0), (nb, nb)).copy_from(&s.z);
            diag.push(Some(s.t));
        }
        k0 += nb;
    }
    // T = Uᵀ M U, block column by block column, then block row by block row (the blocks
    // above the diagonal; the diagonal blocks are their Schur factors)
    for &(j0, nj) in &starts {
        if nj > 1 {
            let uj = u.view((j0, j0), (nj, nj)).into_owned();
            let w = m.view((0, j0), (j0, nj)) * &uj;
            t.view_mut((0, j0), (j0, nj)).copy_from(&w);
        }
    }
    for &(i0, ni) in &starts {
        if ni > 1 {
            let ui = u.view((i0, i0), (ni, ni)).into_owned();
            let right = n - i0 - ni;
            let w = ui.transpose() * t.view((i0, i0 + ni), (ni, right));
            t.view_mut((i0, i0 + ni), (ni, right)).copy_from(&w);
        }
    }
    for (&(k0, nk), tk) in starts.iter().zip(&diag) {
        if let Some(tk) = tk {
            t.view_mut((k0, k0), (nk, nk)).copy_from(tk);
        }
        // below the diagonal block: exact zeros (M is zero there by the permutation)
        for j in k0..k0 + nk {
            for i in k0 + nk..n {
                t[(i, j)] = 0.0;
            }
        }
    }
    let mut z = DMatrix::<f64>::zeros(n, n);
    for (r, &pi) in p.iter().enumerate() {
        z.row_mut(pi).copy_from(&u.row(r));
    }
    Ok(RealSchur { t, z, sweeps })
}

/// Eigenvalues read from a quasi-triangular T in standard form, in diagonal order.
///
/// # Purpose
/// A 1×1 block `t_kk` gives the real eigenvalue `t_kk`; a 2×2 block `[a b; c a]` (c ≠ 0)
/// gives the pair `a ± i·sqrt(|b c|)`, the one with positive imaginary part first. A
/// 2×2 block that is not standardized is handled through DLANV2 (its eigenvalues may then
/// be real). A non-square T is read on its leading `min(rows, cols)` square part.
///
/// # Method
/// A block starts at k and is 2×2 when `t_{k+1,k} ≠ 0`; its eigenvalues are those of the
/// DLANV2 standard form (for a standardized block this is exactly `a ± i·sqrt(|b|)·sqrt(|c|)`).
///
/// # Errors
/// None.
pub fn schur_eigenvalues(t: &DMatrix<f64>) -> Vec<C64> {
    quasi_triangular_eigenvalues(t.as_slice(), t.nrows(), t.nrows().min(t.ncols()))
}

// ---------------------------------------------------------------------------------------
// Small Sylvester equations (DLASY2) and block swapping (DLAEXC).

/// Solves the m×m system (m ≤ 4, column-major with leading dimension 4) `M x = scale·b`
/// by Gaussian elimination with complete pivoting (as in LAPACK DLASY2). Pivots smaller
/// than `smin` are replaced by `smin` and reported by the returned flag; `scale ≤ 1` is
/// chosen to avoid overflow.
fn solve_small(mut mm: [f64; 16], m: usize, mut b: [f64; 4], smin: f64) -> ([f64; 4], f64, bool) {
    let mut perturbed = false;
    let mut jpiv = [0usize, 1, 2, 3];
    for i in 0..m {
        let mut xmax = 0.0;
        let (mut ipsv, mut jpsv) = (i, i);
        for jp in i..m {
            for ip in i..m {
                if mm[ip + 4 * jp].abs() >= xmax {
                    xmax = mm[ip + 4 * jp].abs();
                    ipsv = ip;
                    jpsv = jp;
                }
            }
        }
        if ipsv != i {
            for j in 0..4 {
                mm.swap(ipsv + 4 * j, i + 4 * j);
            }
            b.swap(ipsv, i);
        }
        if jpsv != i {
            for r in 0..4 {
                mm.swap(r + 4 * jpsv, r + 4 * i);
            }
        }
        jpiv[i] = jpsv;
        if mm[i + 4 * i].abs() < smin {
            perturbed = true;
            mm[i + 4 * i] = smin;
        }
        for j in (i + 1)..m {
            mm[j + 4 * i] /= mm[i + 4 * i];
            b[j] -= mm[j + 4 * i] * b[i];
            for k in (i + 1)..m {
                mm[j + 4 * k] -= mm[j + 4 * i] * mm[i + 4 * k];
            }
        }
    }
    let f = match m {
        1 => 1.0,
        2 => 2.0,
        _ => 8.0,
    };
    let mut scale = 1.0;
    if (0..m).any(|i| (f * SMLNUM) * b[i].abs() > mm[i + 4 * i].abs()) {
        let bmax = b[..m].iter().fold(0.0f64, |s, v| s.max(v.abs()));
        scale = (1.0 / f) / bmax;
        b.iter_mut().for_each(|v| *v *= scale);
    }
    let mut x = [0.0f64; 4];
    for k in (0..m).rev() {
        let temp = 1.0 / mm[k + 4 * k];
        x[k] = b[k] * temp;
        for j in (k + 1)..m {
            x[k] -= (temp * mm[k + 4 * j]) * x[j];
        }
    }
    for k in (0..m.saturating_sub(1)).rev() {
        if jpiv[k] != k {
            x.swap(k, jpiv[k]);
        }
    }
    (x, scale, perturbed)
}

/// [`solve_small`] for m = 1: `m0 x = scale·b` with the pivot `m0` replaced by `smin` when
/// smaller (reported by the flag) and `scale ≤ 1` against overflow, in the same arithmetic.
fn solve_scalar(m0: f64, b: f64, smin: f64) -> (f64, f64, bool) {
    let (p, perturbed) = if m0.abs() < smin {
        (smin, true)
    } else {
        (m0, false)
    };
    let (b, scale) = if SMLNUM * b.abs() > p.abs() {
        let scale = 1.0 / b.abs();
        (b * scale, scale)
    } else {
        (b, 1.0)
    };
    (b * (1.0 / p), scale, perturbed)
}

/// Solves `op(TL)·X + sgn·X·TR = scale·B` for X (n1×n2, n1, n2 ∈ {1, 2}) as in LAPACK
/// DLASY2 (op(TL) = TLᵀ if `trans_l`). TL and TR are read from column-major slices with
/// leading dimensions `ldl`, `ldr`; B and the returned X use leading dimension 2.
/// Returns `(X, scale, perturbed)`.
#[allow(clippy::too_many_arguments)]
fn sylv_small(
    tl: &[f64],
    ldl: usize,
    n1: usize,
    trans_l: bool,
    tr: &[f64],
    ldr: usize,
    n2: usize,
    sgn: f64,
    b: [f64; 4],
    smin: f64,
) -> ([f64; 4], f64, bool) {
    let m = n1 * n2;
    let opl = |i: usize, k: usize| {
        if trans_l {
            tl[k + i * ldl]
        } else {
            tl[i + k * ldl]
        }
    };
    let mut mm = [0.0f64; 16];
    let mut rhs = [0.0f64; 4];
    for j in 0..n2 {
        for i in 0..n1 {
            let p = i + j * n1;
            for k in 0..n1 {
                mm[p + 4 * (k + j * n1)] += opl(i, k);
            }
            for k in 0..n2 {
                mm[p + 4 * (i + k * n1)] += sgn * tr[k + j * ldr];
            }
            rhs[p] = b[i + 2 * j];
        }
    }
    let (xv, scale, perturbed) = solve_small(mm, m, rhs, smin);
    let mut x = [0.0f64; 4];
    for j in 0..n2 {
        for i in 0..n1 {
            x[i + 2 * j] = xv[i + j * n1];
        }
    }
    (x, scale, perturbed)
}

/// The smallest allowed pivot of LAPACK DLASY2 for the blocks TL (n1×n1), TR (n2×n2).
fn dlasy2_smin(tl: &[f64], ldl: usize, n1: usize, tr: &[f64], ldr: usize, n2: usize) -> f64 {
    if n1 == 1 && n2 == 1 {
        return SMLNUM;
    }
    let mut mx = 0.0f64;
    for j in 0..n1 {
        for i in 0..n1 {
            mx = mx.max(tl[i + j * ldl].abs());
        }
    }
    for j in 0..n2 {
        for i in 0..n2 {
            mx = mx.max(tr[i + j * ldr].abs());
        }
    }
    (EPS * mx).max(SMLNUM)
}

/// Standardizes the 2×2 block at rows/columns (p, p+1) of T (n×n) by DLANV2 and applies
/// the rotation to the rest of T and to the columns of Q (nq×n).
fn standardize_block(t: &mut [f64], n: usize, q: &mut [f64], nq: usize, p: usize) {
    let ix = |i: usize, j: usize| i + j * n;
    let ([a, b, c, d], cs, sn) = dlanv2(
        t[ix(p, p)],
        t[ix(p, p + 1)],
        t[ix(p + 1, p)],
        t[ix(p + 1, p + 1)],
    );
    t[ix(p, p)] = a;
    t[ix(p, p + 1)] = b;
    t[ix(p + 1, p)] = c;
    t[ix(p + 1, p + 1)] = d;
    rot_rows(t, n, p, p + 2, n, cs, sn);
    rot_cols(t, n, p, 0, p, cs, sn);
    rot_cols(q, nq, p, 0, nq, cs, sn);
}

/// Swaps the adjacent diagonal blocks T11 (n1×n1, at row j1) and T22 (n2×n2) of the
/// quasi-triangular T (n×n) by an orthogonal similarity, accumulated into the columns of
/// Q (nq×n) (LAPACK DLAEXC). Returns `Err(())` (T and Q untouched) if the swap is
/// rejected by the stability test.
fn laexc(
    t: &mut [f64],
    n: usize,
    q: &mut [f64],
    nq: usize,
    j1: usize,
    n1: usize,
    n2: usize,
) -> Result<(), ()> {
    let ix = |i: usize, j: usize| i + j * n;
    if n == 0 || n1 == 0 || n2 == 0 || j1 + n1 >= n {
        return Ok(());
    }
    let j2 = j1 + 1;
    let j3 = j1 + 2;
    if n1 == 1 && n2 == 1 {
        // two 1×1 blocks: one rotation
        let t11 = t[ix(j1, j1)];
        let t22 = t[ix(j2, j2)];
        let (cs, sn) = dlartg(t[ix(j1, j2)], t22 - t11);
        rot_rows(t, n, j1, j3, n, cs, sn);
        rot_cols(t, n, j1, 0, j1, cs, sn);
        t[ix(j1, j1)] = t22;
        t[ix(j2, j2)] = t11;
        rot_cols(q, nq, j1, 0, nq, cs, sn);
        return Ok(());
    }
    // at least one 2×2 block: copy the diagonal block of order nd into d (ld 4)
    let nd = n1 + n2;
    let mut d = [0.0f64; 16];
    for j in 0..nd {
        for i in 0..nd {
            d[i + 4 * j] = t[ix(j1 + i, j1 + j)];
        }
    }
    let d_orig = d;
    let dnorm = d.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    let dnormf = d.iter().fold(0.0f64, |s, v| s.hypot(*v));
    let thresh = (10.0 * EPS * dnorm).max(SMLNUM);
    let thresh_strong = (20.0 * EPS * dnormf).max(SMLNUM);
    // solve T11·X − X·T22 = scale·T12
    let mut b = [0.0f64; 4];
    for j in 0..n2 {
        for i in 0..n1 {
            b[i + 2 * j] = d[i + 4 * (n1 + j)];
        }
    }
    let smin = dlasy2_smin(&d, 4, n1, &d[n1 + 4 * n1..], 4, n2);
    let (x, scale, _) = sylv_small(&d, 4, n1, false, &d[n1 + 4 * n1..], 4, n2, -1.0, b, smin);
    // the reflectors (u, τ) and the rows they act on inside the nd×nd block
    let mut refls: Vec<([f64; 3], f64, usize)> = Vec::with_capacity(2);
    match (n1, n2) {
        (1, 2) => {
            // (scale, X11, X12)·H = (0, 0, *)
            let mut u = [scale, x[0], x[2]];
            let tau = {
                let (xs, a) = u.split_at_mut(2);
                dlarfg(&mut a[0], xs)
            };
            u[2] = 1.0;
            refls.push((u, tau, 0));
        }
        (2, 1) => {
            // H·(−X11, −X21, scale)ᵀ = (*, 0, 0)ᵀ
            let mut u = [-x[0], -x[1], scale];
            let tau = {
                let (a, xs) = u.split_at_mut(1);
                dlarfg(&mut a[0], xs)
            };
            u[0] = 1.0;
            refls.push((u, tau, 0));
        }
        _ => {
            // H2·H1·[−X; scale·I] = [R; 0]
            let mut u1 = [-x[0], -x[1], scale];
            let tau1 = {
                let (a, xs) = u1.split_at_mut(1);
                dlarfg(&mut a[0], xs)
            };
            u1[0] = 1.0;
            let temp = -tau1 * (x[2] + u1[1] * x[3]);
            let mut u2 = [-temp * u1[1] - x[3], -temp * u1[2], scale];
            let tau2 = {
                let (a, xs) = u2.split_at_mut(1);
                dlarfg(&mut a[0], xs)
            };
            u2[0] = 1.0;
            refls.push((u1, tau1, 0));
            refls.push((u2, tau2, 1));
        }
    }
    // perform the swap provisionally on d
    for &(u, tau, r) in &refls {
        refl3_rows(&mut d, 4, r, 0, nd, u, tau);
        refl3_cols(&mut d, 4, r, 0, nd, u, tau);
    }
    // weak stability test (DLAEXC): the new (2,1) block must be negligible
    let weak = match (n1, n2) {
        (1, 2) => d[2]
            .abs()
            .max(d[2 + 4].abs())
            .max((d[2 + 8] - d_orig[0]).abs()),
        (2, 1) => d[1].abs().max(d[2].abs()).max((d[0] - d_orig[2 + 8]).abs()),
        _ => d[2]
            .abs()
            .max(d[3].abs())
            .max(d[2 + 4].abs())
            .max(d[3 + 4].abs()),
    };
    if weak.is_nan() || weak > thresh {
        return Err(());
    }
    // strong stability test (Kågström–Poromaa, as in DTGEX2): transforming the swapped
    // block with its (2,1) block set to zero back must reproduce the original block
    let mut e = d;
    for j in 0..n2 {
        for i in n2..nd {
            e[i + 4 * j] = 0.0;
        }
    }
    match (n1, n2) {
        (1, 2) => e[2 + 8] = d_orig[0],
        (2, 1) => e[0] = d_orig[2 + 8],
        _ => {}
    }
    for &(u, tau, r) in refls.iter().rev() {
        refl3_rows(&mut e, 4, r, 0, nd, u, tau);
        refl3_cols(&mut e, 4, r, 0, nd, u, tau);
    }
    let mut res = 0.0f64;
    for j in 0..nd {
        for i in 0..nd {
            res = res.hypot(e[i + 4 * j] - d_orig[i + 4 * j]);
        }
    }
    if res.is_nan() || res > thresh_strong {
        return Err(());
    }
    // accept the swap: apply the transformation to the entire T and to Q
    for &(u, tau, r) in &refls {
        refl3_rows(t, n, j1 + r, j1, n, u, tau);
        refl3_cols(t, n, j1 + r, 0, (j1 + nd).min(n), u, tau);
        refl3_cols(q, nq, j1 + r, 0, nq, u, tau);
    }
    match (n1, n2) {
        (1, 2) => {
            t[ix(j3, j1)] = 0.0;
            t[ix(j3, j2)] = 0.0;
            t[ix(j3, j3)] = d_orig[0];
        }
        (2, 1) => {
            t[ix(j1, j1)] = d_orig[2 + 8];
            t[ix(j2, j1)] = 0.0;
            t[ix(j3, j1)] = 0.0;
        }
        _ => {
            t[ix(j3, j1)] = 0.0;
            t[ix(j3, j2)] = 0.0;
            t[ix(j3 + 1, j1)] = 0.0;
            t[ix(j3 + 1, j2)] = 0.0;
        }
    }
    // re-standardize the new 2×2 blocks
    if n2 == 2 {
        standardize_block(t, n, q, nq, j1);
    }
    if n1 == 2 {
        standardize_block(t, n, q, nq, j1 + n2);
    }
    Ok(())
}

/// Which swap of [`trexc_up`] was rejected: (row of the upper block, its order, order of
/// the lower block).
type RejectedSwap = (usize, usize, usize);

/// Moves the diagonal block starting at row `ifst` up to row `ilst` (≤ ifst) by adjacent
/// swaps (LAPACK DTREXC, upward direction). Returns the final row, or the rejected swap.
fn trexc_up(
    t: &mut [f64],
    n: usize,
    q: &mut [f64],
    nq: usize,
    ifst: usize,
    ilst: usize,
) -> Result<usize, RejectedSwap> {
    let sub = |t: &[f64], i: usize| t[(i + 1) + i * n]; // t(i+1, i)
    let mut ifst = ifst;
    let mut ilst = ilst;
    if ifst > 0 && sub(t, ifst - 1) != 0.0 {
        ifst -= 1;
    }
    if ilst > 0 && sub(t, ilst - 1) != 0.0 {
        ilst -= 1;
    }
    let mut nbf = if ifst + 1 < n && sub(t, ifst) != 0.0 {
        2
    } else {
        1
    };
    let mut here = ifst;
    while here > ilst {
        let mut nbnext = if here >= 2 && sub(t, here - 2) != 0.0 {
            2
        } else {
            1
        };
        if nbf == 1 || nbf == 2 {
            laexc(t, n, q, nq, here - nbnext, nbnext, nbf)
                .map_err(|_| (here - nbnext, nbnext, nbf))?;
            here -= nbnext;
            // did the 2×2 block split into two 1×1 blocks?
            if nbf == 2 && sub(t, here) == 0.0 {
                nbf = 3;
            }
        } else {
            // two 1×1 blocks, swapped individually
            laexc(t, n, q, nq, here - nbnext, nbnext, 1).map_err(|_| (here - nbnext, nbnext, 1))?;
            if nbnext == 1 {
                laexc(t, n, q, nq, here, 1, 1).map_err(|_| (here, 1, 1))?;
                here -= 1;
            } else {
                if sub(t, here - 1) == 0.0 {
                    nbnext = 1;
                }
                if nbnext == 2 {
                    laexc(t, n, q, nq, here - 1, 2, 1).map_err(|_| (here - 1, 2, 1))?;
                } else {
                    laexc(t, n, q, nq, here, 1, 1).map_err(|_| (here, 1, 1))?;
                    laexc(t, n, q, nq, here - 1, 1, 1).map_err(|_| (here - 1, 1, 1))?;
                }
                here -= 2;
            }
        }
    }
    Ok(here)
}

/// Checks that T is square, finite and quasi-triangular (zero below the first
/// subdiagonal, no two consecutive nonzero subdiagonal entries).
fn check_quasi_triangular(t: &DMatrix<f64>, who: &str) -> Result<(), HinfError> {
    let n = t.nrows();
    if t.ncols() != n {
        return Err(HinfError::Dimension(format!(
            "{who}: T is {} x {}, must be square",
            n,
            t.ncols()
        )));
    }
    if t.iter().any(|x| !x.is_finite()) {
        return Err(HinfError::InvalidArgument(format!(
            "{who}: T has non-finite entries"
        )));
    }
    for j in 0..n {
        for i in (j + 2)..n {
            if t[(i, j)] != 0.0 {
                return Err(HinfError::InvalidArgument(format!(
                    "{who}: T is not quasi-triangular (t[{i},{j}] = {:e} below the first subdiagonal)",
                    t[(i, j)]
                )));
            }
        }
        if j + 2 < n && t[(j + 1, j)] != 0.0 && t[(j + 2, j + 1)] != 0.0 {
            return Err(HinfError::InvalidArgument(format!(
                "{who}: T is not quasi-triangular (consecutive nonzero subdiagonal entries at columns {j}, {})",
                j + 1
            )));
        }
    }
    Ok(())
}

/// Reorder a real Schur form so that the selected eigenvalues lead.
///
/// # Purpose
/// Given `A = Z T Zᵀ` with T quasi-upper-triangular in standard form, computes an
/// orthogonal Q such that `T ← Qᵀ T Q` is again in standard form with the selected
/// eigenvalues in the leading k×k block, and `Z ← Z Q`. Returns k. `select` is evaluated
/// once per 1×1 block (on its real eigenvalue) and once per 2×2 block (on its eigenvalue
/// with positive imaginary part); a 2×2 block is selected or not as a whole and moves as
/// a whole. The relative order of the selected blocks (and of the others) is preserved.
/// Z may have any number of rows (≥ 0); only its columns are transformed. The leading k
/// columns of Z then span the invariant subspace of A belonging to the selected
/// eigenvalues.
///
/// # Method
/// LAPACK DTRSEN's ordering loop over DTREXC, which moves a block upwards by swaps of
/// adjacent 1×1/1×1, 1×2, 2×1 and 2×2 blocks (LAPACK DLAEXC; Bai & Demmel 1993): the
/// Sylvester equation `T11 X − X T22 = scale·T12` is solved by Gaussian elimination with
/// complete pivoting (DLASY2), the QR factorization of `[−X; scale·I]` by one or two 3×3
/// Householder reflectors gives the swapping transformation, which is first applied to
/// the small diagonal block only; the swap is accepted only if the new (2,1) block is
/// below `10·eps·max|D|` (DLAEXC's test) and if transforming back the swapped block with
/// that block set to zero reproduces the original block to `20·eps·‖D‖_F` (the strong
/// test of Kågström & Poromaa used in LAPACK DTGEX2). The swapped 2×2 blocks are
/// re-standardized with DLANV2 (a 2×2 block may split into two 1×1 blocks with real
/// eigenvalues; they keep moving together and count 2 in k, as in DTRSEN).
///
/// # References
/// LAPACK DTRSEN, DTREXC, DLAEXC, DLASY2, DLANV2; Z. Bai, J. W. Demmel, Linear Algebra
/// Appl. 186 (1993) 73–95; Golub & Van Loan, *Matrix Computations*, 4th ed., §7.6.2.
///
/// # Errors
/// [`HinfError::Dimension`] if T is not square or Z does not have n columns,
/// [`HinfError::InvalidArgument`] if T has non-finite entries or is not quasi-triangular,
/// [`HinfError::NoConvergence`] if a swap is rejected by the stability test (eigenvalues
/// too close, the swap would be unstable); the message names the blocks. T and Z then hold
/// a valid, partially reordered Schur decomposition.
pub fn reorder_real_schur(
    t: &mut DMatrix<f64>,
    z: &mut DMatrix<f64>,
    select: impl Fn(C64) -> bool,
) -> Result<usize, HinfError> {
    let n = t.nrows();
    check_quasi_triangular(t, "reorder_real_schur")?;
    if z.ncols() != n {
        return Err(HinfError::Dimension(format!(
            "reorder_real_schur: Z has {} columns, T is {n} x {n}",
            z.ncols()
        )));
    }
    // evaluate select once per block of the original T
    let mut sel = vec![false; n];
    let mut k = 0;
    while k < n {
        if k + 1 < n && t[(k + 1, k)] != 0.0 {
            let (e1, _) = eig2(t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
            sel[k] = select(e1);
            k += 2;
        } else {
            sel[k] = select(C64::new(t[(k, k)], 0.0));
            k += 1;
        }
    }
    let nz = z.nrows();
    let ts = t.as_mut_slice();
    let zs = z.as_mut_slice();
    let mut ks = 0usize;
    let mut pair = false;
    for k in 0..n {
        if pair {
            pair = false;
            continue;
        }
        if k + 1 < n && ts[(k + 1) + k * n] != 0.0 {
            pair = true;
        }
        if sel[k] {
            if k != ks {
                if let Err((r, n1, n2)) = trexc_up(ts, n, zs, nz, k, ks) {
                    return Err(HinfError::NoConvergence(format!(
                        "reorder_real_schur: moving the {sz}x{sz} block at row {k} to row {ks}: swap of the {n1}x{n1} block at row {r} with the {n2}x{n2} block at row {} rejected by the stability test (eigenvalues too close; T, Z hold a partially reordered Schur form)",
                        r + n1,
                        sz = if pair { 2 } else { 1 }
                    )));
                }
            }
            ks += if pair { 2 } else { 1 };
        }
    }
    Ok(ks)
}

/// The error of a small system of the quasi-triangular equations at the blocks (k0, l0) of
/// `who`'s `equation`: singular (`condition` for the two blocks' eigenvalues) if a pivot was
/// perturbed (below `smin`), an overflow if the solution needed scaling.
fn small_solve_ok(
    t: &DMatrix<f64>,
    (who, equation, condition): (&str, &str, &str),
    (perturbed, scale, smin): (bool, f64, f64),
    (k0, l0): (usize, usize),
) -> Result<(), HinfError> {
    if perturbed {
        let ev = schur_eigenvalues(t);
        return Err(HinfError::Singular(format!(
            "{who}: {equation} is (numerically) singular: {condition} for the eigenvalue {} of the block at row {k0} and {} of the block at row {l0} (pivot below {smin:.3e})",
            ev[k0], ev[l0]
        )));
    }
    if scale != 1.0 {
        return Err(HinfError::Singular(format!(
            "{who}: the solution overflows (scale factor {scale:.3e} needed at blocks {k0}, {l0})"
        )));
    }
    Ok(())
}

/// The checks of the quasi-triangular matrix equations ([`lyapunov_quasi_triangular`],
/// [`stein_quasi_triangular`]): T quasi-triangular, C n×n and finite; returns T's diagonal
/// blocks as (start, size).
fn equation_blocks(
    t: &DMatrix<f64>,
    c: &DMatrix<f64>,
    who: &str,
) -> Result<Vec<(usize, usize)>, HinfError> {
    check_quasi_triangular(t, who)?;
    let n = t.nrows();
    if c.nrows() != n || c.ncols() != n {
        return Err(HinfError::Dimension(format!(
            "{who}: C is {} x {}, T is {n} x {n}",
            c.nrows(),
            c.ncols()
        )));
    }
    if c.iter().any(|x| !x.is_finite()) {
        return Err(HinfError::InvalidArgument(format!(
            "{who}: C has non-finite entries"
        )));
    }
    let mut blocks = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        let sz = if k + 1 < n && t[(k + 1, k)] != 0.0 {
            2
        } else {
            1
        };
        blocks.push((k, sz));
        k += sz;
    }
    Ok(blocks)
}

/// Solve `Tᵀ Y + Y T = C` in place (C ← Y) for T quasi-upper-triangular in standard form.
///
/// # Purpose
/// The Lyapunov equation in Schur coordinates, the core of the Bartels–Stewart method: if
/// `A = Z T Zᵀ`, then `Aᵀ X + X A = W` is solved by `C = Zᵀ W Z`, this routine, and
/// `X = Z Y Zᵀ`. The solution is unique iff `λ_i + λ_j ≠ 0` for all eigenvalues of T.
///
/// # Method
/// Block back-substitution as in LAPACK DTRSYL (TRANA = 'T', TRANB = 'N', ISGN = 1): with
/// the diagonal blocks of T (1×1 or 2×2) the block `Y_KL` is found column block by column
/// block, top to bottom, from `T_KKᵀ Y_KL + Y_KL T_LL = C_KL − Σ_{I<K} T_IKᵀ Y_IL −
/// Σ_{J<L} Y_KJ T_JL`; each small system (order 1, 2 or 4) is solved by Gaussian
/// elimination with complete pivoting as in LAPACK DLASY2. The sums run over contiguous
/// columns (the second is applied to the whole column block before its rows are solved).
/// Cost about n³ flops.
///
/// # References
/// LAPACK DTRSYL, DLASY2; R. H. Bartels, G. W. Stewart, Comm. ACM 15 (1972) 820–826;
/// Golub & Van Loan, *Matrix Computations*, 4th ed., §7.6.3.
///
/// # Errors
/// [`HinfError::Dimension`] if T is not square or C is not n×n;
/// [`HinfError::InvalidArgument`] if T or C have non-finite entries or T is not
/// quasi-triangular; [`HinfError::Singular`] if a pivot of a small system is below
/// `max(eps·‖T‖₁, SMLNUM)`, i.e. `λ_i + λ_j ≈ 0` for some eigenvalues (the message names
/// them), or if the solution would overflow. C is then partially overwritten.
pub fn lyapunov_quasi_triangular(t: &DMatrix<f64>, c: &mut DMatrix<f64>) -> Result<(), HinfError> {
    const WHO: &str = "lyapunov_quasi_triangular";
    let blocks = equation_blocks(t, c, WHO)?;
    let n = t.nrows();
    if n == 0 {
        return Ok(());
    }
    let tnorm1 = (0..n)
        .map(|j| t.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0f64, f64::max);
    let smin = (EPS * tnorm1).max(SMLNUM);
    let ts = t.as_slice();
    let cs = c.as_mut_slice();
    for &(l0, nl) in &blocks {
        // C(:, L) −= Y(:, 0..l0)·T(0..l0, L)   (columns 0..l0 of C already hold Y)
        {
            let (done, rest) = cs.split_at_mut(l0 * n);
            for q in 0..nl {
                let cq = &mut rest[q * n..(q + 1) * n];
                let tcol = &ts[(l0 + q) * n..(l0 + q) * n + l0];
                for (j, &tjq) in tcol.iter().enumerate() {
                    if tjq != 0.0 {
                        let yj = &done[j * n..(j + 1) * n];
                        for (ci, &yi) in cq.iter_mut().zip(yj) {
                            *ci -= yi * tjq;
                        }
                    }
                }
            }
        }
        for &(k0, nk) in &blocks {
            // rhs = C(K, L) − T(0..k0, K)ᵀ·Y(0..k0, L)
            let mut b = [0.0f64; 4];
            for q in 0..nl {
                let ycol = &cs[(l0 + q) * n..(l0 + q) * n + k0];
                for p in 0..nk {
                    let tcol = &ts[(k0 + p) * n..(k0 + p) * n + k0];
                    let s: f64 = tcol.iter().zip(ycol).map(|(a, b)| a * b).sum();
                    b[p + 2 * q] = cs[(k0 + p) + (l0 + q) * n] - s;
                }
            }
            let (x, scale, perturbed) = sylv_small(
                &ts[k0 + k0 * n..],
                n,
                nk,
                true,
                &ts[l0 + l0 * n..],
                n,
                nl,
                1.0,
                b,
                smin,
            );
            small_solve_ok(
                t,
                (WHO, "Tᵀ Y + Y T = C", "λ_i + λ_j ≈ 0"),
                (perturbed, scale, smin),
                (k0, l0),
            )?;
            for q in 0..nl {
                for p in 0..nk {
                    cs[(k0 + p) + (l0 + q) * n] = x[p + 2 * q];
                }
            }
        }
    }
    Ok(())
}

/// `Σ a_i b_i` over the common length, in eight independent partial sums (so that the
/// compiler can vectorize it; the order of the additions differs from a sequential sum).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// Solves the real Stein (discrete Lyapunov) equation `Tᵀ Y T − Y = C` in place of C, for an
/// upper quasi-triangular T (a real Schur factor).
///
/// # Purpose
/// The kernel of the Schur method for `A X Aᵀ − X + Q = 0`
/// ([`crate::lyap::SteinSchur`]): with `Aᵀ = Z T Zᵀ` and `Y = Zᵀ X Z` the equation becomes
/// `Tᵀ Y T − Y = −Zᵀ Q Z`.
///
/// # Method
/// Block forward substitution over the 1×1 / 2×2 diagonal blocks, column blocks L in
/// increasing order and row blocks K in increasing order within each (the form
/// `op(A)ᵀ X op(A) − X = C` of SLICOT SB03MX with op(A) = A). Writing the (K, L) block of
/// the equation as `Σ_{I≤K} T_IKᵀ (W_I + Y_IL T_LL) − Y_KL = C_KL` with
/// `W = Σ_{J<L} Y(:, J) T_JL` (from the columns already solved), each block solves the
/// small system `T_KKᵀ Y_KL T_LL − Y_KL = C_KL − T_KKᵀ W_K − Σ_{I<K} T_IKᵀ V_I`, where
/// `V_I = W_I + Y_IL T_LL` is kept for the rows already solved in the current column
/// block. The small systems (order 1, 2 or 4, the Kronecker form `(T_LLᵀ ⊗ T_KKᵀ − I)`)
/// are solved by Gaussian elimination with complete pivoting as in LAPACK DLASY2 (a 1×1
/// system by one division with the same pivot threshold and overflow scaling). Every inner
/// loop runs over contiguous columns. When C is exactly symmetric so is Y: a block above
/// the diagonal (K < L) is copied from the transpose of the block (L, K) solved before it
/// instead of solved, and a diagonal 2×2 block is symmetrized, so that Y is symmetric to
/// the last bit. Cost about 2n³ flops (1.5n³ for a symmetric C).
///
/// # References
/// SLICOT SB03MX; A. Y. Barraud, "A numerical algorithm to solve AᵀXA − X = Q", IEEE TAC
/// 22 (1977) 883–885; G. Kitagawa, "An algorithm for solving the matrix equation
/// X = F X Fᵀ + S", Int. J. Control 25 (1977) 745–753.
///
/// # Errors
/// [`HinfError::Dimension`] if T is not square or C is not n×n;
/// [`HinfError::InvalidArgument`] if T or C have non-finite entries or T is not
/// quasi-triangular; [`HinfError::Singular`] if a pivot of a small system is below
/// `max(eps·m, SMLNUM)` with m the largest entry of that system (at least 1), i.e.
/// `λ_i λ_j ≈ 1` for some eigenvalues (the message names them), or if the solution would
/// overflow. C is then partially overwritten.
pub fn stein_quasi_triangular(t: &DMatrix<f64>, c: &mut DMatrix<f64>) -> Result<(), HinfError> {
    const WHO: &str = "stein_quasi_triangular";
    let blocks = equation_blocks(t, c, WHO)?;
    let n = t.nrows();
    if n == 0 {
        return Ok(());
    }
    let symmetric = (0..n).all(|j| (0..j).all(|i| c[(i, j)] == c[(j, i)]));
    let ts = t.as_slice();
    let cs = c.as_mut_slice();
    // W(:, q) and V(:, q) of the current column block, column-major with leading dimension n
    let mut w = vec![0.0f64; 2 * n];
    let mut v = vec![0.0f64; 2 * n];
    for &(l0, nl) in &blocks {
        // W(:, q) = Σ_{j<l0} Y(:, j) T(j, l0+q)   (columns 0..l0 of C already hold Y)
        let (w0, w1) = w.split_at_mut(n);
        w0.iter_mut().for_each(|x| *x = 0.0);
        let t0 = &ts[l0 * n..l0 * n + l0];
        if nl == 1 {
            for (j, &tj0) in t0.iter().enumerate() {
                if tj0 != 0.0 {
                    let yj = &cs[j * n..(j + 1) * n];
                    for (wi, &yi) in w0.iter_mut().zip(yj) {
                        *wi += yi * tj0;
                    }
                }
            }
        } else {
            // both columns in one pass over Y
            w1.iter_mut().for_each(|x| *x = 0.0);
            let t1 = &ts[(l0 + 1) * n..(l0 + 1) * n + l0];
            for (j, (&tj0, &tj1)) in t0.iter().zip(t1).enumerate() {
                if tj0 != 0.0 || tj1 != 0.0 {
                    let yj = &cs[j * n..(j + 1) * n];
                    for ((a, b), &yi) in w0.iter_mut().zip(w1.iter_mut()).zip(yj) {
                        *a += yi * tj0;
                        *b += yi * tj1;
                    }
                }
            }
        }
        let tl = [
            ts[l0 + l0 * n],
            if nl == 2 { ts[l0 + 1 + l0 * n] } else { 0.0 },
            if nl == 2 { ts[l0 + (l0 + 1) * n] } else { 0.0 },
            if nl == 2 {
                ts[l0 + 1 + (l0 + 1) * n]
            } else {
                0.0
            },
        ];
        for &(k0, nk) in &blocks {
            let tk = [
                ts[k0 + k0 * n],
                if nk == 2 { ts[k0 + 1 + k0 * n] } else { 0.0 },
                if nk == 2 { ts[k0 + (k0 + 1) * n] } else { 0.0 },
                if nk == 2 {
                    ts[k0 + 1 + (k0 + 1) * n]
                } else {
                    0.0
                },
            ];
            if symmetric && k0 < l0 {
                // Y_KL = Y_LKᵀ (column block K is solved), then V_K = W_K + Y_KL T_LL
                for q in 0..nl {
                    for p in 0..nk {
                        cs[(k0 + p) + (l0 + q) * n] = cs[(l0 + q) + (k0 + p) * n];
                    }
                }
                for q in 0..nl {
                    for p in 0..nk {
                        let mut s = w[k0 + p + q * n];
                        for bb in 0..nl {
                            s += cs[(k0 + p) + (l0 + bb) * n] * tl[bb + 2 * q];
                        }
                        v[k0 + p + q * n] = s;
                    }
                }
                continue;
            }
            // rhs = C(K, L) − T_KKᵀ W_K − T(0..k0, K)ᵀ V(0..k0, L)
            let mut b = [0.0f64; 4];
            for q in 0..nl {
                let vq = &v[q * n..q * n + k0];
                for p in 0..nk {
                    let tcol = &ts[(k0 + p) * n..(k0 + p) * n + k0];
                    let s = dot(tcol, vq);
                    let mut d = 0.0;
                    for a in 0..nk {
                        d += tk[a + 2 * p] * w[k0 + a + q * n];
                    }
                    b[p + 2 * q] = cs[(k0 + p) + (l0 + q) * n] - s - d;
                }
            }
            // (T_LLᵀ ⊗ T_KKᵀ − I) vec Y_KL = vec rhs, vec over Y_KL column-major (nk × nl)
            let m = nk * nl;
            if m == 1 {
                let m0 = tk[0] * tl[0] - 1.0;
                let smin = (EPS * m0.abs().max(1.0)).max(SMLNUM);
                let (x, scale, perturbed) = solve_scalar(m0, b[0], smin);
                small_solve_ok(
                    t,
                    (WHO, "Tᵀ Y T − Y = C", "λ_i λ_j ≈ 1"),
                    (perturbed, scale, smin),
                    (k0, l0),
                )?;
                cs[k0 + l0 * n] = x;
                v[k0] = w[k0] + x * tl[0];
                continue;
            }
            let mut mm = [0.0f64; 16];
            let mut rhs = [0.0f64; 4];
            for j in 0..nl {
                for i in 0..nk {
                    let pr = i + j * nk;
                    for bb in 0..nl {
                        for a in 0..nk {
                            mm[pr + 4 * (a + bb * nk)] = tk[a + 2 * i] * tl[bb + 2 * j];
                        }
                    }
                    mm[pr + 4 * pr] -= 1.0;
                    rhs[pr] = b[i + 2 * j];
                }
            }
            // DLASY2's threshold: eps times the largest entry of the small operator
            let mmax = mm.iter().fold(1.0f64, |s, x| s.max(x.abs()));
            let smin = (EPS * mmax).max(SMLNUM);
            let (mut x, scale, perturbed) = solve_small(mm, m, rhs, smin);
            small_solve_ok(
                t,
                (WHO, "Tᵀ Y T − Y = C", "λ_i λ_j ≈ 1"),
                (perturbed, scale, smin),
                (k0, l0),
            )?;
            if symmetric && k0 == l0 && m == 4 {
                // a diagonal 2×2 block of the symmetric Y, symmetric to the last bit
                let s = 0.5 * (x[1] + x[2]);
                x[1] = s;
                x[2] = s;
            }
            for q in 0..nl {
                for p in 0..nk {
                    cs[(k0 + p) + (l0 + q) * n] = x[p + q * nk];
                }
            }
            // V_K = W_K + Y_KL T_LL
            for q in 0..nl {
                for p in 0..nk {
                    let mut s = w[k0 + p + q * n];
                    for bb in 0..nl {
                        s += x[p + bb * nk] * tl[bb + 2 * q];
                    }
                    v[k0 + p + q * n] = s;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
