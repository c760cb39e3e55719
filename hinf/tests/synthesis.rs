//! Synthesis tests: DGKF closed-form case, D11/D22 ≠ 0, discrete plants and every
//! standing-assumption violation.

use hinf::{hinf_feasible, synthesize, HinfError, Options, StateSpace};
use nalgebra::DMatrix;

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

/// ẋ = a x + w1 + u,  z = [x; u],  y = x + w2.
fn scalar_dgkf(a: f64) -> StateSpace {
    StateSpace::new(
        m(1, 1, &[a]),
        m(1, 3, &[1.0, 0.0, 1.0]),
        m(3, 1, &[1.0, 0.0, 1.0]),
        m(3, 3, &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0]),
        None,
    )
    .unwrap()
}

/// DGKF special case (D11 = 0, D12 = [0;1], D21 = [0 1], D12'C1 = 0, B1 D21' = 0, D22 = 0)
/// with a = 1. Both Riccati equations reduce to
///     2aX + (γ⁻² − 1) X² + 1 = 0,
/// stabilising root X = Y = (a + √(a² + 1 − γ⁻²)) / (1 − γ⁻²) (for γ > 1).
/// The coupling condition ρ(XY) = X² < γ² is X < γ. At the boundary X = γ:
///     1 + √(2 − γ⁻²) = γ − γ⁻¹  ⇒ (squaring, × γ²)  γ⁴ − 2γ³ − 3γ² + 2γ + 2 = 0
///     = (γ² − 1)(γ² − 2γ − 2)  ⇒  γ_opt = 1 + √3 ≈ 2.7320508
/// (γ = 1 is spurious: X does not exist there). For γ ∈ (1, γ_opt) X > γ, so γ_opt = 1 + √3.
#[test]
fn dgkf_scalar_closed_form() {
    let p = scalar_dgkf(1.0);
    let sol = synthesize(&p, 1, 1, &Options::default()).unwrap();
    let gex = 1.0 + 3f64.sqrt();
    println!(
        "gamma_opt = {} (exact {gex}), iterations {}",
        sol.gamma_opt,
        sol.iterations.len()
    );
    assert!(
        (sol.gamma_opt - gex).abs() < 2e-4 * gex,
        "gamma_opt = {}",
        sol.gamma_opt
    );
    assert!((sol.gamma - 1.01 * sol.gamma_opt).abs() < 1e-12);
    assert!(sol.closed_loop_norm <= sol.gamma * (1.0 + 1e-6));
    // no controller can beat γ_opt
    assert!(sol.closed_loop_norm >= gex * (1.0 - 1e-6));
    let cl = p.lft(&sol.controller, 1, 1).unwrap();
    assert!(cl.is_stable().unwrap());
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
}

fn random_plant(
    n: usize,
    nw: usize,
    nz: usize,
    nu: usize,
    ny: usize,
    seed: &mut u64,
) -> StateSpace {
    let a = DMatrix::from_fn(n, n, |_, _| lcg(seed));
    let b = DMatrix::from_fn(n, nw + nu, |_, _| lcg(seed));
    let c = DMatrix::from_fn(nz + ny, n, |_, _| lcg(seed));
    let d = DMatrix::from_fn(nz + ny, nw + nu, |_, _| lcg(seed));
    StateSpace::new(a, b, c, d, None).unwrap()
}

#[test]
fn general_d11_d22_random() {
    let mut seed = 42u64;
    for (n, nw, nz, nu, ny) in [
        (3, 2, 2, 1, 1),
        (5, 3, 3, 2, 1),
        (8, 3, 4, 2, 2),
        (12, 4, 3, 2, 2),
    ] {
        let p = random_plant(n, nw, nz, nu, ny, &mut seed);
        let sol = synthesize(&p, ny, nu, &Options::default()).unwrap();
        println!(
            "n={n}: gamma_opt={:.6} gamma={:.6} cl={:.6} iters={}",
            sol.gamma_opt,
            sol.gamma,
            sol.closed_loop_norm,
            sol.iterations.len()
        );
        assert!(sol.closed_loop_norm <= sol.gamma * (1.0 + 1e-6));
        assert!(sol.closed_loop_norm >= sol.gamma_opt * (1.0 - 2e-4));
    }
}

/// The γ search's claim, checked test by test: the reported γ_opt is feasible and
/// γ_opt·(1 − tol) is not, cold and warm-started (the exact γ_opt, a hint above, a hint
/// below, a hint far off), on random plants and on the scalar problem with γ_opt = 1 + √3.
/// The exact hint takes fewer tests than the cold search: the hint (after the Parrott bound
/// when that is tested first), then just below it (2–5 tests against 9).
#[test]
fn gamma_search_brackets_the_optimum() {
    let mut seed = 7u64;
    let mut plants: Vec<(StateSpace, usize, usize)> = vec![(scalar_dgkf(1.0), 1, 1)];
    for (n, nw, nz, nu, ny) in [(4, 2, 2, 1, 1), (9, 3, 4, 2, 2), (20, 4, 4, 2, 2)] {
        plants.push((random_plant(n, nw, nz, nu, ny, &mut seed), ny, nu));
    }
    for (p, ny, nu) in &plants {
        let cold = synthesize(p, *ny, *nu, &Options::default()).unwrap();
        for hint in [None, Some(1.0), Some(1.1), Some(0.93), Some(40.0)] {
            let opts = Options {
                gamma_hint: hint.map(|h| h * cold.gamma_opt),
                ..Options::default()
            };
            let sol = synthesize(p, *ny, *nu, &opts).unwrap();
            let g = sol.gamma_opt;
            assert!(
                hinf_feasible(p, *ny, *nu, g, &opts).unwrap().is_ok(),
                "hint {hint:?}: gamma_opt {g} infeasible"
            );
            let below = g * (1.0 - opts.tol);
            assert!(
                hinf_feasible(p, *ny, *nu, below, &opts).unwrap().is_err(),
                "hint {hint:?}: {below} = gamma_opt (1 - tol) feasible"
            );
            assert!(
                (g / cold.gamma_opt - 1.0).abs() <= opts.tol,
                "{g} vs {}",
                cold.gamma_opt
            );
            println!(
                "n={} hint {hint:?}: gamma_opt {g:.8} in {} tests",
                p.nstates(),
                sol.iterations.len()
            );
            if hint == Some(1.0) {
                assert!(
                    sol.iterations.len() < cold.iterations.len(),
                    "exact hint: {} tests, cold {}",
                    sol.iterations.len(),
                    cold.iterations.len()
                );
            }
        }
    }
}

/// A floor (`Options::gamma_floor`, a γ known infeasible) with the exact hint ends the search
/// in one test when they are within tol of each other, with γ_opt within tol of the cold
/// search and `gamma_lower` = the floor; a floor too high (above γ_opt) gives a controller
/// that is still verified, at a γ_opt no lower than the floor.
#[test]
fn a_floor_below_the_hint_ends_the_search() {
    let mut seed = 17u64;
    let mut plants: Vec<(StateSpace, usize, usize)> = vec![(scalar_dgkf(1.0), 1, 1)];
    for (n, nw, nz, nu, ny) in [(9, 3, 4, 2, 2), (20, 4, 4, 2, 2)] {
        plants.push((random_plant(n, nw, nz, nu, ny, &mut seed), ny, nu));
    }
    for (p, ny, nu) in &plants {
        let cold = synthesize(p, *ny, *nu, &Options::default()).unwrap();
        assert!(cold.gamma_lower < cold.gamma_opt);
        let opts = Options {
            gamma_hint: Some(cold.gamma_opt),
            gamma_floor: Some(cold.gamma_lower),
            ..Options::default()
        };
        let sol = synthesize(p, *ny, *nu, &opts).unwrap();
        assert_eq!(sol.iterations.len(), 1, "{:?}", sol.iterations);
        assert_eq!(sol.gamma_lower, cold.gamma_lower);
        assert!((sol.gamma_opt / cold.gamma_opt - 1.0).abs() <= opts.tol);
        assert!(sol.closed_loop_norm <= sol.gamma * (1.0 + 1e-6));
        // a wrong floor: feasible at 1.2 γ_opt, nothing tested below it
        let high = Options {
            gamma_hint: Some(1.5 * cold.gamma_opt),
            gamma_floor: Some(1.2 * cold.gamma_opt),
            ..Options::default()
        };
        let sol = synthesize(p, *ny, *nu, &high).unwrap();
        assert!(sol.gamma_opt > 1.2 * cold.gamma_opt, "{}", sol.gamma_opt);
        assert!(sol
            .iterations
            .iter()
            .all(|r| r.gamma > 1.2 * cold.gamma_opt));
        assert!(sol.closed_loop_norm <= sol.gamma * (1.0 + 1e-6));
    }
}

/// Without the verification a hint within tol above the floor is not tested: the controller
/// is computed at margin·hint straight away (one test, at that γ), and
/// `confirm_gamma_opt` then tests the hint (feasible: the controller stands, with the γ and
/// γ_opt of the verified search). With the Cayley parameters of the cold search
/// (`Options::cayley`) both Riccati equations of that test are solved by the doubling
/// algorithm from its first step, with the result of the search without them. The verified
/// closed loops are within γ.
#[test]
fn a_hint_at_the_floor_is_tested_in_the_verification() {
    let mut seed = 23u64;
    for (n, nw, nz, nu, ny) in [(9, 3, 4, 2, 2), (20, 4, 4, 2, 2)] {
        let p = random_plant(n, nw, nz, nu, ny, &mut seed);
        let cold = synthesize(&p, ny, nu, &Options::default()).unwrap();
        let warm = |cayley| Options {
            gamma_hint: Some(cold.gamma_opt),
            gamma_floor: Some(cold.gamma_lower),
            cayley,
            ..Options::default()
        };
        let verified = synthesize(&p, ny, nu, &warm([None; 2])).unwrap();
        assert!(verified.gamma_opt_tested);
        for cayley in [[None; 2], cold.cayley] {
            let lazy_opts = Options {
                verify: false,
                ..warm(cayley)
            };
            let mut lazy = synthesize(&p, ny, nu, &lazy_opts).unwrap();
            assert!(!lazy.gamma_opt_tested);
            assert_eq!(lazy.iterations.len(), 1, "{:?}", lazy.iterations);
            assert_eq!(lazy.iterations[0].gamma, lazy.gamma);
            assert_eq!(lazy.gamma, verified.gamma);
            if cayley[0].is_some() {
                let reason = &lazy.iterations[0].reason;
                assert!(
                    reason.contains("X by doubling") && reason.contains("Y by doubling"),
                    "{reason}"
                );
            }
            let replaced = hinf::confirm_gamma_opt(&p, &mut lazy, ny, nu, &lazy_opts).unwrap();
            assert!(!replaced && lazy.gamma_opt_tested);
            assert_eq!(lazy.iterations.len(), 2);
            assert_eq!(
                (lazy.gamma_opt, lazy.gamma_lower),
                (verified.gamma_opt, verified.gamma_lower)
            );
            hinf::verify_closed_loop(&p, &mut lazy, ny, nu, &lazy_opts).unwrap();
            assert!(lazy.closed_loop_norm <= lazy.gamma * (1.0 + 1e-6));
            // (the two controllers at γ come from other Riccati solutions; their closed
            // loops' norms differed by 7e-6 relative on the 9-state plant)
            assert!(lazy.closed_loop_norm >= lazy.gamma_opt * (1.0 - 2e-4));
        }
    }
}

/// Near γ_opt (a Hamiltonian eigenvalue pair about to meet on the imaginary axis, or
/// ρ(XY) → γ², X large): the doubling path and the ordered real Schur path agree on
/// feasibility just above and just below γ_opt, on random plants and on the 65-state
/// Passenger plant (‖H‖ ~ 1e3 after scaling, X-Hamiltonian eigenvalues 1e-6·‖H‖ from the
/// axis at γ_opt).
#[test]
fn doubling_and_schur_agree_near_the_optimum() {
    let mut seed = 11u64;
    let mut plants: Vec<(StateSpace, usize, usize)> = Vec::new();
    for (n, nw, nz, nu, ny) in [(6, 3, 3, 1, 1), (15, 4, 4, 2, 2)] {
        plants.push((random_plant(n, nw, nz, nu, ny, &mut seed), ny, nu));
    }
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/passenger_cont_kw1_3000.json"
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    plants.push((hinf::io::plant_from_json(&v).unwrap(), 4, 4));
    let schur = Options {
        care: hinf::CareOptions {
            doubling: false,
            ..hinf::CareOptions::default()
        },
        ..Options::default()
    };
    for (p, ny, nu) in &plants {
        let g = synthesize(p, *ny, *nu, &Options::default())
            .unwrap()
            .gamma_opt;
        for (f, feasible) in [(1.0 + 3e-4, true), (1.0 - 3e-4, false)] {
            for opts in [&Options::default(), &schur] {
                let r = hinf_feasible(p, *ny, *nu, g * f, opts).unwrap();
                assert_eq!(
                    r.is_ok(),
                    feasible,
                    "n={} gamma = {f} gamma_opt, doubling {}: {r:?}",
                    p.nstates(),
                    opts.care.doubling
                );
            }
        }
    }
}

#[test]
fn discrete_plant() {
    let pc = scalar_dgkf(1.0);
    let pd = hinf::c2d_zoh(&pc, 0.1).unwrap();
    let sol = synthesize(&pd, 1, 1, &Options::default()).unwrap();
    println!("discrete gamma_opt = {}", sol.gamma_opt);
    assert_eq!(sol.controller.dt, Some(0.1));
    let cl = pd.lft(&sol.controller, 1, 1).unwrap();
    assert!(cl.is_stable().unwrap());
    let (g, _) = hinf::hinf_norm(&cl, 1e-9).unwrap();
    assert!(g <= sol.gamma * (1.0 + 1e-6) && g >= sol.gamma_opt * (1.0 - 1e-4));
    // the random D11/D22 plant discretised
    let mut seed = 5u64;
    let mut p = random_plant(4, 2, 2, 1, 1, &mut seed);
    p.a -= DMatrix::identity(4, 4) * 0.5;
    let pd = hinf::c2d_zoh(&p, 0.05).unwrap();
    let sol = synthesize(&pd, 1, 1, &Options::default()).unwrap();
    assert!(sol.closed_loop_norm <= sol.gamma * (1.0 + 1e-6));
}

fn assert_err(p: &StateSpace, check: impl Fn(&HinfError) -> bool) {
    match synthesize(p, 1, 1, &Options::default()) {
        Err(e) => {
            println!("{e}");
            assert!(check(&e), "unexpected error {e:?}");
        }
        Ok(_) => panic!("synthesis should have failed"),
    }
}

/// 2-state plant: w = [w1 w2], z = [z1 (C1,D12)], y (C2, D21).
fn plant2(
    a: &[f64],
    b1: &[f64],
    b2: &[f64],
    c1: &[f64],
    d12: f64,
    c2: &[f64],
    d21: &[f64],
) -> StateSpace {
    let b = m(2, 3, &[b1[0], b1[1], b2[0], b1[2], b1[3], b2[1]]);
    let c = m(2, 2, &[c1[0], c1[1], c2[0], c2[1]]);
    let d = m(2, 3, &[0.0, 0.0, d12, d21[0], d21[1], 0.0]);
    StateSpace::new(m(2, 2, a), b, c, d, None).unwrap()
}

#[test]
fn assumption_unstabilizable() {
    let p = plant2(
        &[1.0, 0.0, 0.0, -1.0],
        &[1.0, 0.0, 1.0, 0.0],
        &[0.0, 1.0],
        &[1.0, 1.0],
        1.0,
        &[1.0, 1.0],
        &[0.0, 1.0],
    );
    assert_err(
        &p,
        |e| matches!(e, HinfError::NotStabilizable { re, .. } if (re - 1.0).abs() < 1e-9),
    );
}

#[test]
fn assumption_undetectable() {
    let p = plant2(
        &[1.0, 0.0, 0.0, -1.0],
        &[1.0, 0.0, 1.0, 0.0],
        &[1.0, 1.0],
        &[1.0, 1.0],
        1.0,
        &[0.0, 1.0],
        &[0.0, 1.0],
    );
    assert_err(
        &p,
        |e| matches!(e, HinfError::NotDetectable { re, .. } if (re - 1.0).abs() < 1e-9),
    );
}

#[test]
fn assumption_d12_rank() {
    let p = plant2(
        &[-1.0, 0.0, 0.0, -2.0],
        &[1.0, 0.0, 1.0, 0.0],
        &[1.0, 1.0],
        &[1.0, 1.0],
        0.0,
        &[1.0, 1.0],
        &[0.0, 1.0],
    );
    assert_err(&p, |e| {
        matches!(e, HinfError::D12RankDeficient { rank: 0, cols: 1 })
    });
}

#[test]
fn assumption_d21_rank() {
    let p = plant2(
        &[-1.0, 0.0, 0.0, -2.0],
        &[1.0, 0.0, 1.0, 0.0],
        &[1.0, 1.0],
        &[1.0, 1.0],
        1.0,
        &[1.0, 1.0],
        &[0.0, 0.0],
    );
    assert_err(&p, |e| {
        matches!(e, HinfError::D21RankDeficient { rank: 0, rows: 1 })
    });
}

/// P12 = (A,B2,C1,D12) = 1 + (−2s + 3)/(s²+2s+1) = (s² + 4)/(s+1)² : zeros at ±2j.
#[test]
fn assumption_jw_zero_p12_at_2() {
    let p = plant2(
        &[0.0, 1.0, -1.0, -2.0],
        &[0.0, 0.0, 1.0, 0.0],
        &[0.0, 1.0],
        &[3.0, -2.0],
        1.0,
        &[1.0, 0.0],
        &[0.0, 1.0],
    );
    assert_err(
        &p,
        |e| matches!(e, HinfError::JwZeroP12 { omega } if (omega - 2.0).abs() < 1e-6),
    );
}

/// P12 = 1 − 1/(s+1) = s/(s+1) (second state decoupled): zero at s = 0.
#[test]
fn assumption_jw_zero_p12_at_0() {
    let p = plant2(
        &[-1.0, 0.0, 0.0, -2.0],
        &[1.0, 0.0, 1.0, 0.0],
        &[1.0, 0.0],
        &[-1.0, 0.0],
        1.0,
        &[1.0, 1.0],
        &[0.0, 1.0],
    );
    assert_err(
        &p,
        |e| matches!(e, HinfError::JwZeroP12 { omega } if omega.abs() < 1e-8),
    );
}

/// P21 = (A,B1,C2,D21) with the transposed realisation of (s²+4)/(s+1)²: zeros at ±2j.
#[test]
fn assumption_jw_zero_p21_at_2() {
    // A' = [0 -1; 1 -2], B1 = [[3, 0], [-2, 0]] (w1 only), C2 = [0 1], D21 = [1 0]... we need
    // D21 full row rank: y = C2 x + w1.
    let a = m(2, 2, &[0.0, -1.0, 1.0, -2.0]);
    let b = m(2, 3, &[3.0, 0.0, 0.0, -2.0, 0.0, 1.0]);
    let c = m(3, 2, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    // z = [x1; u] (D12 = [0;1]), y = x2 + w1 (D21 = [1 0])
    let d = m(3, 3, &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
    let p = StateSpace::new(a, b, c, d, None).unwrap();
    assert_err(
        &p,
        |e| matches!(e, HinfError::JwZeroP21 { omega } if (omega - 2.0).abs() < 1e-6),
    );
}

/// P21 = 1 − 1/(s+1) = s/(s+1): zero at ω = 0.
#[test]
fn assumption_jw_zero_p21_at_0() {
    let p = plant2(
        &[-1.0, 0.0, 0.0, -2.0],
        &[1.0, 0.0, 0.0, 0.0],
        &[1.0, 1.0],
        &[1.0, 1.0],
        1.0,
        &[-1.0, 0.0],
        &[1.0, 0.0],
    );
    assert_err(
        &p,
        |e| matches!(e, HinfError::JwZeroP21 { omega } if omega.abs() < 1e-8),
    );
}

/// Discrete plant with a zero of P12 on the unit circle at θ = ω·dt = 0.5 rad:
/// the error must report ω = 0.5/dt rad/s (not the bilinear-domain frequency).
#[test]
fn assumption_jw_zero_discrete_reports_rad_per_s() {
    // P12(z) = (z² − 2cos(θ)z + 1)/(z² − 0.5 z + 0.06) has zeros at e^{±jθ}
    let th: f64 = 0.5;
    let dt = 0.01;
    let (a1, a0) = (-0.5, 0.06); // den z² + a1 z + a0 (poles 0.2, 0.3)
    let (b1, b0) = (-2.0 * th.cos(), 1.0);
    // controllable canonical form: P12 = 1 + ((b1 - a1) z + (b0 - a0)) / den
    let a = m(2, 2, &[0.0, 1.0, -a0, -a1]);
    let b = m(2, 3, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let c = m(2, 2, &[b0 - a0, b1 - a1, 1.0, 0.0]);
    let d = m(2, 3, &[0.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
    let p = StateSpace::new(a, b, c, d, Some(dt)).unwrap();
    assert_err(
        &p,
        |e| matches!(e, HinfError::JwZeroP12 { omega } if (omega - th / dt).abs() < 1e-6 * th / dt),
    );
}

/// A random 8-state plant (2 measurements, 2 controls) from `seed`, the ZOH discretization
/// at 50 ms of it shifted by −3, and its realization with states scaled over 1e±`decades`
/// (x = D⁻¹ x̃, D = diag(t): D A D⁻¹, D B, C D⁻¹; the same transfer function).
fn three_plants(seed: u64, decades: f64) -> [StateSpace; 3] {
    let mut seed = seed;
    let p = random_plant(8, 3, 3, 2, 2, &mut seed);
    let mut shifted = p.clone();
    shifted.a -= DMatrix::<f64>::identity(8, 8) * 3.0;
    let disc = hinf::c2d_zoh(&shifted, 0.05).unwrap();
    let t: Vec<f64> = (0..8)
        .map(|i| 10f64.powf(-decades + 2.0 * decades * i as f64 / 7.0))
        .collect();
    let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(t));
    let di = DMatrix::from_diagonal(&d.diagonal().map(|x| 1.0 / x));
    let scaled = p.similarity(&di, &d);
    [p, disc, scaled]
}

/// `verify: false` gives the search and controller of `verify: true` without the closed loop
/// (NaN norm); `verify_solution` then fills in what the verified synthesis reports, on a
/// continuous and a discrete plant and on a badly scaled realization (states over 1e±8, the
/// same γ_opt). Where the Parrott bound places the first test but is not attained, the
/// deferred test is made at margin·γ_P(1 + tol/2) instead of γ_P(1 + tol/2): infeasible as
/// well, but its X equation can leave another Cayley parameter for the next tests, whose
/// Riccati solutions then differ in rounding (the γ tests agreed to 2e-13 relative here).
#[test]
fn verification_left_to_verify_solution() {
    let [p, disc, scaled] = three_plants(7, 8.0);
    let reference = synthesize(&p, 2, 2, &Options::default()).unwrap();
    let close = |a: f64, b: f64, tol: f64| (a / b - 1.0).abs() <= tol;
    for plant in [&p, &disc, &scaled] {
        let full = synthesize(plant, 2, 2, &Options::default()).unwrap();
        let lazy_opts = Options {
            verify: false,
            ..Options::default()
        };
        let mut lazy = synthesize(plant, 2, 2, &lazy_opts).unwrap();
        assert!(lazy.closed_loop_norm.is_nan() && lazy.peak_frequency.is_nan());
        assert!(
            lazy.gamma_opt_tested,
            "the bound is not attained on these plants"
        );
        assert!(close(lazy.gamma_opt, full.gamma_opt, 1e-10));
        assert_eq!(lazy.iterations.len(), full.iterations.len());
        // a claimed γ_opt below the bound, left untested: the test replaces it by the search
        let mut fake = lazy.clone();
        fake.gamma_opt = 0.5 * full.gamma_opt;
        fake.gamma_opt_tested = false;
        assert!(hinf::confirm_gamma_opt(plant, &mut fake, 2, 2, &lazy_opts).unwrap());
        assert!(fake.gamma_opt_tested && fake.closed_loop_norm.is_nan());
        assert_eq!(fake.gamma_opt, full.gamma_opt);
        assert_eq!(fake.controller.a, full.controller.a);
        assert_eq!(
            fake.iterations.len(),
            lazy.iterations.len() + 1 + full.iterations.len()
        );
        hinf::verify_solution(plant, &mut lazy, 2, 2, &lazy_opts).unwrap();
        assert!(close(lazy.gamma, full.gamma, 1e-10));
        assert!(close(lazy.closed_loop_norm, full.closed_loop_norm, 1e-8));
        assert!(full.closed_loop_norm <= full.gamma * (1.0 + 1e-6));
        assert!(full.closed_loop_norm >= full.gamma_opt * (1.0 - 2e-4));
    }
    // the scaled realization: the same problem
    let s = synthesize(&scaled, 2, 2, &Options::default()).unwrap();
    assert!((s.gamma_opt / reference.gamma_opt - 1.0).abs() <= 1e-4);
    assert!((s.closed_loop_norm / reference.closed_loop_norm - 1.0).abs() <= 1e-4);
}

/// `closed_loop_norm: false`: the same search and controller, the closed loop certified below
/// γ(1 + 1e-6) by one level-set test (the norm NaN where certified); a γ below the closed
/// loop's norm is never certified (the verification raises γ or fails), on a continuous, a
/// discrete and a badly scaled plant.
#[test]
fn verification_certified_without_the_norm() {
    let [p, disc, scaled] = three_plants(11, 6.0);
    let cert = Options {
        closed_loop_norm: false,
        ..Options::default()
    };
    let mut certified = 0;
    for plant in [&p, &disc, &scaled] {
        let full = synthesize(plant, 2, 2, &Options::default()).unwrap();
        let s = synthesize(plant, 2, 2, &cert).unwrap();
        assert_eq!(s.gamma_opt, full.gamma_opt);
        assert_eq!(s.gamma, full.gamma);
        assert_eq!(s.controller.a, full.controller.a);
        if s.closed_loop_norm.is_nan() {
            certified += 1;
            assert!(s.peak_frequency.is_nan());
        } else {
            assert_eq!(s.closed_loop_norm, full.closed_loop_norm);
        }
        // claim a γ below the norm: not certified at it
        let low = 0.9 * full.closed_loop_norm;
        let mut fake = s.clone();
        fake.gamma = low;
        match hinf::verify_solution(plant, &mut fake, 2, 2, &cert) {
            Ok(()) => assert!(fake.gamma > low, "certified at {low}"),
            Err(e) => assert!(
                matches!(
                    e,
                    HinfError::VerificationFailed(_) | HinfError::Infeasible(_)
                ),
                "{e}"
            ),
        }
    }
    assert_eq!(certified, 3, "the certificate holds at the synthesized γ");
}
