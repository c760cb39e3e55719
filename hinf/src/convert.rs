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
