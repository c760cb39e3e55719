//! Frequency responses at many points through a Hessenberg form.

use crate::error::HinfError;
use crate::linalg::C64;
use crate::ss::StateSpace;
use nalgebra::DMatrix;

/// A system prepared for evaluating its transfer matrix at many points.
///
/// # Purpose
/// Computes `G(x) = C (xI − A)⁻¹ B + D` for many complex `x` (x = jω continuous, e^{jωdt}
/// discrete) in O(n²·m) operations per point instead of the O(n³) of a dense LU.
///
/// # Method
/// Once: the orthogonal reduction `A = Q H Qᵀ` to upper Hessenberg form (Householder,
/// nalgebra's `Hessenberg`), `B̃ = QᵀB`, `C̃ = C Q`. Per point: Gaussian elimination of the
/// Hessenberg matrix `xI − H` with partial pivoting between the two candidate rows of
/// each column (n − 1 row operations), back substitution for the m columns of `B̃`, then
/// `C̃ X + D` (A. J. Laub, "Efficient multivariable frequency response computations",
/// IEEE TAC 26 (1981) 407–408; MATLAB's `freqresp` and SLICOT TB05AD use the same idea).
///
/// # Errors
/// [`HinfError::Singular`] from [`FreqResponse::eval`] if `x` is (numerically exactly) an
/// eigenvalue of A, or a non-finite result.
#[derive(Debug, Clone)]
pub struct FreqResponse {
    h: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    dt: Option<f64>,
}

impl FreqResponse {
    /// Reduces `sys` to Hessenberg form (O(n³), once).
    pub fn new(sys: &StateSpace) -> Result<Self, HinfError> {
        sys.validate()?;
        let n = sys.nstates();
        if n == 0 {
            return Ok(FreqResponse {
                h: sys.a.clone(),
                b: sys.b.clone(),
                c: sys.c.clone(),
                d: sys.d.clone(),
                dt: sys.dt,
            });
        }
        // exact zeros below the subdiagonal (the elimination relies on them)
        let (h, q) = crate::decomp::hessenberg(&sys.a, true);
        let q = q.unwrap_or_else(|| DMatrix::identity(n, n));
        Ok(FreqResponse {
            b: q.transpose() * &sys.b,
            c: &sys.c * &q,
            h,
            d: sys.d.clone(),
            dt: sys.dt,
        })
    }

    /// `G(x)` at the complex point `x`.
    pub fn eval(&self, x: C64) -> Result<DMatrix<C64>, HinfError> {
        let n = self.h.nrows();
        let m = self.b.ncols();
        let p = self.c.nrows();
        let mut g = self.d.map(|v| C64::new(v, 0.0));
        if n == 0 {
            return Ok(g);
        }
        // M = xI − H (upper Hessenberg), X = B̃, column-major work arrays
        let mut mm: Vec<C64> = self.h.iter().map(|v| C64::new(-v, 0.0)).collect();
        for i in 0..n {
            mm[i + i * n] += x;
        }
        let mut xs: Vec<C64> = self.b.iter().map(|v| C64::new(*v, 0.0)).collect();
        let at = |i: usize, j: usize| i + j * n;
        for k in 0..n - 1 {
            let (r0, r1) = (at(k, k), at(k + 1, k));
            if mm[r1].norm_sqr() > mm[r0].norm_sqr() {
                for j in k..n {
                    mm.swap(at(k, j), at(k + 1, j));
                }
                for j in 0..m {
                    xs.swap(at(k, j), at(k + 1, j));
                }
            }
            let piv = mm[at(k, k)];
            let sub = mm[at(k + 1, k)];
            if sub == C64::new(0.0, 0.0) {
                continue;
            }
            if piv == C64::new(0.0, 0.0) {
                return Err(HinfError::Singular(
                    "xI - A (x is a pole) is singular".into(),
                ));
            }
            let l = sub / piv;
            mm[at(k + 1, k)] = C64::new(0.0, 0.0);
            for j in k + 1..n {
                let v = mm[at(k, j)];
                mm[at(k + 1, j)] -= l * v;
            }
            for j in 0..m {
                let v = xs[at(k, j)];
                xs[at(k + 1, j)] -= l * v;
            }
        }
        // back substitution, column by column
        for j in 0..m {
            for i in (0..n).rev() {
                let mut s = xs[at(i, j)];
                for k in i + 1..n {
                    s -= mm[at(i, k)] * xs[at(k, j)];
                }
                let piv = mm[at(i, i)];
                if piv == C64::new(0.0, 0.0) {
                    return Err(HinfError::Singular(
                        "xI - A (x is a pole) is singular".into(),
                    ));
                }
                xs[at(i, j)] = s / piv;
            }
        }
        for j in 0..m {
            for i in 0..p {
                let mut s = C64::new(0.0, 0.0);
                for k in 0..n {
                    s += self.c[(i, k)] * xs[at(k, j)];
                }
                g[(i, j)] += s;
            }
        }
        if g.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
            return Err(HinfError::Singular(
                "xI - A (x is a pole) is numerically singular".into(),
            ));
        }
        Ok(g)
    }

    /// `G(jω)` (continuous) or `G(e^{jω dt})` (discrete), ω in rad/s.
    pub fn freqresp(&self, omega: f64) -> Result<DMatrix<C64>, HinfError> {
        let x = match self.dt {
            None => C64::new(0.0, omega),
            Some(t) => C64::new(0.0, omega * t).exp(),
        };
        self.eval(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize, m: usize, p: usize, dt: Option<f64>) -> StateSpace {
        // deterministic, non-normal, stable-ish test system
        let a = DMatrix::from_fn(n, n, |i, j| {
            let v = ((i * 31 + j * 17 + 3) % 23) as f64 / 23.0 - 0.5;
            if i == j {
                v - 2.0
            } else {
                v * 3.0
            }
        });
        let b = DMatrix::from_fn(n, m, |i, j| ((i * 7 + j * 11) % 13) as f64 - 6.0);
        let c = DMatrix::from_fn(p, n, |i, j| ((i * 5 + j * 3) % 7) as f64 * 1e3);
        let d = DMatrix::from_fn(p, m, |i, j| (i + 2 * j) as f64);
        StateSpace::new(a, b, c, d, dt).unwrap()
    }

    #[test]
    fn matches_dense_lu() {
        for (n, m, p) in [(1, 1, 1), (2, 3, 1), (17, 4, 5), (60, 2, 3)] {
            for dt in [None, Some(0.01)] {
                let s = sample(n, m, p, dt);
                let f = FreqResponse::new(&s).unwrap();
                for w in [0.0, 0.37, 3.0, 41.0, 1e4] {
                    let a = s.freqresp(w).unwrap();
                    let b = f.freqresp(w).unwrap();
                    let scale = a.iter().map(|z| z.norm()).fold(1e-300, f64::max);
                    let err = (a - b).iter().map(|z| z.norm()).fold(0.0, f64::max);
                    assert!(err <= 1e-11 * scale, "n {n} w {w}: {err:e} vs {scale:e}");
                }
            }
        }
    }

    #[test]
    fn pole_is_an_error() {
        let s = StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, 0.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let f = FreqResponse::new(&s).unwrap();
        assert!(f.freqresp(2.0).is_err());
        assert!(f.freqresp(1.0).is_ok());
    }

    #[test]
    fn no_states() {
        let s = StateSpace::gain(DMatrix::from_element(2, 2, 3.0), None);
        let f = FreqResponse::new(&s).unwrap();
        assert_eq!(f.freqresp(1.0).unwrap()[(1, 1)], C64::new(3.0, 0.0));
    }
}
