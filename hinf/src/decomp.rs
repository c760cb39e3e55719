//! Matrix decompositions: diagonal balancing, complex Schur form, eigenvalue reordering
//! and eigenvalues.
//!
//! This module depends only on [`crate::error`] (and nalgebra); the
//! equation solvers built on it are [`crate::lyap::lyap_schur`] (Bartels–Stewart) and
//! [`crate::riccati::care`] (Laub's Schur method). The README section "Eigenvalues: what
//! is used and why" has the measured accuracy and speed of the eigenvalue routines.
//!
//! * [`balance`] / [`balance_leading`] — LAPACK xGEBAL-style power-of-2 scaling (no
//!   permutations), of a square matrix or of the leading rows/columns of a rectangular one;
//! * [`complex_schur`] — `A = Q T Qᴴ`, Q unitary, T upper triangular (complex);
//! * [`complex_schur_balanced`] — the same after balancing, `A = D Q T Qᴴ D⁻¹`;
//! * [`reorder_schur`] — move selected eigenvalues to the leading block (LAPACK ZTRSEN /
//!   ZTREXC logic);
//! * [`eigvals`] — eigenvalues by EISPACK `hqr` after [`balance`];
//! * [`eigvals_robust`] — eigenvalues from the balanced complex Schur form;
//! * [`spectral_radius`], [`spectral_abscissa`] — max |λ| and max Re λ from [`eigvals`].
//!
//! # References
//! G. H. Golub, C. F. Van Loan, *Matrix Computations*, 4th ed., Johns Hopkins 2013,
//! §7.4–7.6; LAPACK ZLAHQR, ZTREXC, ZTRSEN, xGEBAL; K. Braman, R. Byers, R. Mathias and
//! M. Ahues, F. Tisseur (deflation criterion of ZLAHQR); B. N. Parlett, C. Reinsch,
//! Numer. Math. 13 (1969) 293–304.
use crate::error::HinfError;
use nalgebra::{Complex, DMatrix};

/// Complex scalar (the same type as [`crate::linalg::C64`]).
type C64 = Complex<f64>;
/// Machine epsilon.
const EPS: f64 = f64::EPSILON;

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

/// Orthogonal reduction to upper Hessenberg form, `A = Q H Qᵀ`.
///
/// # Purpose
/// Returns H (exact zeros below the first subdiagonal) and, if `want_q`, the orthogonal Q.
///
/// # Method
/// From 64 rows faer's Householder reduction (LAPACK DGEHRD: the blocked variant of
/// Quintana-Ortí and van de Geijn above 256 rows, unblocked below), Q accumulated from the
/// block reflectors (DORGHR); below 64 rows nalgebra's `Hessenberg`, which is faster there.
/// faer is 1.6–2.2× faster at n = 200 and 400 (hinf README, "Building blocks").
///
/// # References
/// G. Quintana-Ortí, R. van de Geijn, "Improving the performance of reduction to
/// Hessenberg form", ACM TOMS 32 (2006); LAPACK DGEHRD, DORGHR; Golub & Van Loan §7.4.3.
///
/// # Errors
/// None; a non-square matrix is returned unchanged with `Q = I`.
pub fn hessenberg(a: &DMatrix<f64>, want_q: bool) -> (DMatrix<f64>, Option<DMatrix<f64>>) {
    use faer::linalg::evd::hessenberg as fh;
    use faer::linalg::householder as hh;
    use faer::reborrow::ReborrowMut;
    use faer::{Conj, Parallelism};
    let n = a.nrows();
    if n != a.ncols() || n < 3 {
        return (a.clone(), want_q.then(|| DMatrix::identity(n, a.ncols())));
    }
    if n < 64 {
        let hs = nalgebra::linalg::Hessenberg::new(a.clone());
        return if want_q {
            let (q, h) = hs.unpack();
            (h, Some(q))
        } else {
            (hs.unpack_h(), None)
        };
    }
    let mut h = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let bs = faer::linalg::qr::no_pivoting::compute::recommended_blocksize::<f64>(n - 1, n - 1);
    let mut refl = faer::Mat::<f64>::zeros(n - 1, bs);
    let req = fh::make_hessenberg_in_place_req::<f64>(n, bs, Parallelism::None).and_then(|r| {
        hh::apply_block_householder_sequence_on_the_right_in_place_req::<f64>(n - 1, bs, n - 1)
            .map(|q| r.or(q))
    });
    let Ok(req) = req else {
        // workspace size overflow: impossible for matrices that fit in memory
        let (q, h) = nalgebra::linalg::Hessenberg::new(a.clone()).unpack();
        return (h, want_q.then_some(q));
    };
    let mut buf = dyn_stack::GlobalPodBuffer::new(req);
    let mut stack = dyn_stack::PodStack::new(&mut buf);
    fh::make_hessenberg_in_place(h.as_mut(), refl.as_mut(), Parallelism::None, stack.rb_mut());
    let q = want_q.then(|| {
        let mut z = faer::Mat::<f64>::identity(n, n);
        hh::apply_block_householder_sequence_on_the_right_in_place_with_conj(
            h.as_ref().submatrix(1, 0, n - 1, n - 1),
            refl.as_ref().transpose(),
            Conj::No,
            z.as_mut().submatrix_mut(1, 1, n - 1, n - 1),
            Parallelism::None,
            stack.rb_mut(),
        );
        DMatrix::from_fn(n, n, |i, j| z.read(i, j))
    });
    let hm = DMatrix::from_fn(n, n, |i, j| if i > j + 1 { 0.0 } else { h.read(i, j) });
    (hm, q)
}

/// The diagonal blocks of the block upper triangular form of A by a symmetric permutation:
/// the strongly connected components of the graph with an edge i → j for every `a_ij ≠ 0`
/// (i ≠ j), in an order in which every edge goes from a block to itself or to a later one,
/// so that `a_{p(k), p(l)} = 0` whenever k lies in a later block than l.
///
/// # Method
/// One block at once when every sub- and superdiagonal entry is nonzero (a path through all
/// vertices both ways); otherwise Tarjan's algorithm (iterative, O(n + nnz)), which emits a
/// component after every component it reaches; the emission order reversed is a
/// topological order of the components. Duff & Reid, "An implementation of Tarjan's algorithm for the block
/// triangularization of a matrix", ACM TOMS 4 (1978) 137–147.
///
/// # Errors
/// None; a non-square matrix gives one block of its leading square part.
pub fn triangular_blocks(a: &DMatrix<f64>) -> Vec<Vec<usize>> {
    let n = a.nrows().min(a.ncols());
    // nonzero sub- and superdiagonals: the path 0 → 1 → … → n−1 → … → 0 joins every vertex
    if n > 0 && (0..n - 1).all(|i| a[(i, i + 1)] != 0.0 && a[(i + 1, i)] != 0.0) {
        return vec![(0..n).collect()];
    }
    // successors of each vertex (row i: the columns j ≠ i with a_ij ≠ 0) in compressed
    // rows, from one pass down the columns (contiguous in memory)
    let mut count = vec![0usize; n + 1];
    for j in 0..n {
        for (i, &x) in a.column(j).iter().take(n).enumerate() {
            if x != 0.0 && i != j {
                count[i + 1] += 1;
            }
        }
    }
    for i in 0..n {
        count[i + 1] += count[i];
    }
    let mut fill = count.clone();
    let mut cols = vec![0usize; count[n]];
    for j in 0..n {
        for (i, &x) in a.column(j).iter().take(n).enumerate() {
            if x != 0.0 && i != j {
                cols[fill[i]] = j;
                fill[i] += 1;
            }
        }
    }
    let succ = |v: usize| &cols[count[v]..count[v + 1]];
    const NONE: usize = usize::MAX;
    let mut index = vec![NONE; n];
    let mut low = vec![0usize; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<usize> = Vec::with_capacity(n);
    let mut emitted: Vec<Vec<usize>> = Vec::new();
    let mut next = 0usize;
    // the depth-first search's call stack: (vertex, position in its successor list)
    let mut calls: Vec<(usize, usize)> = Vec::new();
    for root in 0..n {
        if index[root] != NONE {
            continue;
        }
        calls.push((root, 0));
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut pos)) = calls.last_mut() {
            if let Some(&w) = succ(v).get(*pos) {
                *pos += 1;
                if index[w] == NONE {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    calls.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            calls.pop();
            if let Some(&(u, _)) = calls.last() {
                low[u] = low[u].min(low[v]);
            }
            if low[v] == index[v] {
                let mut comp = Vec::new();
                while let Some(w) = stack.pop() {
                    on_stack[w] = false;
                    comp.push(w);
                    if w == v {
                        break;
                    }
                }
                comp.sort_unstable();
                emitted.push(comp);
            }
        }
    }
    emitted.reverse();
    emitted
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
/// [`balance_leading`] with k = n and [`BalanceNorm::Two`].
///
/// # References
/// B. N. Parlett, C. Reinsch, Numer. Math. 13 (1969) 293–304; LAPACK DGEBAL.
///
/// # Errors
/// None (non-square input returns the input unchanged with d = 1; call sites check).
pub fn balance(a: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut b = a.clone();
    if n != a.ncols() || n < 2 {
        return (b, vec![1.0; n]);
    }
    let d = balance_leading(&mut b, n, BalanceNorm::Two);
    (b, d)
}

/// Vector norm used by [`balance_leading`] for the off-diagonal rows and columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BalanceNorm {
    /// Sum of absolute values (SLICOT TB01ID).
    One,
    /// Euclidean norm (LAPACK DGEBAL since 3.5).
    Two,
}

/// Diagonal power-of-2 balancing of the leading k rows and columns of an m×p matrix, in
/// place.
///
/// # Purpose
/// For `M` m×p with k ≤ min(m, p), finds `d` (powers of 2) and replaces M by
/// `diag(d)⁻¹ M diag(d)` on the leading index set: row i is divided by `d_i` and column
/// i multiplied by it for i < k, other rows and columns are untouched. With k = m = p this
/// is the balancing of a square matrix ([`balance`]); with `M = [A B; C 0]` and k = n it
/// is the state balancing `Ã = D⁻¹AD, B̃ = D⁻¹B, C̃ = CD` of a system
/// ([`crate::balance::balance_states`]).
///
/// # Method
/// Parlett–Reinsch sweeps as in LAPACK xGEBAL (no permutation step): for each i < k the
/// off-diagonal column norm c (all rows j ≠ i of column i) and row norm r (all columns
/// j ≠ i of row i) are computed in the chosen norm, the factor f = 2^e that balances
/// `c f` against `r / f` is applied if it reduces `c + r` by at least 5 %; sweeps repeat
/// until none applies (at most 100 sweeps). The sums over the leading k×k block and over
/// the rest are formed separately and then added. Returns d.
///
/// # References
/// B. N. Parlett, C. Reinsch, Numer. Math. 13 (1969) 293–304; LAPACK DGEBAL; SLICOT
/// TB01ID.
pub fn balance_leading(m: &mut DMatrix<f64>, k: usize, norm: BalanceNorm) -> Vec<f64> {
    let (nr, nc) = m.shape();
    let k = k.min(nr).min(nc);
    let mut d = vec![1.0f64; k];
    let radix = 2.0f64;
    let sfmin = f64::MIN_POSITIVE / EPS;
    let sfmax = 1.0 / sfmin;
    let acc = |s: f64, x: f64| match norm {
        BalanceNorm::One => s + x.abs(),
        BalanceNorm::Two => s + x * x,
    };
    for _sweep in 0..100 {
        let mut noconv = false;
        for i in 0..k {
            // the same sums in the same order over slices: column i is contiguous, row i
            // has stride nr
            let (c, r, c_rest, r_rest) = {
                let ms = m.as_slice();
                let col = &ms[i * nr..(i + 1) * nr];
                let c = col[..i]
                    .iter()
                    .chain(&col[i + 1..k])
                    .fold(0.0, |s, &x| acc(s, x));
                let c_rest = col[k..].iter().fold(0.0, |s, &x| acc(s, x));
                let row = |j: usize| ms[j * nr + i];
                let r = (0..i).chain(i + 1..k).fold(0.0, |s, j| acc(s, row(j)));
                let r_rest = (k..nc).fold(0.0, |s, j| acc(s, row(j)));
                (c, r, c_rest, r_rest)
            };
            let (c, r) = (c + c_rest, r + r_rest);
            let (mut c, mut r) = match norm {
                BalanceNorm::One => (c, r),
                BalanceNorm::Two => (c.sqrt(), r.sqrt()),
            };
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
            for j in 0..nc {
                m[(i, j)] *= gi;
            }
            for j in 0..nr {
                m[(j, i)] *= f;
            }
        }
        if !noconv {
            break;
        }
    }
    d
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
/// Householder reduction to upper Hessenberg form ([`hessenberg`]: faer's blocked reduction from
/// 64 rows, nalgebra's below; real arithmetic), then the single-shift implicit complex QR
/// algorithm with Givens rotations (Golub & Van Loan §7.4–7.5, LAPACK ZLAHQR): Wilkinson shift, deflation when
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
    let (h, q) = hessenberg(a, true);
    let q = q.unwrap_or_else(|| DMatrix::identity(n, n));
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
/// The crate's own eigenvalue routine (no external code), the fallback of [`eigvals`]. Eigenvalues are returned in the order of the
/// diagonal of T (not sorted; complex-conjugate pairs are not exactly conjugate).
///
/// # Errors
/// As [`complex_schur`].
pub fn eigvals_robust(a: &DMatrix<f64>) -> Result<Vec<C64>, HinfError> {
    let (t, _, _) = complex_schur_balanced(a)?;
    Ok((0..t.nrows()).map(|i| t[(i, i)]).collect())
}

/// Eigenvalues of a real square matrix, block by block when it is reducible: the diagonal
/// blocks of its block triangular form by a symmetric permutation ([`triangular_blocks`]),
/// each by [`eigvals`]; the eigenvalues come block by block. The QR iteration then runs on
/// the blocks only: the spectral radius of the 199-state sampled Passenger loop (largest
/// block 151) takes 3.1 ms instead of 6.2 ms (`cargo run --release -p suspension-designs
/// --example eval_parts`, 2-vCPU AMD EPYC VM). [`spectral_radius`] and
/// [`spectral_abscissa`] use it. Not [`eigvals`] itself: a block's eigenvalues can lie a
/// little further from the imaginary axis than the whole matrix's, and the H∞ tests that
/// compare eigenvalues with the axis were measured on the whole matrix (an infeasible test
/// of the Passenger plant at 1 ms then passes the axis test and pays a doubling run, 20 ms
/// instead of 7 ms).
///
/// # Errors
/// Those of [`eigvals`].
pub fn eigvals_blocks(a: &DMatrix<f64>) -> Result<Vec<C64>, HinfError> {
    let n = a.nrows();
    if n != a.ncols() || n <= 2 {
        return eigvals(a);
    }
    let blocks = triangular_blocks(a);
    if blocks.len() == 1 {
        return eigvals(a);
    }
    let mut out = Vec::with_capacity(n);
    for b in &blocks {
        let sub = DMatrix::from_fn(b.len(), b.len(), |i, j| a[(b[i], b[j])]);
        out.extend(eigvals(&sub)?);
    }
    Ok(out)
}

/// Eigenvalues of a general real square matrix.
///
/// Method: [`balance`] (powers of 2, LAPACK xGEBAL), Householder reduction to upper Hessenberg
/// form ([`hessenberg`]), then the Francis implicit double-shift QR iteration of LAPACK
/// DLAHQR with WANTT = WANTZ = .FALSE. (the transformations applied to the active block
/// only; the kernel of [`crate::schur::real_schur`]): Ahues–Tisseur deflation, exceptional
/// shifts, at most 30·max(n, 10) sweeps in all. If that does not converge: EISPACK `hqr`
/// (Wilkinson & Reinsch 1971, Handbook for Automatic Computation II; 60 sweeps per
/// eigenvalue, after 30 also the normwise deflation test ulp·‖H‖₁, which the zero eigenvalues
/// of low-rank matrices need), then [`eigvals_robust`] (complex Schur QR, also capped).
/// DLAHQR's deflation is what the defective eigenvalue clusters of loops with a delay chain
/// need (12 eigenvalues at s = −1 in Jordan blocks of order 3, from the bilinear map of the
/// delay states of the controller FMU's Occupants synthesis at `loop_delay` 2): there `hqr`
/// does not converge, and the complex fallback takes 195 ms on the order-364 Hamiltonian of
/// the synthesis' verification, this kernel 27 ms. On the matrices of order 53–122 of
/// `cargo run --release -p hinf --example eigen_compare` it takes 12–22 % less time than
/// `hqr` with the same accuracy (the two timed alternately; 2-vCPU AMD EPYC VM at 2.25 GHz).
/// faer's real Schur QR is measured against it in `examples/eigen_compare.rs` (hinf README)
/// but not used by the crate: faer 0.19 has no iteration cap and spins for minutes
/// in its aggressive early deflation on the Hamiltonians of the H∞ norm of designs with a
/// washout on their measurements, and a routine the FMUs call at initialization must end.
pub fn eigvals(a: &DMatrix<f64>) -> Result<Vec<C64>, HinfError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(HinfError::Dimension(format!(
            "eigvals: matrix is {} x {}, must be square",
            n,
            a.ncols()
        )));
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(HinfError::InvalidArgument(
            "eigvals: matrix has non-finite entries".into(),
        ));
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    if n == 1 {
        return Ok(vec![C64::new(a[(0, 0)], 0.0)]);
    }
    let (m, _) = balance(a);
    let (h, _) = hessenberg(&m, false);
    let mut t = h.clone();
    let finite = |v: &[C64]| v.iter().all(|z| z.re.is_finite() && z.im.is_finite());
    if crate::francis::hessenberg_qr_real(t.as_mut_slice(), n, &mut [], 0, false).is_ok() {
        let v = crate::francis::quasi_triangular_eigenvalues(t.as_slice(), n, n);
        if finite(&v) {
            return Ok(v);
        }
    }
    match hqr(h) {
        Ok(v) if finite(&v) => Ok(v),
        _ => eigvals_robust(a),
    }
}

fn hqr(h: DMatrix<f64>) -> Result<Vec<C64>, HinfError> {
    let n = h.nrows();
    // 1-based accessors over a column-major copy
    let mut a = vec![0.0f64; (n + 1) * (n + 1)];
    let idx = |i: usize, j: usize| i * (n + 1) + j;
    for i in 1..=n {
        for j in 1..=n {
            a[idx(i, j)] = if i > j + 1 { 0.0 } else { h[(i - 1, j - 1)] };
        }
    }
    let mut wr = vec![0.0f64; n + 1];
    let mut wi = vec![0.0f64; n + 1];
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in (i.max(2) - 1)..=n {
            anorm += a[idx(i, j)].abs();
        }
    }
    if anorm == 0.0 {
        return Ok(vec![C64::new(0.0, 0.0); n]);
    }
    let sign = |a: f64, b: f64| if b >= 0.0 { a.abs() } else { -a.abs() };
    let mut nn = n;
    let mut t = 0.0;
    let mut its = 0usize;
    while nn >= 1 {
        let mut l = nn;
        while l >= 2 {
            let mut s = a[idx(l - 1, l - 1)].abs() + a[idx(l, l)].abs();
            if s == 0.0 {
                s = anorm;
            }
            // the local test of EISPACK; after 30 sweeps on one eigenvalue also the normwise
            // one (a perturbation of ulp·‖H‖₁, as backward stable as the QR sweeps): on the
            // tiny diagonal of a cluster of (numerically) zero eigenvalues, such as the
            // Hessenberg form of a low-rank matrix, the local test never passes
            if a[idx(l, l - 1)].abs() <= EPS * s
                || (its >= 30 && a[idx(l, l - 1)].abs() <= EPS * anorm)
            {
                a[idx(l, l - 1)] = 0.0;
                break;
            }
            l -= 1;
        }
        let mut x = a[idx(nn, nn)];
        if l == nn {
            wr[nn] = x + t;
            wi[nn] = 0.0;
            nn -= 1;
            its = 0;
            continue;
        }
        let mut y = a[idx(nn - 1, nn - 1)];
        let mut w = a[idx(nn, nn - 1)] * a[idx(nn - 1, nn)];
        if l == nn - 1 {
            let p = 0.5 * (y - x);
            let q = p * p + w;
            let mut z = q.abs().sqrt();
            x += t;
            if q >= 0.0 {
                z = p + sign(z, p);
                wr[nn - 1] = x + z;
                wr[nn] = x + z;
                if z != 0.0 {
                    wr[nn] = x - w / z;
                }
                wi[nn - 1] = 0.0;
                wi[nn] = 0.0;
            } else {
                wr[nn - 1] = x + p;
                wr[nn] = x + p;
                wi[nn - 1] = -z;
                wi[nn] = z;
            }
            if nn < 2 {
                break;
            }
            nn -= 2;
            its = 0;
            continue;
        }
        if its >= 60 {
            return Err(HinfError::NoConvergence(format!(
                "QR eigenvalue iteration (hqr) did not converge for eigenvalue {nn} of {n}"
            )));
        }
        if its > 0 && its.is_multiple_of(10) {
            t += x;
            for i in 1..=nn {
                a[idx(i, i)] -= x;
            }
            let s = a[idx(nn, nn - 1)].abs() + a[idx(nn - 1, nn - 2)].abs();
            x = 0.75 * s;
            y = x;
            w = -0.4375 * s * s;
        }
        its += 1;
        let mut m = nn - 2;
        let (mut p, mut q, mut r);
        loop {
            let z = a[idx(m, m)];
            let r0 = x - z;
            let s0 = y - z;
            p = (r0 * s0 - w) / a[idx(m + 1, m)] + a[idx(m, m + 1)];
            q = a[idx(m + 1, m + 1)] - z - r0 - s0;
            r = a[idx(m + 2, m + 1)];
            let s = p.abs() + q.abs() + r.abs();
            p /= s;
            q /= s;
            r /= s;
            if m == l {
                break;
            }
            let u = a[idx(m, m - 1)].abs() * (q.abs() + r.abs());
            let v = p.abs() * (a[idx(m - 1, m - 1)].abs() + z.abs() + a[idx(m + 1, m + 1)].abs());
            if u <= EPS * v {
                break;
            }
            m -= 1;
        }
        for i in (m + 2)..=nn {
            a[idx(i, i - 2)] = 0.0;
            if i != m + 2 {
                a[idx(i, i - 3)] = 0.0;
            }
        }
        let mut k = m;
        while k < nn {
            if k != m {
                p = a[idx(k, k - 1)];
                q = a[idx(k + 1, k - 1)];
                r = 0.0;
                if k != nn - 1 {
                    r = a[idx(k + 2, k - 1)];
                }
                x = p.abs() + q.abs() + r.abs();
                if x != 0.0 {
                    p /= x;
                    q /= x;
                    r /= x;
                }
            }
            let s = sign((p * p + q * q + r * r).sqrt(), p);
            if s != 0.0 {
                if k == m {
                    if l != m {
                        a[idx(k, k - 1)] = -a[idx(k, k - 1)];
                    }
                } else {
                    a[idx(k, k - 1)] = -s * x;
                }
                p += s;
                x = p / s;
                y = q / s;
                let z = r / s;
                q /= p;
                r /= p;
                for j in k..=nn {
                    let mut pp = a[idx(k, j)] + q * a[idx(k + 1, j)];
                    if k != nn - 1 {
                        pp += r * a[idx(k + 2, j)];
                        a[idx(k + 2, j)] -= pp * z;
                    }
                    a[idx(k + 1, j)] -= pp * y;
                    a[idx(k, j)] -= pp * x;
                }
                let mmin = if nn < k + 3 { nn } else { k + 3 };
                for i in l..=mmin {
                    let mut pp = x * a[idx(i, k)] + y * a[idx(i, k + 1)];
                    if k != nn - 1 {
                        pp += z * a[idx(i, k + 2)];
                        a[idx(i, k + 2)] -= pp * r;
                    }
                    a[idx(i, k + 1)] -= pp * q;
                    a[idx(i, k)] -= pp;
                }
            }
            k += 1;
        }
    }
    Ok((1..=n).map(|i| C64::new(wr[i], wi[i])).collect())
}

/// Spectral radius ρ(A) = max |λ_i(A)| (0 for an empty matrix), from [`eigvals_blocks`].
///
/// # Errors
/// As [`eigvals`].
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64, HinfError> {
    Ok(eigvals_blocks(a)?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max))
}

/// Spectral abscissa max Re λ_i(A) (−∞ for an empty matrix), from [`eigvals_blocks`].
///
/// # Errors
/// As [`eigvals`].
pub fn spectral_abscissa(a: &DMatrix<f64>) -> Result<f64, HinfError> {
    Ok(eigvals_blocks(a)?
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::tests_support::lcg;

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
    fn eigvals_of_companion_and_random() {
        // (s+1)(s+2)(s^2+2s+5)
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                -5.0, -13.0, -19.0, -10.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
                0.0,
            ],
        );
        let mut e = eigvals(&a).unwrap();
        // sort by (Re rounded, Im): the three eigenvalues with Re = -1 tie up to rounding
        let key = |z: &C64| ((z.re * 1e6).round() as i64, (z.im * 1e6).round() as i64);
        e.sort_by_key(key);
        assert_eq!(e.len(), 4, "{e:?}");
        assert!((e[0].re + 2.0).abs() < 1e-10, "{e:?}");
        assert!((e[1].re + 1.0).abs() < 1e-10 && (e[1].im + 2.0).abs() < 1e-10);
        assert!((e[3].re + 1.0).abs() < 1e-10 && (e[3].im - 2.0).abs() < 1e-10);
        // random matrices: trace and determinant consistency
        let mut seed = 7u64;
        for n in [3usize, 10, 40, 120] {
            let m = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
            let e = eigvals(&m).unwrap();
            let tr: f64 = e.iter().map(|z| z.re).sum();
            assert!((tr - m.trace()).abs() < 1e-9 * n as f64, "n={n}");
            let imsum: f64 = e.iter().map(|z| z.im).sum();
            assert!(imsum.abs() < 1e-9);
            // each eigenvalue makes (A - lambda I) singular
            for z in e.iter().take(5) {
                let mc = m.map(|x| C64::new(x, 0.0)) - DMatrix::<C64>::identity(n, n) * *z;
                let s = nalgebra::SVD::new(mc, false, false);
                let smin = s
                    .singular_values
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min);
                assert!(smin < 1e-8 * n as f64, "smin {smin}");
            }
        }
    }

    #[test]
    fn eigvals_of_badly_scaled_matrix_and_errors() {
        // exact power-of-2 similarity of diag(-1, -2, ..., -8) plus a nilpotent coupling:
        // the eigenvalues are exactly -1..-8; entries span 2^±40
        let n = 8;
        let d: Vec<f64> = (0..n)
            .map(|i| 2f64.powi(10 * (i as i32 % 5) - 20))
            .collect();
        let a0 = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -(i as f64 + 1.0)
            } else if j > i {
                ((i + 2 * j) % 5) as f64
            } else {
                0.0
            }
        });
        let a = DMatrix::from_fn(n, n, |i, j| a0[(i, j)] * d[j] / d[i]);
        let mut e = eigvals(&a).unwrap();
        e.sort_by(|x, y| y.re.total_cmp(&x.re));
        for (k, z) in e.iter().enumerate() {
            assert!(
                (z - C64::new(-(k as f64 + 1.0), 0.0)).norm() < 1e-12,
                "{e:?}"
            );
        }
        assert!((spectral_radius(&a).unwrap() - 8.0).abs() < 1e-12);
        assert!((spectral_abscissa(&a).unwrap() + 1.0).abs() < 1e-12);
        assert!(eigvals(&DMatrix::zeros(2, 3)).is_err());
        assert!(eigvals(&DMatrix::from_element(2, 2, f64::NAN)).is_err());
        assert!(eigvals(&DMatrix::zeros(0, 0)).unwrap().is_empty());
        assert_eq!(spectral_radius(&DMatrix::zeros(0, 0)).unwrap(), 0.0);
    }

    /// Low-rank matrices of order 200 (a rank-16 integer pattern, and U·V with U 200×3 and
    /// V 3×200): their Hessenberg forms end in a block of rounding-level entries, where the
    /// local deflation test never passes; `hqr` itself converges (no fallback), the trace is
    /// kept, the nonzero eigenvalues are those of V·U and the others are at rounding level.
    #[test]
    fn eigvals_of_low_rank_matrices() {
        let n = 200;
        let pattern = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 17) as f64 - 8.0);
        let u = DMatrix::from_fn(n, 3, |i, j| ((i * 31 + j * 17) % 11) as f64 - 5.0);
        let v = DMatrix::from_fn(3, n, |i, j| ((i * 13 + j * 7) % 9) as f64 - 4.0);
        let mut seed = 11u64;
        let ur = DMatrix::from_fn(n, 3, |_, _| lcg(&mut seed));
        let vr = DMatrix::from_fn(3, n, |_, _| lcg(&mut seed));
        for (a, small) in [
            (pattern, None),
            (&u * &v, Some(&v * &u)),
            (&ur * &vr, Some(&vr * &ur)),
        ] {
            let (m, _) = balance(&a);
            let (h, _) = hessenberg(&m, false);
            let mut e = hqr(h).unwrap();
            assert_eq!(e.len(), n);
            let scale = a.norm();
            let tr: f64 = e.iter().map(|z| z.re).sum();
            assert!(
                (tr - a.trace()).abs() <= 1e-10 * scale,
                "{tr} {}",
                a.trace()
            );
            assert_eq!(eigvals(&a).unwrap().len(), n);
            if let Some(s) = small {
                // by modulus, a conjugate pair's members by their imaginary part
                let order =
                    |x: &C64, y: &C64| y.norm().total_cmp(&x.norm()).then(y.im.total_cmp(&x.im));
                e.sort_by(order);
                let mut f = eigvals(&s).unwrap();
                f.sort_by(order);
                for (x, y) in e.iter().zip(&f) {
                    assert!((x - y).norm() <= 1e-6 * scale, "{x} vs {y}");
                }
                for x in &e[3..] {
                    assert!(x.norm() <= 1e-6 * scale, "{x}");
                }
            }
        }
    }

    /// A random block upper triangular matrix with dense diagonal blocks of sizes `sizes`,
    /// its rows and columns permuted by `perm` (`b[(perm[i], perm[j])] = m[(i, j)]`).
    fn permuted_blocks(sizes: &[usize], seed: &mut u64) -> (DMatrix<f64>, Vec<usize>) {
        let n: usize = sizes.iter().sum();
        let mut block = vec![0usize; n];
        let mut k = 0;
        for (bi, &s) in sizes.iter().enumerate() {
            block[k..k + s].iter_mut().for_each(|b| *b = bi);
            k += s;
        }
        let m = DMatrix::from_fn(n, n, |i, j| {
            let x = lcg(seed);
            if block[i] <= block[j] {
                x + 0.1
            } else {
                0.0
            }
        });
        // a fixed pseudo-random permutation (Fisher–Yates)
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = ((lcg(seed) + 0.5) * (i + 1) as f64) as usize % (i + 1);
            perm.swap(i, j);
        }
        let mut b = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                b[(perm[i], perm[j])] = m[(i, j)];
            }
        }
        (b, perm)
    }

    #[test]
    fn triangular_blocks_of_permuted_block_triangular_matrices() {
        let mut seed = 41u64;
        for sizes in [
            vec![3usize, 1, 5, 2],
            vec![1, 1, 1],
            vec![7],
            vec![2, 40, 1, 3, 30],
        ] {
            let (a, _) = permuted_blocks(&sizes, &mut seed);
            let n = a.nrows();
            let blocks = triangular_blocks(&a);
            let mut got: Vec<usize> = blocks.iter().map(|b| b.len()).collect();
            assert_eq!(got.len(), sizes.len(), "{sizes:?}");
            got.sort_unstable();
            let mut want = sizes.clone();
            want.sort_unstable();
            assert_eq!(got, want);
            // every nonzero lies in a block row not after its block column
            let mut of = vec![0usize; n];
            for (k, b) in blocks.iter().enumerate() {
                b.iter().for_each(|&i| of[i] = k);
            }
            for i in 0..n {
                for j in 0..n {
                    if a[(i, j)] != 0.0 {
                        assert!(of[i] <= of[j], "{sizes:?}: a[{i},{j}] below the blocks");
                    }
                }
            }
            // the eigenvalues are the blocks', and those of a similar irreducible matrix
            let mut e = eigvals_blocks(&a).unwrap();
            let q = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed)).qr().q();
            let mut f = eigvals(&(q.transpose() * &a * &q)).unwrap();
            let order = |x: &C64, y: &C64| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im));
            e.sort_by(order);
            f.sort_by(order);
            for (x, y) in e.iter().zip(&f) {
                assert!((x - y).norm() <= 1e-9 * a.norm(), "{sizes:?}: {x} vs {y}");
            }
        }
        // an irreducible matrix is one block
        assert_eq!(
            triangular_blocks(&DMatrix::from_element(4, 4, 1.0)).len(),
            1
        );
        assert_eq!(triangular_blocks(&DMatrix::identity(3, 3)).len(), 3);
    }
}
