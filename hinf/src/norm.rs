//! H∞ norm of stable LTI systems.

use crate::convert::unit_bilinear_d2c;
use crate::error::HinfError;
use crate::freq::FreqResponse;
use crate::linalg::{self, block, norm1, sigma_max, sigma_max_c};
use crate::ss::StateSpace;
use nalgebra::DMatrix;

/// H∞ norm and peak frequency of a stable system.
///
/// # Purpose
/// Returns `(‖G‖∞, ω_peak)` with ω in rad/s (`f64::INFINITY` if the supremum is attained
/// only as ω → ∞, i.e. equals σ̄(D)). Discrete systems: ω ∈ [0, π/dt].
///
/// # Arguments
/// * `sys` – continuous or discrete system, must be stable.
/// * `tol` – relative tolerance; the result `g` satisfies `g ≤ ‖G‖∞ ≤ g(1 + 2 tol)`
///   (g is an attained value σ̄(G(jω_peak))). Values below 1e-12 are raised to 1e-12.
///
/// # Method
/// Bruinsma & Steinbuch (1990) two-step level-set algorithm (quadratically convergent
/// Boyd–Balakrishnan variant): start with the lower bound from ω = 0, ∞, the poles'
/// natural frequencies and a coarse log grid; at `γ = (1+2tol)·γ_lb` compute the
/// eigenvalues of
/// `H(γ) = [A + B R⁻¹D'C, B R⁻¹B'; −C'(I + D R⁻¹D')C, −(A + B R⁻¹D'C)']`,
/// `R = γ²I − D'D`, whose imaginary eigenvalues jω are exactly the frequencies where γ is a
/// singular value of G(jω); evaluate σ̄ (through the Hessenberg form of A, see
/// [`FreqResponse`]) at the midpoints of consecutive such ω and update
/// the lower bound until no imaginary eigenvalue remains (or no midpoint improves). The
/// imaginary-axis test is generous and relative (`|Re λ| ≤ 1e-7‖H‖₁` or `≤ 1e-6|λ|`):
/// a false positive costs only an extra evaluation, a false negative would under-estimate.
/// Discrete systems are mapped by `z = (1+s)/(1−s)` (norm preserving) and
/// `ω = 2·atan(ω_c)/dt`.
///
/// # References
/// N. A. Bruinsma, M. Steinbuch, "A fast algorithm to compute the H∞-norm of a transfer
/// function matrix", Systems & Control Letters 14 (1990) 287–293; S. Boyd,
/// V. Balakrishnan, Systems & Control Letters 15 (1990); SLICOT AB13DD.
///
/// # Errors
/// [`HinfError::Unstable`] if the system is not stable; [`HinfError::NoConvergence`].
pub fn hinf_norm(sys: &StateSpace, tol: f64) -> Result<(f64, f64), HinfError> {
    sys.validate()?;
    let tol = if tol.is_finite() && tol > 1e-12 {
        tol
    } else {
        1e-12
    };
    match sys.dt {
        None => hinf_norm_c(sys, tol),
        Some(dt) => {
            let unstable = || -> Result<HinfError, HinfError> {
                Ok(HinfError::Unstable(format!(
                    "hinf_norm: discrete system has spectral radius {} >= 1",
                    sys.stability_abscissa()?
                )))
            };
            // the bilinear map sends the open unit disk onto the open left half-plane, so
            // the continuous image's pole test is the discrete stability test (an
            // eigenvalue at −1, where the map is singular, is unstable)
            let c = match unit_bilinear_d2c(sys) {
                Ok(c) => c,
                Err(e) => return Err(if sys.is_stable()? { e } else { unstable()? }),
            };
            let (g, w) = match hinf_norm_c(&c, tol) {
                Err(HinfError::Unstable(_)) => return Err(unstable()?),
                r => r?,
            };
            let theta = if w.is_infinite() {
                std::f64::consts::PI
            } else {
                2.0 * w.atan()
            };
            Ok((g, theta / dt))
        }
    }
}

fn sv_at(fr: &FreqResponse, w: f64) -> Result<f64, HinfError> {
    sigma_max_c(&fr.freqresp(w)?)
}

fn hinf_norm_c(sys: &StateSpace, tol: f64) -> Result<(f64, f64), HinfError> {
    let n = sys.nstates();
    let sd = sigma_max(&sys.d)?;
    if n == 0 || sys.ninputs() == 0 || sys.noutputs() == 0 {
        return Ok((sd, if n == 0 { 0.0 } else { f64::INFINITY }));
    }
    let poles = sys.poles()?;
    let amax = poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    if amax >= 0.0 {
        return Err(HinfError::Unstable(format!(
            "hinf_norm: continuous system has a pole with Re = {amax:.3e} >= 0"
        )));
    }
    let fr = FreqResponse::new(sys)?;
    // --- initial lower bound
    let mut lb = sd;
    let mut wpk = f64::INFINITY;
    let mut cands: Vec<f64> = vec![0.0];
    let mut pm: Vec<(f64, f64)> = poles
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| {
            let r = z.norm();
            (
                if z.im == 0.0 {
                    0.0
                } else {
                    (z.im / z.re).abs() / r.max(1e-300)
                },
                r,
            )
        })
        .collect();
    pm.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap_or(std::cmp::Ordering::Equal));
    for &(_, r) in pm.iter().take(12) {
        cands.push(r);
    }
    for z in poles.iter().filter(|z| z.im > 0.0).take(12) {
        cands.push(z.im);
    }
    let rmin = poles
        .iter()
        .map(|z| z.norm())
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    let rmax = poles.iter().map(|z| z.norm()).fold(0.0, f64::max).max(rmin);
    let ng = 16;
    let (l0, l1) = ((rmin / 10.0).ln(), (rmax * 10.0).ln());
    for k in 0..ng {
        cands.push((l0 + (l1 - l0) * k as f64 / (ng - 1) as f64).exp());
    }
    for &w in &cands {
        let s = sv_at(&fr, w)?;
        if s > lb {
            lb = s;
            wpk = w;
        }
    }
    if lb == 0.0 {
        return Ok((0.0, 0.0));
    }
    let (m, p) = (sys.ninputs(), sys.noutputs());
    let dt_ = sys.d.transpose();
    for _iter in 0..100 {
        let g = (1.0 + 2.0 * tol) * lb;
        let r = DMatrix::<f64>::identity(m, m) * (g * g) - &dt_ * &sys.d;
        let ri = linalg::inv_equilibrated(&r, "γ²I − D'D in hinf_norm")?;
        let a_ = &sys.a + &sys.b * &ri * &dt_ * &sys.c;
        let h12 = &sys.b * &ri * sys.b.transpose();
        let h21 =
            -(sys.c.transpose() * (DMatrix::<f64>::identity(p, p) + &sys.d * &ri * &dt_) * &sys.c);
        let h = block(&[&[&a_, &h12], &[&h21, &(-a_.transpose())]])?;
        let nh = norm1(&h);
        let ev = crate::decomp::eigvals(&h)?;
        let mut ws: Vec<f64> = ev
            .iter()
            .filter(|z| z.im >= 0.0 && (z.re.abs() <= 1e-7 * nh || z.re.abs() <= 1e-6 * z.norm()))
            .map(|z| z.im)
            .collect();
        if ws.is_empty() {
            break;
        }
        ws.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        ws.dedup_by(|a, b| (*a - *b).abs() <= 1e-14 * b.abs().max(1e-300));
        let mut pts: Vec<f64> = ws.clone();
        for k in 0..ws.len().saturating_sub(1) {
            pts.push(0.5 * (ws[k] + ws[k + 1]));
        }
        let mut improved = false;
        for &w in &pts {
            let s = sv_at(&fr, w)?;
            if s > lb * (1.0 + tol * 1e-3) {
                improved = true;
            }
            if s > lb {
                lb = s;
                wpk = w;
            }
        }
        if !improved {
            break;
        }
    }
    Ok((lb, wpk))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_order_peak() {
        // 1/(s² + 2ζω s + ω²): peak 1/(2ζ√(1−ζ²) ω²) at ω√(1−2ζ²)
        for &(z, w) in &[(0.05, 3.0), (0.2, 1.0), (0.5, 10.0), (0.01, 0.7)] {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
            let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
            let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
            let s = StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap();
            let (g, wp) = hinf_norm(&s, 1e-9).unwrap();
            let gex = 1.0 / (2.0 * z * (1.0 - z * z).sqrt() * w * w);
            let wex = w * (1.0 - 2.0 * z * z).sqrt();
            assert!((g - gex).abs() < 1e-8 * gex, "z={z} g={g} gex={gex}");
            assert!((wp - wex).abs() < 1e-3 * wex, "wp={wp} wex={wex}");
        }
    }

    #[test]
    fn feedthrough_dominates_and_unstable() {
        // G = 2 - 1/(s+1): |G(jw)| increases from 1 to 2 at infinity
        let s = StateSpace::new(
            DMatrix::from_element(1, 1, -1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, -1.0),
            DMatrix::from_element(1, 1, 2.0),
            None,
        )
        .unwrap();
        let (g, w) = hinf_norm(&s, 1e-9).unwrap();
        assert!((g - 2.0).abs() < 1e-8 && w.is_infinite());
        let mut u = s.clone();
        u.a[(0, 0)] = 1.0;
        assert!(matches!(hinf_norm(&u, 1e-6), Err(HinfError::Unstable(_))));
    }

    #[test]
    fn discrete_norm() {
        // y_{k+1} = a y_k + u_k, G(z) = 1/(z-a): peak at z = 1 for a>0: 1/(1-a); at z=-1 for a<0
        for &a in &[0.9, -0.8] {
            let s = StateSpace::new(
                DMatrix::from_element(1, 1, a),
                DMatrix::from_element(1, 1, 1.0),
                DMatrix::from_element(1, 1, 1.0),
                DMatrix::zeros(1, 1),
                Some(0.01),
            )
            .unwrap();
            let (g, w) = hinf_norm(&s, 1e-9).unwrap();
            assert!((g - 1.0 / (1.0 - a.abs())).abs() < 1e-7, "a={a} g={g}");
            let wex = if a > 0.0 {
                0.0
            } else {
                std::f64::consts::PI / 0.01
            };
            assert!((w - wex).abs() < 1e-3 * (1.0 + wex), "w={w}");
        }
        // discretised lightly damped mode: compare with dense grid
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.2]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let s = StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap();
        let d = crate::convert::c2d_zoh(&s, 0.1).unwrap();
        let (g, w) = hinf_norm(&d, 1e-10).unwrap();
        let mut best = 0.0;
        for k in 0..20000 {
            let wk = k as f64 * std::f64::consts::PI / 0.1 / 20000.0;
            best = f64::max(best, sigma_max_c(&d.freqresp(wk).unwrap()).unwrap());
        }
        assert!(
            g >= best * (1.0 - 1e-9) && g <= best * 1.001,
            "g={g} grid={best}"
        );
        assert!((w - 2.0).abs() < 0.05, "w={w}");
    }
}
