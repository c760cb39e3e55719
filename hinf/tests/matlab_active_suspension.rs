//! MATLAB "Robust Control of an Active Suspension" quarter-car example (nominal model,
//! no uncertainty), reproduced with `hinf::synthesize`.
//!
//! MATLAB documents γ ≈ 0.94 for β = 0.01 (`hinfsyn(qcaric, 2, 1)`).

use hinf::{synthesize, Options, StateSpace};
use nalgebra::DMatrix;

fn tf1(num: [f64; 2], den: [f64; 2]) -> StateSpace {
    // (n1 s + n0)/(d1 s + d0), d1 != 0
    let (n1, n0) = (num[0] / den[0], num[1] / den[0]);
    let d0 = den[1] / den[0];
    // = n1 + (n0 - n1 d0)/(s + d0)
    StateSpace::new(
        DMatrix::from_element(1, 1, -d0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, n0 - n1 * d0),
        DMatrix::from_element(1, 1, n1),
        None,
    )
    .unwrap()
}

fn gain(d: DMatrix<f64>) -> StateSpace {
    StateSpace::gain(d, None)
}

/// Same inputs, outputs stacked: y = [G1 u; G2 u].
fn stack_outputs(g1: &StateSpace, g2: &StateSpace) -> StateSpace {
    let a = g1.a.clone().resize(
        g1.nstates() + g2.nstates(),
        g1.nstates() + g2.nstates(),
        0.0,
    );
    let mut a = a;
    a.view_mut((g1.nstates(), g1.nstates()), (g2.nstates(), g2.nstates()))
        .copy_from(&g2.a);
    let mut b = DMatrix::zeros(g1.nstates() + g2.nstates(), g1.ninputs());
    b.view_mut((0, 0), g1.b.shape()).copy_from(&g1.b);
    b.view_mut((g1.nstates(), 0), g2.b.shape()).copy_from(&g2.b);
    let mut c = DMatrix::zeros(g1.noutputs() + g2.noutputs(), g1.nstates() + g2.nstates());
    c.view_mut((0, 0), g1.c.shape()).copy_from(&g1.c);
    c.view_mut((g1.noutputs(), g1.nstates()), g2.c.shape())
        .copy_from(&g2.c);
    let mut d = DMatrix::zeros(g1.noutputs() + g2.noutputs(), g1.ninputs());
    d.view_mut((0, 0), g1.d.shape()).copy_from(&g1.d);
    d.view_mut((g1.noutputs(), 0), g2.d.shape())
        .copy_from(&g2.d);
    StateSpace::new(a, b, c, d, None).unwrap()
}

/// Generalized plant with inputs [d1 d2 d3 u] and outputs [e1 e2 e3 y1 y2].
pub fn qcaric(beta: f64) -> StateSpace {
    let (mb, mw, bs, ks, kt) = (300.0, 60.0, 1000.0, 16000.0, 190000.0);
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            1.0,
            0.0,
            0.0,
            -ks / mb,
            -bs / mb,
            ks / mb,
            bs / mb,
            0.0,
            0.0,
            0.0,
            1.0,
            ks / mw,
            bs / mw,
            (-ks - kt) / mw,
            -bs / mw,
        ],
    );
    let b = DMatrix::from_row_slice(
        4,
        2,
        &[0.0, 0.0, 0.0, 1e3 / mb, 0.0, 0.0, kt / mw, -1e3 / mw],
    );
    // outputs sd = x1 - x3, ab = A(2,:) x + B(2,:) [r; fs]
    let c = DMatrix::from_row_slice(
        2,
        4,
        &[
            1.0,
            0.0,
            -1.0,
            0.0,
            a[(1, 0)],
            a[(1, 1)],
            a[(1, 2)],
            a[(1, 3)],
        ],
    );
    let d = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, b[(1, 0)], b[(1, 1)]]);
    let qcar = StateSpace::new(a, b, c, d, None).unwrap();
    let act = tf1([0.0, 1.0], [1.0 / 60.0, 1.0]);
    let wroad = gain(DMatrix::from_element(1, 1, 0.07));
    // [d1; u] -> [r; fs] -> [sd; ab]
    let core = wroad.append(&act).unwrap().series(&qcar).unwrap();
    // inputs v = [d1 d2 d3 u]
    let sel = gain(DMatrix::from_row_slice(
        2,
        4,
        &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    ));
    let core4 = sel.series(&core).unwrap();
    let upass = gain(DMatrix::from_row_slice(1, 4, &[0.0, 0.0, 0.0, 1.0]));
    let z = stack_outputs(&upass, &core4); // [u; sd; ab]
    let wact = tf1([0.8, 0.8 * 50.0], [1.0, 500.0]);
    // HandlingTarget = 0.04 (s/8+1)/(s/80+1); Wsd = beta / HandlingTarget
    let wsd = tf1([beta / 80.0, beta], [0.04 / 8.0, 0.04]);
    // ComfortTarget = 0.4 (s/0.45+1)/(s/150+1); Wab = (1-beta)/ComfortTarget
    let wab = tf1([(1.0 - beta) / 150.0, 1.0 - beta], [0.4 / 0.45, 0.4]);
    let w = wact.append(&wsd).unwrap().append(&wab).unwrap();
    let meas = gain(DMatrix::from_row_slice(
        2,
        3,
        &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
    ));
    let post = stack_outputs(&w, &meas); // [e1; e2; e3; sd; ab]
    let p0 = z.series(&post).unwrap();
    let mut noise = DMatrix::zeros(5, 4);
    noise[(3, 1)] = 0.01; // Wd2 on the travel measurement
    noise[(4, 2)] = 0.5; // Wd3 on the acceleration measurement
    p0.parallel(&gain(noise)).unwrap()
}

#[test]
fn matlab_active_suspension_gamma() {
    for &beta in &[0.01, 0.5, 0.99] {
        let p = qcaric(beta);
        assert_eq!((p.nstates(), p.ninputs(), p.noutputs()), (8, 4, 5));
        let sol = synthesize(&p, 2, 1, &Options::default()).unwrap();
        println!(
            "beta = {beta}: gamma_opt = {:.4}, gamma = {:.4}, closed-loop norm = {:.4} at {:.3} rad/s, {} gamma tests, {:.1} ms",
            sol.gamma_opt,
            sol.gamma,
            sol.closed_loop_norm,
            sol.peak_frequency,
            sol.iterations.len(),
            sol.elapsed.as_secs_f64() * 1e3
        );
        if beta == 0.01 {
            assert!(
                (sol.gamma_opt - 0.94).abs() < 0.03 * 0.94,
                "gamma_opt = {}",
                sol.gamma_opt
            );
        }
        assert!(sol.closed_loop_norm >= sol.gamma_opt * (1.0 - 2e-4));
        let cl = p.lft(&sol.controller, 2, 1).unwrap();
        assert!(cl.is_stable().unwrap());
    }
}

/// Badly scaled realisation of the same plant (state similarity with factors 1e-3..1e4,
/// ‖A‖ ~ 1e10): the transfer function — hence γ_opt — is unchanged. Balancing plus
/// the relative tolerances must recover the same γ_opt.
#[test]
fn badly_scaled_realisation_same_gamma() {
    let p = qcaric(0.01);
    let n = p.nstates();
    let f: Vec<f64> = (0..n).map(|i| 10f64.powi(i as i32 - 3)).collect();
    let t = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(f.clone()));
    let ti = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        n,
        f.iter().map(|x| 1.0 / x),
    ));
    let ps = p.similarity(&t, &ti);
    println!(
        "||A|| original {:.3e}, scaled {:.3e}",
        p.a.norm(),
        ps.a.norm()
    );
    let s0 = synthesize(&p, 2, 1, &Options::default()).unwrap();
    let s1 = synthesize(&ps, 2, 1, &Options::default()).unwrap();
    println!(
        "gamma_opt original {:.6}, badly scaled {:.6}",
        s0.gamma_opt, s1.gamma_opt
    );
    assert!((s0.gamma_opt - s1.gamma_opt).abs() < 2e-4 * s0.gamma_opt);
    let nb = Options {
        balance: false,
        ..Options::default()
    };
    match synthesize(&ps, 2, 1, &nb) {
        Ok(s) => println!("without balancing: gamma_opt {:.6}", s.gamma_opt),
        Err(e) => println!("without balancing: {e}"),
    }
}

/// `Options::gamma_hint`: an accurate hint needs fewer γ tests, a wrong one (far too low,
/// far too high, below the D11 bound, not finite) only costs tests; γ_opt agrees within
/// the bisection tolerance in every case.
#[test]
fn gamma_hint_changes_cost_not_result() {
    let p = qcaric(0.5);
    let base = synthesize(&p, 2, 1, &Options::default()).unwrap();
    let g = base.gamma_opt;
    let mut counts = vec![];
    for hint in [
        g * 1.002,
        g * 0.998,
        g * 1e-3,
        g * 1e3,
        0.0,
        f64::NAN,
        1e300,
    ] {
        let o = Options {
            gamma_hint: Some(hint),
            ..Options::default()
        };
        let s = synthesize(&p, 2, 1, &o).unwrap();
        assert!(
            (s.gamma_opt - g).abs() <= 2e-4 * g,
            "hint {hint}: gamma_opt {} vs {g}",
            s.gamma_opt
        );
        assert!(s.closed_loop_norm <= s.gamma * (1.0 + 1e-6));
        counts.push(s.iterations.len());
    }
    println!(
        "tests without hint {}, with hints {counts:?}",
        base.iterations.len()
    );
    assert!(counts[0] < base.iterations.len() && counts[1] < base.iterations.len());
    // a hint far above gamma_max is ignored; an infeasible problem still reports Infeasible
    let o = Options {
        gamma_hint: Some(g * 0.5),
        gamma_max: g * 0.9,
        ..Options::default()
    };
    assert!(matches!(
        synthesize(&p, 2, 1, &o),
        Err(hinf::HinfError::Infeasible(_))
    ));
}
