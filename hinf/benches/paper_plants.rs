//! Criterion benchmark: full γ-iteration synthesis (`hinf::synthesize`, default options) on
//! the paper's six generalized plants — the Passenger / SeatPosition / VehicleCoG designs,
//! continuous and discrete (1 ms) — as written by `suspension-designs` to
//! `dist/designs/<passenger|seat|cog>.json` (`continuous|discrete.generalized_plant`,
//! `nmeas`, `ncon`). Skips with a message if `dist/designs` is missing (run
//! `scripts/build.sh` first). `bench/synthesis.py` compares the same plants with SLICOT.
//!
//! `CARGO_TARGET_DIR=/work/target-perf cargo bench -p hinf --bench paper_plants`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::Duration;

use hinf::test_plants::paper_plants as plants;

fn bench(c: &mut Criterion) {
    let plants = match plants() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("paper_plants: skipped ({e}); build dist/ with scripts/build.sh first");
            return;
        }
    };
    let mut g = c.benchmark_group("synthesize_paper");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(10));
    for (name, p, ny, nu) in &plants {
        g.bench_with_input(BenchmarkId::from_parameter(name), p, |b, p| {
            b.iter(|| hinf::synthesize(p, *ny, *nu, &hinf::Options::default()).map(|s| s.gamma_opt))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
