//! Speed of the real Schur decomposition (`hinf::schur`) against the complex Schur QR of
//! `hinf::decomp` and nalgebra's `Schur`, on Hamiltonians `H = [A −B Bᵀ; −Cᵀ C −Aᵀ]`
//! (A n×n with entries ~ 1/sqrt(n), B n×3, C 3×n), 2n = 50, 100, 200, 400.
//!
//! `cargo run --release -p hinf --example schur_speed`
//!
//! Prints the median wall time (ms) of: `real_schur`; `real_schur` + `reorder_real_schur`
//! (Re λ < 0 first); `decomp::complex_schur_iters`; the same + `decomp::reorder_schur`;
//! `nalgebra::linalg::Schur::new`; the ratio complex/real; and the QR sweeps.
use hinf::schur::{real_schur, reorder_real_schur};
use nalgebra::DMatrix;
use std::hint::black_box;
use std::time::Instant;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
}

fn hamiltonian(n: usize, seed: &mut u64) -> DMatrix<f64> {
    let a = DMatrix::from_fn(n, n, |_, _| lcg(seed) / (n as f64).sqrt());
    let b = DMatrix::from_fn(n, 3, |_, _| lcg(seed));
    let c = DMatrix::from_fn(3, n, |_, _| lcg(seed));
    let r = -(&b * b.transpose());
    let q = c.transpose() * &c;
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&a);
    h.view_mut((0, n), (n, n)).copy_from(&r);
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    h
}

fn main() -> Result<(), hinf::HinfError> {
    let mut seed = 2024u64;
    println!(
        "{:>5} {:>10} {:>12} {:>10} {:>12} {:>10} {:>8} {:>8} {:>7} {:>7}",
        "2n",
        "real",
        "real+reord",
        "complex",
        "cplx+reord",
        "nalgebra",
        "cplx/re",
        "c+r/r+r",
        "sweeps",
        "c-swps"
    );
    for n in [25usize, 50, 100, 200] {
        let h = hamiltonian(n, &mut seed);
        let reps = match n {
            25 => 41,
            50 => 21,
            100 => 11,
            _ => 7,
        };
        let sweeps = real_schur(&h)?.sweeps;
        let csweeps = hinf::decomp::complex_schur_iters(&h)?.2;
        let k = {
            let mut s = real_schur(&h)?;
            reorder_real_schur(&mut s.t, &mut s.z, |l| l.re < 0.0)?
        };
        let k_ok = k == n;
        // the methods run round-robin, so that a change of the machine load hits all alike
        let methods: [&dyn Fn(); 5] = [
            &|| {
                let _ = black_box(real_schur(&h));
            },
            &|| {
                if let Ok(mut s) = real_schur(&h) {
                    let _ = black_box(reorder_real_schur(&mut s.t, &mut s.z, |l| l.re < 0.0));
                }
            },
            &|| {
                let _ = black_box(hinf::decomp::complex_schur_iters(&h));
            },
            &|| {
                if let Ok((mut t, mut q, _)) = hinf::decomp::complex_schur_iters(&h) {
                    black_box(hinf::decomp::reorder_schur(&mut t, &mut q, |l| l.re < 0.0));
                }
            },
            &|| {
                let _ = black_box(nalgebra::linalg::Schur::new(h.clone()));
            },
        ];
        let mut times = vec![Vec::with_capacity(reps); methods.len()];
        for _ in 0..reps {
            for (m, f) in methods.iter().enumerate() {
                let t = Instant::now();
                f();
                times[m].push(t.elapsed().as_secs_f64() * 1e3);
            }
        }
        let med: Vec<f64> = times
            .iter_mut()
            .map(|v| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            })
            .collect();
        let (t_real, t_real_re, t_cplx, t_cplx_re, t_nalg) =
            (med[0], med[1], med[2], med[3], med[4]);
        println!(
            "{:>5} {:>10.3} {:>12.3} {:>10.3} {:>12.3} {:>10.3} {:>8.2} {:>8.2} {:>7} {:>7}{}",
            2 * n,
            t_real,
            t_real_re,
            t_cplx,
            t_cplx_re,
            t_nalg,
            t_cplx / t_real,
            t_cplx_re / t_real_re,
            sweeps,
            csweeps,
            if k_ok { "" } else { "  (reorder: k != n!)" }
        );
    }
    Ok(())
}
