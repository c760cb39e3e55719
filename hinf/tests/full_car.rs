//! Full-vehicle (7-DOF) active-suspension generalized plant in SI units (forces in N,
//! 29 states, 11 disturbances, 11 errors, 4 controls, 7 measurements) — a smaller
//! relative of the application plants (badly scaled: B entries ~1e-4, tire stiffness
//! 2e5 N/m, weights with poles from 0.45 to 500 rad/s).

use hinf::{synthesize, Options, StateSpace};
use nalgebra::DMatrix;

fn tf1(num: [f64; 2], den: [f64; 2]) -> StateSpace {
    let (n1, n0) = (num[0] / den[0], num[1] / den[0]);
    let d0 = den[1] / den[0];
    StateSpace::new(
        DMatrix::from_element(1, 1, -d0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, n0 - n1 * d0),
        DMatrix::from_element(1, 1, n1),
        None,
    )
    .unwrap()
}

fn diag_of(g: &StateSpace, k: usize) -> StateSpace {
    let mut s = g.clone();
    for _ in 1..k {
        s = s.append(g).unwrap();
    }
    s
}

fn gain(d: DMatrix<f64>) -> StateSpace {
    StateSpace::gain(d, None)
}

/// Mechanical model: inputs [r (4); f_act (4) in N], outputs [sd (4); body acc (3)].
fn full_car() -> StateSpace {
    full_car_ext(false)
}

/// As [`full_car`], with 4 extra outputs (tire deflections zw − r) if `tire`.
fn full_car_ext(tire: bool) -> StateSpace {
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
    let minv = mass.clone().try_inverse().unwrap();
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
        return StateSpace::new(a, b, c2, d2, None).unwrap();
    }
    StateSpace::new(a, b, c, d, None).unwrap()
}

/// (n2 s² + n1 s + n0)/(s² + d1 s + d0) in controllable canonical form.
fn tf2(num: [f64; 3], den: [f64; 2]) -> StateSpace {
    let [n2, n1, n0] = num;
    let [d1, d0] = den;
    StateSpace::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -d0, -d1]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(1, 2, &[n0 - n2 * d0, n1 - n2 * d1]),
        DMatrix::from_element(1, 1, n2),
        None,
    )
    .unwrap()
}

/// Larger generalized plant (51 states, the size class of the application plants):
/// second-order actuators (60 rad/s, ζ = 0.7), coloured road inputs, second-order comfort
/// weights, weighted tire deflections, first-order measurement filters (200 rad/s) with
/// the sensor noise added after the filter.
/// Inputs [d_road (4), n_sd (4), n_acc (3), u (4, N)],
/// outputs [e_u (4), e_sd (4), e_acc (3), e_tire (4), y_sd (4), y_acc (3)].
pub fn full_car_plant_51(beta: f64) -> StateSpace {
    let car = full_car_ext(true); // [r; f] -> [sd; acc; td]
    let wa = 60.0f64;
    let act = diag_of(&tf2([0.0, 0.0, wa * wa], [2.0 * 0.7 * wa, wa * wa]), 4);
    let wroad = diag_of(&tf1([0.0, 0.07], [1.0 / 10.0, 1.0]), 4);
    let core = wroad.append(&act).unwrap().series(&car).unwrap();
    let nin = 15;
    let sel = gain(DMatrix::from_fn(8, nin, |i, j| {
        if i < 4 {
            (j == i) as u8 as f64
        } else {
            (j == 11 + (i - 4)) as u8 as f64
        }
    }));
    let core15 = sel.series(&core).unwrap();
    let upass = gain(DMatrix::from_fn(4, nin, |i, j| (j == 11 + i) as u8 as f64));
    let z = stack_outputs(&upass, &core15); // [u; sd; acc; td]
    let wact = diag_of(&tf1([0.8e-3, 0.8e-3 * 50.0], [1.0, 500.0]), 4);
    let wsd = diag_of(&tf1([beta / 80.0, beta], [0.04 / 8.0, 0.04]), 4);
    // (1-beta)/ComfortTarget times a 30 rad/s low-pass:
    // c0 (s/150 + 1)/((s/0.45 + 1)(s/30 + 1)) = k (s + 150)/((s + 0.45)(s + 30))
    let c0 = (1.0 - beta) / 0.4;
    let k = c0 * 0.45 * 30.0 / 150.0;
    let wab = diag_of(&tf2([0.0, k, k * 150.0], [30.45, 0.45 * 30.0]), 3);
    let wtd = diag_of(&tf1([0.0, 10.0], [1.0 / 50.0, 1.0]), 4);
    let w = wact
        .append(&wsd)
        .unwrap()
        .append(&wab)
        .unwrap()
        .append(&wtd)
        .unwrap();
    let filt = diag_of(&tf1([0.0, 1.0], [1.0 / 200.0, 1.0]), 7);
    let meas = gain(DMatrix::from_fn(7, 15, |i, j| (j == 4 + i) as u8 as f64))
        .series(&filt)
        .unwrap();
    let post = stack_outputs(&w, &meas);
    let p0 = z.series(&post).unwrap();
    let mut noise = DMatrix::zeros(22, nin);
    for i in 0..4 {
        noise[(15 + i, 4 + i)] = 0.01;
    }
    for i in 0..3 {
        noise[(19 + i, 8 + i)] = 0.5;
    }
    p0.parallel(&gain(noise)).unwrap()
}

/// Same inputs, outputs stacked.
fn stack_outputs(g1: &StateSpace, g2: &StateSpace) -> StateSpace {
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
    StateSpace::new(a, b, c, d, None).unwrap()
}

/// Generalized plant: inputs [d_road (4), n_sd (4), n_acc (3), u (4, N)],
/// outputs [e_u (4), e_sd (4), e_acc (3), y_sd (4), y_acc (3)].
pub fn full_car_plant(beta: f64) -> StateSpace {
    let car = full_car();
    let act = diag_of(&tf1([0.0, 1.0], [1.0 / 60.0, 1.0]), 4);
    let wroad = gain(DMatrix::identity(4, 4) * 0.07);
    let core = wroad.append(&act).unwrap().series(&car).unwrap(); // [d_road; u] -> [sd; acc]
    let nin = 15;
    let sel = gain(DMatrix::from_fn(8, nin, |i, j| {
        if i < 4 {
            (j == i) as u8 as f64
        } else {
            (j == 11 + (i - 4)) as u8 as f64
        }
    }));
    let core15 = sel.series(&core).unwrap();
    let upass = gain(DMatrix::from_fn(4, nin, |i, j| (j == 11 + i) as u8 as f64));
    let z = stack_outputs(&upass, &core15); // [u; sd; acc]
                                            // Wact per kN of command, Wsd = beta/HandlingTarget, Wacc = (1-beta)/ComfortTarget
    let wact = diag_of(&tf1([0.8e-3, 0.8e-3 * 50.0], [1.0, 500.0]), 4);
    let wsd = diag_of(&tf1([beta / 80.0, beta], [0.04 / 8.0, 0.04]), 4);
    let wab = diag_of(
        &tf1([(1.0 - beta) / 150.0, 1.0 - beta], [0.4 / 0.45, 0.4]),
        3,
    );
    let w = wact.append(&wsd).unwrap().append(&wab).unwrap();
    let meas = gain(DMatrix::from_fn(7, 11, |i, j| (j == 4 + i) as u8 as f64));
    let post = stack_outputs(&w, &meas);
    let p0 = z.series(&post).unwrap();
    let mut noise = DMatrix::zeros(18, nin);
    for i in 0..4 {
        noise[(11 + i, 4 + i)] = 0.01;
    }
    for i in 0..3 {
        noise[(15 + i, 8 + i)] = 0.5;
    }
    p0.parallel(&gain(noise)).unwrap()
}

#[test]
fn full_car_synthesis() {
    let p = full_car_plant(0.3);
    assert_eq!((p.nstates(), p.ninputs(), p.noutputs()), (29, 15, 18));
    println!("||A||_F = {:.3e}, ||B||_F = {:.3e}", p.a.norm(), p.b.norm());
    let sol = synthesize(&p, 7, 4, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "full car: gamma_opt = {:.5}, gamma = {:.5}, closed-loop = {:.5} at {:.2} rad/s, {} gamma tests, {:.0} ms",
        sol.gamma_opt,
        sol.gamma,
        sol.closed_loop_norm,
        sol.peak_frequency,
        sol.iterations.len(),
        sol.elapsed.as_secs_f64() * 1e3
    );
    for it in sol.iterations.iter().rev().take(2) {
        println!("  {:.6} {} {}", it.gamma, it.feasible, it.reason);
    }
    assert!(sol.closed_loop_norm <= sol.gamma * (1.0 + 1e-6));
    assert!(
        full_car().is_stable().unwrap(),
        "passive car must be stable"
    );
    // a badly scaled realisation (states in mm / km) gives the same gamma_opt
    let n = p.nstates();
    let f: Vec<f64> = (0..n)
        .map(|i| {
            if i % 3 == 0 {
                1e3
            } else if i % 3 == 1 {
                1e-3
            } else {
                1.0
            }
        })
        .collect();
    let t = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(f.clone()));
    let ti = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        n,
        f.iter().map(|x| 1.0 / x),
    ));
    let ps = p.similarity(&t, &ti);
    let s2 = synthesize(&ps, 7, 4, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "scaled realisation: gamma_opt = {:.5} (||A||_F = {:.3e})",
        s2.gamma_opt,
        ps.a.norm()
    );
    assert!((s2.gamma_opt - sol.gamma_opt).abs() < 3e-4 * sol.gamma_opt);
}

#[test]
fn full_car_51_states() {
    let p = full_car_plant_51(0.3);
    assert_eq!((p.nstates(), p.ninputs(), p.noutputs()), (51, 15, 22));
    let sol = synthesize(&p, 7, 4, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    let last_ok = sol
        .iterations
        .iter()
        .rev()
        .find(|r| r.feasible)
        .map(|r| r.reason.clone());
    println!(
        "51-state full car: gamma_opt = {:.5}, closed-loop = {:.5} at {:.2} rad/s, {} gamma tests, {:.0} ms\n  {}",
        sol.gamma_opt,
        sol.closed_loop_norm,
        sol.peak_frequency,
        sol.iterations.len(),
        sol.elapsed.as_secs_f64() * 1e3,
        last_ok.unwrap_or_default()
    );
    assert!(sol.closed_loop_norm <= sol.gamma * (1.0 + 1e-6));
    // no controller beats the optimum: γ_opt (within tol) must not exceed the achieved norm
    assert!(sol.closed_loop_norm >= sol.gamma_opt * (1.0 - 2e-4));
}
