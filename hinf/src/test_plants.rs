//! Plants shared by the crate's examples and benchmarks (feature `test-plants`, which the
//! package's dev-dependency on itself enables for them; not part of the normal library):
//! - [`bench_plant`]: the deterministic random plants of `benches/synthesis.rs`,
//!   `examples/random_plants.rs` (which writes them as JSON for `bench_vs_slycot.py`) and
//!   `examples/profile_parts.rs`;
//! - [`paper_plants`]: the paper's six generalized plants from `dist/designs`, for
//!   `benches/paper_plants.rs`, `examples/paper_timing.rs` and `examples/verify_timing.rs`;
//! - [`full_car_plant`], [`full_car_plant_51`], [`passive_full_car`]: a full-vehicle (7-DOF)
//!   active-suspension generalized plant in SI units, for `tests/full_car.rs` and
//!   `examples/full_car.rs` (which prints it as JSON for the slycot cross-check).

use crate::{HinfError, StateSpace};
use nalgebra::DMatrix;
use std::path::PathBuf;

/// (name, generalized plant, nmeas, ncon).
pub type Plant = (String, StateSpace, usize, usize);

/// A deterministic random generalized plant with `n` states, 4 disturbances, 4 errors,
/// 2 controls and 2 measurements; returns (plant, nmeas, ncon).
///
/// Entries are uniform in [-1, 1) from a 64-bit linear congruential generator (Knuth's MMIX
/// constants) seeded with 1234 + n, in the order A, B, C, D (column-major within each). A is
/// scaled by 2/√n and shifted by a multiple of the identity so that its rightmost eigenvalue
/// has real part +0.2 (a few unstable modes); the disturbance-to-error block D11 is scaled
/// by 0.2; D22 ≠ 0.
pub fn bench_plant(n: usize) -> Result<(StateSpace, usize, usize), HinfError> {
    let mut seed = 1234u64 + n as u64;
    let mut r = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (nw, nz, nu, ny) = (4, 4, 2, 2);
    let scale = 1.0 / (n as f64).sqrt();
    let mut a = DMatrix::from_fn(n, n, |_, _| r() * scale * 2.0);
    // shift so that a few modes are unstable (max Re λ = +0.2)
    let amax = crate::decomp::eigvals(&a)
        .unwrap_or_default()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    for i in 0..n {
        a[(i, i)] -= amax - 0.2;
    }
    let b = DMatrix::from_fn(n, nw + nu, |_, _| r());
    let c = DMatrix::from_fn(nz + ny, n, |_, _| r());
    let mut d = DMatrix::from_fn(nz + ny, nw + nu, |_, _| r());
    for i in 0..nz {
        for j in 0..nw {
            d[(i, j)] *= 0.2;
        }
    }
    Ok((StateSpace::new(a, b, c, d, None)?, ny, nu))
}

/// The paper's six generalized plants (`dist/designs/<passenger|seat|cog>.json`,
/// `continuous|discrete.generalized_plant`, with their `nmeas` and `ncon`), named
/// `<design>_<kind>`, or why they cannot be read (e.g. `dist/` not built yet).
pub fn paper_plants() -> Result<Vec<Plant>, String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../dist/designs");
    let mut out = Vec::new();
    for design in ["passenger", "seat", "cog"] {
        let path = dir.join(format!("{design}.json"));
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let nmeas = v["nmeas"].as_u64().unwrap_or(4) as usize;
        let ncon = v["ncon"].as_u64().unwrap_or(4) as usize;
        for kind in ["continuous", "discrete"] {
            let p = crate::io::plant_from_json(&v[kind]["generalized_plant"])
                .map_err(|e| format!("{}: {kind}: {e}", path.display()))?;
            out.push((format!("{design}_{kind}"), p, nmeas, ncon));
        }
    }
    Ok(out)
}

// ---- the full-vehicle (7-DOF) generalized plant: forces in N, 29 states, 11 disturbances,
// 11 errors, 4 controls, 7 measurements, a smaller relative of the application plants (badly
// scaled: B entries ~1e-4, tire stiffness 2e5 N/m, weights with poles from 0.45 to 500 rad/s)

/// (n1 s + n0)/(d1 s + d0) as a one-state system.
fn tf1(num: [f64; 2], den: [f64; 2]) -> Result<StateSpace, HinfError> {
    let (n1, n0) = (num[0] / den[0], num[1] / den[0]);
    let d0 = den[1] / den[0];
    StateSpace::new(
        DMatrix::from_element(1, 1, -d0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, n0 - n1 * d0),
        DMatrix::from_element(1, 1, n1),
        None,
    )
}

/// k copies of g on the diagonal (block-diagonal append).
fn diag_of(g: &StateSpace, k: usize) -> Result<StateSpace, HinfError> {
    let mut s = g.clone();
    for _ in 1..k {
        s = s.append(g)?;
    }
    Ok(s)
}

/// The static gain d.
fn gain(d: DMatrix<f64>) -> StateSpace {
    StateSpace::gain(d, None)
}

/// The passive car's mechanical model (14 states): inputs [r (4); f_act (4) in N], outputs
/// [sd (4); body acc (3)].
pub fn passive_full_car() -> Result<StateSpace, HinfError> {
    full_car_ext(false)
}

/// As [`passive_full_car`], with 4 extra outputs (tire deflections zw − r) if `tire`.
fn full_car_ext(tire: bool) -> Result<StateSpace, HinfError> {
    let (m, ith, iph, mw) = (1200.0, 2000.0, 500.0, 40.0);
    let (ks, bs, kt) = (20000.0, 1500.0, 200000.0);
    let xs = [1.2, 1.2, -1.4, -1.4];
    let ys = [0.75, -0.75, 0.75, -0.75];
    // q = [z, th, ph, zw1..4]; corner displacement zc = T qb
    let t = DMatrix::from_fn(4, 3, |i, j| [1.0, xs[i], ys[i]][j]);
    // suspension travel sd = T qb - qw = S q, S = [T, -I]
    let mut s = DMatrix::<f64>::zeros(4, 7);
    s.view_mut((0, 0), (4, 3)).copy_from(&t);
    for i in 0..4 {
        s[(i, 3 + i)] = -1.0;
    }
    // f = -ks sd - bs sd' + u (force on the body at each corner, opposite on the wheel);
    // generalized forces G f with G = [T'; -I] = S'
    let g = s.transpose();
    let mass = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        m, ith, iph, mw, mw, mw, mw,
    ]));
    let minv = mass
        .clone()
        .try_inverse()
        .ok_or_else(|| HinfError::Singular("full car: mass matrix".into()))?;
    let kq = -(&g * &s) * ks;
    let cq = -(&g * &s) * bs;
    // tire: wheels get kt (r - zw)
    let mut ktm = DMatrix::<f64>::zeros(7, 7);
    let mut kr = DMatrix::<f64>::zeros(7, 4);
    for i in 0..4 {
        ktm[(3 + i, 3 + i)] = -kt;
        kr[(3 + i, i)] = kt;
    }
    let mut a = DMatrix::<f64>::zeros(14, 14);
    a.view_mut((0, 7), (7, 7))
        .copy_from(&DMatrix::identity(7, 7));
    a.view_mut((7, 0), (7, 7))
        .copy_from(&(&minv * (&kq + &ktm)));
    a.view_mut((7, 7), (7, 7)).copy_from(&(&minv * &cq));
    let mut b = DMatrix::<f64>::zeros(14, 8);
    b.view_mut((7, 0), (7, 4)).copy_from(&(&minv * &kr));
    b.view_mut((7, 4), (7, 4)).copy_from(&(&minv * &g));
    let mut c = DMatrix::<f64>::zeros(7, 14);
    c.view_mut((0, 0), (4, 7)).copy_from(&s);
    c.view_mut((4, 0), (3, 14))
        .copy_from(&a.view((7, 0), (3, 14)));
    let mut d = DMatrix::<f64>::zeros(7, 8);
    d.view_mut((4, 0), (3, 8))
        .copy_from(&b.view((7, 0), (3, 8)));
    if tire {
        let mut c2 = DMatrix::<f64>::zeros(11, 14);
        c2.view_mut((0, 0), (7, 14)).copy_from(&c);
        let mut d2 = DMatrix::<f64>::zeros(11, 8);
        d2.view_mut((0, 0), (7, 8)).copy_from(&d);
        for i in 0..4 {
            c2[(7 + i, 3 + i)] = 1.0;
            d2[(7 + i, i)] = -1.0;
        }
        return StateSpace::new(a, b, c2, d2, None);
    }
    StateSpace::new(a, b, c, d, None)
}

/// (n2 s² + n1 s + n0)/(s² + d1 s + d0) in controllable canonical form.
fn tf2(num: [f64; 3], den: [f64; 2]) -> Result<StateSpace, HinfError> {
    let [n2, n1, n0] = num;
    let [d1, d0] = den;
    StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -d0, -d1]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(1, 2, &[n0 - n2 * d0, n1 - n2 * d1]),
        DMatrix::from_element(1, 1, n2),
        None,
    )
}

/// Larger generalized plant (51 states, the size class of the application plants):
/// second-order actuators (60 rad/s, ζ = 0.7), coloured road inputs, second-order comfort
/// weights, weighted tire deflections, first-order measurement filters (200 rad/s) with
/// the sensor noise added after the filter.
/// Inputs [d_road (4), n_sd (4), n_acc (3), u (4, N)],
/// outputs [e_u (4), e_sd (4), e_acc (3), e_tire (4), y_sd (4), y_acc (3)].
pub fn full_car_plant_51(beta: f64) -> Result<StateSpace, HinfError> {
    let car = full_car_ext(true)?; // [r; f] -> [sd; acc; td]
    let wa = 60.0f64;
    let act = diag_of(&tf2([0.0, 0.0, wa * wa], [2.0 * 0.7 * wa, wa * wa])?, 4)?;
    let wroad = diag_of(&tf1([0.0, 0.07], [1.0 / 10.0, 1.0])?, 4)?;
    let core = wroad.append(&act)?.series(&car)?;
    let nin = 15;
    let sel = gain(DMatrix::from_fn(8, nin, |i, j| {
        if i < 4 {
            (j == i) as u8 as f64
        } else {
            (j == 11 + (i - 4)) as u8 as f64
        }
    }));
    let core15 = sel.series(&core)?;
    let upass = gain(DMatrix::from_fn(4, nin, |i, j| (j == 11 + i) as u8 as f64));
    let z = stack_outputs(&upass, &core15)?; // [u; sd; acc; td]
    let wact = diag_of(&tf1([0.8e-3, 0.8e-3 * 50.0], [1.0, 500.0])?, 4)?;
    let wsd = diag_of(&tf1([beta / 80.0, beta], [0.04 / 8.0, 0.04])?, 4)?;
    // (1-beta)/ComfortTarget times a 30 rad/s low-pass:
    // c0 (s/150 + 1)/((s/0.45 + 1)(s/30 + 1)) = k (s + 150)/((s + 0.45)(s + 30))
    let c0 = (1.0 - beta) / 0.4;
    let k = c0 * 0.45 * 30.0 / 150.0;
    let wab = diag_of(&tf2([0.0, k, k * 150.0], [30.45, 0.45 * 30.0])?, 3)?;
    let wtd = diag_of(&tf1([0.0, 10.0], [1.0 / 50.0, 1.0])?, 4)?;
    let w = wact.append(&wsd)?.append(&wab)?.append(&wtd)?;
    let filt = diag_of(&tf1([0.0, 1.0], [1.0 / 200.0, 1.0])?, 7)?;
    let meas = gain(DMatrix::from_fn(7, 15, |i, j| (j == 4 + i) as u8 as f64)).series(&filt)?;
    let post = stack_outputs(&w, &meas)?;
    let p0 = z.series(&post)?;
    let mut noise = DMatrix::zeros(22, nin);
    for i in 0..4 {
        noise[(15 + i, 4 + i)] = 0.01;
    }
    for i in 0..3 {
        noise[(19 + i, 8 + i)] = 0.5;
    }
    p0.parallel(&gain(noise))
}

/// Same inputs, outputs stacked.
fn stack_outputs(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace, HinfError> {
    let (n1, n2) = (g1.nstates(), g2.nstates());
    let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
    a.view_mut((0, 0), (n1, n1)).copy_from(&g1.a);
    a.view_mut((n1, n1), (n2, n2)).copy_from(&g2.a);
    let mut b = DMatrix::zeros(n1 + n2, g1.ninputs());
    b.view_mut((0, 0), g1.b.shape()).copy_from(&g1.b);
    b.view_mut((n1, 0), g2.b.shape()).copy_from(&g2.b);
    let mut c = DMatrix::zeros(g1.noutputs() + g2.noutputs(), n1 + n2);
    c.view_mut((0, 0), g1.c.shape()).copy_from(&g1.c);
    c.view_mut((g1.noutputs(), n1), g2.c.shape())
        .copy_from(&g2.c);
    let mut d = DMatrix::zeros(g1.noutputs() + g2.noutputs(), g1.ninputs());
    d.view_mut((0, 0), g1.d.shape()).copy_from(&g1.d);
    d.view_mut((g1.noutputs(), 0), g2.d.shape())
        .copy_from(&g2.d);
    StateSpace::new(a, b, c, d, None)
}

/// Generalized plant: inputs [d_road (4), n_sd (4), n_acc (3), u (4, N)],
/// outputs [e_u (4), e_sd (4), e_acc (3), y_sd (4), y_acc (3)].
pub fn full_car_plant(beta: f64) -> Result<StateSpace, HinfError> {
    let car = passive_full_car()?;
    let act = diag_of(&tf1([0.0, 1.0], [1.0 / 60.0, 1.0])?, 4)?;
    let wroad = gain(DMatrix::identity(4, 4) * 0.07);
    let core = wroad.append(&act)?.series(&car)?; // [d_road; u] -> [sd; acc]
    let nin = 15;
    let sel = gain(DMatrix::from_fn(8, nin, |i, j| {
        if i < 4 {
            (j == i) as u8 as f64
        } else {
            (j == 11 + (i - 4)) as u8 as f64
        }
    }));
    let core15 = sel.series(&core)?;
    let upass = gain(DMatrix::from_fn(4, nin, |i, j| (j == 11 + i) as u8 as f64));
    let z = stack_outputs(&upass, &core15)?; // [u; sd; acc]
                                             // Wact per kN of command, Wsd = beta/HandlingTarget, Wacc = (1-beta)/ComfortTarget
    let wact = diag_of(&tf1([0.8e-3, 0.8e-3 * 50.0], [1.0, 500.0])?, 4)?;
    let wsd = diag_of(&tf1([beta / 80.0, beta], [0.04 / 8.0, 0.04])?, 4)?;
    let wab = diag_of(
        &tf1([(1.0 - beta) / 150.0, 1.0 - beta], [0.4 / 0.45, 0.4])?,
        3,
    )?;
    let w = wact.append(&wsd)?.append(&wab)?;
    let meas = gain(DMatrix::from_fn(7, 11, |i, j| (j == 4 + i) as u8 as f64));
    let post = stack_outputs(&w, &meas)?;
    let p0 = z.series(&post)?;
    let mut noise = DMatrix::zeros(18, nin);
    for i in 0..4 {
        noise[(11 + i, 4 + i)] = 0.01;
    }
    for i in 0..3 {
        noise[(15 + i, 8 + i)] = 0.5;
    }
    p0.parallel(&gain(noise))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_plant_is_deterministic_with_the_documented_shape_and_shift() {
        let (p, ny, nu) = bench_plant(10).unwrap_or_else(|e| panic!("{e}"));
        let (q, _, _) = bench_plant(10).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((ny, nu), (2, 2));
        assert_eq!((p.nstates(), p.ninputs(), p.noutputs()), (10, 6, 6));
        assert_eq!(p.a, q.a);
        let re = crate::decomp::eigvals(&p.a)
            .unwrap_or_else(|e| panic!("{e}"))
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((re - 0.2).abs() < 1e-9, "rightmost eigenvalue {re}");
        assert!(p.d.view((0, 0), (4, 4)).iter().all(|x| x.abs() <= 0.2));
    }
}
