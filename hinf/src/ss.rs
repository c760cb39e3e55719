//! State-space systems and interconnections.

use crate::error::HinfError;
use crate::linalg::{self, blkdiag, block, hstack, inv, vstack, C64};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// A linear time-invariant system in state-space form
/// `dx = A x + B u, y = C x + D u`, continuous time if `dt` is `None`,
/// discrete time with sample time `dt` (seconds) otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateSpace {
    /// State matrix (n x n).
    pub a: DMatrix<f64>,
    /// Input matrix (n x m).
    pub b: DMatrix<f64>,
    /// Output matrix (p x n).
    pub c: DMatrix<f64>,
    /// Feedthrough matrix (p x m).
    pub d: DMatrix<f64>,
    /// Sample time in seconds for discrete-time systems, `None` for continuous time.
    pub dt: Option<f64>,
}

impl StateSpace {
    /// Build a system, checking that A is n x n, B is n x m, C is p x n, D is p x m,
    /// all entries are finite and `dt` (if given) is positive.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        dt: Option<f64>,
    ) -> Result<Self, HinfError> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(HinfError::Dimension(format!(
                "A must be square, got {}x{}",
                a.nrows(),
                a.ncols()
            )));
        }
        if b.nrows() != n {
            return Err(HinfError::Dimension(format!(
                "B has {} rows, A has {n}",
                b.nrows()
            )));
        }
        if c.ncols() != n {
            return Err(HinfError::Dimension(format!(
                "C has {} columns, A has {n}",
                c.ncols()
            )));
        }
        if d.nrows() != c.nrows() || d.ncols() != b.ncols() {
            return Err(HinfError::Dimension(format!(
                "D is {}x{}, expected {}x{}",
                d.nrows(),
                d.ncols(),
                c.nrows(),
                b.ncols()
            )));
        }
        if let Some(t) = dt {
            if !(t > 0.0 && t.is_finite()) {
                return Err(HinfError::InvalidArgument(format!(
                    "sample time must be positive, got {t}"
                )));
            }
        }
        if a.iter()
            .chain(b.iter())
            .chain(c.iter())
            .chain(d.iter())
            .any(|x| !x.is_finite())
        {
            return Err(HinfError::InvalidArgument(
                "state-space matrices contain non-finite entries".into(),
            ));
        }
        Ok(StateSpace { a, b, c, d, dt })
    }

    /// Re-check the invariants of [`StateSpace::new`] (the fields are public, so a system
    /// may have been built or modified by hand). Every routine of the crate taking a
    /// system calls this first, so inconsistent dimensions give
    /// [`HinfError::Dimension`] instead of a panic.
    pub fn validate(&self) -> Result<(), HinfError> {
        let n = self.a.nrows();
        let ok = self.a.ncols() == n
            && self.b.nrows() == n
            && self.c.ncols() == n
            && self.d.nrows() == self.c.nrows()
            && self.d.ncols() == self.b.ncols();
        if !ok {
            return Err(HinfError::Dimension(format!(
                "inconsistent system: A {}x{}, B {}x{}, C {}x{}, D {}x{}",
                self.a.nrows(),
                self.a.ncols(),
                self.b.nrows(),
                self.b.ncols(),
                self.c.nrows(),
                self.c.ncols(),
                self.d.nrows(),
                self.d.ncols()
            )));
        }
        if let Some(t) = self.dt {
            if !(t > 0.0 && t.is_finite()) {
                return Err(HinfError::InvalidArgument(format!(
                    "sample time must be positive, got {t}"
                )));
            }
        }
        Ok(())
    }

    /// Static gain `y = D u` (no states).
    pub fn gain(d: DMatrix<f64>, dt: Option<f64>) -> Self {
        let (p, m) = d.shape();
        StateSpace {
            a: DMatrix::zeros(0, 0),
            b: DMatrix::zeros(0, m),
            c: DMatrix::zeros(p, 0),
            d,
            dt,
        }
    }

    /// Number of states.
    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
    /// True for discrete-time systems.
    pub fn is_discrete(&self) -> bool {
        self.dt.is_some()
    }

    fn same_domain(&self, o: &StateSpace) -> Result<Option<f64>, HinfError> {
        self.validate()?;
        o.validate()?;
        match (self.dt, o.dt) {
            (None, None) => Ok(None),
            (Some(a), Some(b)) if (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) => Ok(Some(a)),
            _ => Err(HinfError::IncompatibleSystems(format!(
                "sample times differ: {:?} vs {:?}",
                self.dt, o.dt
            ))),
        }
    }

    /// Series connection `other * self` (the output of `self` drives `other`):
    /// y = G2 G1 u. State vector [x1; x2].
    ///
    /// # Errors
    /// [`HinfError::Dimension`] if `self.noutputs() != other.ninputs()`,
    /// [`HinfError::IncompatibleSystems`] if the sample times differ.
    pub fn series(&self, other: &StateSpace) -> Result<StateSpace, HinfError> {
        let dt = self.same_domain(other)?;
        if self.noutputs() != other.ninputs() {
            return Err(HinfError::Dimension(format!(
                "series: {} outputs feed {} inputs",
                self.noutputs(),
                other.ninputs()
            )));
        }
        let (n1, n2) = (self.nstates(), other.nstates());
        let z12 = DMatrix::zeros(n1, n2);
        let a = block(&[&[&self.a, &z12], &[&(&other.b * &self.c), &other.a]])?;
        let b = vstack(&[&self.b, &(&other.b * &self.d)])?;
        let c = hstack(&[&(&other.d * &self.c), &other.c])?;
        let d = &other.d * &self.d;
        StateSpace::new(a, b, c, d, dt)
    }

    /// Parallel connection y = G1 u + G2 u.
    ///
    /// # Errors
    /// [`HinfError::Dimension`] if the I/O sizes differ,
    /// [`HinfError::IncompatibleSystems`] if the sample times differ.
    pub fn parallel(&self, other: &StateSpace) -> Result<StateSpace, HinfError> {
        let dt = self.same_domain(other)?;
        if self.ninputs() != other.ninputs() || self.noutputs() != other.noutputs() {
            return Err(HinfError::Dimension("parallel: I/O sizes differ".into()));
        }
        let a = blkdiag(&self.a, &other.a);
        let b = vstack(&[&self.b, &other.b])?;
        let c = hstack(&[&self.c, &other.c])?;
        let d = &self.d + &other.d;
        StateSpace::new(a, b, c, d, dt)
    }

    /// Block-diagonal append: inputs [u1; u2], outputs [y1; y2].
    pub fn append(&self, other: &StateSpace) -> Result<StateSpace, HinfError> {
        let dt = self.same_domain(other)?;
        StateSpace::new(
            blkdiag(&self.a, &other.a),
            blkdiag(&self.b, &other.b),
            blkdiag(&self.c, &other.c),
            blkdiag(&self.d, &other.d),
            dt,
        )
    }

    /// Negative feedback `y = G1 (u - G2 y)`: closed loop from u to y with `self` in the
    /// forward path and `other` in the feedback path. Errors with [`HinfError::IllPosed`]
    /// if `I + D1 D2` is singular.
    pub fn feedback(&self, other: &StateSpace) -> Result<StateSpace, HinfError> {
        let dt = self.same_domain(other)?;
        let (p1, m1) = (self.noutputs(), self.ninputs());
        if other.ninputs() != p1 || other.noutputs() != m1 {
            return Err(HinfError::Dimension(
                "feedback: I/O sizes do not match".into(),
            ));
        }
        // y = C1 x1 + D1 (u - C2 x2 - D2 y)  => (I + D1 D2) y = C1 x1 - D1 C2 x2 + D1 u
        let e = DMatrix::identity(p1, p1) + &self.d * &other.d;
        let ei = inv(&e, "I + D1*D2 in feedback")
            .map_err(|e| HinfError::IllPosed(format!("feedback: {e}")))?;
        let cy = hstack(&[&(&ei * &self.c), &(-(&ei * &self.d * &other.c))])?;
        let dy = &ei * &self.d;
        // x1' = A1 x1 + B1 (u - C2 x2 - D2 y); x2' = A2 x2 + B2 y
        let (n1, n2) = (self.nstates(), other.nstates());
        let mut a = blkdiag(&self.a, &other.a);
        {
            let top = -(&self.b * &other.d) * &cy;
            let mut t = a.view_mut((0, 0), (n1, n1 + n2));
            t += &top;
            let mut t2 = a.view_mut((0, n1), (n1, n2));
            t2 -= &self.b * &other.c;
            let bot = &other.b * &cy;
            let mut t3 = a.view_mut((n1, 0), (n2, n1 + n2));
            t3 += &bot;
        }
        let b = vstack(&[&(&self.b - &self.b * &other.d * &dy), &(&other.b * &dy)])?;
        StateSpace::new(a, b, cy, dy, dt)
    }

    /// Lower linear fractional transformation `F_l(P, K)`.
    ///
    /// The last `ncon` inputs of `self` (P) are controls driven by K, the last
    /// `nmeas` outputs of P are measurements fed to K (python-control / MATLAB
    /// `lft` semantics). Handles D22 != 0 and DK != 0; fails with
    /// [`HinfError::IllPosed`] if `I - D22 DK` is singular.
    /// State vector of the result: [x_P; x_K].
    pub fn lft(&self, k: &StateSpace, nmeas: usize, ncon: usize) -> Result<StateSpace, HinfError> {
        let dt = self.same_domain(k)?;
        let p = self.noutputs();
        let m = self.ninputs();
        if nmeas > p || ncon > m {
            return Err(HinfError::Dimension(format!(
                "lft: nmeas={nmeas} > outputs={p} or ncon={ncon} > inputs={m}"
            )));
        }
        if k.ninputs() != nmeas || k.noutputs() != ncon {
            return Err(HinfError::Dimension(format!(
                "lft: controller is {}x{}, expected {ncon}x{nmeas}",
                k.noutputs(),
                k.ninputs()
            )));
        }
        let (p1, m1) = (p - nmeas, m - ncon);
        let n = self.nstates();
        let nk = k.nstates();
        let b1 = self.b.columns(0, m1).into_owned();
        let b2 = self.b.columns(m1, ncon).into_owned();
        let c1 = self.c.rows(0, p1).into_owned();
        let c2 = self.c.rows(p1, nmeas).into_owned();
        let d11 = self.d.view((0, 0), (p1, m1)).into_owned();
        let d12 = self.d.view((0, m1), (p1, ncon)).into_owned();
        let d21 = self.d.view((p1, 0), (nmeas, m1)).into_owned();
        let d22 = self.d.view((p1, m1), (nmeas, ncon)).into_owned();
        // u = Ck xk + Dk y ; y = C2 x + D21 w + D22 u
        // => (I - Dk D22) u = Ck xk + Dk C2 x + Dk D21 w
        let e = DMatrix::identity(ncon, ncon) - &k.d * &d22;
        let ei =
            inv(&e, "I - DK*D22 in lft").map_err(|e| HinfError::IllPosed(format!("lft: {e}")))?;
        // u = Ux [x; xk] + Uw w
        let ux = hstack(&[&(&ei * &k.d * &c2), &(&ei * &k.c)])?;
        let uw = &ei * &k.d * &d21;
        // y = C2 x + D21 w + D22 u = Yx [x;xk] + Yw w
        let c2e = hstack(&[&c2, &DMatrix::zeros(nmeas, nk)])?;
        let yx = &c2e + &d22 * &ux;
        let yw = &d21 + &d22 * &uw;
        let ae = blkdiag(&self.a, &k.a);
        let b2e = vstack(&[&b2, &DMatrix::zeros(nk, ncon)])?;
        let bke = vstack(&[&DMatrix::zeros(n, nmeas), &k.b])?;
        let a = &ae + &b2e * &ux + &bke * &yx;
        let b1e = vstack(&[&b1, &DMatrix::zeros(nk, m1)])?;
        let b = &b1e + &b2e * &uw + &bke * &yw;
        let c1e = hstack(&[&c1, &DMatrix::zeros(p1, nk)])?;
        let c = &c1e + &d12 * &ux;
        let d = &d11 + &d12 * &uw;
        StateSpace::new(a, b, c, d, dt)
    }

    /// Poles (eigenvalues of A), see [`crate::decomp::eigvals_robust`] (balanced complex Schur form).
    ///
    /// # Errors
    /// [`HinfError::NoConvergence`] if the QR iteration fails.
    pub fn poles(&self) -> Result<Vec<C64>, HinfError> {
        self.validate()?;
        crate::decomp::eigvals(&self.a)
    }

    /// Stability: continuous max Re(λ) < 0, discrete max |λ| < 1 (strict).
    pub fn is_stable(&self) -> Result<bool, HinfError> {
        let p = self.poles()?;
        Ok(match self.dt {
            None => p.iter().all(|z| z.re < 0.0),
            Some(_) => p.iter().all(|z| z.norm() < 1.0),
        })
    }

    /// Stability margin: continuous `max Re(λ)`, discrete `max |λ|` (−inf / 0 without states).
    pub fn stability_abscissa(&self) -> Result<f64, HinfError> {
        let p = self.poles()?;
        Ok(match self.dt {
            None => p.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max),
            Some(_) => p.iter().map(|z| z.norm()).fold(0.0, f64::max),
        })
    }

    /// Transfer matrix `G(x) = C (xI - A)^{-1} B + D` at the complex point `x`
    /// (x = s for continuous systems, x = z for discrete ones), by complex LU.
    ///
    /// # Errors
    /// [`HinfError::Singular`] if `x` is a pole.
    pub fn eval(&self, x: C64) -> Result<DMatrix<C64>, HinfError> {
        self.validate()?;
        let n = self.nstates();
        let d = linalg::to_c(&self.d);
        if n == 0 {
            return Ok(d);
        }
        let m = DMatrix::<C64>::identity(n, n) * x - linalg::to_c(&self.a);
        let sol = linalg::solve_c(m, &linalg::to_c(&self.b), "xI - A (x is a pole)")?;
        Ok(linalg::to_c(&self.c) * sol + d)
    }

    /// Frequency response at `omega` rad/s: `G(jω)` (continuous) or `G(e^{jω dt})` (discrete).
    pub fn freqresp(&self, omega: f64) -> Result<DMatrix<C64>, HinfError> {
        let x = match self.dt {
            None => C64::new(0.0, omega),
            Some(t) => C64::new(0.0, omega * t).exp(),
        };
        self.eval(x)
    }

    /// DC gain: `G(0)` continuous, `G(1)` discrete. Errors if there is a pole there.
    pub fn dcgain(&self) -> Result<DMatrix<f64>, HinfError> {
        let x = if self.dt.is_some() { 1.0 } else { 0.0 };
        let g = self.eval(C64::new(x, 0.0))?;
        Ok(g.map(|z| z.re))
    }

    /// Transposed (dual) system (A', C', B', D').
    pub fn transpose(&self) -> StateSpace {
        StateSpace {
            a: self.a.transpose(),
            b: self.c.transpose(),
            c: self.b.transpose(),
            d: self.d.transpose(),
            dt: self.dt,
        }
    }

    /// Select outputs `rows` and inputs `cols` (sub-system, same states).
    pub fn subsystem(&self, rows: &[usize], cols: &[usize]) -> Result<StateSpace, HinfError> {
        self.validate()?;
        if rows.iter().any(|&r| r >= self.noutputs()) || cols.iter().any(|&c| c >= self.ninputs()) {
            return Err(HinfError::Dimension("subsystem index out of range".into()));
        }
        let b = DMatrix::from_fn(self.nstates(), cols.len(), |i, j| self.b[(i, cols[j])]);
        let c = DMatrix::from_fn(rows.len(), self.nstates(), |i, j| self.c[(rows[i], j)]);
        let d = DMatrix::from_fn(rows.len(), cols.len(), |i, j| self.d[(rows[i], cols[j])]);
        StateSpace::new(self.a.clone(), b, c, d, self.dt)
    }

    /// Apply a state similarity x = T x̃ given T and T^{-1}.
    pub fn similarity(&self, t: &DMatrix<f64>, tinv: &DMatrix<f64>) -> StateSpace {
        StateSpace {
            a: tinv * &self.a * t,
            b: tinv * &self.b,
            c: &self.c * t,
            d: self.d.clone(),
            dt: self.dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_order(a: f64, b: f64, c: f64, d: f64) -> StateSpace {
        StateSpace::new(
            DMatrix::from_element(1, 1, a),
            DMatrix::from_element(1, 1, b),
            DMatrix::from_element(1, 1, c),
            DMatrix::from_element(1, 1, d),
            None,
        )
        .unwrap()
    }

    fn val(g: &StateSpace, s: f64) -> f64 {
        g.eval(C64::new(s, 0.0)).unwrap()[(0, 0)].re
    }

    #[test]
    fn dimension_errors() {
        let e = StateSpace::new(
            DMatrix::zeros(2, 2),
            DMatrix::zeros(3, 1),
            DMatrix::zeros(1, 2),
            DMatrix::zeros(1, 1),
            None,
        );
        assert!(matches!(e, Err(HinfError::Dimension(_))));
        let e = StateSpace::new(
            DMatrix::zeros(1, 1),
            DMatrix::zeros(1, 1),
            DMatrix::zeros(1, 1),
            DMatrix::zeros(1, 1),
            Some(-1.0),
        );
        assert!(matches!(e, Err(HinfError::InvalidArgument(_))));
    }

    #[test]
    fn series_parallel_feedback() {
        let g1 = first_order(-1.0, 1.0, 1.0, 0.0); // 1/(s+1)
        let g2 = first_order(-2.0, 1.0, 3.0, 0.5); // 3/(s+2)+0.5
        for s in [0.3, 1.7] {
            let s1 = val(&g1, s);
            let s2 = val(&g2, s);
            assert!((val(&g1.series(&g2).unwrap(), s) - s1 * s2).abs() < 1e-12);
            assert!((val(&g1.parallel(&g2).unwrap(), s) - (s1 + s2)).abs() < 1e-12);
            assert!((val(&g1.feedback(&g2).unwrap(), s) - s1 / (1.0 + s1 * s2)).abs() < 1e-12);
            assert!((val(&g2.feedback(&g1).unwrap(), s) - s2 / (1.0 + s1 * s2)).abs() < 1e-12);
        }
        // ill-posed feedback: D1 D2 = -1
        let k = StateSpace::gain(DMatrix::from_element(1, 1, -2.0), None);
        assert!(matches!(g2.feedback(&k), Err(HinfError::IllPosed(_))));
    }

    #[test]
    fn lft_against_hand_computation() {
        // Scalar P with transfer matrix [[P11,P12],[P21,P22]] as four separate first-order
        // systems in one realization; F_l = P11 + P12 K (1 - P22 K)^{-1} P21.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -3.0]);
        let b = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let c = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 1.0, -1.0]);
        let d = DMatrix::from_row_slice(2, 2, &[0.2, 0.3, 0.1, 0.4]);
        let p = StateSpace::new(a, b, c, d, None).unwrap();
        let k = first_order(-5.0, 2.0, 1.5, 0.7);
        let cl = p.lft(&k, 1, 1).unwrap();
        for s in [0.0, 0.5, 2.0] {
            let g = p.eval(C64::new(s, 0.0)).unwrap();
            let kv = val(&k, s);
            let expect =
                g[(0, 0)].re + g[(0, 1)].re * kv / (1.0 - g[(1, 1)].re * kv) * g[(1, 0)].re;
            assert!((val(&cl, s) - expect).abs() < 1e-12, "s={s}");
        }
        // I - D22 DK singular: D22 = 0.4, DK = 2.5
        let kbad = StateSpace::gain(DMatrix::from_element(1, 1, 2.5), None);
        assert!(matches!(p.lft(&kbad, 1, 1), Err(HinfError::IllPosed(_))));
    }

    #[test]
    fn stability_and_dcgain() {
        let g = first_order(-2.0, 1.0, 4.0, 1.0);
        assert!(g.is_stable().unwrap());
        assert!((g.dcgain().unwrap()[(0, 0)] - 3.0).abs() < 1e-14);
        let mut gd = g.clone();
        gd.dt = Some(0.1);
        gd.a[(0, 0)] = 0.5;
        assert!(gd.is_stable().unwrap());
        assert!((gd.dcgain().unwrap()[(0, 0)] - (1.0 + 4.0 / 0.5)).abs() < 1e-12);
        gd.a[(0, 0)] = -1.2;
        assert!(!gd.is_stable().unwrap());
    }
}
