//! Rough timing of the building blocks on a 100-state plant (development aid).
use std::time::Instant;

fn main() {
    let (p, ny, nu) = hinf::test_plants::bench_plant(100).unwrap_or_else(|e| panic!("{e}"));
    let n = p.nstates();
    let h = nalgebra::DMatrix::from_fn(2 * n, 2 * n, |i, j| ((i * 7 + j * 13) % 17) as f64 - 8.0);
    let t = Instant::now();
    let _ = hinf::decomp::eigvals(&h);
    println!(
        "eigvals {}x{}: {:.3} s",
        2 * n,
        2 * n,
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let _ = h.clone().lu().try_inverse();
    println!(
        "inverse {}x{}: {:.4} s",
        2 * n,
        2 * n,
        t.elapsed().as_secs_f64()
    );
    let opts = hinf::Options::default();
    let t = Instant::now();
    let r = hinf::hinf_feasible(&p, ny, nu, 3000.0, &opts);
    println!(
        "feasibility at one gamma: {:.3} s ({:?})",
        t.elapsed().as_secs_f64(),
        r.map(|x| x.is_ok())
    );
    let t = Instant::now();
    let s = hinf::synthesize(&p, ny, nu, &opts).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "synthesize: {:.3} s, {} gamma tests",
        t.elapsed().as_secs_f64(),
        s.iterations.len()
    );
    let cl = p
        .lft(&s.controller, ny, nu)
        .unwrap_or_else(|e| panic!("{e}"));
    let t = Instant::now();
    let _ = hinf::hinf_norm(&cl, 1e-8);
    println!(
        "closed-loop norm ({} states): {:.3} s",
        cl.nstates(),
        t.elapsed().as_secs_f64()
    );
}
