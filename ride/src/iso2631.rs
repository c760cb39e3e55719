//! ISO 2631-1:1997 frequency weightings Wk (vertical, z) and Wd (horizontal, x/y).
//!
//! # Definition
//! ISO 2631-1:1997 Annex A (the same parameters are tabulated in ISO 8041; checked against
//! ISO 8041's parameter table as reproduced in the Larson Davis HVM200 Reference Manual,
//! Table 3.1). With `ω_i = 2π f_i` the weighting is the product of
//!
//! * band-limiting high-pass `H_h(s) = s² / (s² + ω₁ s/Q₁ + ω₁²)`,
//! * band-limiting low-pass  `H_l(s) = ω₂² / (s² + ω₂ s/Q₂ + ω₂²)`,
//! * acceleration–velocity transition `H_t(s) = (1 + s/ω₃) / (1 + s/(Q₄ ω₄) + s²/ω₄²)`,
//! * upward step `H_s(s) = (s² + ω₅ s/Q₅ + ω₅²) / (s² + ω₆ s/Q₆ + ω₆²)` (Wk only),
//!
//! | | f₁ | Q₁ | f₂ | Q₂ | f₃ | f₄ | Q₄ | f₅ | Q₅ | f₆ | Q₆ |
//! |---|---|---|---|---|---|---|---|---|---|---|---|
//! | Wk | 0.4 | 1/√2 | 100 | 1/√2 | 12.5 | 12.5 | 0.63 | 2.37 | 0.91 | 3.35 | 0.91 |
//! | Wd | 0.4 | 1/√2 | 100 | 1/√2 | 2.0 | 2.0 | 0.63 | – | – | – | – |
//!
//! (frequencies in Hz). `H_s(0) = (f₅/f₆)² ≈ 0.5` and `H_s(∞) = 1`: this form reproduces
//! Table 3 of ISO 2631-1, e.g. |Wk(1 Hz)| = 0.482. Wk is of order 8 (numerator degree 5), Wd of
//! order 6 (numerator degree 3). Digital versions of these filters (bilinear transform with
//! pre-warping, Rimell & Mansfield 2007) are in the Python package `suspension_tools.ridecomfort`
//! (tools/src/suspension_tools/ridecomfort), an independent implementation that
//! tests/python/test_ridecomfort.py compares with this crate (through `ride-table`).

use crate::StateSpace;
use nalgebra::{Complex, DMatrix};
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// One second-order section `H(s) = (b2 s² + b1 s + b0) / (s² + (ω0/q) s + ω0²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Numerator coefficient of `s²`.
    pub b2: f64,
    /// Numerator coefficient of `s`.
    pub b1: f64,
    /// Numerator constant.
    pub b0: f64,
    /// Natural angular frequency of the poles [rad/s].
    pub w0: f64,
    /// Quality factor of the poles.
    pub q: f64,
}

impl Section {
    /// Complex response at the Laplace variable `s`.
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let num = s * s * self.b2 + s * self.b1 + self.b0;
        let den = s * s + s * (self.w0 / self.q) + self.w0 * self.w0;
        num / den
    }

    /// Denominator `[1, ω0/q, ω0²]`, descending powers of `s`.
    pub fn den(&self) -> [f64; 3] {
        [1.0, self.w0 / self.q, self.w0 * self.w0]
    }

    /// Numerator `[b2, b1, b0]`, descending powers of `s`.
    pub fn num(&self) -> [f64; 3] {
        [self.b2, self.b1, self.b0]
    }

    /// Scaled 2-state realization.
    ///
    /// With `q̈ + (ω0/q) q̇ + ω0² q = ω0² u` (so `q` has unit DC gain) the states are
    /// `x₁ = q`, `x₂ = q̇/ω0`, both O(1) for a unit input:
    /// `A = [[0, ω0], [−ω0, −ω0/q]]`, `B = [0, ω0]ᵀ`,
    /// `C = [b0/ω0² − b2, b1/ω0 − b2/q]`, `D = b2`.
    pub fn state_space(&self) -> ([[f64; 2]; 2], [f64; 2], [f64; 2], f64) {
        let w = self.w0;
        (
            [[0.0, w], [-w, -w / self.q]],
            [0.0, w],
            [self.b0 / (w * w) - self.b2, self.b1 / w - self.b2 / self.q],
            self.b2,
        )
    }
}

/// The ISO 2631-1 principal frequency weightings used for seated comfort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Weighting {
    /// Vertical (z) acceleration at the seat surface (and, here, trunk and head).
    Wk,
    /// Horizontal (x, y) acceleration at the seat surface.
    Wd,
}

/// Parameters `(f1, q1, f2, q2, f3, f4, q4, upward step (f5, q5, f6, q6))` of a weighting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    /// High-pass corner [Hz].
    pub f1: f64,
    /// High-pass Q.
    pub q1: f64,
    /// Low-pass corner [Hz].
    pub f2: f64,
    /// Low-pass Q.
    pub q2: f64,
    /// a-v transition zero [Hz].
    pub f3: f64,
    /// a-v transition poles [Hz].
    pub f4: f64,
    /// a-v transition Q.
    pub q4: f64,
    /// Upward step `(f5, q5, f6, q6)`, `None` if absent.
    pub step: Option<(f64, f64, f64, f64)>,
}

impl Weighting {
    /// The parameter table of ISO 2631-1:1997 Annex A (see the module documentation).
    pub fn parameters(self) -> Parameters {
        match self {
            Weighting::Wk => Parameters {
                f1: 0.4,
                q1: FRAC_1_SQRT_2,
                f2: 100.0,
                q2: FRAC_1_SQRT_2,
                f3: 12.5,
                f4: 12.5,
                q4: 0.63,
                step: Some((2.37, 0.91, 3.35, 0.91)),
            },
            Weighting::Wd => Parameters {
                f1: 0.4,
                q1: FRAC_1_SQRT_2,
                f2: 100.0,
                q2: FRAC_1_SQRT_2,
                f3: 2.0,
                f4: 2.0,
                q4: 0.63,
                step: None,
            },
        }
    }

    /// The cascade of second-order sections: high-pass, low-pass, a-v transition, upward step.
    pub fn sections(self) -> Vec<Section> {
        let p = self.parameters();
        let tp = 2.0 * PI;
        let (w1, w2, w3, w4) = (tp * p.f1, tp * p.f2, tp * p.f3, tp * p.f4);
        let mut s = vec![
            Section {
                b2: 1.0,
                b1: 0.0,
                b0: 0.0,
                w0: w1,
                q: p.q1,
            },
            Section {
                b2: 0.0,
                b1: 0.0,
                b0: w2 * w2,
                w0: w2,
                q: p.q2,
            },
            Section {
                b2: 0.0,
                b1: w4 * w4 / w3,
                b0: w4 * w4,
                w0: w4,
                q: p.q4,
            },
        ];
        if let Some((f5, q5, f6, q6)) = p.step {
            let (w5, w6) = (tp * f5, tp * f6);
            s.push(Section {
                b2: 1.0,
                b1: w5 / q5,
                b0: w5 * w5,
                w0: w6,
                q: q6,
            });
        }
        s
    }

    /// Analogue transfer function `W(s) = num(s)/den(s)`, coefficients in descending powers of
    /// `s` (leading zeros of the numerator removed; `den[0] = 1`).
    pub fn transfer_function(self) -> (Vec<f64>, Vec<f64>) {
        let mut num = vec![1.0];
        let mut den = vec![1.0];
        for s in self.sections() {
            num = polymul(&num, &s.num());
            den = polymul(&den, &s.den());
        }
        let first = num.iter().position(|&c| c != 0.0).unwrap_or(num.len());
        (num[first..].to_vec(), den)
    }

    /// Complex response `W(j 2π f)` at `f_hz` [Hz].
    pub fn response(self, f_hz: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * PI * f_hz);
        self.sections()
            .iter()
            .fold(Complex::new(1.0, 0.0), |h, sec| h * sec.eval(s))
    }

    /// Magnitude `|W(j 2π f)|` at `f_hz` [Hz].
    pub fn magnitude(self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }

    /// Minimal, well-scaled state-space realization `(A, B, C, D)` (SISO).
    ///
    /// Series connection of the sections' scaled 2-state realizations
    /// ([`Section::state_space`]) in the order high-pass → low-pass → a-v transition →
    /// upward step; `A` is block lower-triangular with the sections' poles as eigenvalues.
    /// Every state is a unit-DC-gain second-order response (or its derivative over ω0) of an
    /// O(1) signal, so the states are O(1) for a unit input at any frequency. Minimal: the
    /// sections have no common pole–zero pairs (order 8 for Wk, 6 for Wd).
    pub fn state_space(self) -> StateSpace {
        let secs = self.sections();
        let n = 2 * secs.len();
        let mut a = DMatrix::<f64>::zeros(n, n);
        let mut b = DMatrix::<f64>::zeros(n, 1);
        // current section input u_k = cu · x + du · u
        let mut cu = DMatrix::<f64>::zeros(1, n);
        let mut du = 1.0;
        for (k, s) in secs.iter().enumerate() {
            let o = 2 * k;
            let (ak, bk, ck, dk) = s.state_space();
            for i in 0..2 {
                for j in 0..n {
                    a[(o + i, j)] += bk[i] * cu[(0, j)];
                }
                for j in 0..2 {
                    a[(o + i, o + j)] = ak[i][j];
                }
                b[(o + i, 0)] = bk[i] * du;
            }
            cu *= dk;
            cu[(0, o)] += ck[0];
            cu[(0, o + 1)] += ck[1];
            du *= dk;
        }
        (a, b, cu, DMatrix::from_element(1, 1, du))
    }
}

fn polymul(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut r = vec![0.0; p.len() + q.len() - 1];
    for (i, &pi) in p.iter().enumerate() {
        for (j, &qj) in q.iter().enumerate() {
            r[i + j] += pi * qj;
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One-third-octave bands 0.5–80 Hz.
    const BANDS: [f64; 23] = [
        0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0,
        25.0, 31.5, 40.0, 50.0, 63.0, 80.0,
    ];
    /// ISO 2631-1:1997 Table 3, Wk factors × 1000, from public transcriptions of the table
    /// (see tests/python/test_ridecomfort.py for the sources).
    const WK: [f64; 23] = [
        418.0, 459.0, 477.0, 482.0, 484.0, 494.0, 531.0, 631.0, 804.0, 967.0, 1039.0, 1054.0,
        1036.0, 988.0, 902.0, 768.0, 636.0, 513.0, 405.0, 314.0, 246.0, 186.0, 132.0,
    ];
    /// ISO 2631-1:1997 Table 3, Wd factors × 1000. The 10 Hz entry 212 is a misprint of the
    /// published table (the curve is ∝ 1/f there: 8 Hz·0.253 = 2.02, 12.5 Hz·0.161 = 2.01;
    /// Annex A gives 0.2017); it is excluded from the tolerance check.
    const WD: [f64; 23] = [
        853.0, 944.0, 992.0, 1011.0, 1008.0, 968.0, 890.0, 776.0, 642.0, 512.0, 409.0, 323.0,
        253.0, 212.0, 161.0, 125.0, 100.0, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1,
    ];
    const WD_MISPRINT: usize = 13;

    fn max_rel_err(w: Weighting, table: &[f64; 23], skip: Option<usize>) -> f64 {
        BANDS
            .iter()
            .zip(table.iter())
            .enumerate()
            .filter(|(i, _)| Some(*i) != skip)
            .map(|(_, (&f, &t))| (w.magnitude(f) / (t / 1000.0) - 1.0).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn wk_matches_iso_table3() {
        let e = max_rel_err(Weighting::Wk, &WK, None);
        println!("max rel err {e:.5}");
        assert!(e < 0.005, "max rel err {e}");
    }

    #[test]
    fn wd_matches_iso_table3() {
        let e = max_rel_err(Weighting::Wd, &WD, Some(WD_MISPRINT));
        println!("max rel err {e:.5}");
        assert!(e < 0.005, "max rel err {e}");
        assert!((Weighting::Wd.magnitude(10.0) - 0.2017).abs() < 5e-4);
    }

    fn ss_response(ss: &StateSpace, f: f64) -> Complex<f64> {
        let (a, b, c, d) = ss;
        let n = a.nrows();
        let jw = Complex::new(0.0, 2.0 * PI * f);
        let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
            let diag = if i == j { jw } else { Complex::new(0.0, 0.0) };
            diag - Complex::new(a[(i, j)], 0.0)
        });
        let bc = b.map(|x| Complex::new(x, 0.0));
        let x = m.lu().solve(&bc).unwrap();
        let y = c.map(|v| Complex::new(v, 0.0)) * x;
        y[(0, 0)] + d[(0, 0)]
    }

    #[test]
    fn transfer_function_and_state_space_agree_with_sections() {
        for w in [Weighting::Wk, Weighting::Wd] {
            let (num, den) = w.transfer_function();
            let ss = w.state_space();
            let order = if w == Weighting::Wk { 8 } else { 6 };
            assert_eq!(den.len(), order + 1);
            assert_eq!(num.len(), if w == Weighting::Wk { 6 } else { 4 });
            assert_eq!(ss.0.nrows(), order);
            for k in 0..60 {
                let f = 10f64.powf(-1.5 + 4.0 * k as f64 / 59.0);
                let h = w.response(f);
                let s = Complex::new(0.0, 2.0 * PI * f);
                let eval = |p: &[f64]| p.iter().fold(Complex::new(0.0, 0.0), |acc, &c| acc * s + c);
                let htf = eval(&num) / eval(&den);
                assert!((htf - h).norm() <= 1e-9 * h.norm().max(1e-12), "tf at {f}");
                let hss = ss_response(&ss, f);
                assert!((hss - h).norm() <= 1e-9 * h.norm().max(1e-12), "ss at {f}");
            }
        }
    }

    #[test]
    fn state_space_states_are_order_one() {
        // |x_i(jω)/u| for all states over 0.01–1000 Hz: O(1)
        for w in [Weighting::Wk, Weighting::Wd] {
            let (a, b, _, _) = w.state_space();
            let n = a.nrows();
            let mut peak = vec![0.0f64; n];
            for k in 0..200 {
                let f = 10f64.powf(-2.0 + 5.0 * k as f64 / 199.0);
                let jw = Complex::new(0.0, 2.0 * PI * f);
                let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
                    let diag = if i == j { jw } else { Complex::new(0.0, 0.0) };
                    diag - Complex::new(a[(i, j)], 0.0)
                });
                let x = m.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
                for i in 0..n {
                    peak[i] = peak[i].max(x[(i, 0)].norm());
                }
            }
            for (i, p) in peak.iter().enumerate() {
                assert!(*p > 0.2 && *p < 3.0, "{w:?} state {i} peak gain {p}");
            }
            // stable: all poles in the open left half plane
            for ev in a.complex_eigenvalues().iter() {
                assert!(ev.re < 0.0);
            }
        }
    }
}
