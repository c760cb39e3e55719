//! Timing of `hinf::synthesize` (default options) on the paper's six generalized plants
//! (`dist/designs/<passenger|seat|cog>.json`, `continuous|discrete.generalized_plant`):
//! median of RUNS (default 5) runs, the number of γ tests, and the time of parts measured
//! from outside: `feas+`/`feas-` one cold feasibility test (`hinf_feasible`, including the
//! preparation: bilinear map, balancing, assumption checks, normalisation) at 1.001·γ_opt
//! and 0.999·γ_opt, `final` the controller at `margin·γ_opt` with its verification
//! (`synthesize_at`, also including the preparation). `-v` lists the γ tests,
//! `--synth-only` times `synthesize` alone (median and minimum).
//!
//! `CARGO_TARGET_DIR=... cargo run --release -p hinf --example paper_timing [-- RUNS] [-v] [--synth-only]`

use hinf::test_plants::paper_plants as plants;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let runs = args
        .iter()
        .skip(1)
        .find_map(|a| a.parse::<usize>().ok())
        .unwrap_or(5);
    let verbose = args.iter().any(|a| a == "-v");
    let synth_only = args.iter().any(|a| a == "--synth-only");
    let plants = match plants() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("paper_timing: {e}");
            std::process::exit(1);
        }
    };
    let opts = hinf::Options::default();
    println!(
        "{:<22} {:>3} {:>6} {:>12} {:>10} {:>10} {:>10} {:>10}",
        "plant", "n", "tests", "gamma_opt", "synth ms", "feas+ ms", "feas- ms", "final ms"
    );
    let mut total = 0.0;
    for (name, p, ny, nu) in &plants {
        let mut times = Vec::new();
        let mut sol = None;
        for _ in 0..runs {
            let t = Instant::now();
            match hinf::synthesize(p, *ny, *nu, &opts) {
                Ok(s) => sol = Some(s),
                Err(e) => {
                    eprintln!("{name}: {e}");
                    std::process::exit(1);
                }
            }
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let Some(s) = sol else { continue };
        if synth_only {
            let min = times.iter().copied().fold(f64::INFINITY, f64::min);
            let m = median(times);
            total += m;
            println!(
                "{name:<22} {:>3} {:>6} {:>12.6} {:>10.1} (min {min:.1})",
                p.nstates(),
                s.iterations.len(),
                s.gamma_opt,
                m
            );
            continue;
        }
        let ntests = s
            .iterations
            .iter()
            .filter(|r| !r.reason.starts_with("final"))
            .count();
        // one cold feasibility test just above / below γ_opt (includes the preparation)
        let tf = |g: f64| {
            let v: Vec<f64> = (0..runs)
                .map(|_| {
                    let t = Instant::now();
                    let _ = hinf::hinf_feasible(p, *ny, *nu, g, &opts);
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            median(v)
        };
        let fplus = tf(s.gamma_opt * 1.001);
        let fminus = tf(s.gamma_opt * 0.999);
        let tfin: Vec<f64> = (0..runs)
            .map(|_| {
                let t = Instant::now();
                let _ = hinf::synthesize_at(p, *ny, *nu, s.gamma, &opts);
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        let m = median(times);
        total += m;
        println!(
            "{:<22} {:>3} {:>6} {:>12.6} {:>10.1} {:>10.1} {:>10.1} {:>10.1}",
            name,
            p.nstates(),
            ntests,
            s.gamma_opt,
            m,
            fplus,
            fminus,
            median(tfin)
        );
        if verbose {
            for r in &s.iterations {
                let short: String = r.reason.chars().take(150).collect();
                println!("    {:.8e} {} {}", r.gamma, r.feasible, short);
            }
        }
    }
    println!("total of medians: {total:.1} ms");
}
