//! Write the benchmark plants (random, 10/25/50/100 states, D11 ≠ 0, D22 ≠ 0) as JSON.
//!
//! `cargo run -p hinf --release --example random_plants -- OUTDIR`
//! writes OUTDIR/plant_{n}.json with {"A","B","C","D","nmeas","ncon"}
//! (`hinf::test_plants::bench_plant`, also used by `benches/synthesis.rs`).

use hinf::io::ss_to_json;
use hinf::test_plants::bench_plant;

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| ".".into());
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    for n in [10usize, 25, 50, 100] {
        let (p, ny, nu) = bench_plant(n).unwrap_or_else(|e| panic!("{e}"));
        let mut v = ss_to_json(&p);
        v["nmeas"] = serde_json::json!(ny);
        v["ncon"] = serde_json::json!(nu);
        let path = format!("{dir}/plant_{n}.json");
        std::fs::write(&path, serde_json::to_string(&v).unwrap_or_default())
            .unwrap_or_else(|e| panic!("{e}"));
        println!("{path}");
    }
}
