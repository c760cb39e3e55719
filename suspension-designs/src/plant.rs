//! Generalized plants of the designs (paper §3, Fig. 6, and the Occupants design that weighs
//! every occupied seat's head), built from the plant crate's own matrices, in continuous time
//! and for the sampled loop a co-simulation master runs.

use crate::tf::append_all;
use crate::weights::{Design, Weights};
use hinf::{c2d_tustin, c2d_zoh, HinfError, StateSpace};
use nalgebra::DMatrix;
use std::f64::consts::PI;
use vehicle_model::{LinearPlant, PlantParams};

/// The design model: for the paper's designs that of its Table 3, the vehicle with one
/// passenger, front-left; for [`Design::Occupants`] both front passengers (as in the
/// evaluation plant) and each rear seat whose head has a positive weight.
pub fn design_plant_params(design: Design, w: &Weights) -> PlantParams {
    let mut p = PlantParams::default();
    let heads = w.occupants_head();
    for (k, s) in p.seats.iter_mut().enumerate() {
        s.occupied = match design {
            Design::Occupants => k < 2 || heads[k] > 0.0,
            _ => k == 0,
        };
    }
    p
}

fn row(lin: &LinearPlant, name: &str) -> Result<usize, HinfError> {
    lin.output_index(name)
        .map_err(|e| HinfError::InvalidArgument(e.to_string()))
}

/// The road model of the design, per wheel: white noise w_g → Q_d(s) (eq 16) → road
/// velocity → 1/(s + a) → road displacement z_r, scaled so that z_r has the ISO 8608 PSD of
/// the design road class above the cut-off. States per wheel: [q, q̇, z_r].
fn road_block(w: &Weights, road: Road) -> (DMatrix<f64>, DMatrix<f64>) {
    let wd = match road {
        Road::Design => 2.0 * PI * w.road_filter_hz,
        Road::Iso => 0.0,
    };
    let a_cut = 2.0 * PI * w.road_cutoff_cycles_per_m * w.speed;
    let b = w.road_velocity_gain();
    let mut a = DMatrix::zeros(3, 3);
    let mut bb = DMatrix::zeros(3, 1);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -wd * wd;
    a[(1, 1)] = -2.0 * w.road_zeta * wd;
    match road {
        Road::Design => {
            bb[(1, 0)] = wd * wd * b;
            a[(2, 0)] = 1.0;
        }
        Road::Iso => {
            // q, q̇ unused (decoupled, stable); the road velocity is white: ż_r = b w − a z_r
            a[(0, 0)] = -1.0;
            a[(1, 1)] = -1.0;
            a[(1, 0)] = 0.0;
            a[(0, 1)] = 0.0;
            bb[(2, 0)] = b;
        }
    }
    a[(2, 2)] = -a_cut;
    (a, bb)
}

/// Which road model drives the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Road {
    /// The design model: white noise → Q_d (eq 16) → velocity → 1/(s + a) → displacement.
    Design,
    /// The evaluation road: ISO 8608 (waviness 2: white velocity) with the same cut-off.
    Iso,
}

/// The plant with its road model: inputs [w_g (4), F (4)], outputs: the rows of `outputs`
/// of the linear plant. States: [plant states, 4 × (q, q̇, z_r)].
pub fn plant_with_road(
    lin: &LinearPlant,
    w: &Weights,
    road: Road,
    outputs: &[&str],
) -> Result<StateSpace, HinfError> {
    let np = lin.a.nrows();
    let n = np + 12;
    let (ar, br) = road_block(w, road);
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 8);
    a.view_mut((0, 0), (np, np)).copy_from(&lin.a);
    for i in 0..4 {
        let o = np + 3 * i;
        a.view_mut((o, o), (3, 3)).copy_from(&ar);
        b.view_mut((o, i), (3, 1)).copy_from(&br);
        // road displacement state drives plant input zr_i
        for r in 0..np {
            a[(r, o + 2)] = lin.b[(r, i)];
        }
        for r in 0..np {
            b[(r, 4 + i)] = lin.b[(r, 4 + i)];
        }
    }
    let mut c = DMatrix::zeros(outputs.len(), n);
    let mut d = DMatrix::zeros(outputs.len(), 8);
    for (k, name) in outputs.iter().enumerate() {
        let j = row(lin, name)?;
        for r in 0..np {
            c[(k, r)] = lin.c[(j, r)];
        }
        for i in 0..4 {
            c[(k, np + 3 * i + 2)] = lin.d[(j, i)];
            d[(k, 4 + i)] = lin.d[(j, 4 + i)];
        }
    }
    StateSpace::new(a, b, c, d, None)
}

/// The controller that runs on the raw measurements: the synthesized `k` (which sees the
/// washed-out measurements of the generalized plant) behind the washout, if any.
pub fn implemented_controller(
    k: &StateSpace,
    w: &Weights,
    design: Design,
) -> Result<StateSpace, HinfError> {
    if w.measurement_filter(design)?.is_some() {
        measurement_block(w, design, k.dt)?.series(k)
    } else {
        Ok(k.clone())
    }
}

/// Names of the four measured accelerations.
pub const MEASUREMENTS: [&str; 4] = ["a1", "a2", "a3", "a4"];

/// The performance outputs of the plant: z1's outputs, then vcg and zt1..4.
fn perf_outputs(design: Design, w: &Weights) -> Vec<&'static str> {
    let mut o: Vec<&'static str> = design.z1_outputs(w).into_iter().map(|(n, _)| n).collect();
    o.extend(["vcg", "zt1", "zt2", "zt3", "zt4"]);
    o
}

/// The diagonal weight block diag(K_w1 g_i W1 (each z1 output, relative weight g_i), K_w2 W2,
/// K_w3 W3 ×4, K_w4 W4 ×4).
fn weight_block(design: Design, w: &Weights, kw1: f64) -> Result<StateSpace, HinfError> {
    let mut parts = Vec::new();
    for (_, g) in design.z1_outputs(w) {
        parts.push(w.w1(kw1 * g)?);
    }
    parts.push(w.w2()?);
    for _ in 0..4 {
        parts.push(w.w3()?);
    }
    for _ in 0..4 {
        parts.push(w.w4()?);
    }
    append_all(&parts)
}

/// The block on the four measurements: identity, or the washout of each (`washout_hz` > 0).
fn measurement_block(
    w: &Weights,
    design: Design,
    dt: Option<f64>,
) -> Result<StateSpace, HinfError> {
    if let Some(f) = w.measurement_filter(design)? {
        let hp = append_all(&[f.clone(), f.clone(), f.clone(), f])?;
        match dt {
            None => Ok(hp),
            Some(dt) => c2d_tustin(&hp, dt),
        }
    } else {
        Ok(StateSpace::gain(DMatrix::identity(4, 4), dt))
    }
}

/// Adds the sensor noise σ_n n to the measurements y (the last four rows, columns 4..8)
/// after the measurement block.
fn add_sensor_noise(mut g: StateSpace, w: &Weights, design: Design) -> StateSpace {
    let y0 = g.d.nrows() - 4;
    for i in 0..4 {
        g.d[(y0 + i, 4 + i)] += w.sensor_noise(design);
    }
    g
}

/// The continuous generalized plant of eq (18): inputs [w_g (4), n (4), F (4)], outputs
/// [z1 (one per z1 output), z2, z3 (4), z4 (4), y (4)] with y = a1..a4 + σ_n n.
pub fn generalized_continuous(
    design: Design,
    w: &Weights,
    kw1: f64,
) -> Result<StateSpace, HinfError> {
    let lin = design_plant_params(design, w)
        .build()
        .map_err(|e| HinfError::InvalidArgument(e.to_string()))?;
    let mut outs = perf_outputs(design, w);
    let np = outs.len();
    outs.extend(MEASUREMENTS);
    let g = plant_with_road(&lin, w, Road::Design, &outs)?; // inputs [wg, F], outputs [s1.., vcg, zt(4), a(4)]
    let n = g.nstates();
    // core: inputs [wg, n, F], outputs [s1.., vcg, zt(4), F(4), y(4)]
    let mut b = DMatrix::zeros(n, 12);
    b.columns_mut(0, 4).copy_from(&g.b.columns(0, 4));
    b.columns_mut(8, 4).copy_from(&g.b.columns(4, 4));
    let mut c = DMatrix::zeros(np + 8, n);
    let mut d = DMatrix::zeros(np + 8, 12);
    c.rows_mut(0, np).copy_from(&g.c.rows(0, np));
    d.view_mut((0, 8), (np, 4))
        .copy_from(&g.d.view((0, 4), (np, 4)));
    for i in 0..4 {
        d[(np + i, 8 + i)] = 1.0;
    }
    c.rows_mut(np + 4, 4).copy_from(&g.c.rows(np, 4));
    d.view_mut((np + 4, 8), (4, 4))
        .copy_from(&g.d.view((np, 4), (4, 4)));
    let core = StateSpace::new(g.a.clone(), b, c, d, None)?;
    let wb = weight_block(design, w, kw1)?.append(&measurement_block(w, design, None)?)?;
    Ok(add_sensor_noise(core.series(&wb)?, w, design))
}

/// The loop delay the shipped designs are synthesized for [samples]: a Jacobi master's (the
/// controller's command acts from the next sample on; [`crate::analysis::SampledLoop`]).
pub const DESIGN_DELAY: usize = 1;

/// The discrete generalized plant of the sampled loop at period `dt` with the design loop
/// delay ([`DESIGN_DELAY`]); see [`generalized_discrete_with_delay`].
pub fn generalized_discrete(
    design: Design,
    w: &Weights,
    kw1: f64,
    dt: f64,
) -> Result<StateSpace, HinfError> {
    generalized_discrete_with_delay(design, w, kw1, dt, DESIGN_DELAY)
}

/// Largest loop delay a generalized plant is built for [samples] (each sample adds four
/// states; a rig's latency is one or two).
pub const MAX_DELAY: usize = 20;

/// The discrete generalized plant of the sampled loop at period `dt` (module docs of
/// [`crate`]) with `delay` samples between the controller's reading y_k and the first step
/// its command v_k acts on (the timing of [`crate::analysis::SampledLoop::with_delay`]):
/// plant and road discretized with zero-order hold, the force delays as states
/// (p_k = F_{k−1} held over the last step; for `delay` ≥ 1 the line L_1 … L_delay with
/// F_k = L_1, L_j⁺ = L_{j+1}, L_delay⁺ = v_k; for `delay` = 0 F_k = v_k), and measurements
/// y_k = a(t_k⁻) + σ_n n_k sampled at the end of the step with the force held over it.
/// Inputs [w (4), n (4), v (4)], outputs [z1 (one per z1 output), z2, z3 (4), z4 (4), y (4)]
/// with the weights
/// discretized by Tustin's method and W4 acting on v (a shift does not change the energy of
/// z4). `delay` = 1 is the design model of the shipped controllers.
pub fn generalized_discrete_with_delay(
    design: Design,
    w: &Weights,
    kw1: f64,
    dt: f64,
    delay: usize,
) -> Result<StateSpace, HinfError> {
    if delay > MAX_DELAY {
        return Err(HinfError::InvalidArgument(format!(
            "loop delay {delay} samples: at most {MAX_DELAY}"
        )));
    }
    let lin = design_plant_params(design, w)
        .build()
        .map_err(|e| HinfError::InvalidArgument(e.to_string()))?;
    let mut outs = perf_outputs(design, w);
    let np = outs.len();
    outs.extend(MEASUREMENTS);
    let g = c2d_zoh(&plant_with_road(&lin, w, Road::Design, &outs)?, dt)?;
    let nc = g.nstates();
    let n = nc + 4 + 4 * delay;
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 12);
    let mut c = DMatrix::zeros(np + 8, n);
    let mut d = DMatrix::zeros(np + 8, 12);
    a.view_mut((0, 0), (nc, nc)).copy_from(&g.a);
    b.view_mut((0, 0), (nc, 4)).copy_from(&g.b.columns(0, 4));
    c.view_mut((0, 0), (np, nc)).copy_from(&g.c.rows(0, np));
    if delay == 0 {
        // F_k = v_k: into ξ⁺, p⁺ and the performance outputs directly
        b.view_mut((0, 8), (nc, 4)).copy_from(&g.b.columns(4, 4));
        d.view_mut((0, 8), (np, 4))
            .copy_from(&g.d.view((0, 4), (np, 4)));
        for i in 0..4 {
            b[(nc + i, 8 + i)] = 1.0; // p⁺ = v
        }
    } else {
        let l1 = nc + 4;
        a.view_mut((0, l1), (nc, 4)).copy_from(&g.b.columns(4, 4)); // F_k = L_1
        c.view_mut((0, l1), (np, 4))
            .copy_from(&g.d.view((0, 4), (np, 4)));
        for i in 0..4 {
            a[(nc + i, l1 + i)] = 1.0; // p⁺ = L_1
            for j in 1..delay {
                a[(l1 + 4 * (j - 1) + i, l1 + 4 * j + i)] = 1.0; // L_j⁺ = L_{j+1}
            }
            b[(l1 + 4 * (delay - 1) + i, 8 + i)] = 1.0; // L_delay⁺ = v
        }
    }
    for i in 0..4 {
        d[(np + i, 8 + i)] = 1.0;
    }
    c.view_mut((np + 4, 0), (4, nc)).copy_from(&g.c.rows(np, 4));
    c.view_mut((np + 4, nc), (4, 4))
        .copy_from(&g.d.view((np, 4), (4, 4))); // a(t_k^-) uses p_k
    let core = StateSpace::new(a, b, c, d, Some(dt))?;
    let wb = c2d_tustin(&weight_block(design, w, kw1)?, dt)?.append(&measurement_block(
        w,
        design,
        Some(dt),
    )?)?;
    Ok(add_sensor_noise(core.series(&wb)?, w, design))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ‖D‖ and ‖C A^{j−1} B‖ for j = 1..=n of the channel rows × cols (Markov parameters).
    fn markov(g: &StateSpace, rows: (usize, usize), cols: (usize, usize), n: usize) -> Vec<f64> {
        let c = g.c.rows(rows.0, rows.1).into_owned();
        let mut ab = g.b.columns(cols.0, cols.1).into_owned();
        let mut out = vec![g.d.view((rows.0, cols.0), (rows.1, cols.1)).norm()];
        for _ in 0..n {
            out.push((&c * &ab).norm());
            ab = &g.a * ab;
        }
        out
    }

    /// The loop delay is where it should be: the command v_k first reaches the measurements
    /// y at k + d + 1 (a(t⁻) sees the force held over the step before), and the weighted head
    /// acceleration z1 at k + d + 1 too (the head has no direct feedthrough from the force:
    /// the force F_k = v_{k−d} moves it from t_{k+1} on); d = 1 is the plant
    /// `generalized_discrete` builds.
    #[test]
    fn the_command_reaches_the_outputs_after_the_loop_delay() {
        let w = Weights::default();
        for d in [0, 1, 2, 4] {
            let g = generalized_discrete_with_delay(Design::Passenger, &w, 300.0, 1e-3, d).unwrap();
            let y = markov(&g, (10, 4), (8, 4), d + 2);
            let z1 = markov(&g, (0, 1), (8, 4), d + 2);
            let tiny = 1e-12 * y[d + 1];
            assert!(y[..=d].iter().all(|m| *m <= tiny), "d {d}: y {y:?}");
            assert!(y[d + 1] > 1e-6, "d {d}: y {y:?}");
            assert!(
                z1[..=d].iter().all(|m| *m <= 1e-12 * z1[d + 1]),
                "d {d}: z1 {z1:?}"
            );
            assert!(z1[d + 1] > 0.0, "d {d}: z1 {z1:?}");
        }
        let g1 = generalized_discrete(Design::Passenger, &w, 300.0, 1e-3).unwrap();
        let g = generalized_discrete_with_delay(Design::Passenger, &w, 300.0, 1e-3, 1).unwrap();
        assert_eq!((g1.a, g1.b, g1.c, g1.d), (g.a, g.b, g.c, g.d));
        assert!(
            generalized_discrete_with_delay(Design::Passenger, &w, 300.0, 1e-3, MAX_DELAY + 1)
                .is_err()
        );
    }
}
