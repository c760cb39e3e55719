//! What a design must survive outside the nominal loop: the loop delay of other masters and
//! rigs, sensor bias, and other cars (crate README, "Robustness").
//!
//! * Loop delay: a Jacobi master (every output read, every input set, then every FMU
//!   stepped) closes the loop with one sample between the controller's reading y_k and the
//!   force it commands ([`crate::analysis::SampledLoop::with_delay`], delay 1, the design
//!   model); a sequential (Gauss–Seidel) master that steps the plant first hands the
//!   controller the new outputs and removes that sample (delay 0); a rig adds its own
//!   latency (2 and more).
//! * Sensor bias: the steady force from a constant offset on the measurements is the
//!   controller's DC gain K(1) (discrete) or K(0) (continuous) times the offset, because the
//!   plant's accelerations have no DC response to a constant force.
//! * The car: body mass and inertias, tyre stiffness, dampers and the Table 4 subjects.

use crate::analysis::{
    evaluation_system, loop_from_sampled, SampledLoop, SampledPlant, Stats, SIGNALS,
};
use crate::weights::Weights;
use hinf::linalg::spectral_radius;
use hinf::{HinfError, StateSpace};
use nalgebra::DMatrix;
use serde::Serialize;
use vehicle_model::{PlantParams, Subject};

/// The loop delays every design is checked at (samples).
pub const DELAYS: [usize; 3] = [0, 1, 2];

/// Bound on the controllers' DC gain [N per m/s²]: a bias of 0.1 m/s² then commands less
/// than 50 N in steady state.
pub const DC_GAIN_BOUND: f64 = 500.0;

/// The sampled loop at one loop delay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayStats {
    /// Samples between the controller's reading and the first step its command acts on.
    pub delay: usize,
    /// Spectral radius of the sampled loop (< 1: stable).
    pub spectral_radius: f64,
    /// Stationary RMS force [N] (None if unstable).
    pub rms_force_n: Option<f64>,
    /// Stationary Wk-weighted RMS of [`SIGNALS`] [m/s²] (None if unstable).
    pub weighted_rms: Option<Vec<f64>>,
}

impl DelayStats {
    /// The record of a loop at `delay` with spectral radius `rho` and its statistics (None
    /// if unstable).
    pub fn from_loop(delay: usize, rho: f64, stats: Option<&Stats>) -> Self {
        DelayStats {
            delay,
            spectral_radius: rho,
            rms_force_n: stats.map(|s| s.rms_force_n),
            weighted_rms: stats.map(|s| s.weighted_rms.clone()),
        }
    }
}

/// Statistics of the sampled loop at each of `delays` (`eval` with the Wk weighting).
pub fn delay_stats(
    eval: &StateSpace,
    k: &StateSpace,
    dt: f64,
    delays: &[usize],
) -> Result<Vec<DelayStats>, HinfError> {
    let plant = SampledPlant::new(eval, dt)?;
    delays
        .iter()
        .map(|&delay| {
            let (rho, st) = SampledLoop::close(&plant, k, delay)?.radius_and_stats(true)?;
            Ok(DelayStats::from_loop(delay, rho, st.as_ref()))
        })
        .collect()
}

/// Spectral radius of the sampled loop of the plant `eval` ([`evaluation_system`]) and the
/// discrete controller `k` at sample period `dt` for each of `delays`
/// ([`crate::analysis::loop_dynamics`], no noise covariance): the stability part of [`delay_stats`], for
/// checks that need no statistics (a controller synthesized at an FMU's initialization).
pub fn delay_radii(
    eval: &StateSpace,
    k: &StateSpace,
    dt: f64,
    delays: &[usize],
) -> Result<Vec<(usize, f64)>, HinfError> {
    let plant = SampledPlant::dynamics(eval, dt)?;
    Ok(delays
        .iter()
        .copied()
        .zip(loop_radii(&plant, k, delays)?)
        .collect())
}

/// Spectral radius of the sampled loop of `plant` and `k` at each of `delays`.
pub fn loop_radii(
    plant: &SampledPlant,
    k: &StateSpace,
    delays: &[usize],
) -> Result<Vec<f64>, HinfError> {
    delays
        .iter()
        .map(|&d| spectral_radius(&loop_from_sampled(plant, k, d)?.0))
        .collect()
}

/// The controller's DC gain from each measurement (column) to each force (row)
/// [N per m/s²]: K(1) = D + C (I − A)⁻¹ B for a discrete controller, K(0) = D − C A⁻¹ B for a
/// continuous one (LU solve).
pub fn dc_gain(k: &StateSpace) -> Result<DMatrix<f64>, HinfError> {
    let n = k.nstates();
    let m = if k.dt.is_some() {
        DMatrix::identity(n, n) - &k.a
    } else {
        -k.a.clone()
    };
    let x = m.lu().solve(&k.b).ok_or_else(|| {
        HinfError::Singular("the controller has a pole at DC (z = 1 or s = 0)".into())
    })?;
    Ok(&k.d + &k.c * x)
}

/// Largest |entry| of a matrix.
pub fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0f64, |acc, x| acc.max(x.abs()))
}

/// One car of the robustness grid.
#[derive(Debug, Clone)]
pub struct Car {
    /// What differs from the nominal car, e.g. "Mb x0.8 I x1.3 Kt x0.8 C x0.7".
    pub name: String,
    pub params: PlantParams,
}

/// The robustness grid: every corner of body mass and both body inertias 0.8..1.3×, tyre
/// stiffness ±20 % and both dampers ±30 % (16 cars, nominal passengers), and each Table 4
/// subject in either front seat of the nominal car (6 cars).
pub fn car_grid() -> Vec<Car> {
    let mut out = Vec::new();
    for &m in &[0.8, 1.3] {
        for &i in &[0.8, 1.3] {
            for &kt in &[0.8, 1.2] {
                for &c in &[0.7, 1.3] {
                    let mut p = PlantParams::default();
                    p.vehicle.mb *= m;
                    p.vehicle.ir *= i;
                    p.vehicle.ip *= i;
                    p.vehicle.kt *= kt;
                    p.vehicle.cf *= c;
                    p.vehicle.cr *= c;
                    out.push(Car {
                        name: format!("Mb x{m} I x{i} Kt x{kt} C x{c}"),
                        params: p,
                    });
                }
            }
        }
    }
    for subj in Subject::ALL.into_iter().skip(1) {
        for seat in 0..2 {
            let mut p = PlantParams::default();
            p.seats[seat].passenger = subj.passenger();
            out.push(Car {
                name: format!("{subj:?} in seat {}", seat + 1),
                params: p,
            });
        }
    }
    out
}

/// The grid's result at one loop delay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridStats {
    pub delay: usize,
    /// Largest spectral radius over the grid.
    pub worst_spectral_radius: f64,
    /// The car that gave it.
    pub worst_car: String,
    /// Cars whose loop is unstable at this delay.
    pub unstable: Vec<String>,
}

/// Spectral radius of the sampled loop of `k` over [`car_grid`] at each of `delays`.
pub fn grid_stability(
    w: &Weights,
    k: &StateSpace,
    dt: f64,
    delays: &[usize],
) -> Result<Vec<GridStats>, HinfError> {
    let cars = car_grid();
    let radii = cars
        .iter()
        .map(|car| {
            let plant = SampledPlant::dynamics(&evaluation_system(&car.params, w, None)?, dt)?;
            loop_radii(&plant, k, delays)
        })
        .collect::<Result<Vec<_>, HinfError>>()?;
    let names: Vec<&str> = cars.iter().map(|c| c.name.as_str()).collect();
    Ok(grid_from_radii(&names, &radii, delays))
}

/// The grid's result at each of `delays` from the spectral radii of each car (`radii[car]`
/// at `delays`, [`loop_radii`]).
pub fn grid_from_radii(names: &[&str], radii: &[Vec<f64>], delays: &[usize]) -> Vec<GridStats> {
    delays
        .iter()
        .enumerate()
        .map(|(j, &delay)| {
            let mut g = GridStats {
                delay,
                worst_spectral_radius: 0.0,
                worst_car: String::new(),
                unstable: vec![],
            };
            for (name, r) in names.iter().zip(radii) {
                let rho = r[j];
                if rho > g.worst_spectral_radius {
                    g.worst_spectral_radius = rho;
                    g.worst_car = name.to_string();
                }
                if rho >= 1.0 {
                    g.unstable.push(name.to_string());
                }
            }
            g
        })
        .collect()
}

/// One vehicle corner of the grid at the nominal delay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CornerStats {
    pub car: String,
    /// Spectral radius of the sampled loop.
    pub spectral_radius: f64,
    /// Head-1 Wk-weighted RMS [m/s²] (None if unstable).
    pub head1_weighted_rms: Option<f64>,
    /// RMS force [N] (None if unstable).
    pub rms_force_n: Option<f64>,
}

/// The number of vehicle corners at the head of [`car_grid`].
pub const CORNERS: usize = 16;

impl CornerStats {
    /// The record of `car`'s loop with spectral radius `rho` and its statistics (None if
    /// unstable).
    pub fn from_loop(car: &str, rho: f64, stats: Option<&Stats>) -> Result<Self, HinfError> {
        let head1 = SIGNALS
            .iter()
            .position(|s| *s == "head1.az")
            .ok_or_else(|| HinfError::InvalidArgument("head1.az not evaluated".into()))?;
        Ok(CornerStats {
            car: car.to_string(),
            spectral_radius: rho,
            head1_weighted_rms: stats.map(|s| s.weighted_rms[head1]),
            rms_force_n: stats.map(|s| s.rms_force_n),
        })
    }
}

/// Head-1 Wk RMS and RMS force at the nominal delay for the [`CORNERS`] vehicle corners of
/// [`car_grid`].
pub fn corner_stats(
    w: &Weights,
    wk: &StateSpace,
    k: &StateSpace,
    dt: f64,
) -> Result<Vec<CornerStats>, HinfError> {
    car_grid()
        .into_iter()
        .take(CORNERS)
        .map(|car| {
            let eval = evaluation_system(&car.params, w, Some(wk))?;
            let (rho, st) = SampledLoop::new(&eval, k, dt)?.radius_and_stats(true)?;
            CornerStats::from_loop(&car.name, rho, st.as_ref())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dc_gain_of_known_systems() {
        // x+ = 0.5 x + y, v = x + 2 y: K(1) = 2 + 1/(1 − 0.5) = 4
        let k = StateSpace::new(
            DMatrix::from_element(1, 1, 0.5),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 2.0),
            Some(1e-3),
        )
        .unwrap();
        assert!((dc_gain(&k).unwrap()[(0, 0)] - 4.0).abs() < 1e-12);
        // ẋ = −2 x + y, v = 3 x: K(0) = 3/2
        let k = StateSpace::new(
            DMatrix::from_element(1, 1, -2.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 3.0),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        assert!((dc_gain(&k).unwrap()[(0, 0)] - 1.5).abs() < 1e-12);
        // an integrator has no DC gain: an error, not a number
        let k = StateSpace::new(
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::zeros(1, 1),
            Some(1e-3),
        )
        .unwrap();
        assert!(dc_gain(&k).is_err());
    }

    #[test]
    fn grid_has_every_corner_and_subject() {
        let g = car_grid();
        assert_eq!(g.len(), 22);
        assert!(g.iter().any(|c| c.name == "Mb x1.3 I x0.8 Kt x1.2 C x0.7"));
        assert!(g.iter().any(|c| c.name == "Subject2 in seat 2"));
        assert!(g.iter().all(|c| c.params.validate().is_ok()));
    }
}
