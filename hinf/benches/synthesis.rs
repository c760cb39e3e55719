//! Criterion benchmark: full γ-iteration synthesis on random plants with 10, 25, 50 and
//! 100 states (4 disturbances, 4 errors, 2 controls, 2 measurements, D11 ≠ 0, D22 ≠ 0).
//! The plants are `hinf::test_plants::bench_plant`, the ones `examples/random_plants.rs`
//! writes for `bench_vs_slycot.py`.
//!
//! `CARGO_TARGET_DIR=/work/target-hinf cargo bench -p hinf --bench synthesis`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("synthesize");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    for n in [10usize, 25, 50, 100] {
        let (p, ny, nu) = hinf::test_plants::bench_plant(n).unwrap_or_else(|e| panic!("{e}"));
        g.measurement_time(Duration::from_secs(if n >= 100 { 30 } else { 5 }));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| hinf::synthesize(&p, ny, nu, &hinf::Options::default()).map(|s| s.gamma_opt))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
