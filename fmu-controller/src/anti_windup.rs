//! Model-recovery anti-windup for the saturated loop of an open-loop unstable controller.
//!
//! # What it computes
//! With the unlimited command v_k and the applied force u_k = sat(v_k), a model of the plant's
//! response to the clipping error Δ_k = u_k − v_k,
//!
//! ```text
//! ξ_{k+1} = Φ ξ_k + Γ_F Δ_{k−d},    ŷ_{k+1} = C_a ξ_{k+1} + D_aF Δ_{k−d},
//! ```
//!
//! is subtracted from the measurements: the controller reads y_k − ŷ_k. Δ_{k−d} is the
//! clipping error of the force the plant applies from t_k to t_{k+1}, d the loop delay in
//! samples (a Jacobi master applies the command of the step at t_{k−1} from t_k on, d = 1,
//! the design loop delay; a sequential master d = 0; a rig's latency adds to it).
//! If the model equals the plant, y − ŷ is the measurement the unlimited command would have
//! produced, so the controller runs the unconstrained linear loop, stable by design, whatever
//! the saturation does; the plant, stable itself, only sees a bounded force. Without
//! saturation Δ = 0, ŷ = 0 and the controller is unchanged.
//!
//! # Method
//! The plant model is the vehicle model with its default parameters (`PlantParams::default()`,
//! the plant FMU's start values) from the forces F1..F4 to the accelerations a1..a4, discretized
//! exactly for a piecewise-constant input ([`ZohDiscretization`], the plant FMU's own
//! integrator). This is the IMC / model-recovery anti-windup with zero stabilizing feedback
//! (the plant is exponentially stable), the simplest member of the family.
//!
//! # Why not the observer form
//! The observer-form correction x⁺ += L (u − v) (Kothare et al. 1994) stabilizes the
//! controller's own unstable mode under saturation but not the saturated loop of the
//! Passenger design (whose H∞ controller has an unstable pair at 14.9 Hz, |z| = 1.024): on the
//! class C road at 16.6 m/s with force_limit 1500 N its loop falls into a 1.2 Hz limit cycle
//! (head-1 Wk RMS 1.50 to 1.60 m/s² against the passive car's 0.91, any observer weight from
//! 1e-3 to 1e3), plain clipping into a 14.9 Hz one (1.14); model recovery gives 0.37 (500 N: 0.69;
//! 50 N: 0.89). Measured with the monolithic loop (`closed-loop`, 20 s, seed 7) on the 2-vCPU
//! AMD EPYC VM. Open-loop stable controllers (Seat, CoG) are better clipped as they are
//! (0.28 and 0.65 at 1500 N against 0.41 and 0.68 with model recovery), so only unstable ones
//! get it ([`needs_anti_windup`]).
//!
//! # References
//! L. Zaccarian, A. R. Teel, *Modern Anti-windup Synthesis*, Princeton University Press 2011,
//! ch. 4 ("model recovery anti-windup"); A. Zheng, M. V. Kothare, M. Morari, "Anti-windup
//! design for internal model control", Int. J. Control 60 (1994) 1015–1024; M. V. Kothare,
//! P. J. Campo, M. Morari, C. N. Nett, "A unified framework for the study of anti-windup
//! designs", Automatica 30 (1994) 1869–1883.

use nalgebra::DMatrix;
use vehicle_model::{ModelError, PlantParams, ZohDiscretization};

/// Whether a discrete controller with state matrix `a` gets the anti-windup: it is not
/// Schur stable (spectral radius ≥ 1), so clipping can let its state grow without bound.
pub fn needs_anti_windup(a: &DMatrix<f64>) -> Result<bool, hinf::HinfError> {
    Ok(a.nrows() > 0 && hinf::linalg::spectral_radius(a)? >= 1.0)
}

/// The anti-windup of a discrete controller with state matrix `a` at sample period `dt` [s]
/// and loop delay `delay` [samples] (the rule of the FMU and of the `closed-loop` reference):
/// a [`ModelRecovery`] of the plant at its default parameters if the controller is open-loop unstable ([`needs_anti_windup`]),
/// `None` if it is stable (clipped as it is). Errors as text (eigenvalues, plant model).
pub fn for_controller(
    a: &DMatrix<f64>,
    dt: f64,
    delay: usize,
) -> Result<Option<ModelRecovery>, String> {
    if !needs_anti_windup(a).map_err(|e| format!("controller eigenvalues: {e}"))? {
        return Ok(None);
    }
    ModelRecovery::with_delay(&PlantParams::default(), dt, delay)
        .map(Some)
        .map_err(|e| format!("anti-windup plant model: {e}"))
}

/// The plant model and its state (no allocation per sample).
#[derive(Debug, Clone)]
pub struct ModelRecovery {
    zoh: ZohDiscretization,
    /// Model state ξ.
    x: Vec<f64>,
    /// ŷ at the next sample: subtracted from the measurements.
    y: [f64; 4],
    /// Clipping errors Δ_{k−d} … Δ_{k−1} of the loop delay, oldest first (4 d values).
    pending: Vec<f64>,
    work: Vec<f64>,
}

impl ModelRecovery {
    /// The model for the sample period `dt` [s] and the plant `params` at the design loop
    /// delay of one sample.
    pub fn new(params: &PlantParams, dt: f64) -> Result<Self, ModelError> {
        Self::with_delay(params, dt, 1)
    }

    /// The model for the sample period `dt` [s], the plant `params` and a loop delay of
    /// `delay` samples between the controller's sample and the first step its command acts on.
    pub fn with_delay(params: &PlantParams, dt: f64, delay: usize) -> Result<Self, ModelError> {
        let lin = params.build()?;
        let f_cols: Vec<usize> = (1..=4)
            .map(|i| lin.input_index(&format!("F{i}")))
            .collect::<Result<_, _>>()?;
        let a_rows: Vec<usize> = (1..=4)
            .map(|i| lin.output_index(&format!("a{i}")))
            .collect::<Result<_, _>>()?;
        let n = lin.a.nrows();
        let b = DMatrix::from_fn(n, 4, |i, j| lin.b[(i, f_cols[j])]);
        let c = DMatrix::from_fn(4, n, |i, j| lin.c[(a_rows[i], j)]);
        let d = DMatrix::from_fn(4, 4, |i, j| lin.d[(a_rows[i], f_cols[j])]);
        let zoh = ZohDiscretization::with_outputs(&lin.a, &b, &c, &d, dt)?;
        let work = vec![0.0; zoh.work_len()];
        Ok(ModelRecovery {
            zoh,
            x: vec![0.0; n],
            y: [0.0; 4],
            pending: vec![0.0; 4 * delay],
            work,
        })
    }

    /// ŷ_k, to subtract from the measurements y_k before the controller reads them.
    pub fn correction(&self) -> &[f64; 4] {
        &self.y
    }

    /// After the controller's sample k with the unlimited command `v` and the applied `u`:
    /// steps the model with the clipping error of the force the plant applies now (that of
    /// sample k − d) and keeps Δ_k = u − v for the samples to come.
    pub fn advance(&mut self, v: &[f64], u: &[f64]) -> Result<(), ModelError> {
        let mut delta = [0.0; 4];
        for ((di, ui), vi) in delta.iter_mut().zip(u).zip(v) {
            *di = ui - vi;
        }
        let applied = match self.pending.get(..4) {
            None => delta,
            Some(oldest) => {
                let mut a = [0.0; 4];
                a.copy_from_slice(oldest);
                let n = self.pending.len();
                self.pending.copy_within(4.., 0);
                self.pending[n - 4..].copy_from_slice(&delta);
                a
            }
        };
        self.zoh
            .step_with_outputs(&mut self.x, &applied, &mut self.y, &mut self.work)?;
        Ok(())
    }

    /// Number of model states.
    pub fn n_states(&self) -> usize {
        self.x.len()
    }

    /// Length of [`Self::state`]: n model states, ŷ (4) and the pending clipping errors (4 d).
    pub fn state_len(&self) -> usize {
        self.x.len() + 4 + self.pending.len()
    }

    /// The state `[ξ; ŷ; Δ…]` ([`Self::state_len`] values), for fmi2GetFMUstate and
    /// serialization.
    pub fn state(&self) -> impl Iterator<Item = f64> + '_ {
        self.x
            .iter()
            .chain(self.y.iter())
            .chain(self.pending.iter())
            .copied()
    }

    /// Sets the state from `[ξ; ŷ; Δ…]`; false if the length is not [`Self::state_len`].
    pub fn set_state(&mut self, s: &[f64]) -> bool {
        let n = self.x.len();
        if s.len() != self.state_len() {
            return false;
        }
        self.x.copy_from_slice(&s[..n]);
        self.y.copy_from_slice(&s[n..n + 4]);
        self.pending.copy_from_slice(&s[n + 4..]);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    #[test]
    fn inactive_without_saturation() {
        let mut m = ModelRecovery::new(&PlantParams::default(), 1e-3).unwrap();
        for k in 0..50 {
            let v = [k as f64, -2.0 * k as f64, 3.0, 0.0];
            m.advance(&v, &v).unwrap();
            assert_eq!(m.correction(), &[0.0; 4]);
        }
    }

    /// The model's correction is the plant's response to the clipping error, one sample late:
    /// with a clipping error at sample 0 only, ŷ_1 is still 0 (that force is applied from
    /// t_1 on), ŷ_2 = C Γ Δ + D Δ, and ŷ follows the plant's exact-ZOH response after that.
    #[test]
    fn correction_is_the_plants_response_to_the_clipping_error_one_sample_late() {
        let p = PlantParams::default();
        let dt = 1e-3;
        let mut m = ModelRecovery::new(&p, dt).unwrap();
        let lin = p.build().unwrap();
        let zoh = ZohDiscretization::new(&lin.a, &lin.b, dt).unwrap();
        let rows: Vec<usize> = (1..=4)
            .map(|i| lin.output_index(&format!("a{i}")).unwrap())
            .collect();
        let f1 = lin.input_index("F1").unwrap();
        // sample 0: v = 1000 on F1 clipped to 400
        m.advance(&[1000.0, 0.0, 0.0, 0.0], &[400.0, 0.0, 0.0, 0.0])
            .unwrap();
        assert_eq!(m.correction(), &[0.0; 4]);
        let n = lin.a.nrows();
        let (mut x, mut s) = (DVector::zeros(n), DVector::zeros(n));
        let mut u = DVector::zeros(lin.b.ncols());
        u[f1] = -600.0;
        for k in 1..20 {
            m.advance(&[0.0; 4], &[0.0; 4]).unwrap();
            let uk = if k == 1 {
                u.clone()
            } else {
                DVector::zeros(u.len())
            };
            zoh.step(&mut x, &uk, &mut s).unwrap();
            let y = &lin.c * &x + &lin.d * &uk;
            for (i, &r) in rows.iter().enumerate() {
                let e = (m.correction()[i] - y[r]).abs();
                assert!(
                    e <= 1e-9 * y[r].abs().max(1e-6),
                    "sample {k}, a{}: {e}",
                    i + 1
                );
            }
            if k == 1 {
                assert!(
                    m.correction()[0].abs() > 0.1,
                    "the clipping error shows in a1"
                );
            }
        }
    }

    /// With a loop delay of d samples the clipping error of sample 0 shows in ŷ from sample
    /// d + 1 on, and the response is the one of delay 1 shifted by d − 1 samples.
    #[test]
    fn the_correction_waits_for_the_loop_delay() {
        let p = PlantParams::default();
        let run = |delay: usize| -> Vec<[f64; 4]> {
            let mut m = ModelRecovery::with_delay(&p, 1e-3, delay).unwrap();
            let mut out = vec![];
            for k in 0..12 {
                let (v, u) = if k == 0 {
                    ([1000.0, 0.0, 0.0, 0.0], [400.0, 0.0, 0.0, 0.0])
                } else {
                    ([0.0; 4], [0.0; 4])
                };
                m.advance(&v, &u).unwrap();
                out.push(*m.correction());
            }
            out
        };
        let (d0, d1, d3) = (run(0), run(1), run(3));
        assert!(d0[0][0].abs() > 0.1, "delay 0: at once");
        assert_eq!(d1[0], [0.0; 4]);
        assert!(d3[..3].iter().all(|y| *y == [0.0; 4]));
        for k in 0..8 {
            assert_eq!(d0[k], d1[k + 1], "delay 0 vs 1, sample {k}");
            assert_eq!(d1[k + 1], d3[k + 3], "delay 1 vs 3, sample {k}");
        }
        let m = ModelRecovery::with_delay(&p, 1e-3, 3).unwrap();
        assert_eq!(m.state_len(), m.n_states() + 4 + 12);
    }

    #[test]
    fn state_round_trips() {
        let mut m = ModelRecovery::new(&PlantParams::default(), 1e-3).unwrap();
        m.advance(&[900.0, 0.0, 0.0, 0.0], &[500.0, 0.0, 0.0, 0.0])
            .unwrap();
        m.advance(&[0.0; 4], &[0.0; 4]).unwrap();
        let s: Vec<f64> = m.state().collect();
        assert_eq!(s.len(), m.n_states() + 8);
        assert_eq!(s.len(), m.state_len());
        let mut m2 = ModelRecovery::new(&PlantParams::default(), 1e-3).unwrap();
        assert!(m2.set_state(&s));
        assert!(!m2.set_state(&s[1..]));
        m.advance(&[0.0; 4], &[0.0; 4]).unwrap();
        m2.advance(&[0.0; 4], &[0.0; 4]).unwrap();
        assert_eq!(m.correction(), m2.correction());
    }

    #[test]
    fn only_unstable_controllers_need_it() {
        let stable = DMatrix::from_row_slice(2, 2, &[0.5, 1.0, 0.0, 0.9]);
        let unstable = DMatrix::from_row_slice(2, 2, &[1.01, 1.0, 0.0, 0.9]);
        assert!(!needs_anti_windup(&stable).unwrap());
        assert!(needs_anti_windup(&unstable).unwrap());
        assert!(!needs_anti_windup(&DMatrix::zeros(0, 0)).unwrap());
    }
}
