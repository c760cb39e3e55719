//! ISO 8608 road roughness classes and the road shaping filter for covariance analysis.
//!
//! # Conventions (ISO 8608:1995/2016)
//! * Spatial frequency `n` [cycle/m], reference `n0 = 0.1` cycle/m, waviness `w = 2`.
//! * `G_d(n)` is the **one-sided** displacement PSD [m³]: `var(z) = ∫₀^∞ G_d(n) dn`, and
//!   `G_d(n) = G_d(n0) (n/n0)^-2`, with the geometric-mean class values
//!   `G_d(n0) = 4^(k+1)·10⁻⁶ m³` for class k = 1..8 (A = 16·10⁻⁶ … H = 262144·10⁻⁶).
//! * At speed `v` the temporal frequency is `f = n v` [Hz] and the one-sided temporal PSD is
//!   `G(f) = G_d(f/v)/v` [m²/Hz].
//!
//! # Road velocity is white
//! With `w = 2`: `G(f) = G_d(n0) n0² v / f²`, so the one-sided PSD of the road velocity
//! `ż` is `(2πf)² G(f) = 4π² n0² G_d(n0) v`, flat. As a two-sided PSD per Hz
//! (`R(τ) = ∫ S(f) e^{j2πfτ} df`) this is `q = 2π² n0² G_d(n0) v`, i.e. `ż = √q · w` with
//! `E[w(t) w(τ)] = δ(t − τ)`: see [`RoadClass::velocity_white_noise_intensity`].
//!
//! # Shaping filter
//! A pure integrator from `ż` to `z` is not stabilizable, so a first-order cut-off is added:
//! `z = b/(s + a) · w`, `a = 2π n_cut v`, with `w` unit-intensity white noise (two-sided PSD 1
//! per Hz). The one-sided PSD of `z` is `G_z(f) = 2 b²/(ω² + a²)`, `ω = 2πf`. For `n ≫ n_cut`
//! it is `2 b²/ω²`; equating with `G(f) = G_d(n0) n0² v/f²` gives
//!
//! `b² = 2π² n0² G_d(n0) v` (= `q`, the velocity intensity).
//!
//! In spatial terms the filter reproduces `G_d(n0) n0² / (n² + n_cut²)`, i.e. the ISO line
//! with a flat plateau below `n_cut`. Its stationary variance (Lyapunov: `−2a P + b² = 0`) is
//! `P = b²/(2a) = π n0² G_d(n0) / (2 n_cut)`, independent of the speed.

use crate::{positive, RideError, StateSpace};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Reference spatial frequency `n0` [cycle/m].
pub const N0: f64 = 0.1;
/// Waviness exponent `w` of the class lines.
pub const WAVINESS: f64 = 2.0;

/// ISO 8608 road class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RoadClass {
    /// `G_d(n0)` = 16·10⁻⁶ m³
    A,
    /// 64·10⁻⁶ m³
    B,
    /// 256·10⁻⁶ m³ (the paper's road)
    C,
    /// 1024·10⁻⁶ m³
    D,
    /// 4096·10⁻⁶ m³
    E,
    /// 16384·10⁻⁶ m³
    F,
    /// 65536·10⁻⁶ m³
    G,
    /// 262144·10⁻⁶ m³
    H,
}

impl RoadClass {
    /// All classes, A to H.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// Class index k = 1 (A) … 8 (H).
    pub fn index(self) -> u32 {
        self as u32 + 1
    }

    /// Parse `"A"`..`"H"` (case-insensitive).
    pub fn from_letter(s: &str) -> Result<RoadClass, RideError> {
        let t = s.trim().to_ascii_uppercase();
        let mut chars = t.chars();
        match (chars.next(), chars.next()) {
            (Some(c @ 'A'..='H'), None) => Ok(RoadClass::ALL[(c as u8 - b'A') as usize]),
            _ => Err(RideError::UnknownRoadClass(s.to_string())),
        }
    }

    /// Geometric-mean displacement PSD at `n0`, `G_d(n0) = 4^(k+1)·10⁻⁶` [m³].
    pub fn gd_n0(self) -> f64 {
        4f64.powi(self.index() as i32 + 1) * 1e-6
    }

    /// One-sided spatial displacement PSD of the class line, `G_d(n) = G_d(n0)(n/n0)^-2` [m³],
    /// `n` in cycle/m.
    pub fn displacement_psd(self, n: f64) -> f64 {
        self.gd_n0() * (n / N0).powf(-WAVINESS)
    }

    /// One-sided temporal displacement PSD `G(f) = G_d(f/v)/v` [m²/Hz] at speed `v` [m/s].
    pub fn temporal_displacement_psd(self, f_hz: f64, speed: f64) -> f64 {
        self.displacement_psd(f_hz / speed) / speed
    }

    /// Intensity `q` [m²/s] of the white road velocity: two-sided PSD per Hz
    /// (`E[ż(t) ż(τ)] = q δ(t − τ)`), `q = 2π² n0² G_d(n0) v`. The one-sided velocity PSD
    /// is `2q` [(m/s)²/Hz].
    pub fn velocity_white_noise_intensity(self, speed: f64) -> Result<f64, RideError> {
        let v = positive("speed", speed)?;
        Ok(2.0 * PI * PI * N0 * N0 * self.gd_n0() * v)
    }

    /// Coefficients `(a, b)` of the shaping filter `z = b/(s + a) w`:
    /// `a = 2π n_cut v` [1/s], `b = √(2π² n0² G_d(n0) v)` [m/√s].
    pub fn shaping_filter_coefficients(
        self,
        speed: f64,
        n_cut: f64,
    ) -> Result<(f64, f64), RideError> {
        let v = positive("speed", speed)?;
        let nc = positive("n_cut", n_cut)?;
        let b2 = self.velocity_white_noise_intensity(v)?;
        Ok((2.0 * PI * nc * v, b2.sqrt()))
    }

    /// The shaping filter as state space `(A = [−a], B = [b], C = [1], D = [0])`, driven by
    /// unit-intensity white noise (see the module documentation for the derivation).
    pub fn shaping_filter(self, speed: f64, n_cut: f64) -> Result<StateSpace, RideError> {
        let (a, b) = self.shaping_filter_coefficients(speed, n_cut)?;
        Ok((
            DMatrix::from_element(1, 1, -a),
            DMatrix::from_element(1, 1, b),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 0.0),
        ))
    }

    /// One-sided temporal PSD of the shaping filter's output, `2 b²/(ω² + a²)` [m²/Hz].
    pub fn shaping_filter_psd(self, f_hz: f64, speed: f64, n_cut: f64) -> Result<f64, RideError> {
        let (a, b) = self.shaping_filter_coefficients(speed, n_cut)?;
        let w = 2.0 * PI * f_hz;
        Ok(2.0 * b * b / (w * w + a * a))
    }

    /// Stationary variance of the shaping filter's output,
    /// `b²/(2a) = π n0² G_d(n0)/(2 n_cut)` [m²] (independent of the speed).
    pub fn stationary_variance(self, speed: f64, n_cut: f64) -> Result<f64, RideError> {
        let (a, b) = self.shaping_filter_coefficients(speed, n_cut)?;
        Ok(b * b / (2.0 * a))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const V: f64 = 16.6;
    const NC: f64 = 0.011;

    #[test]
    fn class_values() {
        let want = [
            16.0, 64.0, 256.0, 1024.0, 4096.0, 16384.0, 65536.0, 262144.0,
        ];
        for (c, w) in RoadClass::ALL.iter().zip(want) {
            assert!((c.gd_n0() / (w * 1e-6) - 1.0).abs() < 1e-12);
        }
        assert_eq!(RoadClass::from_letter("c"), Ok(RoadClass::C));
        assert!(RoadClass::from_letter("I").is_err());
        assert!((RoadClass::C.displacement_psd(1.0) - 256e-8).abs() < 1e-18);
        assert!(RoadClass::C.shaping_filter(-1.0, NC).is_err());
        assert!(RoadClass::C.shaping_filter(V, 0.0).is_err());
    }

    #[test]
    fn filter_reproduces_iso_line_for_n_much_larger_than_n_cut() {
        for c in [RoadClass::A, RoadClass::C, RoadClass::H] {
            for &n in &[0.5, 1.0, 5.0, 20.0] {
                let f = n * V;
                let g = c.shaping_filter_psd(f, V, NC).unwrap();
                let iso = c.temporal_displacement_psd(f, V);
                // exact ratio: n²/(n² + n_cut²)
                let ratio = n * n / (n * n + NC * NC);
                assert!((g / iso - ratio).abs() < 1e-12, "{c:?} n={n}: {}", g / iso);
                assert!((g / iso - 1.0).abs() < 5e-4);
            }
        }
    }

    #[test]
    fn velocity_intensity_matches_iso_line() {
        // one-sided velocity PSD (2πf)² G(f) = 2 q at any f
        let q = RoadClass::C.velocity_white_noise_intensity(V).unwrap();
        for &f in &[0.5, 3.0, 40.0] {
            let w = 2.0 * PI * f;
            let gv = w * w * RoadClass::C.temporal_displacement_psd(f, V);
            assert!((gv / (2.0 * q) - 1.0).abs() < 1e-12);
        }
        let (_, b) = RoadClass::C.shaping_filter_coefficients(V, NC).unwrap();
        assert!((b * b / q - 1.0).abs() < 1e-12);
    }

    #[test]
    fn stationary_variance_equals_integral_of_psd_and_lyapunov() {
        let c = RoadClass::C;
        let var = c.stationary_variance(V, NC).unwrap();
        // ∫₀^∞ G_z(f) df with f = a/(2π) tan θ, θ ∈ [0, π/2): smooth integrand, Simpson
        let (a, _) = c.shaping_filter_coefficients(V, NC).unwrap();
        let m = 2000;
        let h = (PI / 2.0) / m as f64;
        let mut sum = 0.0;
        for i in 0..=m {
            let th = i as f64 * h;
            let w = if i == 0 || i == m {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let integrand = if i == m {
                // limit θ → π/2: G_z(f) df/dθ → 2b²/a² · a/(2π) (finite)
                let (_, b) = c.shaping_filter_coefficients(V, NC).unwrap();
                2.0 * b * b / (a * a) * a / (2.0 * PI)
            } else {
                let f = a / (2.0 * PI) * th.tan();
                let dfdth = a / (2.0 * PI) / th.cos().powi(2);
                c.shaping_filter_psd(f, V, NC).unwrap() * dfdth
            };
            sum += w * integrand;
        }
        let integral = sum * h / 3.0;
        assert!((integral / var - 1.0).abs() < 1e-9, "{integral} vs {var}");
        // closed form π n0² G_d(n0) / (2 n_cut) and speed independence
        let closed = PI * N0 * N0 * c.gd_n0() / (2.0 * NC);
        assert!((var / closed - 1.0).abs() < 1e-12);
        assert!((c.stationary_variance(30.0, NC).unwrap() / var - 1.0).abs() < 1e-12);
        // Lyapunov A P + P Aᵀ + B Bᵀ = 0
        let (aa, bb, cc, dd) = c.shaping_filter(V, NC).unwrap();
        let p = var;
        let res = 2.0 * aa[(0, 0)] * p + bb[(0, 0)] * bb[(0, 0)];
        assert!(res.abs() < 1e-12 * bb[(0, 0)].powi(2));
        assert_eq!((cc[(0, 0)], dd[(0, 0)]), (1.0, 0.0));
    }
}
