//! Time integration of a generic LTI system `ẋ = A x + B u` with the input held constant
//! over a step (zero-order hold). Both steppers allocate only in `new`.

use nalgebra::{DMatrix, DVector};

use crate::error::ModelError;

pub mod kernel;
use kernel::Fused;

fn check_step(name: &'static str, h: f64) -> Result<(), ModelError> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(ModelError::InvalidStepSize { name, value: h })
    }
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), ModelError> {
    if expected == found {
        Ok(())
    } else {
        Err(ModelError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

fn check_ab(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<(), ModelError> {
    check_len("a.ncols", a.nrows(), a.ncols())?;
    check_len("b.nrows", a.nrows(), b.nrows())?;
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return Err(ModelError::Numerical("non-finite entry in A or B".into()));
    }
    Ok(())
}

/// Exact zero-order-hold discretization: `x_{k+1} = Φ x_k + Γ u_k` with `Φ = e^{Ah}`,
/// `Γ = ∫₀ʰ e^{As} ds B`, both read off the exponential of the augmented matrix
/// `[[A, B], [0, 0]]·h` (nalgebra's `DMatrix::exp`, Padé approximation with scaling and
/// squaring).
///
/// For the fused step [`ZohDiscretization::step_with_outputs`] it also keeps
/// `M = [[Φ, Γ], [C Φ, C Γ + D]]` for output rows `(C, D)` given to
/// [`ZohDiscretization::with_outputs`], so that one step (state and those outputs at the end of
/// the step) is one matrix–vector product `[x⁺; y⁺] = M [x; u]`.
#[derive(Debug, Clone, PartialEq)]
pub struct ZohDiscretization {
    phi: DMatrix<f64>,
    gamma: DMatrix<f64>,
    h: f64,
    fused: Fused,
    n_out: usize,
}

impl ZohDiscretization {
    /// Discretizes `(a, b)` for the step `h` [s].
    pub fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> Result<Self, ModelError> {
        Self::with_outputs(
            a,
            b,
            &DMatrix::zeros(0, a.nrows()),
            &DMatrix::zeros(0, b.ncols()),
            h,
        )
    }

    /// Discretizes `(a, b)` for the step `h` [s] and prepares the fused step for the outputs
    /// `y = c x + d u` (`c`: p × n, `d`: p × m).
    pub fn with_outputs(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        c: &DMatrix<f64>,
        d: &DMatrix<f64>,
        h: f64,
    ) -> Result<Self, ModelError> {
        check_step("h", h)?;
        check_ab(a, b)?;
        let n = a.nrows();
        let m = b.ncols();
        let p = c.nrows();
        check_len("c.ncols", n, c.ncols())?;
        check_len("d.nrows", p, d.nrows())?;
        check_len("d.ncols", m, d.ncols())?;
        if c.iter().chain(d.iter()).any(|v| !v.is_finite()) {
            return Err(ModelError::Numerical("non-finite entry in C or D".into()));
        }
        let mut aug = DMatrix::zeros(n + m, n + m);
        aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
        aug.view_mut((0, n), (n, m)).copy_from(&(b * h));
        let e = aug.exp();
        if e.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::Numerical(
                "matrix exponential is not finite".into(),
            ));
        }
        let phi = e.view((0, 0), (n, n)).into_owned();
        let gamma = e.view((0, n), (n, m)).into_owned();
        // [[Φ, Γ], [C Φ, C Γ + D]]
        let top = e.view((0, 0), (n, n + m)).into_owned();
        let mut bottom = c * &top;
        {
            let mut bd = bottom.view_mut((0, n), (p, m));
            bd += d;
        }
        let fused = Fused::new(
            n + p,
            n + m,
            |i, j| {
                if i < n {
                    top[(i, j)]
                } else {
                    bottom[(i - n, j)]
                }
            },
            |_| n + p,
        );
        Ok(ZohDiscretization {
            phi,
            gamma,
            h,
            fused,
            n_out: p,
        })
    }

    /// `Φ = e^{Ah}` (n × n).
    pub fn phi(&self) -> &DMatrix<f64> {
        &self.phi
    }
    /// `Γ = ∫₀ʰ e^{As} ds B` (n × m).
    pub fn gamma(&self) -> &DMatrix<f64> {
        &self.gamma
    }
    /// The step `h` [s].
    pub fn h(&self) -> f64 {
        self.h
    }
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.phi.nrows()
    }

    /// One step: `x ← Φ x + Γ u`. `scratch` must have the length of `x`; no allocation.
    pub fn step(
        &self,
        x: &mut DVector<f64>,
        u: &DVector<f64>,
        scratch: &mut DVector<f64>,
    ) -> Result<(), ModelError> {
        check_len("x", self.phi.nrows(), x.len())?;
        check_len("u", self.gamma.ncols(), u.len())?;
        check_len("scratch", self.phi.nrows(), scratch.len())?;
        scratch.gemv(1.0, &self.phi, x, 0.0);
        scratch.gemv(1.0, &self.gamma, u, 1.0);
        x.copy_from(scratch);
        Ok(())
    }

    /// Length of the `work` buffer of [`ZohDiscretization::step_with_outputs`].
    pub fn work_len(&self) -> usize {
        self.fused.cols() + self.fused.rows()
    }

    /// One fused step: `x ← Φ x + Γ u` and `out ← C x + D u` at the new state (the output
    /// rows given to [`ZohDiscretization::with_outputs`]), as one product with
    /// `[[Φ, Γ], [C Φ, C Γ + D]]`. `work` must have [`ZohDiscretization::work_len`] entries;
    /// no allocation. Equal to [`ZohDiscretization::step`] followed by `C x + D u` up to
    /// round-off.
    pub fn step_with_outputs(
        &self,
        x: &mut [f64],
        u: &[f64],
        out: &mut [f64],
        work: &mut [f64],
    ) -> Result<(), ModelError> {
        let n = self.phi.nrows();
        let m = self.gamma.ncols();
        check_len("x", n, x.len())?;
        check_len("u", m, u.len())?;
        check_len("out", self.n_out, out.len())?;
        check_len("work", self.work_len(), work.len())?;
        let (w, y) = work.split_at_mut(self.fused.cols());
        // w = [x; u; 0 padding]
        let (wx, wu) = w.split_at_mut(n);
        wx.copy_from_slice(x);
        wu[..m].copy_from_slice(u);
        if !self.fused.apply(w, y) {
            return Err(ModelError::Numerical(
                "fused step: inconsistent sizes".into(),
            ));
        }
        let (yx, yo) = y.split_at(n);
        x.copy_from_slice(yx);
        out.copy_from_slice(yo);
        Ok(())
    }
}

/// Classical 4th-order Runge–Kutta for `ẋ = A x + B u` with u held over a step.
/// A communication step `dt` is split into `n = ⌊dt/h_int⌋` full steps of `h_int` plus one
/// remainder step (skipped when the remainder is below `1e-9·h_int`).
#[derive(Debug, Clone, PartialEq)]
pub struct Rk4 {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    h_int: f64,
    bu: DVector<f64>,
    k1: DVector<f64>,
    k2: DVector<f64>,
    k3: DVector<f64>,
    k4: DVector<f64>,
    xt: DVector<f64>,
}

impl Rk4 {
    /// Copies `(a, b)` and preallocates every buffer; `h_int` [s] is the internal step.
    pub fn new(a: &DMatrix<f64>, b: &DMatrix<f64>, h_int: f64) -> Result<Self, ModelError> {
        check_step("h_int", h_int)?;
        check_ab(a, b)?;
        let n = a.nrows();
        Ok(Rk4 {
            a: a.clone(),
            b: b.clone(),
            h_int,
            bu: DVector::zeros(n),
            k1: DVector::zeros(n),
            k2: DVector::zeros(n),
            k3: DVector::zeros(n),
            k4: DVector::zeros(n),
            xt: DVector::zeros(n),
        })
    }

    /// The internal step [s].
    pub fn h_int(&self) -> f64 {
        self.h_int
    }

    /// Advances `x` over `dt` [s] (any length ≥ 0) with `u` constant; no allocation.
    pub fn step(
        &mut self,
        x: &mut DVector<f64>,
        u: &DVector<f64>,
        dt: f64,
    ) -> Result<(), ModelError> {
        check_len("x", self.a.nrows(), x.len())?;
        check_len("u", self.b.ncols(), u.len())?;
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(ModelError::InvalidStepSize {
                name: "dt",
                value: dt,
            });
        }
        self.bu.gemv(1.0, &self.b, u, 0.0);
        let ratio = dt / self.h_int;
        // Tolerate round-off: 2.9999999999 full steps count as 3.
        let n_full = (ratio + 1e-9).floor();
        let rem = dt - n_full * self.h_int;
        // n_full is finite and non-negative; the conversion saturates for absurd values.
        let n_full = n_full as u64;
        for _ in 0..n_full {
            self.rk4_step(x, self.h_int);
        }
        if rem > 1e-9 * self.h_int {
            self.rk4_step(x, rem);
        }
        Ok(())
    }

    fn rk4_step(&mut self, x: &mut DVector<f64>, h: f64) {
        // k1 = A x + Bu
        self.k1.copy_from(&self.bu);
        self.k1.gemv(1.0, &self.a, x, 1.0);
        // k2 = A (x + h/2 k1) + Bu
        self.xt.copy_from(x);
        self.xt.axpy(0.5 * h, &self.k1, 1.0);
        self.k2.copy_from(&self.bu);
        self.k2.gemv(1.0, &self.a, &self.xt, 1.0);
        // k3 = A (x + h/2 k2) + Bu
        self.xt.copy_from(x);
        self.xt.axpy(0.5 * h, &self.k2, 1.0);
        self.k3.copy_from(&self.bu);
        self.k3.gemv(1.0, &self.a, &self.xt, 1.0);
        // k4 = A (x + h k3) + Bu
        self.xt.copy_from(x);
        self.xt.axpy(h, &self.k3, 1.0);
        self.k4.copy_from(&self.bu);
        self.k4.gemv(1.0, &self.a, &self.xt, 1.0);
        // x += h/6 (k1 + 2 k2 + 2 k3 + k4)
        x.axpy(h / 6.0, &self.k1, 1.0);
        x.axpy(h / 3.0, &self.k2, 1.0);
        x.axpy(h / 3.0, &self.k3, 1.0);
        x.axpy(h / 6.0, &self.k4, 1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// exp of a harmonic oscillator block is a rotation: checks nalgebra's exp accuracy.
    #[test]
    fn exp_matches_closed_form_oscillator() {
        let w = 80.0; // rad/s, wheel-hop order
        let h = 0.001;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let z = ZohDiscretization::new(&a, &b, h).unwrap();
        let (s, c) = (w * h).sin_cos();
        let phi = DMatrix::from_row_slice(2, 2, &[c, s / w, -w * s, c]);
        let gamma = DMatrix::from_row_slice(2, 1, &[(1.0 - c) / (w * w), s / w]);
        let err = (z.phi() - &phi).amax();
        assert!(err < 1e-14, "{err}");
        assert!((z.gamma() - &gamma).amax() < 1e-16);
    }

    /// Large-norm exponential (scaling and squaring) against e^{λh} of a diagonalizable
    /// matrix with known eigenvectors.
    #[test]
    fn exp_matches_eigen_decomposition() {
        let t = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0]);
        let ti = t.clone().try_inverse().unwrap();
        let lam = [-300.0, -2.0, 0.5];
        let a = &t * DMatrix::from_diagonal(&DVector::from_row_slice(&lam)) * &ti;
        let b = DMatrix::zeros(3, 1);
        let h = 0.01;
        let z = ZohDiscretization::new(&a, &b, h).unwrap();
        let ex =
            &t * DMatrix::from_diagonal(&DVector::from_iterator(
                3,
                lam.iter().map(|l| (l * h).exp()),
            )) * &ti;
        assert!((z.phi() - &ex).amax() < 1e-13, "{}", (z.phi() - &ex).amax());
    }

    #[test]
    fn rk4_remainder_step_and_scalar_decay() {
        // ẋ = −x + u, u = 1, x0 = 0: x(t) = 1 − e^{−t}
        let a = DMatrix::from_element(1, 1, -1.0);
        let b = DMatrix::from_element(1, 1, 1.0);
        let mut rk = Rk4::new(&a, &b, 0.003).unwrap();
        let mut x = DVector::zeros(1);
        let u = DVector::from_element(1, 1.0);
        rk.step(&mut x, &u, 0.01).unwrap(); // 3 full steps + 0.001 remainder
        let exact = 1.0 - (-0.01f64).exp();
        assert!((x[0] - exact).abs() < 1e-14);
        rk.step(&mut x, &u, 0.0).unwrap();
        assert!((x[0] - exact).abs() < 1e-14);
        assert!(rk.step(&mut x, &u, -1.0).is_err());
        assert!(Rk4::new(&a, &b, 0.0).is_err());
        assert!(ZohDiscretization::new(&a, &b, f64::NAN).is_err());
    }

    #[test]
    fn fused_step_matches_step_and_outputs() {
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -40.0, -2.0, 5.0, 1.0, 0.0, -3.0]);
        let b = DMatrix::from_row_slice(3, 2, &[0.0, 1.0, 1.0, 0.0, 0.5, -1.0]);
        let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 2.0, -1.0, 3.0, 0.0]);
        let d = DMatrix::from_row_slice(2, 2, &[0.1, 0.0, 0.0, -0.2]);
        let z = ZohDiscretization::with_outputs(&a, &b, &c, &d, 0.01).unwrap();
        let mut x = DVector::from_row_slice(&[0.3, -0.1, 0.7]);
        let mut xf = x.as_slice().to_vec();
        let mut s = DVector::zeros(3);
        let mut work = vec![0.0; z.work_len()];
        let mut out = [0.0; 2];
        for k in 0..50 {
            let u = DVector::from_row_slice(&[(k as f64 * 0.3).sin(), 1.0]);
            z.step(&mut x, &u, &mut s).unwrap();
            z.step_with_outputs(&mut xf, u.as_slice(), &mut out, &mut work)
                .unwrap();
            let y = &c * &x + &d * &u;
            for i in 0..3 {
                assert!((x[i] - xf[i]).abs() < 1e-12 * (1.0 + x[i].abs()));
            }
            for i in 0..2 {
                assert!((y[i] - out[i]).abs() < 1e-12 * (1.0 + y[i].abs()));
            }
        }
        assert!(z
            .step_with_outputs(&mut xf, &[0.0], &mut out, &mut work)
            .is_err());
    }

    #[test]
    fn step_rejects_bad_sizes() {
        let a = DMatrix::from_element(2, 2, 0.0);
        let b = DMatrix::from_element(2, 1, 1.0);
        let z = ZohDiscretization::new(&a, &b, 0.1).unwrap();
        let mut x = DVector::zeros(3);
        let mut s = DVector::zeros(2);
        assert!(z.step(&mut x, &DVector::zeros(1), &mut s).is_err());
        let bad_b = DMatrix::from_element(3, 1, 1.0);
        assert!(ZohDiscretization::new(&a, &bad_b, 0.1).is_err());
    }
}
