use suspension_designs::design::{synthesize_loop, Kind};
use suspension_designs::*;
fn main() {
    let w = Weights::default();
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (d, dt, delay, kw1, g) = (
        args[0] as usize,
        args[1],
        args[2] as usize,
        args[3],
        args[4],
    );
    let design = Design::ALL[d];
    let t = std::time::Instant::now();
    let s = synthesize_loop(design, Kind::Sampled { dt }, delay, &w, kw1, Some(g), false).unwrap();
    println!(
        "{:?}: {} γ tests, γ_opt {}, {:.3} s",
        design,
        s.solution.iterations.len(),
        s.solution.gamma_opt,
        t.elapsed().as_secs_f64()
    );
    for it in &s.solution.iterations {
        println!(
            "   {} {} {}",
            it.gamma,
            it.feasible,
            &it.reason[..it.reason.len().min(150)]
        );
    }
    let mut s2 = s.clone();
    let t = std::time::Instant::now();
    let changed = suspension_designs::design::verify_design(&mut s2, &w).unwrap();
    println!(
        "verify_design {:.3} s changed {changed} gamma {} norm {}",
        t.elapsed().as_secs_f64(),
        s2.solution.gamma,
        s2.solution.closed_loop_norm
    );
    for it in &s2.solution.iterations[s.solution.iterations.len()..] {
        println!(
            "   {} {} {}",
            it.gamma,
            it.feasible,
            &it.reason[..it.reason.len().min(150)]
        );
    }
    let checks: Vec<usize> = (delay.saturating_sub(1)..=delay + 1).collect();
    let t = std::time::Instant::now();
    let c = suspension_designs::robustness::synthesize_checked(
        design,
        dt,
        delay,
        &w,
        kw1,
        Some(g),
        &checks,
        &[1.0],
    )
    .unwrap();
    println!(
        "synthesize_checked {:.3} s radii {:?}",
        t.elapsed().as_secs_f64(),
        c.radii
    );
}
#[allow(dead_code)]
fn unused() {}
