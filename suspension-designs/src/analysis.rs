//! Stationary closed-loop statistics on the ISO 8608 road, computed analytically from the
//! covariance of the closed loop (Lyapunov equations), continuous or sampled.
//!
//! The evaluation plant is the paper's simulation model (Table 3: passengers in both front
//! seats) driven by four independent ISO 8608 tracks (white road velocity of intensity b²,
//! see [`Weights::road_velocity_gain`], with the low-frequency cut-off of the design).

use crate::plant::{plant_with_road, Road, MEASUREMENTS};
use crate::weights::Weights;
use hinf::linalg::spectral_radius;
use hinf::{c2d_zoh, lyap, HinfError, StateSpace, SteinSchur};
use nalgebra::DMatrix;
use vehicle_model::PlantParams;

/// Signals of the evaluation whose stationary RMS is reported (vertical, in m/s²).
pub const SIGNALS: [&str; 7] = [
    "cog.az", "seat1.az", "body1.az", "head1.az", "seat2.az", "body2.az", "head2.az",
];

/// Stationary statistics of one closed loop.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// RMS force of each wheel [N].
    pub rms_force_per_wheel_n: [f64; 4],
    /// Root of the mean of the four per-wheel mean squares [N].
    pub rms_force_n: f64,
    /// RMS of [`SIGNALS`] [m/s²].
    pub rms: Vec<f64>,
    /// ISO 2631-1 (Wk) weighted RMS of [`SIGNALS`] [m/s²] (empty without a weighting).
    pub weighted_rms: Vec<f64>,
    /// Correlation coefficient of F1 and F2 (left/right front).
    pub corr_f1_f2: f64,
}

/// The evaluation system: continuous, inputs [w (4), F (4)], outputs [a1..a4, SIGNALS,
/// weighted SIGNALS (if `wk` is given)].
pub fn evaluation_system(
    params: &PlantParams,
    w: &Weights,
    wk: Option<&StateSpace>,
) -> Result<StateSpace, HinfError> {
    let lin = params
        .build()
        .map_err(|e| HinfError::InvalidArgument(e.to_string()))?;
    let mut outs: Vec<&str> = MEASUREMENTS.to_vec();
    outs.extend(SIGNALS);
    if wk.is_some() {
        outs.extend(SIGNALS);
    }
    let g = plant_with_road(&lin, w, Road::Iso, &outs)?;
    let Some(wk) = wk else { return Ok(g) };
    let mut block = StateSpace::gain(
        DMatrix::identity(4 + SIGNALS.len(), 4 + SIGNALS.len()),
        None,
    );
    for _ in SIGNALS {
        block = block.append(wk)?;
    }
    g.series(&block)
}

/// The statistics from the covariance `cov` of the outputs `[F (4 forces); signals]`.
fn stats_from(cov: &DMatrix<f64>, n_sig: usize, weighted: bool) -> Stats {
    let rms_f: [f64; 4] = std::array::from_fn(|i| cov[(i, i)].max(0.0).sqrt());
    let mean_sq = (0..4).map(|i| cov[(i, i)]).sum::<f64>() / 4.0;
    let all: Vec<f64> = (4..cov.nrows())
        .map(|i| cov[(i, i)].max(0.0).sqrt())
        .collect();
    let (rms, wrms) = if weighted {
        (all[..n_sig].to_vec(), all[n_sig..].to_vec())
    } else {
        (all, vec![])
    };
    Stats {
        rms_force_per_wheel_n: rms_f,
        rms_force_n: mean_sq.max(0.0).sqrt(),
        rms,
        weighted_rms: wrms,
        corr_f1_f2: cov[(0, 1)] / (rms_f[0] * rms_f[1]).max(f64::MIN_POSITIVE),
    }
}

/// Statistics of the continuous loop `F = K(a)` (continuous controller `k`).
pub fn continuous_stats(
    eval: &StateSpace,
    k: &StateSpace,
    weighted: bool,
) -> Result<Stats, HinfError> {
    // Close the loop: plant outputs [a (4), s...], inputs [w (4), F (4)].
    let n_out = eval.noutputs();
    // Reorder so that the measurements are last, as lft expects: [s..., a].
    let perm: Vec<usize> = (4..n_out).chain(0..4).collect();
    let g = eval.subsystem(&perm, &(0..8).collect::<Vec<_>>())?;
    // forces as outputs: F = K y; build with an augmented plant that also outputs F.
    let ns = n_out - 4;
    let mut c = DMatrix::zeros(ns + 4 + 4, g.nstates());
    let mut d = DMatrix::zeros(ns + 4 + 4, 8);
    c.rows_mut(0, ns).copy_from(&g.c.rows(0, ns));
    d.rows_mut(0, ns).copy_from(&g.d.rows(0, ns));
    for i in 0..4 {
        d[(ns + i, 4 + i)] = 1.0;
    }
    c.rows_mut(ns + 4, 4).copy_from(&g.c.rows(ns, 4));
    d.rows_mut(ns + 4, 4).copy_from(&g.d.rows(ns, 4));
    let ga = StateSpace::new(g.a.clone(), g.b.clone(), c, d, None)?;
    let cla = ga.lft(k, 4, 4)?;
    if cla.d.iter().any(|x| *x != 0.0) {
        return Err(HinfError::InvalidArgument(
            "white road noise reaches an output directly".into(),
        ));
    }
    let q = &cla.b * cla.b.transpose();
    let p = lyap(&cla.a, &q)?;
    let c = hinf::linalg::vstack(&[
        &cla.c.rows(ns, 4).into_owned(),
        &cla.c.rows(0, ns).into_owned(),
    ])?;
    let cov = &c * p * c.transpose();
    Ok(stats_from(&cov, SIGNALS.len(), weighted))
}

/// Van Loan's method: the covariance of the state increment of `ẋ = A x + B w` over `dt` for
/// unit white noise w, `Q_d = ∫₀^dt e^{Aτ} B B' e^{A'τ} dτ` (C. Van Loan, "Computing
/// integrals involving the matrix exponential", IEEE TAC 23, 1978).
/// `exp([[−A, B Bᵀ], [0, Aᵀ]]·dt) = [[·, F12], [0, Φᵀ]]` gives `Q_d = Φ F12`; the
/// exponential keeps the block structure ([`hinf::expm_block_upper`]): `SampledPlant::new`
/// of the 106-state evaluation system takes 9.3 ms against 14.4 ms with nalgebra's `exp()`
/// of the whole matrix (`cargo run --release -p suspension-designs --example eval_parts`).
///
/// # Errors
/// Those of [`hinf::expm_block_upper`] (non-finite entries, overflow).
pub fn van_loan(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> Result<DMatrix<f64>, HinfError> {
    let (_, f12, phi_t) =
        hinf::expm_block_upper(&(a * -dt), &(b * b.transpose() * dt), &(a.transpose() * dt))?;
    let q = phi_t.transpose() * f12;
    Ok((&q + q.transpose()) * 0.5)
}

/// The evaluation system sampled at period `dt`, the part of a [`SampledLoop`] that does not
/// depend on the controller: the zero-order hold of the force inputs and the covariance of
/// the road noise's effect over one sample (Van Loan). Built once, it closes the loop with
/// any number of controllers and loop delays ([`SampledLoop::close`]).
#[derive(Debug, Clone)]
pub struct SampledPlant {
    /// The continuous evaluation system ([`evaluation_system`]).
    pub eval: StateSpace,
    /// Its force inputs sampled with a zero-order hold at `dt`.
    pub forces: StateSpace,
    /// Covariance of the state increment per sample from the unit white road inputs (None
    /// for [`SampledPlant::dynamics`]).
    pub q: Option<DMatrix<f64>>,
    pub dt: f64,
}

impl SampledPlant {
    /// Samples `eval` at `dt` (two matrix exponentials).
    pub fn new(eval: &StateSpace, dt: f64) -> Result<Self, HinfError> {
        let mut p = Self::dynamics(eval, dt)?;
        p.q = Some(van_loan(&eval.a, &eval.b.columns(0, 4).into_owned(), dt)?);
        Ok(p)
    }

    /// The sampled dynamics only, without the noise covariance: enough for the loop's
    /// state matrix ([`loop_from_sampled`]), not for its statistics (one matrix exponential).
    pub fn dynamics(eval: &StateSpace, dt: f64) -> Result<Self, HinfError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(HinfError::InvalidArgument(format!(
                "sample period {dt} must be positive and finite"
            )));
        }
        if eval.ninputs() != 8 || eval.noutputs() < 4 || eval.dt.is_some() {
            return Err(HinfError::Dimension(format!(
                "the evaluation system must be continuous with inputs [w (4), F (4)] and the 4 measurements first; it has {} inputs and {} outputs",
                eval.ninputs(),
                eval.noutputs()
            )));
        }
        let f_only = StateSpace::new(
            eval.a.clone(),
            eval.b.columns(4, 4).into_owned(),
            eval.c.clone(),
            eval.d.columns(4, 4).into_owned(),
            None,
        )?;
        Ok(SampledPlant {
            forces: c2d_zoh(&f_only, dt)?,
            q: None,
            eval: eval.clone(),
            dt,
        })
    }
}

/// The sampled loop of a co-simulation at period `dt` (the timing of
/// [`crate::plant::generalized_discrete`]): the discrete controller reads a(t_k⁻) and its
/// command acts from t_{k+1} on; the road noise is continuous between samples (Van Loan).
/// State [ξ (plant, road, weights), p (4) = F_{k−1}, q (4) = F_k, x_K].
#[derive(Debug, Clone)]
pub struct SampledLoop {
    pub a: DMatrix<f64>,
    /// Covariance of the state increment per sample.
    pub q: DMatrix<f64>,
    /// Rows giving F_k.
    pub c_f: DMatrix<f64>,
    /// Rows giving the evaluation signals at the sample instants.
    pub c_s: DMatrix<f64>,
    pub dt: f64,
}

impl SampledLoop {
    /// Closes the loop of the evaluation system `eval` (see [`evaluation_system`]) with the
    /// discrete controller `k` (x+ = A x + B y, v = C x + D y).
    pub fn new(eval: &StateSpace, k: &StateSpace, dt: f64) -> Result<Self, HinfError> {
        Self::with_delay(eval, k, dt, 1)
    }

    /// The loop with `delay` samples between the controller's reading of y_k = a(t_k⁻) and
    /// the first step its command acts on: 1 for a Jacobi master (the command acts from
    /// t_{k+1}), 0 for a sequential master that hands the plant's new outputs to the
    /// controller before stepping the plant again, 2 or more for a rig's extra latency.
    /// State [ξ, p = F_{k−1}, L_1 = F_k, …, L_delay, x_K] (no L for `delay` = 0).
    pub fn with_delay(
        eval: &StateSpace,
        k: &StateSpace,
        dt: f64,
        delay: usize,
    ) -> Result<Self, HinfError> {
        Self::close(&SampledPlant::new(eval, dt)?, k, delay)
    }

    /// [`SampledLoop::with_delay`] on an evaluation system sampled already.
    pub fn close(plant: &SampledPlant, k: &StateSpace, delay: usize) -> Result<Self, HinfError> {
        let Some(qd) = &plant.q else {
            return Err(HinfError::InvalidArgument(
                "SampledLoop::close: the sampled plant has no noise covariance (SampledPlant::dynamics)".into(),
            ));
        };
        let (a, c_f) = loop_from_sampled(plant, k, delay)?;
        let eval = &plant.eval;
        let n = eval.nstates();
        let ns = eval.noutputs() - 4;
        let nt = a.nrows();
        let mut q = DMatrix::zeros(nt, nt);
        q.view_mut((0, 0), (n, n)).copy_from(qd);
        let mut c_s = DMatrix::zeros(ns, nt);
        c_s.view_mut((0, 0), (ns, n)).copy_from(&eval.c.rows(4, ns));
        let dsf = eval.d.view((4, 4), (ns, 4)) * &c_f;
        c_s += dsf;
        Ok(SampledLoop {
            a,
            q,
            c_f,
            c_s,
            dt: plant.dt,
        })
    }

    /// Stationary statistics at the sample instants (discrete Lyapunov equation).
    ///
    /// # Errors
    /// [`HinfError::Unstable`] if the loop is not stable (no stationary statistics).
    pub fn stats(&self, weighted: bool) -> Result<Stats, HinfError> {
        match self.radius_and_stats(weighted)? {
            (_, Some(st)) => Ok(st),
            (rho, None) => Err(HinfError::Unstable(format!(
                "the sampled loop has spectral radius {rho}: no stationary statistics"
            ))),
        }
    }

    /// The spectral radius and, if it is below 1, the stationary statistics, from one real
    /// Schur form of the loop ([`SteinSchur`]).
    pub fn radius_and_stats(&self, weighted: bool) -> Result<(f64, Option<Stats>), HinfError> {
        let s = SteinSchur::new(&self.a)?;
        let rho = s.spectral_radius();
        if rho >= 1.0 {
            return Ok((rho, None));
        }
        let c = hinf::linalg::vstack(&[&self.c_f, &self.c_s])?;
        let cov = s.output_covariance(&self.q, &c)?;
        let st = stats_from(&cov, SIGNALS.len(), weighted);
        Ok((rho, Some(st)))
    }

    /// Spectral radius of the closed loop (< 1: the co-simulated loop is stable).
    pub fn spectral_radius(&self) -> Result<f64, HinfError> {
        spectral_radius(&self.a)
    }

    /// One-sided PSD [(m/s²)²/Hz] of signal row `row` of `c_s` at `f_hz`:
    /// S(f) = 2 dt Σ_i |c (zI − A)⁻¹ l_i|², z = e^{j2πf dt}, with L L' = Q (the sampled
    /// sequence's spectrum; its integral over 0..fs/2 is the variance).
    pub fn psd(&self, row: usize, f_hz: &[f64]) -> Result<Vec<f64>, HinfError> {
        if row >= self.c_s.nrows() {
            return Err(HinfError::InvalidArgument(format!(
                "psd: signal row {row} of {}",
                self.c_s.nrows()
            )));
        }
        // The dual system (Aᵀ, cᵀ, Lᵀ): its transfer function is the transpose of
        // c (zI − A)⁻¹ L, one input, so each point costs O(n²) in Hessenberg form.
        let l = cholesky_psd(&self.q);
        let dual = StateSpace::new(
            self.a.transpose(),
            self.c_s.rows(row, 1).transpose(),
            l.transpose(),
            DMatrix::zeros(l.ncols(), 1),
            Some(self.dt),
        )?;
        let fr = hinf::FreqResponse::new(&dual)?;
        let mut out = Vec::with_capacity(f_hz.len());
        for f in f_hz {
            let z = C64::from_polar(1.0, 2.0 * std::f64::consts::PI * f * self.dt);
            let h = fr.eval(z).map_err(|_| {
                HinfError::Singular("zI - A (closed-loop pole on the unit circle)".into())
            })?;
            out.push(2.0 * self.dt * h.iter().map(|v| v.norm_sqr()).sum::<f64>());
        }
        Ok(out)
    }
}

/// The state matrix of the sampled loop of [`SampledLoop::with_delay`] and the rows that
/// give the force F_k acting over [t_k, t_{k+1}] (no noise covariance: for stability checks).
pub fn loop_dynamics(
    eval: &StateSpace,
    k: &StateSpace,
    dt: f64,
    delay: usize,
) -> Result<(DMatrix<f64>, DMatrix<f64>), HinfError> {
    loop_from_sampled(&SampledPlant::dynamics(eval, dt)?, k, delay)
}

/// [`loop_dynamics`] on an evaluation system sampled already.
pub fn loop_from_sampled(
    plant: &SampledPlant,
    k: &StateSpace,
    delay: usize,
) -> Result<(DMatrix<f64>, DMatrix<f64>), HinfError> {
    if k.ninputs() != 4 || k.noutputs() != 4 {
        return Err(HinfError::Dimension(format!(
            "the controller must map the 4 measurements to the 4 forces; it has {} inputs and {} outputs",
            k.ninputs(),
            k.noutputs()
        )));
    }
    let eval = &plant.eval;
    let gd = &plant.forces;
    let n = eval.nstates();
    let nk = k.nstates();
    let ik = n + 4 + 4 * delay; // first controller state
    let nt = ik + nk;
    let ca = eval.c.rows(0, 4).into_owned();
    let da = eval.d.view((0, 4), (4, 4)).into_owned();
    // y = [Ca Da] [ξ; p]; v = Ck xk + Dk y
    let mut cy = DMatrix::zeros(4, nt);
    cy.view_mut((0, 0), (4, n)).copy_from(&ca);
    cy.view_mut((0, n), (4, 4)).copy_from(&da);
    let mut cv = &k.d * &cy;
    cv.view_mut((0, ik), (4, nk)).copy_from(&k.c);
    // F_k: the first delay stage, or v_k itself without delay
    let mut c_f = DMatrix::zeros(4, nt);
    if delay == 0 {
        c_f.copy_from(&cv);
    } else {
        for i in 0..4 {
            c_f[(i, n + 4 + i)] = 1.0;
        }
    }
    let mut a = DMatrix::zeros(nt, nt);
    a.view_mut((0, 0), (n, n)).copy_from(&gd.a);
    // ξ+ = Ad ξ + Bd F_k ; p+ = F_k
    let ax = a.rows(0, n) + &gd.b * &c_f;
    a.rows_mut(0, n).copy_from(&ax);
    a.rows_mut(n, 4).copy_from(&c_f);
    // L_j+ = L_{j+1}, L_delay+ = v
    for j in 1..delay {
        for i in 0..4 {
            a[(n + 4 + 4 * (j - 1) + i, n + 4 + 4 * j + i)] = 1.0;
        }
    }
    if delay > 0 {
        a.rows_mut(n + 4 + 4 * (delay - 1), 4).copy_from(&cv);
    }
    // xk+ = Ak xk + Bk y
    let mut ak = &k.b * &cy;
    ak.view_mut((0, ik), (nk, nk)).copy_from(&k.a);
    a.rows_mut(ik, nk).copy_from(&ak);
    Ok((a, c_f))
}

use hinf::linalg::C64;

/// A factor L with L Lᵀ = Q for a symmetric positive semidefinite Q (eigen-decomposition,
/// negative round-off eigenvalues clipped to zero).
fn cholesky_psd(q: &DMatrix<f64>) -> DMatrix<f64> {
    let e = nalgebra::SymmetricEigen::new(q.clone());
    let mut l = e.eigenvectors.clone();
    for (j, lam) in e.eigenvalues.iter().enumerate() {
        let s = lam.max(0.0).sqrt();
        for i in 0..l.nrows() {
            l[(i, j)] *= s;
        }
    }
    l
}

/// Mean of the one-sided PSD over [f_lo, f_hi] (31 points, trapezoidal).
pub fn band_mean(lp: &SampledLoop, row: usize, f_lo: f64, f_hi: f64) -> Result<f64, HinfError> {
    let n = 31;
    let f: Vec<f64> = (0..n)
        .map(|i| f_lo + (f_hi - f_lo) * i as f64 / (n - 1) as f64)
        .collect();
    let s = lp.psd(row, &f)?;
    let mut acc = 0.0;
    for i in 0..n - 1 {
        acc += 0.5 * (s[i] + s[i + 1]);
    }
    Ok(acc / (n - 1) as f64)
}

/// Spectral radius of the sampled closed loop (stability of the co-simulated loop).
pub fn sampled_spectral_radius(
    eval: &StateSpace,
    k: &StateSpace,
    dt: f64,
) -> Result<f64, HinfError> {
    SampledLoop::new(eval, k, dt)?.spectral_radius()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An unstable loop has a spectral radius and no statistics; a sampled plant needs a
    /// positive period and the evaluation system's shape; a dynamics-only plant closes no
    /// loop with statistics.
    #[test]
    fn unstable_loops_and_bad_plants_are_errors() {
        let lp = SampledLoop {
            a: DMatrix::from_row_slice(2, 2, &[1.5, 0.0, 0.0, 0.5]),
            q: DMatrix::identity(2, 2),
            c_f: DMatrix::zeros(4, 2),
            c_s: DMatrix::zeros(1, 2),
            dt: 0.01,
        };
        let (rho, st) = lp.radius_and_stats(false).unwrap();
        assert!((rho - 1.5).abs() < 1e-15 && st.is_none());
        assert!(matches!(lp.stats(false), Err(HinfError::Unstable(_))));
        let eval = evaluation_system(&PlantParams::default(), &Weights::default(), None).unwrap();
        for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert!(SampledPlant::new(&eval, dt).is_err(), "dt {dt}");
        }
        let wrong = eval.subsystem(&[0, 1, 2, 3], &[0, 1, 2, 3]).unwrap();
        assert!(matches!(
            SampledPlant::new(&wrong, 1e-3),
            Err(HinfError::Dimension(_))
        ));
        let dynamics = SampledPlant::dynamics(&eval, 1e-3).unwrap();
        let k = StateSpace::gain(DMatrix::zeros(4, 4), Some(1e-3));
        assert!(loop_from_sampled(&dynamics, &k, 1).is_ok());
        let k3 = StateSpace::gain(DMatrix::zeros(3, 4), Some(1e-3));
        assert!(matches!(
            loop_from_sampled(&dynamics, &k3, 1),
            Err(HinfError::Dimension(_))
        ));
        assert!(matches!(
            SampledLoop::close(&dynamics, &k, 1),
            Err(HinfError::InvalidArgument(_))
        ));
    }

    /// Two independent AR(1) sequences x⁺ = a x + w (variance q) and a signal that sums
    /// them: S(f) = 2 dt Σ q_i / |z − a_i|², and the PSD integrates to the variance.
    #[test]
    fn psd_of_ar1_sum() {
        let dt = 0.01;
        let (a1, a2, q1, q2) = (0.9, -0.5, 2.0, 0.5);
        let lp = SampledLoop {
            a: DMatrix::from_row_slice(2, 2, &[a1, 0.0, 0.0, a2]),
            q: DMatrix::from_row_slice(2, 2, &[q1, 0.0, 0.0, q2]),
            c_f: DMatrix::zeros(4, 2),
            c_s: DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 0.0]),
            dt,
        };
        let f: Vec<f64> = (0..=500).map(|i| i as f64 * 0.1).collect();
        let s = lp.psd(0, &f).unwrap();
        for (fi, si) in f.iter().zip(&s) {
            let z = C64::from_polar(1.0, 2.0 * std::f64::consts::PI * fi * dt);
            let exact = 2.0 * dt * (q1 / (z - a1).norm_sqr() + q2 / (z - a2).norm_sqr());
            assert!(
                (si - exact).abs() <= 1e-12 * exact,
                "f {fi}: {si} vs {exact}"
            );
        }
        // ∫₀^{fs/2} S df = variance = q1/(1−a1²) + q2/(1−a2²)
        let var: f64 = s.windows(2).map(|w| 0.05 * (w[0] + w[1])).sum();
        let exact = q1 / (1.0 - a1 * a1) + q2 / (1.0 - a2 * a2);
        assert!((var - exact).abs() < 2e-3 * exact, "{var} vs {exact}");
        let st = lp.stats(false).unwrap();
        assert!((st.rms[0].powi(2) - exact).abs() < 1e-9 * exact);
        assert!(lp.psd(2, &f).is_err());
        // a pole on the unit circle is an error, not a number
        let mut on = lp.clone();
        on.a[(0, 0)] = 1.0;
        assert!(on.psd(0, &[0.0]).is_err());
    }
}
