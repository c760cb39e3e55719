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
        let zero = C64::new(0.0, 0.0);
        let singular = || HinfError::Singular("xI - A (x is a pole) is singular".into());
        // M = xI − H (upper Hessenberg) and X = B̃, stored by rows with the real and
        // imaginary parts apart, so that the row operations and the back substitution run
        // along contiguous memory and vectorize; every entry gets the operations of the
        // complex arithmetic (a·b = (ar br − ai bi, ar bi + ai br)), in the same order as
        // the textbook column-by-column loops. Entries below the subdiagonal are never read.
        let mut mr = vec![0.0f64; n * n];
        let mut mi = vec![0.0f64; n * n];
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                mr[i * n + j] = -self.h[(i, j)];
            }
            mr[i * n + i] += x.re;
            mi[i * n + i] += x.im;
        }
        let mut xr = vec![0.0f64; n * m];
        let mut xi = vec![0.0f64; n * m];
        for i in 0..n {
            for j in 0..m {
                xr[i * m + j] = self.b[(i, j)];
            }
        }
        // t ← t − l·v on rows stored apart
        fn axpy(tr: &mut [f64], ti: &mut [f64], vr: &[f64], vi: &[f64], l: C64) {
            for (((tr, ti), &vr), &vi) in tr.iter_mut().zip(ti.iter_mut()).zip(vr).zip(vi) {
                *tr -= l.re * vr - l.im * vi;
                *ti -= l.re * vi + l.im * vr;
            }
        }
        for k in 0..n - 1 {
            let (r0, r1) = (k * n, (k + 1) * n);
            let at = |v: &[f64], w: &[f64], q: usize| C64::new(v[q], w[q]);
            if at(&mr, &mi, r1 + k).norm_sqr() > at(&mr, &mi, r0 + k).norm_sqr() {
                for j in k..n {
                    mr.swap(r0 + j, r1 + j);
                    mi.swap(r0 + j, r1 + j);
                }
                for j in 0..m {
                    xr.swap(k * m + j, (k + 1) * m + j);
                    xi.swap(k * m + j, (k + 1) * m + j);
                }
            }
            let piv = at(&mr, &mi, r0 + k);
            let sub = at(&mr, &mi, r1 + k);
            if sub == zero {
                continue;
            }
            if piv == zero {
                return Err(singular());
            }
            let l = sub / piv;
            mr[r1 + k] = 0.0;
            mi[r1 + k] = 0.0;
            {
                let (tr, br) = mr.split_at_mut(r1);
                let (ti, bi) = mi.split_at_mut(r1);
                axpy(
                    &mut br[k + 1..n],
                    &mut bi[k + 1..n],
                    &tr[r0 + k + 1..r0 + n],
                    &ti[r0 + k + 1..r0 + n],
                    l,
                );
            }
            let (tr, br) = xr.split_at_mut((k + 1) * m);
            let (ti, bi) = xi.split_at_mut((k + 1) * m);
            axpy(
                &mut br[..m],
                &mut bi[..m],
                &tr[k * m..(k + 1) * m],
                &ti[k * m..(k + 1) * m],
                l,
            );
        }
        // back substitution, all columns at once
        let mut sr = vec![0.0f64; m];
        let mut si = vec![0.0f64; m];
        for i in (0..n).rev() {
            sr.copy_from_slice(&xr[i * m..(i + 1) * m]);
            si.copy_from_slice(&xi[i * m..(i + 1) * m]);
            for k in i + 1..n {
                let mik = C64::new(mr[i * n + k], mi[i * n + k]);
                axpy(
                    &mut sr,
                    &mut si,
                    &xr[k * m..(k + 1) * m],
                    &xi[k * m..(k + 1) * m],
                    mik,
                );
            }
            let piv = C64::new(mr[i * n + i], mi[i * n + i]);
            if piv == zero {
                return Err(singular());
            }
            for j in 0..m {
                let v = C64::new(sr[j], si[j]) / piv;
                xr[i * m + j] = v.re;
                xi[i * m + j] = v.im;
            }
        }
        for j in 0..m {
            for i in 0..p {
                let mut s = zero;
                for k in 0..n {
                    s += self.c[(i, k)] * C64::new(xr[k * m + j], xi[k * m + j]);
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
