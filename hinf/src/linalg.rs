//! Dense linear-algebra helpers on top of nalgebra (no panics, explicit errors).

use crate::error::HinfError;
use nalgebra::{Complex, DMatrix, SymmetricEigen, SVD};

/// Complex scalar used throughout the crate.
pub type C64 = Complex<f64>;

/// Machine epsilon.
pub const EPS: f64 = f64::EPSILON;

/// A copy of `m` as a faer matrix (faer's products and LU are the faster ones from
/// n ≈ 50: README, "Building blocks").
pub fn to_faer(m: &DMatrix<f64>) -> faer::Mat<f64> {
    faer::Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// A copy of a faer matrix as a nalgebra matrix.
pub fn from_faer(m: faer::MatRef<'_, f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m.read(i, j))
}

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

/// Spectral radius and abscissa: [`crate::decomp::spectral_radius`] and
/// [`crate::decomp::spectral_abscissa`], also reachable here.
pub use crate::decomp::{spectral_abscissa, spectral_radius};

#[cfg(test)]
pub(crate) mod tests_support {
    pub(crate) fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
}
