//! Synthesis on the full-vehicle (7-DOF) active-suspension generalized plants of
//! `hinf::test_plants` (29 and 51 states, SI units, badly scaled): the closed loop meets γ,
//! a rescaled realisation gives the same γ_opt, and no controller beats the optimum.

use hinf::test_plants::{full_car_plant, full_car_plant_51, passive_full_car};
use hinf::{synthesize, Options};
use nalgebra::DMatrix;

#[test]
fn full_car_synthesis() {
    let p = full_car_plant(0.3).unwrap_or_else(|e| panic!("{e}"));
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
        passive_full_car()
            .and_then(|car| car.is_stable())
            .unwrap_or_else(|e| panic!("{e}")),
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
    let p = full_car_plant_51(0.3).unwrap_or_else(|e| panic!("{e}"));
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
