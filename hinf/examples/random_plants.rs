//! Write the benchmark plants (random, 10/25/50/100 states, D11 ≠ 0, D22 ≠ 0) as JSON.
//!
//! `cargo run -p hinf --release --example random_plants -- OUTDIR`
//! writes OUTDIR/plant_{n}.json with {"A","B","C","D","nmeas","ncon"}.

use hinf::io::ss_to_json;
use hinf::StateSpace;
use nalgebra::DMatrix;

/// Deterministic plant generator shared with the criterion benchmark.
pub fn bench_plant(n: usize) -> (StateSpace, usize, usize) {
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
    let amax = hinf::decomp::eigvals(&a)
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
    let p = StateSpace::new(a, b, c, d, None).unwrap_or_else(|e| panic!("{e}"));
    (p, ny, nu)
}

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| ".".into());
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    for n in [10usize, 25, 50, 100] {
        let (p, ny, nu) = bench_plant(n);
        let mut v = ss_to_json(&p);
        v["nmeas"] = serde_json::json!(ny);
        v["ncon"] = serde_json::json!(nu);
        let path = format!("{dir}/plant_{n}.json");
        std::fs::write(&path, serde_json::to_string(&v).unwrap_or_default())
            .unwrap_or_else(|e| panic!("{e}"));
        println!("{path}");
    }
}
