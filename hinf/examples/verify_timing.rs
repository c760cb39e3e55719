//! The closed-loop verification of the paper plants' syntheses two ways: `hinf_norm` (the
//! norm, as `Options::closed_loop_norm = true` computes it) against `hinf_norm_below` at
//! γ(1 + 1e-6) (the level-set certificate of `closed_loop_norm = false`), minimum of 10 runs
//! each, interleaved, on the closed loop of the controller `synthesize` returns.
//!
//! `cargo run --release -p hinf --example verify_timing` (needs `dist/designs`, see
//! `paper_timing`)

use std::time::Instant;
fn main() {
    let plants = match hinf::test_plants::paper_plants() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("verify_timing: {e}");
            std::process::exit(1);
        }
    };
    for (name, p, ny, nu) in &plants {
        let opts = hinf::Options {
            verify: false,
            ..Default::default()
        };
        let s = match hinf::synthesize(p, *ny, *nu, &opts) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{name}: {e}");
                std::process::exit(1);
            }
        };
        let cl = p.lft(&s.controller, *ny, *nu).unwrap();
        let mut a = vec![];
        let mut b = vec![];
        let mut ok = true;
        for _ in 0..10 {
            let t = Instant::now();
            let _ = hinf::hinf_norm(&cl, 1e-8).unwrap();
            a.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            ok &= hinf::hinf_norm_below(&cl, s.gamma * (1.0 + 1e-6)).unwrap();
            b.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let m = |v: &Vec<f64>| v.iter().cloned().fold(f64::INFINITY, f64::min);
        println!(
            "{name}: n {} norm {:.1} ms, certificate {:.1} ms, certified {ok}",
            cl.nstates(),
            m(&a),
            m(&b)
        );
    }
}
