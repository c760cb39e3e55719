//! Continuous ↔ discrete conversions.

use crate::error::HinfError;
use crate::linalg::inv;
use crate::ss::StateSpace;
use nalgebra::DMatrix;

/// Zero-order-hold discretisation with sample time `dt`.
///
/// # Method
/// `exp([A B; 0 0]·dt) = [Ad Bd; 0 I]` computed by nalgebra's scaling-and-squaring
/// Padé matrix exponential (Higham 2005); `Cd = C`, `Dd = D`.
///
/// # References
/// C. Van Loan, "Computing integrals involving the matrix exponential", IEEE TAC 23 (1978);
/// N. J. Higham, SIAM J. Matrix Anal. Appl. 26 (2005).
///
/// # Errors
/// [`HinfError::InvalidArgument`] if `sys` is discrete or `dt <= 0`.
pub fn c2d_zoh(sys: &StateSpace, dt: f64) -> Result<StateSpace, HinfError> {
    sys.validate()?;
    if sys.is_discrete() {
        return Err(HinfError::InvalidArgument(
            "c2d_zoh: system is already discrete".into(),
        ));
    }
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(HinfError::InvalidArgument(format!("c2d_zoh: dt = {dt}")));
    }
    let (n, m) = (sys.nstates(), sys.ninputs());
    let zero = DMatrix::zeros(m, n + m);
    let top = crate::linalg::hstack(&[&sys.a, &sys.b])?;
    let mm = crate::linalg::vstack(&[&top, &zero])? * dt;
    let e = mm.exp();
    let ad = e.view((0, 0), (n, n)).into_owned();
    let bd = e.view((0, n), (n, m)).into_owned();
    StateSpace::new(ad, bd, sys.c.clone(), sys.d.clone(), Some(dt))
}

/// A block upper triangular matrix `[[X1, X2], [0, X3]]` (X1 n×n, X2 n×m, X3 m×m) in faer.
#[derive(Clone)]
struct BlockUpper {
    x1: faer::Mat<f64>,
    x2: faer::Mat<f64>,
    x3: faer::Mat<f64>,
}

impl BlockUpper {
    fn mul(&self, y: &BlockUpper) -> BlockUpper {
        BlockUpper {
            x1: &self.x1 * &y.x1,
            x2: &self.x1 * &y.x2 + &self.x2 * &y.x3,
            x3: &self.x3 * &y.x3,
        }
    }

    /// `Σ c_k X_k + c_I I`.
    fn combine(terms: &[(f64, &BlockUpper)], c_identity: f64) -> BlockUpper {
        let (n, m) = (terms[0].1.x1.nrows(), terms[0].1.x3.nrows());
        let mut out = BlockUpper {
            x1: faer::Mat::<f64>::identity(n, n) * faer::scale(c_identity),
            x2: faer::Mat::<f64>::zeros(n, m),
            x3: faer::Mat::<f64>::identity(m, m) * faer::scale(c_identity),
        };
        for &(c, x) in terms {
            out.x1 += &x.x1 * faer::scale(c);
            out.x2 += &x.x2 * faer::scale(c);
            out.x3 += &x.x3 * faer::scale(c);
        }
        out
    }

    /// The 1-norm (largest column sum).
    fn norm1(&self) -> f64 {
        let col =
            |m: &faer::Mat<f64>, j: usize| (0..m.nrows()).map(|i| m.read(i, j).abs()).sum::<f64>();
        let left = (0..self.x1.ncols())
            .map(|j| col(&self.x1, j))
            .fold(0.0, f64::max);
        let right = (0..self.x3.ncols())
            .map(|j| col(&self.x2, j) + col(&self.x3, j))
            .fold(0.0, f64::max);
        left.max(right)
    }

    /// `P⁻¹ Q` for this P by the LU factorizations of its diagonal blocks (partial pivoting):
    /// `Z3 = P3⁻¹ Q3`, `Z1 = P1⁻¹ Q1`, `Z2 = P1⁻¹ (Q2 − P2 Z3)`.
    fn solve(&self, q: &BlockUpper) -> Result<BlockUpper, HinfError> {
        use faer::prelude::SpSolver;
        let finite = |m: &faer::Mat<f64>| {
            (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m.read(i, j).is_finite()))
        };
        let lu1 = self.x1.partial_piv_lu();
        let z3 = if self.x3.nrows() > 0 {
            self.x3.partial_piv_lu().solve(&q.x3)
        } else {
            q.x3.clone()
        };
        let z1 = lu1.solve(&q.x1);
        let z2 = lu1.solve(&(&q.x2 - &self.x2 * &z3));
        if !(finite(&z1) && finite(&z2) && finite(&z3)) {
            return Err(HinfError::Singular(
                "matrix exponential: the Padé denominator is singular".into(),
            ));
        }
        Ok(BlockUpper {
            x1: z1,
            x2: z2,
            x3: z3,
        })
    }
}

/// `(E11, E12, E22)` of [`expm_block_upper`].
pub type BlockExp = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

/// The exponential of a block upper triangular matrix,
/// `exp([[A11, A12], [0, A22]]) = [[E11, E12], [0, E22]]` (A11 n×n, A12 n×m, A22 m×m),
/// returned as `(E11, E12, E22)`.
///
/// # Purpose
/// The integrals of Van Loan (1978) — zero-order hold `exp([[A, B], [0, 0]]·dt)`, the noise
/// covariance of a sample `exp([[−A, B Bᵀ], [0, Aᵀ]]·dt)` — without the products of the zero
/// block: every power and the Padé solve stay block triangular, so a product costs the
/// four block products (`n³ + n²m + nm² + m³` multiply-adds instead of `(n + m)³`).
///
/// # Method
/// Scaling and squaring with the [13/13] Padé approximant (Higham 2005, Algorithm 2.3):
/// `s = max(0, ⌈log₂(‖A‖₁/θ₁₃)⌉)` with θ₁₃ = 5.371920351148152, `A ← A/2^s`, the
/// approximant `(V − U)⁻¹(V + U)` from A², A⁴, A⁶ (six products), then s squarings; the
/// products in faer, the solve by the LU factorizations of the two diagonal blocks.
///
/// # References
/// N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
/// SIAM J. Matrix Anal. Appl. 26 (2005) 1179–1193; C. Van Loan, "Computing integrals
/// involving the matrix exponential", IEEE TAC 23 (1978) 395–404.
///
/// # Errors
/// [`HinfError::Dimension`] if the blocks do not fit, [`HinfError::InvalidArgument`] for
/// non-finite entries, [`HinfError::Singular`] if the Padé denominator cannot be solved
/// (entries so large that the scaled exponential overflows).
pub fn expm_block_upper(
    a11: &DMatrix<f64>,
    a12: &DMatrix<f64>,
    a22: &DMatrix<f64>,
) -> Result<BlockExp, HinfError> {
    let (n, m) = (a11.nrows(), a22.nrows());
    if a11.ncols() != n || a22.ncols() != m || a12.shape() != (n, m) {
        return Err(HinfError::Dimension(format!(
            "expm_block_upper: blocks {}x{}, {}x{}, {}x{} do not form a square matrix",
            a11.nrows(),
            a11.ncols(),
            a12.nrows(),
            a12.ncols(),
            a22.nrows(),
            a22.ncols()
        )));
    }
    if [a11, a12, a22]
        .iter()
        .any(|b| b.iter().any(|x| !x.is_finite()))
    {
        return Err(HinfError::InvalidArgument(
            "expm_block_upper: non-finite entries".into(),
        ));
    }
    const B: [f64; 14] = [
        64764752532480000.0,
        32382376266240000.0,
        7771770303897600.0,
        1187353796428800.0,
        129060195264000.0,
        10559470521600.0,
        670442572800.0,
        33522128640.0,
        1323241920.0,
        40840800.0,
        960960.0,
        16380.0,
        182.0,
        1.0,
    ];
    const THETA13: f64 = 5.371920351148152;
    let mut a = BlockUpper {
        x1: crate::linalg::to_faer(a11),
        x2: crate::linalg::to_faer(a12),
        x3: crate::linalg::to_faer(a22),
    };
    let norm = a.norm1();
    let s = if norm > THETA13 {
        (norm / THETA13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    if s > 0 {
        let f = 0.5f64.powi(s);
        a = BlockUpper::combine(&[(f, &a)], 0.0);
    }
    let a2 = a.mul(&a);
    let a4 = a2.mul(&a2);
    let a6 = a2.mul(&a4);
    let u_in = BlockUpper::combine(&[(B[13], &a6), (B[11], &a4), (B[9], &a2)], 0.0);
    let u = a.mul(&BlockUpper::combine(
        &[(1.0, &a6.mul(&u_in)), (B[7], &a6), (B[5], &a4), (B[3], &a2)],
        B[1],
    ));
    let v_in = BlockUpper::combine(&[(B[12], &a6), (B[10], &a4), (B[8], &a2)], 0.0);
    let v = BlockUpper::combine(
        &[(1.0, &a6.mul(&v_in)), (B[6], &a6), (B[4], &a4), (B[2], &a2)],
        B[0],
    );
    let p = BlockUpper::combine(&[(1.0, &v), (-1.0, &u)], 0.0);
    let q = BlockUpper::combine(&[(1.0, &v), (1.0, &u)], 0.0);
    let mut r = p.solve(&q)?;
    for _ in 0..s {
        r = r.mul(&r);
    }
    let back = |x: &faer::Mat<f64>| crate::linalg::from_faer(x.as_ref());
    Ok((back(&r.x1), back(&r.x2), back(&r.x3)))
}

/// Unit bilinear map discrete → continuous with `z = (1+s)/(1−s)`.
///
/// `Ac = (Ad+I)⁻¹(Ad−I)`, `Bc = √2 (Ad+I)⁻¹Bd`, `Cc = √2 Cd (Ad+I)⁻¹`,
/// `Dc = Dd − Cd (Ad+I)⁻¹ Bd`. Preserves stability (|z|<1 ↔ Re s<0) and the H∞ norm;
/// the frequency maps as `θ = 2·atan(ω_c)` (θ = ω·dt). The result is continuous (dt = None).
///
/// # Errors
/// [`HinfError::Singular`] if Ad has an eigenvalue at −1.
pub fn unit_bilinear_d2c(sys: &StateSpace) -> Result<StateSpace, HinfError> {
    sys.validate()?;
    let n = sys.nstates();
    let id = DMatrix::<f64>::identity(n, n);
    let m = inv(&(&sys.a + &id), "Ad + I (pole at z = -1)")?;
    let s2 = std::f64::consts::SQRT_2;
    StateSpace::new(
        &m * (&sys.a - &id),
        &m * &sys.b * s2,
        &sys.c * &m * s2,
        &sys.d - &sys.c * &m * &sys.b,
        None,
    )
}

/// Unit bilinear map continuous → discrete with `z = (1+s)/(1−s)` (inverse of
/// [`unit_bilinear_d2c`]); the result is labelled with sample time `dt`.
///
/// `Ad = (I−Ac)⁻¹(I+Ac)`, `Bd = √2 (I−Ac)⁻¹Bc`, `Cd = √2 Cc (I−Ac)⁻¹`,
/// `Dd = Dc + Cc (I−Ac)⁻¹ Bc`.
///
/// # Errors
/// [`HinfError::Singular`] if Ac has an eigenvalue at s = 1.
pub fn unit_bilinear_c2d(sys: &StateSpace, dt: f64) -> Result<StateSpace, HinfError> {
    sys.validate()?;
    let n = sys.nstates();
    let id = DMatrix::<f64>::identity(n, n);
    let m = inv(&(&id - &sys.a), "I - Ac (pole at s = 1)")?;
    let s2 = std::f64::consts::SQRT_2;
    StateSpace::new(
        &m * (&id + &sys.a),
        &m * &sys.b * s2,
        &sys.c * &m * s2,
        &sys.d + &sys.c * &m * &sys.b,
        Some(dt),
    )
}

/// Tustin (bilinear) discretisation `s = (2/dt)(z−1)/(z+1)`.
pub fn c2d_tustin(sys: &StateSpace, dt: f64) -> Result<StateSpace, HinfError> {
    sys.validate()?;
    if sys.is_discrete() || !(dt > 0.0 && dt.is_finite()) {
        return Err(HinfError::InvalidArgument(
            "c2d_tustin needs a continuous system and dt > 0".into(),
        ));
    }
    let al = 2.0 / dt;
    let sa = al.sqrt();
    let w = StateSpace::new(&sys.a / al, &sys.b / sa, &sys.c / sa, sys.d.clone(), None)?;
    unit_bilinear_c2d(&w, dt)
}

/// Inverse Tustin `z = (1 + s dt/2)/(1 − s dt/2)` of a discrete system.
pub fn d2c_tustin(sys: &StateSpace) -> Result<StateSpace, HinfError> {
    let dt = sys
        .dt
        .ok_or_else(|| HinfError::InvalidArgument("d2c_tustin needs a discrete system".into()))?;
    let w = unit_bilinear_d2c(sys)?;
    let al = 2.0 / dt;
    let sa = al.sqrt();
    StateSpace::new(&w.a * al, &w.b * sa, &w.c * sa, w.d, None)
}

/// Bilinear (Tustin) transform in the direction implied by the system:
/// continuous → discrete with sample time `dt` (required), discrete → continuous
/// (`dt` ignored, the system's own sample time is used).
pub fn bilinear(sys: &StateSpace, dt: Option<f64>) -> Result<StateSpace, HinfError> {
    if sys.is_discrete() {
        d2c_tustin(sys)
    } else {
        let dt = dt
            .ok_or_else(|| HinfError::InvalidArgument("bilinear: dt is required for c2d".into()))?;
        c2d_tustin(sys, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::C64;

    #[test]
    fn expm_block_upper_is_the_exponential_of_the_whole_matrix() {
        let mut seed = 5u64;
        let mut r = || crate::linalg::tests_support::lcg(&mut seed);
        // (n, m, scale): small and large norms (no scaling, many squarings), empty blocks
        for (n, m, scale) in [
            (1, 1, 0.1),
            (5, 2, 1.0),
            (30, 30, 3.0),
            (40, 4, 60.0),
            (6, 0, 2.0),
            (0, 3, 1.0),
        ] {
            let a11 = DMatrix::from_fn(n, n, |_, _| r() * scale);
            let a12 = DMatrix::from_fn(n, m, |_, _| r() * scale);
            let a22 = DMatrix::from_fn(m, m, |_, _| r() * scale);
            let mut full = DMatrix::zeros(n + m, n + m);
            full.view_mut((0, 0), (n, n)).copy_from(&a11);
            full.view_mut((0, n), (n, m)).copy_from(&a12);
            full.view_mut((n, n), (m, m)).copy_from(&a22);
            let want = full.exp();
            let (e11, e12, e22) = expm_block_upper(&a11, &a12, &a22).unwrap();
            let mut got = DMatrix::zeros(n + m, n + m);
            got.view_mut((0, 0), (n, n)).copy_from(&e11);
            got.view_mut((0, n), (n, m)).copy_from(&e12);
            got.view_mut((n, n), (m, m)).copy_from(&e22);
            let d = (&got - &want).norm() / want.norm().max(1e-300);
            assert!(d < 1e-12, "n={n} m={m} scale={scale}: {d:e}");
        }
        // exp(0) = I and exp of a diagonal block
        let (e11, e12, e22) = expm_block_upper(
            &DMatrix::zeros(2, 2),
            &DMatrix::zeros(2, 1),
            &DMatrix::zeros(1, 1),
        )
        .unwrap();
        assert!((e11 - DMatrix::identity(2, 2)).norm() < 1e-15);
        assert_eq!(e12, DMatrix::zeros(2, 1));
        assert!((e22 - DMatrix::identity(1, 1)).norm() < 1e-15);
        assert!(matches!(
            expm_block_upper(
                &DMatrix::zeros(2, 2),
                &DMatrix::zeros(3, 1),
                &DMatrix::zeros(1, 1)
            ),
            Err(HinfError::Dimension(_))
        ));
        let mut bad = DMatrix::zeros(2, 2);
        bad[(0, 1)] = f64::NAN;
        assert!(matches!(
            expm_block_upper(&bad, &DMatrix::zeros(2, 1), &DMatrix::zeros(1, 1)),
            Err(HinfError::InvalidArgument(_))
        ));
    }

    fn sys2() -> StateSpace {
        StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.4]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.5]),
            DMatrix::from_element(1, 1, 0.1),
            None,
        )
        .unwrap()
    }

    #[test]
    fn zoh_scalar() {
        let s = StateSpace::new(
            DMatrix::from_element(1, 1, -2.0),
            DMatrix::from_element(1, 1, 3.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let d = c2d_zoh(&s, 0.1).unwrap();
        let ad = (-0.2f64).exp();
        assert!((d.a[(0, 0)] - ad).abs() < 1e-15);
        assert!((d.b[(0, 0)] - 3.0 * (1.0 - ad) / 2.0).abs() < 1e-14);
        // dc gain preserved
        assert!((d.dcgain().unwrap()[(0, 0)] - 1.5).abs() < 1e-13);
    }

    #[test]
    fn tustin_roundtrip_and_frequency_map() {
        let s = sys2();
        let dt = 0.05;
        let d = c2d_tustin(&s, dt).unwrap();
        let back = d2c_tustin(&d).unwrap();
        let x = C64::new(0.2, 1.3);
        assert!((s.eval(x).unwrap()[(0, 0)] - back.eval(x).unwrap()[(0, 0)]).norm() < 1e-12);
        // G_d(e^{jθ}) = G_c(j (2/dt) tan(θ/2))
        let th = 0.7;
        let gd = d.eval(C64::new(0.0, th).exp()).unwrap()[(0, 0)];
        let gc = s.freqresp(2.0 / dt * (th / 2.0).tan()).unwrap()[(0, 0)];
        assert!((gd - gc).norm() < 1e-12);
        let u = unit_bilinear_d2c(&d).unwrap();
        let dd = unit_bilinear_c2d(&u, dt).unwrap();
        assert!((dd.a - d.a).norm() < 1e-12);
    }
}
