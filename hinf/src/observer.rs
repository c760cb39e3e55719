//! Output-injection (observer) gains, for observer-form anti-windup of controllers.

use crate::convert::{unit_bilinear_c2d, unit_bilinear_d2c};
use crate::error::HinfError;
use crate::linalg::{self, sigma_max};
use crate::riccati::{care, CareOptions};
use crate::ss::StateSpace;
use nalgebra::DMatrix;

/// An output-injection gain L that makes `A − L C` stable.
///
/// # Purpose
/// For a controller `K = (A, B, C, D)` whose output `v = C x + D y` passes through a
/// saturation `u = sat(v)`, the observer-form anti-windup
/// `x⁺ = A x + B y + L (u − v)` (discrete; `ẋ = …` continuous) leaves the controller
/// unchanged while `u = v`, and under saturation runs its state with `A − L C`, driven by
/// the applied command: an open-loop unstable controller then no longer winds up.
///
/// # Arguments
/// * `sys` – the controller (only A, C and dt are used); continuous or discrete.
/// * `q` – state weight relative to the output weight (> 0). Small q moves mainly the
///   unstable poles (to their mirror images); larger q makes `A − L C` faster.
///
/// # Method
/// Continuous: `L = P Cᵀ/r`, P the stabilizing solution of the filter Riccati equation
/// `A P + P Aᵀ − P Cᵀ C P / r + q r_x I = 0` with `r = σ̄(C)²` and `r_x = 1` (so that the
/// equation is scale-free in the output units), solved by [`care`] on the dual data.
/// Discrete: the pair (A, C) is mapped by the unit bilinear transform (`unit_bilinear_d2c`),
/// the continuous gain `L_c` computed there, and the system `(A_c, L_c, C_c, 0)` mapped
/// back: `(A, B_d, C, D_d)`, whose unity negative feedback has state matrix
/// `A − B_d (I + D_d)⁻¹ C`; so `L = B_d (I + D_d)⁻¹`, stable because the bilinear map takes
/// the Hurwitz `A_c − L_c C_c` to a Schur matrix. The result is checked: the spectral
/// abscissa / radius of `A − L C` must be < 0 / < 1.
///
/// # References
/// K. J. Åström, L. Rundqwist, "Integrator windup and how to avoid it", ACC 1989;
/// M. V. Kothare, P. J. Campo, M. Morari, C. N. Nett, "A unified framework for the study
/// of anti-windup designs", Automatica 30 (1994) 1869–1883 (observer-based form);
/// B. D. O. Anderson, J. B. Moore, *Optimal Filtering* (1979) (the filter Riccati equation).
///
/// # Errors
/// [`HinfError::InvalidArgument`] for `q ≤ 0`, a system without states or outputs or with
/// C = 0; Riccati errors (an unstable mode unobservable through C cannot be moved:
/// no stabilizing solution); [`HinfError::NoConvergence`] if the check fails.
pub fn observer_gain(sys: &StateSpace, q: f64) -> Result<DMatrix<f64>, HinfError> {
    sys.validate()?;
    let (n, p) = (sys.nstates(), sys.noutputs());
    if !(q.is_finite() && q > 0.0) {
        return Err(HinfError::InvalidArgument(format!(
            "observer_gain: q must be positive and finite, got {q}"
        )));
    }
    if n == 0 || p == 0 {
        return Err(HinfError::InvalidArgument(
            "observer_gain: the system needs states and outputs".into(),
        ));
    }
    let (ac, cc) = match sys.dt {
        None => (sys.a.clone(), sys.c.clone()),
        Some(_) => {
            let probe = StateSpace::new(
                sys.a.clone(),
                DMatrix::zeros(n, 1),
                sys.c.clone(),
                DMatrix::zeros(p, 1),
                sys.dt,
            )?;
            let c = unit_bilinear_d2c(&probe)?;
            (c.a, c.c)
        }
    };
    let r = sigma_max(&cc)?.powi(2);
    if !(r > 0.0 && r.is_finite()) {
        return Err(HinfError::InvalidArgument(
            "observer_gain: C is zero (nothing to inject)".into(),
        ));
    }
    // dual data: Aᵀ-form CARE  (Aᵀ)ᵀP + P Aᵀ + P (−CᵀC/r) P + q I = 0
    let at = ac.transpose();
    let rr = -(cc.transpose() * &cc) / r;
    let qq = DMatrix::<f64>::identity(n, n) * q;
    let (pm, diag) = care(&at, &rr, &qq, &CareOptions::default())?;
    if diag.closed_loop_abscissa.is_nan() || diag.closed_loop_abscissa >= 0.0 {
        return Err(HinfError::NoConvergence(format!(
            "observer_gain: the Riccati solution is not stabilizing (max Re = {:.3e})",
            diag.closed_loop_abscissa
        )));
    }
    let lc = &pm * cc.transpose() / r;
    let l = match sys.dt {
        None => lc,
        Some(dt) => {
            let cs = StateSpace::new(ac, lc, cc, DMatrix::zeros(p, p), None)?;
            let d = unit_bilinear_c2d(&cs, dt)?;
            let ipd = DMatrix::<f64>::identity(p, p) + &d.d;
            let inv = linalg::inv(&ipd, "I + D_d in observer_gain")?;
            &d.b * inv
        }
    };
    let acl = &sys.a - &l * &sys.c;
    let (bound, ok) = match sys.dt {
        None => {
            let b = crate::decomp::spectral_abscissa(&acl)?;
            (b, b < 0.0)
        }
        Some(_) => {
            let b = crate::decomp::spectral_radius(&acl)?;
            (b, b < 1.0)
        }
    };
    if !ok || l.iter().any(|v| !v.is_finite()) {
        return Err(HinfError::NoConvergence(format!(
            "observer_gain: A - L C is not stable (bound {bound:.6e})"
        )));
    }
    Ok(l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decomp::{spectral_abscissa, spectral_radius};

    fn unstable(dt: Option<f64>) -> StateSpace {
        // poles: continuous 2, -1, -3±4j (mode 2 observable); discrete 1.88, 0.5, 0.9±0.3j
        let a = match dt {
            None => DMatrix::from_row_slice(
                4,
                4,
                &[
                    2.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -3.0, 4.0, 0.0, 0.0, -4.0,
                    -3.0,
                ],
            ),
            Some(_) => DMatrix::from_row_slice(
                4,
                4,
                &[
                    1.88, 1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.9, 0.3, 0.0, 0.0, -0.3,
                    0.9,
                ],
            ),
        };
        let c = DMatrix::from_row_slice(2, 4, &[1000.0, 0.0, 500.0, 0.0, 0.0, 300.0, 0.0, 1.0]);
        StateSpace::new(a, DMatrix::zeros(4, 2), c, DMatrix::zeros(2, 2), dt).unwrap()
    }

    #[test]
    fn stabilizes_continuous_and_discrete() {
        for dt in [None, Some(1e-3)] {
            let s = unstable(dt);
            for q in [1e-6, 1e-2, 1.0] {
                let l = observer_gain(&s, q).unwrap();
                let acl = &s.a - &l * &s.c;
                match dt {
                    None => assert!(spectral_abscissa(&acl).unwrap() < 0.0),
                    Some(_) => assert!(spectral_radius(&acl).unwrap() < 1.0),
                }
            }
            // small q mirrors the unstable pole: 2 → ≈ −2, 1.88 → ≈ 1/1.88
            let l = observer_gain(&s, 1e-8).unwrap();
            let acl = &s.a - &l * &s.c;
            let ev = crate::decomp::eigvals_robust(&acl).unwrap();
            let want = match dt {
                None => crate::linalg::C64::new(-2.0, 0.0),
                Some(_) => crate::linalg::C64::new(1.0 / 1.88, 0.0),
            };
            assert!(
                ev.iter().any(|z| (z - want).norm() < 1e-3),
                "{ev:?} lacks {want}"
            );
        }
    }

    #[test]
    fn errors() {
        let s = unstable(Some(1e-3));
        assert!(observer_gain(&s, 0.0).is_err());
        assert!(observer_gain(&s, f64::NAN).is_err());
        let mut z = s.clone();
        z.c.fill(0.0);
        assert!(observer_gain(&z, 1.0).is_err());
        // the unstable mode invisible in C: no stabilizing gain
        let mut hid = s.clone();
        hid.c.column_mut(0).fill(0.0);
        hid.a[(0, 1)] = 0.0;
        assert!(observer_gain(&hid, 1.0).is_err());
    }
}
