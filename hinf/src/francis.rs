//! The Francis double-shift QR kernel of LAPACK DLAHQR on an upper Hessenberg matrix and
//! the small reflections and rotations it is built from (DLARFG, DLARTG, DLANV2, DROT,
//! DLARFX of order 2 and 3), shared by the real Schur form ([`crate::schur::real_schur`],
//! with the Schur vectors) and the eigenvalues alone ([`crate::decomp::eigvals`]).
//!
//! This module depends only on [`crate::error`] and nalgebra, so that both of its users can
//! depend on it.
//!
//! # References
//! E. Anderson et al., *LAPACK Users' Guide*, 3rd ed., SIAM 1999 (DLAHQR, DLANV2, DLARFG,
//! DLARTG); M. Ahues, F. Tisseur, LAPACK Working Note 122 (1997); G. H. Golub, C. F. Van
//! Loan, *Matrix Computations*, 4th ed., §7.5.
use crate::error::HinfError;
use nalgebra::Complex;

/// Complex scalar.
type C64 = Complex<f64>;
/// Relative machine precision (LAPACK DLAMCH('P') = 2⁻⁵²).
const EPS: f64 = f64::EPSILON;
/// Safe minimum (LAPACK DLAMCH('S')).
const SAFMIN: f64 = f64::MIN_POSITIVE;

/// Fortran `SIGN(a, b)`: |a| with the sign of b (+ for b = ±0).
#[inline]
pub(crate) fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 {
        a.abs()
    } else {
        -a.abs()
    }
}

/// Elementary reflector (LAPACK DLARFG): on return `alpha` holds β and `x` the tail v₂…
/// of `v = [1; x]`, and `(I − τ v vᵀ)·[alpha; x] = [β; 0]`. Returns τ (0 if x = 0).
pub(crate) fn dlarfg(alpha: &mut f64, x: &mut [f64]) -> f64 {
    // sqrt of the sum of squares when no over/underflow is possible, else hypot
    let nrm2 = |x: &[f64]| {
        let s: f64 = x.iter().map(|v| v * v).sum();
        if s > 1e-280 && s < 1e280 {
            s.sqrt()
        } else {
            x.iter().fold(0.0f64, |s, v| s.hypot(*v))
        }
    };
    let pyth = |a: f64, b: f64| {
        let s = a * a + b * b;
        if s > 1e-280 && s < 1e280 {
            s.sqrt()
        } else {
            a.hypot(b)
        }
    };
    let mut xnorm = nrm2(x);
    if xnorm == 0.0 {
        return 0.0;
    }
    let mut beta = -sign(pyth(*alpha, xnorm), *alpha);
    let safmin = SAFMIN / (0.5 * EPS);
    let rsafmn = 1.0 / safmin;
    let mut knt = 0;
    if beta.abs() < safmin {
        // xnorm and beta may be inaccurate: scale x and recompute them
        loop {
            knt += 1;
            x.iter_mut().for_each(|v| *v *= rsafmn);
            beta *= rsafmn;
            *alpha *= rsafmn;
            if beta.abs() >= safmin || knt >= 20 {
                break;
            }
        }
        xnorm = nrm2(x);
        beta = -sign(pyth(*alpha, xnorm), *alpha);
    }
    let tau = (beta - *alpha) / beta;
    let scal = 1.0 / (*alpha - beta);
    x.iter_mut().for_each(|v| *v *= scal);
    for _ in 0..knt {
        beta *= safmin;
    }
    *alpha = beta;
    tau
}

/// Plane rotation (LAPACK DLARTG): `(c, s)` with `[c s; −s c]·[f; g] = [r; 0]`.
#[inline]
pub(crate) fn dlartg(f: f64, g: f64) -> (f64, f64) {
    if g == 0.0 {
        return (1.0, 0.0);
    }
    if f == 0.0 {
        return (0.0, sign(1.0, g));
    }
    let d = f.hypot(g);
    let r = sign(d, f);
    (f.abs() / d, g / r)
}

/// Schur factorization of a real 2×2 matrix in standard form (LAPACK DLANV2).
///
/// Returns `([a, b, c, d], cs, sn)` with
/// `[a_in b_in; c_in d_in] = [cs −sn; sn cs]·[a b; c d]·[cs sn; −sn cs]`, where either
/// c = 0 (real eigenvalues a, d) or a = d and b·c < 0 (eigenvalues a ± i·sqrt(|b c|)).
pub(crate) fn dlanv2(mut a: f64, mut b: f64, mut c: f64, mut d: f64) -> ([f64; 4], f64, f64) {
    const MULTPL: f64 = 4.0;
    let safmn2 = 2f64.powi(((SAFMIN / EPS).log2() / 2.0) as i32);
    let safmx2 = 1.0 / safmn2;
    let (cs, sn);
    if c == 0.0 {
        cs = 1.0;
        sn = 0.0;
    } else if b == 0.0 {
        // swap rows and columns
        cs = 0.0;
        sn = 1.0;
        std::mem::swap(&mut a, &mut d);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && sign(1.0, b) != sign(1.0, c) {
        cs = 1.0;
        sn = 0.0;
    } else {
        let temp = a - d;
        let mut p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * sign(1.0, b) * sign(1.0, c);
        let scale = p.abs().max(bcmax);
        let mut z = (p / scale) * p + (bcmax / scale) * bcmis;
        if z >= MULTPL * EPS {
            // real eigenvalues: compute a and d
            z = p + sign(scale.sqrt() * z.sqrt(), p);
            a = d + z;
            d -= (bcmax / z) * bcmis;
            let tau = c.hypot(z);
            cs = z / tau;
            sn = c / tau;
            b -= c;
            c = 0.0;
        } else {
            // complex or (almost) equal real eigenvalues: make the diagonal equal
            let mut count = 0;
            let mut sigma = b + c;
            let mut temp = temp;
            loop {
                count += 1;
                let scale = temp.abs().max(sigma.abs());
                if scale >= safmx2 {
                    sigma *= safmn2;
                    temp *= safmn2;
                    if count <= 20 {
                        continue;
                    }
                }
                if scale <= safmn2 {
                    sigma *= safmx2;
                    temp *= safmx2;
                    if count <= 20 {
                        continue;
                    }
                }
                break;
            }
            p = 0.5 * temp;
            let tau = sigma.hypot(temp);
            let mut cs1 = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            let mut sn1 = -(p / (tau * cs1)) * sign(1.0, sigma);
            // [aa bb; cc dd] = [a b; c d]·[cs1 −sn1; sn1 cs1]
            let aa = a * cs1 + b * sn1;
            let bb = -a * sn1 + b * cs1;
            let cc = c * cs1 + d * sn1;
            let dd = -c * sn1 + d * cs1;
            // [a b; c d] = [cs1 sn1; −sn1 cs1]·[aa bb; cc dd]
            a = aa * cs1 + cc * sn1;
            b = bb * cs1 + dd * sn1;
            c = -aa * sn1 + cc * cs1;
            d = -bb * sn1 + dd * cs1;
            let temp = 0.5 * (a + d);
            a = temp;
            d = temp;
            if c != 0.0 {
                if b != 0.0 {
                    if sign(1.0, b) == sign(1.0, c) {
                        // real eigenvalues: reduce to upper triangular form
                        let sab = b.abs().sqrt();
                        let sac = c.abs().sqrt();
                        p = sign(sab * sac, c);
                        let tau = 1.0 / (b + c).abs().sqrt();
                        a = temp + p;
                        d = temp - p;
                        b -= c;
                        c = 0.0;
                        let cs2 = sab * tau;
                        let sn2 = sac * tau;
                        let t = cs1 * cs2 - sn1 * sn2;
                        sn1 = cs1 * sn2 + sn1 * cs2;
                        cs1 = t;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                    let t = cs1;
                    cs1 = -sn1;
                    sn1 = t;
                }
            }
            cs = cs1;
            sn = sn1;
        }
    }
    ([a, b, c, d], cs, sn)
}

/// Eigenvalues of a 2×2 block `[a b; c d]` (positive imaginary part first).
pub(crate) fn eig2(a: f64, b: f64, c: f64, d: f64) -> (C64, C64) {
    let ([a, b, c, d], _, _) = dlanv2(a, b, c, d);
    if c == 0.0 {
        (C64::new(a, 0.0), C64::new(d, 0.0))
    } else {
        let im = b.abs().sqrt() * c.abs().sqrt();
        (C64::new(a, im), C64::new(d, -im))
    }
}

// ---------------------------------------------------------------------------------------
// Column-major kernels (index i + j·ld).

/// Rows r, r+1 ← `[c s; −s c]`·rows, for columns j0..j1 (BLAS DROT on rows).
#[inline]
pub(crate) fn rot_rows(a: &mut [f64], ld: usize, r: usize, j0: usize, j1: usize, c: f64, s: f64) {
    if j1 <= j0 {
        return;
    }
    for col in a[j0 * ld..j1 * ld].chunks_exact_mut(ld) {
        let x = col[r];
        let y = col[r + 1];
        col[r] = c * x + s * y;
        col[r + 1] = c * y - s * x;
    }
}

/// Columns j, j+1 ← columns·`[c −s; s c]`, for rows i0..i1 (BLAS DROT on columns).
#[inline]
pub(crate) fn rot_cols(a: &mut [f64], ld: usize, j: usize, i0: usize, i1: usize, c: f64, s: f64) {
    if i1 <= i0 {
        return;
    }
    let (left, right) = a.split_at_mut((j + 1) * ld);
    let x = &mut left[j * ld + i0..j * ld + i1];
    let y = &mut right[i0..i1];
    for (xi, yi) in x.iter_mut().zip(y.iter_mut()) {
        let p = *xi;
        let q = *yi;
        *xi = c * p + s * q;
        *yi = c * q - s * p;
    }
}

/// Rows r..r+3 ← (I − τ u uᵀ)·rows, for columns j0..j1 (LAPACK DLARFX 'L', order 3).
#[inline]
pub(crate) fn refl3_rows(
    a: &mut [f64],
    ld: usize,
    r: usize,
    j0: usize,
    j1: usize,
    u: [f64; 3],
    tau: f64,
) {
    if j1 <= j0 || tau == 0.0 {
        return;
    }
    let [u0, u1, u2] = u;
    let (t0, t1, t2) = (tau * u0, tau * u1, tau * u2);
    for col in a[j0 * ld..j1 * ld].chunks_exact_mut(ld) {
        let c = &mut col[r..r + 3];
        let sum = u0 * c[0] + u1 * c[1] + u2 * c[2];
        c[0] -= sum * t0;
        c[1] -= sum * t1;
        c[2] -= sum * t2;
    }
}

/// Columns j..j+3 ← columns·(I − τ u uᵀ), for rows i0..i1 (LAPACK DLARFX 'R', order 3).
#[inline]
pub(crate) fn refl3_cols(
    a: &mut [f64],
    ld: usize,
    j: usize,
    i0: usize,
    i1: usize,
    u: [f64; 3],
    tau: f64,
) {
    if i1 <= i0 || tau == 0.0 {
        return;
    }
    let [u0, u1, u2] = u;
    let (t0, t1, t2) = (tau * u0, tau * u1, tau * u2);
    let (c0, rest) = a[j * ld..].split_at_mut(ld);
    let (c1, c2) = rest.split_at_mut(ld);
    let c0 = &mut c0[i0..i1];
    let c1 = &mut c1[i0..i1];
    let c2 = &mut c2[i0..i1];
    for ((x, y), w) in c0.iter_mut().zip(c1.iter_mut()).zip(c2.iter_mut()) {
        let sum = u0 * *x + u1 * *y + u2 * *w;
        *x -= sum * t0;
        *y -= sum * t1;
        *w -= sum * t2;
    }
}

/// Rows r..r+3 ← (I − τ u uᵀ)·rows with u = [1, v2, v3], columns j0..j1.
#[inline]
pub(crate) fn refl3u_rows(a: &mut [f64], ld: usize, r: usize, j0: usize, j1: usize, rf: Refl) {
    if j1 <= j0 || rf.tau == 0.0 {
        return;
    }
    let (v2, v3, t1) = (rf.v2, rf.v3, rf.tau);
    let (t2, t3) = (t1 * v2, t1 * v3);
    for col in a[j0 * ld..j1 * ld].chunks_exact_mut(ld) {
        let c = &mut col[r..r + 3];
        let sum = c[0] + v2 * c[1] + v3 * c[2];
        c[0] -= sum * t1;
        c[1] -= sum * t2;
        c[2] -= sum * t3;
    }
}

/// Columns j..j+4 ← columns·(I − τ₁ u₁ u₁ᵀ)·(I − τ₂ u₂ u₂ᵀ), rows 0..m, where reflector
/// 1 (u = [1, v2, v3]) acts on columns j..j+3 and reflector 2 on columns j+1..j+4: two
/// consecutive bulge-chasing steps applied to Z in one pass.
#[inline]
pub(crate) fn refl3u_pair_cols(a: &mut [f64], ld: usize, m: usize, j: usize, r1: Refl, r2: Refl) {
    let (a0, rest) = a[j * ld..].split_at_mut(ld);
    let (a1, rest) = rest.split_at_mut(ld);
    let (a2, a3) = rest.split_at_mut(ld);
    let (p2, p3, t1) = (r1.v2, r1.v3, r1.tau);
    let (s12, s13) = (t1 * p2, t1 * p3);
    let (q2, q3, t2) = (r2.v2, r2.v3, r2.tau);
    let (s22, s23) = (t2 * q2, t2 * q3);
    for (((x0, x1), x2), x3) in a0[..m]
        .iter_mut()
        .zip(a1[..m].iter_mut())
        .zip(a2[..m].iter_mut())
        .zip(a3[..m].iter_mut())
    {
        let (mut y0, mut y1, mut y2, mut y3) = (*x0, *x1, *x2, *x3);
        let sum = y0 + p2 * y1 + p3 * y2;
        y0 -= sum * t1;
        y1 -= sum * s12;
        y2 -= sum * s13;
        let sum = y1 + q2 * y2 + q3 * y3;
        y1 -= sum * t2;
        y2 -= sum * s22;
        y3 -= sum * s23;
        *x0 = y0;
        *x1 = y1;
        *x2 = y2;
        *x3 = y3;
    }
}

/// Rows r, r+1 ← (I − τ u uᵀ)·rows with u = [1, v2], columns j0..j1.
#[inline]
pub(crate) fn refl2_rows(
    a: &mut [f64],
    ld: usize,
    r: usize,
    j0: usize,
    j1: usize,
    v2: f64,
    tau: f64,
) {
    if j1 <= j0 || tau == 0.0 {
        return;
    }
    let t2 = tau * v2;
    for col in a[j0 * ld..j1 * ld].chunks_exact_mut(ld) {
        let c = &mut col[r..r + 2];
        let sum = c[0] + v2 * c[1];
        c[0] -= sum * tau;
        c[1] -= sum * t2;
    }
}

/// Columns j, j+1 ← columns·(I − τ u uᵀ) with u = [1, v2], rows i0..i1.
#[inline]
pub(crate) fn refl2_cols(
    a: &mut [f64],
    ld: usize,
    j: usize,
    i0: usize,
    i1: usize,
    v2: f64,
    tau: f64,
) {
    if i1 <= i0 || tau == 0.0 {
        return;
    }
    let t2 = tau * v2;
    let (c0, c1) = a[j * ld..].split_at_mut(ld);
    let c0 = &mut c0[i0..i1];
    let c1 = &mut c1[i0..i1];
    for (x, y) in c0.iter_mut().zip(c1.iter_mut()) {
        let sum = *x + v2 * *y;
        *x -= sum * tau;
        *y -= sum * t2;
    }
}

/// Number of bulge-chasing steps whose far updates are applied together.
pub(crate) const GROUP: usize = 32;
/// Column tile of the deferred left updates.
pub(crate) const COL_TILE: usize = 16;

/// A reflector `I − τ u uᵀ` of the bulge chase, u = [1, v2, v3] (or [1, v2]).
#[derive(Clone, Copy, Default)]
pub(crate) struct Refl {
    pub(crate) v2: f64,
    pub(crate) v3: f64,
    pub(crate) tau: f64,
    pub(crate) three: bool,
}

/// Applies the group reflectors from the left to the columns j0..j1 of `a`; reflector s
/// acts on rows r0+s.. (in order s = 0, 1, …), in tiles of [`COL_TILE`] columns (each
/// reflector is applied to all columns of a tile before the next one, so the updates of
/// different columns are independent and the tile stays in the L1 cache).
pub(crate) fn defer_left(
    a: &mut [f64],
    ld: usize,
    r0: usize,
    j0: usize,
    j1: usize,
    group: &[Refl],
) {
    if j1 <= j0 || group.is_empty() {
        return;
    }
    for tile in a[j0 * ld..j1 * ld].chunks_mut(COL_TILE * ld) {
        let mut s = 0;
        while s < group.len() {
            let rf = group[s];
            let r = r0 + s;
            let t2 = rf.tau * rf.v2;
            if rf.three && s + 1 < group.len() && group[s + 1].three {
                // two consecutive reflectors on rows r..r+4, in registers
                let rg = group[s + 1];
                let t3 = rf.tau * rf.v3;
                let (g2, g3) = (rg.tau * rg.v2, rg.tau * rg.v3);
                for col in tile.chunks_exact_mut(ld) {
                    let w = &mut col[r..r + 4];
                    let (mut x0, mut x1, mut x2, mut x3) = (w[0], w[1], w[2], w[3]);
                    let sum = x0 + rf.v2 * x1 + rf.v3 * x2;
                    x0 -= sum * rf.tau;
                    x1 -= sum * t2;
                    x2 -= sum * t3;
                    let sum = x1 + rg.v2 * x2 + rg.v3 * x3;
                    x1 -= sum * rg.tau;
                    x2 -= sum * g2;
                    x3 -= sum * g3;
                    w[0] = x0;
                    w[1] = x1;
                    w[2] = x2;
                    w[3] = x3;
                }
                s += 2;
                continue;
            }
            s += 1;
            if rf.three {
                let t3 = rf.tau * rf.v3;
                for col in tile.chunks_exact_mut(ld) {
                    let w = &mut col[r..r + 3];
                    let sum = w[0] + rf.v2 * w[1] + rf.v3 * w[2];
                    w[0] -= sum * rf.tau;
                    w[1] -= sum * t2;
                    w[2] -= sum * t3;
                }
            } else {
                for col in tile.chunks_exact_mut(ld) {
                    let w = &mut col[r..r + 2];
                    let sum = w[0] + rf.v2 * w[1];
                    w[0] -= sum * rf.tau;
                    w[1] -= sum * t2;
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Francis double-shift QR (DLAHQR with WANTT = WANTZ = true).

/// Double-shift QR iteration on the upper Hessenberg `h` (n×n, column-major) with the
/// transformations accumulated into the columns of `z` (nz×n). Returns the sweeps. With
/// `wantt` false (LAPACK's WANTT = .FALSE., for the eigenvalues alone) the transformations
/// are applied only to the active block, so on return only the diagonal 1×1 and 2×2 blocks
/// of `h` are meaningful (the 2×2 blocks in standard form); `z` should then be empty.
pub(crate) fn hessenberg_qr_real(
    h: &mut [f64],
    n: usize,
    z: &mut [f64],
    nz: usize,
    wantt: bool,
) -> Result<usize, HinfError> {
    if n == 0 {
        return Ok(0);
    }
    // clear out the trash below the first subdiagonal
    for j in 0..n {
        for i in (j + 2)..n {
            h[i + j * n] = 0.0;
        }
    }
    if n == 1 {
        return Ok(0);
    }
    const DAT1: f64 = 0.75;
    const DAT2: f64 = -0.4375;
    const KEXSH: usize = 10;
    let ulp = EPS;
    let smlnum = SAFMIN * (n as f64 / ulp);
    let itmax = 30 * n.max(10);
    let ix = |i: usize, j: usize| i + j * n;
    let mut total = 0usize;
    let mut kdefl = 0usize;
    // active block is rows/columns l..=i; i decreases by 1 or 2 at each deflation
    let mut i_top: isize = n as isize - 1;
    while i_top >= 0 {
        let i = i_top as usize;
        let mut l = 0usize;
        // the columns a transformation from the left reaches, from the right the rows
        let col_end = if wantt { n } else { i + 1 };
        loop {
            // look for a single small subdiagonal element (Ahues–Tisseur criterion)
            let mut k = i;
            while k > l {
                let hkk1 = h[ix(k, k - 1)].abs();
                if hkk1 <= smlnum {
                    break;
                }
                let mut tst = h[ix(k - 1, k - 1)].abs() + h[ix(k, k)].abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[ix(k - 1, k - 2)].abs();
                    }
                    if k + 1 < n {
                        tst += h[ix(k + 1, k)].abs();
                    }
                }
                if hkk1 <= ulp * tst {
                    let hk1k = h[ix(k - 1, k)].abs();
                    let ab = hkk1.max(hk1k);
                    let ba = hkk1.min(hk1k);
                    let hkk = h[ix(k, k)].abs();
                    let dd = (h[ix(k - 1, k - 1)] - h[ix(k, k)]).abs();
                    let aa = hkk.max(dd);
                    let bb = hkk.min(dd);
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[ix(l, l - 1)] = 0.0;
            }
            let row_start = if wantt { 0 } else { l };
            // a block of order 1 or 2 has split off at the bottom
            if l + 1 >= i {
                break;
            }
            total += 1;
            if total > itmax {
                return Err(HinfError::NoConvergence(format!(
                    "real_schur: double-shift QR did not converge in {itmax} sweeps (n = {n}, {} eigenvalues not found)",
                    i + 1
                )));
            }
            kdefl += 1;
            // shifts: Francis double shift, or an exceptional shift every KEXSH iterations
            let (mut h11, mut h12, mut h21, mut h22);
            if kdefl.is_multiple_of(2 * KEXSH) {
                let s = h[ix(i, i - 1)].abs() + h[ix(i - 1, i - 2)].abs();
                h11 = DAT1 * s + h[ix(i, i)];
                h12 = DAT2 * s;
                h21 = s;
                h22 = h11;
            } else if kdefl.is_multiple_of(KEXSH) {
                let s = h[ix(l + 1, l)].abs() + h[ix(l + 2, l + 1)].abs();
                h11 = DAT1 * s + h[ix(l, l)];
                h12 = DAT2 * s;
                h21 = s;
                h22 = h11;
            } else {
                h11 = h[ix(i - 1, i - 1)];
                h21 = h[ix(i, i - 1)];
                h12 = h[ix(i - 1, i)];
                h22 = h[ix(i, i)];
            }
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i);
            if s == 0.0 {
                rt1r = 0.0;
                rt1i = 0.0;
                rt2r = 0.0;
                rt2i = 0.0;
            } else {
                h11 /= s;
                h21 /= s;
                h12 /= s;
                h22 /= s;
                let tr = (h11 + h22) / 2.0;
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    // complex-conjugate shifts
                    rt1r = tr * s;
                    rt2r = rt1r;
                    rt1i = rtdisc * s;
                    rt2i = -rt1i;
                } else {
                    // real shifts: use the one closer to h22 twice
                    let a1 = tr + rtdisc;
                    let a2 = tr - rtdisc;
                    let r = if (a1 - h22).abs() <= (a2 - h22).abs() {
                        a1 * s
                    } else {
                        a2 * s
                    };
                    rt1r = r;
                    rt2r = r;
                    rt1i = 0.0;
                    rt2i = 0.0;
                }
            }
            // look for two consecutive small subdiagonal elements
            let mut v = [0.0f64; 3];
            let mut m = i - 2;
            loop {
                let hmm = h[ix(m, m)];
                let h21s0 = h[ix(m + 1, m)];
                let s = (hmm - rt2r).abs() + rt2i.abs() + h21s0.abs();
                let h21s = h21s0 / s;
                v[0] =
                    h21s * h[ix(m, m + 1)] + (hmm - rt1r) * ((hmm - rt2r) / s) - rt1i * (rt2i / s);
                v[1] = h21s * (hmm + h[ix(m + 1, m + 1)] - rt1r - rt2r);
                v[2] = h21s * h[ix(m + 2, m + 1)];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                v[0] /= s;
                v[1] /= s;
                v[2] /= s;
                if m == l {
                    break;
                }
                let h00 = h[ix(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
                let h01 = ulp
                    * v[0].abs()
                    * (h[ix(m - 1, m - 1)].abs() + hmm.abs() + h[ix(m + 1, m + 1)].abs());
                if h00 <= h01 {
                    break;
                }
                m -= 1;
            }
            // double-shift QR sweep: introduce the bulge at m and chase it down to i, in
            // groups of up to GROUP steps. Inside a group the reflectors are applied at
            // once only to the window rows/columns k0..k1+2 they are computed from; the
            // updates of the columns right of the window (from the left), of the rows
            // above it and of Z (from the right) are deferred to the end of the group and
            // applied column by column / in row tiles, all reflectors of the group at a
            // time. Every entry receives the same operations in the same order as in
            // DLAHQR, so the result is identical; only the memory traffic is smaller.
            let mut k0 = m;
            let mut pending_z: Option<(usize, Refl)> = None;
            while k0 < i {
                let k1 = (k0 + GROUP).min(i);
                let jwin = (k1 + 2).min(n);
                let mut refls = [Refl::default(); GROUP];
                for k in k0..k1 {
                    let nr = 3.min(i - k + 1);
                    if k > m {
                        v[..nr].copy_from_slice(&h[ix(k, k - 1)..ix(k, k - 1) + nr]);
                    }
                    let t1 = {
                        let (alpha, x) = v.split_at_mut(1);
                        dlarfg(&mut alpha[0], &mut x[..nr - 1])
                    };
                    if k > m {
                        h[ix(k, k - 1)] = v[0];
                        h[ix(k + 1, k - 1)] = 0.0;
                        if k + 1 < i {
                            h[ix(k + 2, k - 1)] = 0.0;
                        }
                    } else if m > l {
                        // instead of h(k,k-1) = -h(k,k-1): avoids a bug when v2, v3 underflow
                        h[ix(k, k - 1)] *= 1.0 - t1;
                    }
                    let rf = Refl {
                        v2: v[1],
                        v3: if nr == 3 { v[2] } else { 0.0 },
                        tau: t1,
                        three: nr == 3,
                    };
                    refls[k - k0] = rf;
                    let imax = (k + 3).min(i) + 1;
                    if rf.three {
                        refl3u_rows(h, n, k, k, jwin, rf);
                        refl3_cols(h, n, k, row_start, imax, [1.0, rf.v2, rf.v3], t1);
                        // Z (never read by the iteration) is updated two steps at a time
                        match pending_z.take() {
                            Some((kp, rp)) if kp + 1 == k => {
                                refl3u_pair_cols(z, nz, nz, kp, rp, rf)
                            }
                            Some((kp, rp)) => {
                                refl3_cols(z, nz, kp, 0, nz, [1.0, rp.v2, rp.v3], rp.tau);
                                pending_z = Some((k, rf));
                            }
                            None => pending_z = Some((k, rf)),
                        }
                    } else {
                        refl2_rows(h, n, k, k, jwin, rf.v2, t1);
                        refl2_cols(h, n, k, row_start, imax, rf.v2, t1);
                        if let Some((kp, rp)) = pending_z.take() {
                            refl3_cols(z, nz, kp, 0, nz, [1.0, rp.v2, rp.v3], rp.tau);
                        }
                        refl2_cols(z, nz, k, 0, nz, rf.v2, t1);
                    }
                }
                defer_left(h, n, k0, jwin, col_end, &refls[..k1 - k0]);
                k0 = k1;
            }
            if let Some((kp, rp)) = pending_z.take() {
                refl3_cols(z, nz, kp, 0, nz, [1.0, rp.v2, rp.v3], rp.tau);
            }
        }
        if l + 1 == i {
            // a 2×2 block has converged: standardize it (DLANV2) and apply the rotation
            let p = i - 1;
            let ([a, b, c, d], cs, sn) = dlanv2(h[ix(p, p)], h[ix(p, i)], h[ix(i, p)], h[ix(i, i)]);
            h[ix(p, p)] = a;
            h[ix(p, i)] = b;
            h[ix(i, p)] = c;
            h[ix(i, i)] = d;
            if wantt {
                rot_rows(h, n, p, i + 1, n, cs, sn);
                rot_cols(h, n, p, 0, p, cs, sn);
            }
            rot_cols(z, nz, p, 0, nz, cs, sn);
        }
        kdefl = 0;
        i_top = l as isize - 1;
    }
    Ok(total)
}

/// The eigenvalues of the diagonal blocks of a quasi-triangular T (column-major with leading
/// dimension `ld`, its leading n×n part), in diagonal order: a 1×1 block `t_kk` gives
/// `t_kk`, a 2×2 block (`t_{k+1,k} ≠ 0`) the two eigenvalues of its DLANV2 standard form,
/// the one with positive imaginary part first.
pub(crate) fn quasi_triangular_eigenvalues(t: &[f64], ld: usize, n: usize) -> Vec<C64> {
    let ix = |i: usize, j: usize| i + j * ld;
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if k + 1 < n && t[ix(k + 1, k)] != 0.0 {
            let (e1, e2) = eig2(
                t[ix(k, k)],
                t[ix(k, k + 1)],
                t[ix(k + 1, k)],
                t[ix(k + 1, k + 1)],
            );
            out.push(e1);
            out.push(e2);
            k += 2;
        } else {
            out.push(C64::new(t[ix(k, k)], 0.0));
            k += 1;
        }
    }
    out
}
