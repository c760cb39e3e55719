//! The dense building blocks of the Riccati solvers, nalgebra against faer, on the sizes of
//! the H∞ equations (n and 2n for plants of 25 to 200 states): matrix product, LU solve with
//! n right-hand sides, Hessenberg reduction (H only, and H with Q). Median of repeated calls.
//!
//! ```text
//! cargo run --release -p hinf --example building_blocks
//! ```
//! The hinf README ("Building blocks") has the table and what the crate uses.
use faer::solvers::SpSolver;
use nalgebra::DMatrix;
use std::time::Instant;

fn median(mut f: impl FnMut(), reps: usize) -> f64 {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    t[reps / 2]
}

fn main() {
    let mut seed = 7u64;
    let mut r = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    println!("| n | product nalgebra | product faer | LU solve nalgebra | LU solve faer | Hessenberg H nalgebra | Hessenberg H faer | Hessenberg H, Q nalgebra | Hessenberg H, Q faer |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for n in [50usize, 100, 200, 400] {
        let a = DMatrix::from_fn(n, n, |_, _| r());
        let b = DMatrix::from_fn(n, n, |_, _| r());
        let fa = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
        let fb = faer::Mat::<f64>::from_fn(n, n, |i, j| b[(i, j)]);
        let reps = if n <= 100 { 41 } else { 9 };
        let ms = |t: f64| format!("{:.3} ms", t * 1e3);
        let pn = median(|| drop(std::hint::black_box(&a * &b)), reps);
        let pf = median(|| drop(std::hint::black_box(&fa * &fb)), reps);
        let ln = median(
            || drop(std::hint::black_box(a.clone().lu().solve(&b))),
            reps,
        );
        let lf = median(
            || drop(std::hint::black_box(fa.partial_piv_lu().solve(&fb))),
            reps,
        );
        let hn = median(
            || {
                drop(std::hint::black_box(
                    nalgebra::linalg::Hessenberg::new(a.clone()).h(),
                ))
            },
            reps,
        );
        let hf = median(
            || drop(std::hint::black_box(hinf::decomp::hessenberg(&a, false))),
            reps,
        );
        let hqn = median(
            || {
                drop(std::hint::black_box(
                    nalgebra::linalg::Hessenberg::new(a.clone()).unpack(),
                ))
            },
            reps,
        );
        let hqf = median(
            || drop(std::hint::black_box(hinf::decomp::hessenberg(&a, true))),
            reps,
        );
        println!(
            "| {n} | {} | {} | {} | {} | {} | {} | {} | {} |",
            ms(pn),
            ms(pf),
            ms(ln),
            ms(lf),
            ms(hn),
            ms(hf),
            ms(hqn),
            ms(hqf)
        );
    }
}
