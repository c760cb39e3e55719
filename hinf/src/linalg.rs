//! Dense linear-algebra helpers on top of nalgebra (no panics, explicit errors).

use crate::error::HinfError;
use nalgebra::{Complex, DMatrix, SymmetricEigen, SVD};

/// Complex scalar used throughout the crate.
pub type C64 = Complex<f64>;

/// Machine epsilon.
pub const EPS: f64 = f64::EPSILON;

/// Horizontal concatenation `[a b]` (row counts must agree).
pub fn hstack(blocks: &[&DMatrix<f64>]) -> Result<DMatrix<f64>, HinfError> {
    let rows = blocks.first().map(|b| b.nrows()).unwrap_or(0);
    let cols: usize = blocks.iter().map(|b| b.ncols()).sum();
    let mut out = DMatrix::zeros(rows, cols);
    let mut c = 0;
    for b in blocks {
        if b.nrows() != rows {
            return Err(HinfError::Dimension(format!(
                "hstack: {} rows vs {} rows",
                b.nrows(),
                rows
            )));
        }
        out.view_mut((0, c), (rows, b.ncols())).copy_from(b);
        c += b.ncols();
    }
    Ok(out)
}

/// Vertical concatenation `[a; b]` (column counts must agree).
pub fn vstack(blocks: &[&DMatrix<f64>]) -> Result<DMatrix<f64>, HinfError> {
    let cols = blocks.first().map(|b| b.ncols()).unwrap_or(0);
    let rows: usize = blocks.iter().map(|b| b.nrows()).sum();
    let mut out = DMatrix::zeros(rows, cols);
    let mut r = 0;
    for b in blocks {
        if b.ncols() != cols {
            return Err(HinfError::Dimension(format!(
                "vstack: {} cols vs {} cols",
                b.ncols(),
                cols
            )));
        }
        out.view_mut((r, 0), (b.nrows(), cols)).copy_from(b);
        r += b.nrows();
    }
    Ok(out)
}

/// Block matrix from a row-major grid of blocks.
pub fn block(rows: &[&[&DMatrix<f64>]]) -> Result<DMatrix<f64>, HinfError> {
    let mut r = Vec::with_capacity(rows.len());
    for row in rows {
        r.push(hstack(row)?);
    }
    let refs: Vec<&DMatrix<f64>> = r.iter().collect();
    vstack(&refs)
}

/// Block-diagonal matrix.
pub fn blkdiag(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.nrows() + b.nrows(), a.ncols() + b.ncols());
    out.view_mut((0, 0), a.shape()).copy_from(a);
    out.view_mut((a.nrows(), a.ncols()), b.shape()).copy_from(b);
    out
}

/// Matrix 1-norm (max column sum).
pub fn norm1(a: &DMatrix<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Matrix 1-norm (max column sum of moduli) of a complex matrix.
pub fn norm1_c(a: &DMatrix<C64>) -> f64 {
    (0..a.ncols())
        .map(|j| a.column(j).iter().map(|x| x.norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Frobenius norm.
pub fn normf(a: &DMatrix<f64>) -> f64 {
    a.norm()
}

/// Inverse with a reciprocal-condition check (1-norm estimate from the explicit inverse).
///
/// Errors with [`HinfError::Singular`] (mentioning `what`) if the matrix is singular or
/// its reciprocal condition number is below `1e3 * eps`.
pub fn inv(a: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, HinfError> {
    if a.nrows() != a.ncols() {
        return Err(HinfError::Dimension(format!(
            "inverse of non-square {what}"
        )));
    }
    if a.nrows() == 0 {
        return Ok(a.clone());
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(HinfError::Singular(format!(
            "{what} has non-finite entries"
        )));
    }
    let lu = a.clone().lu();
    let ai = lu
        .try_inverse()
        .ok_or_else(|| HinfError::Singular(format!("{what} is exactly singular")))?;
    let rc = 1.0 / (norm1(a) * norm1(&ai));
    if !rc.is_finite() || rc < 1e3 * EPS {
        return Err(HinfError::Singular(format!(
            "{what} is numerically singular (rcond ~ {rc:.2e})"
        )));
    }
    Ok(ai)
}

/// Inverse of a square matrix after two-sided diagonal (Jacobi) equilibration:
/// `A⁻¹ = S (S A S)⁻¹ S` with `S = diag(1/sqrt(max(|a_ii|, row max)))`, so that the
/// singularity test is made on the equilibrated matrix. Used for the indefinite
/// `R = D'D − diag(γ²I, 0)` matrices whose blocks differ by γ² in scale.
pub fn inv_equilibrated(a: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, HinfError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(HinfError::Dimension(format!(
            "inverse of non-square {what}"
        )));
    }
    let s: Vec<f64> = (0..n)
        .map(|i| {
            let m = a.row(i).iter().fold(0.0f64, |acc, x| acc.max(x.abs()));
            if m > 0.0 {
                1.0 / m.sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let sa = DMatrix::from_fn(n, n, |i, j| s[i] * a[(i, j)] * s[j]);
    let si = inv(&sa, what)?;
    Ok(DMatrix::from_fn(n, n, |i, j| s[i] * si[(i, j)] * s[j]))
}

/// Reciprocal condition number estimate in the 1-norm (0 if singular).
pub fn rcond(a: &DMatrix<f64>) -> f64 {
    if a.nrows() == 0 {
        return 1.0;
    }
    match a.clone().lu().try_inverse() {
        Some(ai) => {
            let r = 1.0 / (norm1(a) * norm1(&ai));
            if r.is_finite() {
                r
            } else {
                0.0
            }
        }
        None => 0.0,
    }
}

/// Solve `a x = b` (LU with partial pivoting) with singularity check.
pub fn solve(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>, HinfError> {
    let ai = inv(a, what)?;
    Ok(ai * b)
}

/// Singular value decomposition with an iteration cap: returns (U, s, V^T) thin, s descending.
/// Thin SVD factors `(U, singular values, V^T)`.
pub type SvdFactors = (DMatrix<f64>, Vec<f64>, DMatrix<f64>);

/// Thin SVD `m = U diag(s) V^T` (s descending), iteration-capped.
pub fn svd(m: &DMatrix<f64>) -> Result<SvdFactors, HinfError> {
    let (r, c) = m.shape();
    let k = r.min(c);
    if k == 0 {
        return Ok((DMatrix::zeros(r, 0), vec![], DMatrix::zeros(0, c)));
    }
    let s = SVD::try_new(m.clone(), true, true, EPS, 10_000)
        .ok_or_else(|| HinfError::NoConvergence("SVD".into()))?;
    let u =
        s.u.ok_or_else(|| HinfError::NoConvergence("SVD (U)".into()))?;
    let vt = s
        .v_t
        .ok_or_else(|| HinfError::NoConvergence("SVD (V)".into()))?;
    Ok((u, s.singular_values.iter().copied().collect(), vt))
}

/// Singular values (descending); empty matrix gives an empty vector.
pub fn singular_values(m: &DMatrix<f64>) -> Result<Vec<f64>, HinfError> {
    let (r, c) = m.shape();
    if r.min(c) == 0 {
        return Ok(vec![]);
    }
    let s = SVD::try_new(m.clone(), false, false, EPS, 10_000)
        .ok_or_else(|| HinfError::NoConvergence("SVD".into()))?;
    let mut v: Vec<f64> = s.singular_values.iter().copied().collect();
    v.sort_by(|a, b| b.partial_cmp(a).unwrap_or(std::cmp::Ordering::Equal));
    Ok(v)
}

/// Largest singular value (0 for empty).
pub fn sigma_max(m: &DMatrix<f64>) -> Result<f64, HinfError> {
    Ok(singular_values(m)?.first().copied().unwrap_or(0.0))
}

/// Largest singular value of a complex matrix (0 for empty).
pub fn sigma_max_c(m: &DMatrix<C64>) -> Result<f64, HinfError> {
    let (r, c) = m.shape();
    if r.min(c) == 0 {
        return Ok(0.0);
    }
    let s = SVD::try_new(m.clone(), false, false, EPS, 10_000)
        .ok_or_else(|| HinfError::NoConvergence("complex SVD".into()))?;
    Ok(s.singular_values.iter().copied().fold(0.0, f64::max))
}

/// Numerical rank with relative tolerance `rtol * sigma_max`.
pub fn rank(m: &DMatrix<f64>, rtol: f64) -> Result<usize, HinfError> {
    let s = singular_values(m)?;
    let smax = s.first().copied().unwrap_or(0.0);
    Ok(s.iter()
        .filter(|&&x| x > rtol * smax.max(f64::MIN_POSITIVE))
        .count())
}

/// Symmetric eigendecomposition (values ascending, vectors as columns).
pub fn sym_eig(m: &DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>), HinfError> {
    let n = m.nrows();
    if n == 0 {
        return Ok((vec![], DMatrix::zeros(0, 0)));
    }
    let s = (m + m.transpose()) * 0.5;
    let e = SymmetricEigen::try_new(s, EPS, 10_000)
        .ok_or_else(|| HinfError::NoConvergence("symmetric eigenvalue problem".into()))?;
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| {
        e.eigenvalues[a]
            .partial_cmp(&e.eigenvalues[b])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let vals = idx.iter().map(|&i| e.eigenvalues[i]).collect();
    let mut vecs = DMatrix::zeros(n, n);
    for (j, &i) in idx.iter().enumerate() {
        vecs.set_column(j, &e.eigenvectors.column(i));
    }
    Ok((vals, vecs))
}

/// Orthonormal basis of the orthogonal complement of the range of the orthonormal columns `u`.
pub fn orth_complement(u: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let p = u.nrows();
    let k = u.ncols();
    if k >= p {
        return Ok(DMatrix::zeros(p, 0));
    }
    let proj = DMatrix::identity(p, p) - u * u.transpose();
    // eigenvalues are ~0 (k of them) and ~1 (p-k of them); take the largest p-k.
    let (_, vecs) = sym_eig(&proj)?;
    Ok(vecs.columns(k, p - k).into_owned())
}

/// Eigenvalues of a general real square matrix.
///
/// Method: Parlett–Reinsch balancing (nalgebra), Householder reduction to upper
/// Hessenberg form (nalgebra), then the Francis implicit double-shift QR iteration
/// with exceptional shifts (EISPACK `hqr`, Wilkinson & Reinsch 1971, Handbook for
/// Automatic Computation II). Errors with [`HinfError::NoConvergence`] after 60
/// iterations on one eigenvalue instead of looping forever.
pub fn eigvals(a: &DMatrix<f64>) -> Result<Vec<C64>, HinfError> {
    let n = a.nrows();
    if n != a.ncols() {
        return Err(HinfError::Dimension(
            "eigvals of a non-square matrix".into(),
        ));
    }
    if n == 0 {
        return Ok(vec![]);
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(HinfError::InvalidArgument(
            "eigvals: matrix has non-finite entries".into(),
        ));
    }
    if n == 1 {
        return Ok(vec![C64::new(a[(0, 0)], 0.0)]);
    }
    let mut m = a.clone();
    let _d = nalgebra::linalg::balancing::balance_parlett_reinsch(&mut m);
    let h = nalgebra::linalg::Hessenberg::new(m).unpack_h();
    hqr(h)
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
            if a[idx(l, l - 1)].abs() <= EPS * s {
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

/// Convert a real matrix to complex.
pub fn to_c(a: &DMatrix<f64>) -> DMatrix<C64> {
    a.map(|x| C64::new(x, 0.0))
}

/// Solve the complex system `a x = b` by LU; errors if singular.
pub fn solve_c(a: DMatrix<C64>, b: &DMatrix<C64>, what: &str) -> Result<DMatrix<C64>, HinfError> {
    let lu = a.lu();
    lu.solve(b)
        .ok_or_else(|| HinfError::Singular(format!("{what} is singular")))
}

/// Spectral radius ρ(A) = lim ‖A^k‖^{1/k} (Gelfand's formula), evaluated with k = 2^60 by
/// repeated squaring with a running log-scale, so that it is robust where an eigenvalue
/// iteration is not (large, non-normal closed loops). Relative accuracy about
/// ln(κ)/2^60 for an eigenvector condition κ. Reference: N. J. Higham, *Functions of
/// Matrices*, SIAM 2008, §B.
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64, HinfError> {
    let mut m = a.clone();
    let mut log_scale = 0.0f64;
    let mut k = 1.0f64;
    for _ in 0..60 {
        let nrm = m.norm();
        if nrm == 0.0 {
            return Ok(0.0);
        }
        if !nrm.is_finite() {
            return Err(HinfError::InvalidArgument(
                "spectral radius: non-finite matrix".into(),
            ));
        }
        m /= nrm;
        log_scale += nrm.ln() / k;
        m = &m * &m;
        k *= 2.0;
    }
    let nrm = m.norm();
    let tail = if nrm > 0.0 {
        nrm.ln() / k
    } else {
        f64::NEG_INFINITY
    };
    Ok((log_scale + tail).exp())
}

/// Largest real part of the eigenvalues of A, from [`spectral_radius`] of e^{Aτ}
/// (max Re λ = ln ρ(e^{Aτ}) / τ), τ = 1/‖A‖.
pub fn spectral_abscissa(a: &DMatrix<f64>) -> Result<f64, HinfError> {
    let tau = 1.0 / a.norm().max(1e-300);
    let e = (a * tau).exp();
    Ok(spectral_radius(&e)?.ln() / tau)
}

#[cfg(test)]
pub(crate) mod tests_support {
    pub(crate) fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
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
    fn eig_of_companion_and_random() {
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
        e.sort_by(|x, y| {
            x.re.partial_cmp(&y.re)
                .unwrap()
                .then(x.im.partial_cmp(&y.im).unwrap())
        });
        assert!((e[0].re + 2.0).abs() < 1e-10);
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
                let mc = to_c(&m) - DMatrix::<C64>::identity(n, n) * *z;
                let s = SVD::new(mc, false, false);
                let smin = s
                    .singular_values
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min);
                assert!(smin < 1e-8 * n as f64, "smin {smin}");
            }
        }
    }
}
