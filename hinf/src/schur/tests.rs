//! Unit tests of the real Schur form, its reordering and the quasi-triangular Lyapunov and
//! Stein solvers ([`super`]): reconstruction, orthogonality and standard form on random
//! matrices and Hamiltonians, known spectra, every block-swap type of the reordering and its
//! refusals, residuals of the solvers, edge cases. Here rather than in `tests/` because they
//! use crate-private items (the test generator `linalg::tests_support::lcg` and `francis`'
//! 2×2 standardization `dlanv2`).

use super::*;
use crate::linalg::tests_support::lcg;
use std::cell::Cell;

fn rand_mat(r: usize, c: usize, seed: &mut u64, scale: f64) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| lcg(seed) * scale)
}

/// H = [A −B Bᵀ; −Cᵀ C −Aᵀ], A n×n with entries ~ 1/sqrt(n), B n×3, C 3×n.
fn hamiltonian(n: usize, seed: &mut u64) -> DMatrix<f64> {
    let a = rand_mat(n, n, seed, 1.0 / (n as f64).sqrt());
    let b = rand_mat(n, 3, seed, 1.0);
    let c = rand_mat(3, n, seed, 1.0);
    let r = -(&b * b.transpose());
    let q = c.transpose() * &c;
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&a);
    h.view_mut((0, n), (n, n)).copy_from(&r);
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    h
}

/// Asserts the structure of a real Schur form: zeros below the first subdiagonal,
/// no two consecutive nonzero subdiagonal entries, standardized 2×2 blocks.
fn assert_standard_form(t: &DMatrix<f64>) {
    let n = t.nrows();
    for j in 0..n {
        for i in (j + 2)..n {
            assert_eq!(t[(i, j)], 0.0, "t[{i},{j}] below the subdiagonal");
        }
    }
    for k in 0..n.saturating_sub(1) {
        if t[(k + 1, k)] != 0.0 {
            if k + 2 < n {
                assert_eq!(t[(k + 2, k + 1)], 0.0, "consecutive subdiagonals at {k}");
            }
            assert_eq!(
                t[(k, k)],
                t[(k + 1, k + 1)],
                "2x2 block at {k}: unequal diagonal"
            );
            assert!(
                t[(k + 1, k)] * t[(k, k + 1)] < 0.0,
                "2x2 block at {k}: b c >= 0"
            );
        }
    }
}

/// Returns (‖A − Z T Zᵀ‖_F / ‖A‖_F, ‖ZᵀZ − I‖_F).
fn errors(a: &DMatrix<f64>, t: &DMatrix<f64>, z: &DMatrix<f64>) -> (f64, f64) {
    let n = a.nrows();
    let rec = (a - z * t * z.transpose()).norm() / a.norm().max(f64::MIN_POSITIVE);
    let orth = (z.transpose() * z - DMatrix::<f64>::identity(n, n)).norm();
    (rec, orth)
}

fn check_schur(a: &DMatrix<f64>, rel_tol_per_n: f64) -> RealSchur {
    let rs = real_schur(a).unwrap();
    let n = a.nrows() as f64;
    let (rec, orth) = errors(a, &rs.t, &rs.z);
    assert!(rec <= rel_tol_per_n * n, "n = {n}: reconstruction {rec:e}");
    assert!(orth <= rel_tol_per_n * n, "n = {n}: orthogonality {orth:e}");
    assert_standard_form(&rs.t);
    rs
}

/// Greedy matching distance: max over a of min over unused b of |a − b| / scale.
fn spectra_match(a: &[C64], b: &[C64], scale: f64) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut used = vec![false; b.len()];
    let mut worst = 0.0f64;
    for x in a {
        let mut best = (f64::INFINITY, 0);
        for (j, y) in b.iter().enumerate() {
            if !used[j] && (x - y).norm() < best.0 {
                best = ((x - y).norm(), j);
            }
        }
        used[best.1] = true;
        worst = worst.max(best.0 / scale);
    }
    worst
}

#[test]
fn random_matrices_reconstruct() {
    let mut seed = 11u64;
    let mut worst = (0.0f64, 0.0f64);
    let sizes = (1..=60).chain([63, 64, 65, 66, 95, 96, 97, 128, 161, 200]);
    for n in sizes {
        let a = rand_mat(n, n, &mut seed, 1.0);
        let rs = check_schur(&a, 1e-14);
        let (rec, orth) = errors(&a, &rs.t, &rs.z);
        worst = (worst.0.max(rec / n as f64), worst.1.max(orth / n as f64));
        assert!(rs.sweeps <= 30 * n.max(10));
    }
    eprintln!(
        "random: max rec/n = {:e}, max orth/n = {:e}",
        worst.0, worst.1
    );
}

#[test]
fn hamiltonians_reconstruct() {
    let mut seed = 5u64;
    for n in [1usize, 2, 3, 5, 8, 13, 20, 30, 45, 60] {
        let h = hamiltonian(n, &mut seed);
        check_schur(&h, 1e-14);
    }
}

#[test]
fn known_spectrum() {
    // J = blockdiag(−1, 2 ± 0 (1×1 each), −0.5 ± 2i, 1 ± 0.3i, 3, 0.25 ± 5i, −4)
    let mut seed = 3u64;
    let mut expected: Vec<C64> = Vec::new();
    let mut blocks: Vec<DMatrix<f64>> = Vec::new();
    for &x in &[-1.0, 2.0, 3.0, -4.0, 0.5] {
        blocks.push(DMatrix::from_element(1, 1, x));
        expected.push(C64::new(x, 0.0));
    }
    for &(re, im) in &[(-0.5, 2.0), (1.0, 0.3), (0.25, 5.0), (-2.0, 0.01)] {
        // a non-normal real block with eigenvalues re ± i·im: [re, 2 im; −im/2, re]
        blocks.push(DMatrix::from_row_slice(
            2,
            2,
            &[re, 2.0 * im, -im / 2.0, re],
        ));
        expected.push(C64::new(re, im));
        expected.push(C64::new(re, -im));
    }
    let n: usize = blocks.iter().map(|b| b.nrows()).sum();
    let mut j = DMatrix::zeros(n, n);
    let mut p = 0;
    for b in &blocks {
        j.view_mut((p, p), b.shape()).copy_from(b);
        p += b.nrows();
    }
    let s = DMatrix::<f64>::identity(n, n) + rand_mat(n, n, &mut seed, 0.3 / (n as f64).sqrt());
    let sinv = s.clone().try_inverse().unwrap();
    let a = &s * &j * &sinv;
    let rs = check_schur(&a, 1e-14);
    let ev = schur_eigenvalues(&rs.t);
    let scale = 5.0;
    let d = spectra_match(&ev, &expected, scale);
    assert!(d <= 1e-10, "eigenvalue mismatch {d:e}");
    // pairs are exactly conjugate, positive imaginary part first
    let mut k = 0;
    while k < n {
        if ev[k].im != 0.0 {
            assert!(ev[k].im > 0.0);
            assert_eq!(ev[k + 1], ev[k].conj());
            k += 2;
        } else {
            k += 1;
        }
    }
}

#[test]
fn eigenvalues_agree_with_decomp_eigvals() {
    let mut seed = 17u64;
    for n in [2usize, 3, 7, 15, 31, 50] {
        let a = rand_mat(n, n, &mut seed, 1.0);
        let ev = schur_eigenvalues(&real_schur(&a).unwrap().t);
        let reference = crate::decomp::eigvals(&a).unwrap();
        let d = spectra_match(&ev, &reference, a.norm());
        assert!(d <= 1e-12, "n = {n}: {d:e}");
    }
}

#[test]
fn reorder_hamiltonian_stable_subspace() {
    let mut seed = 23u64;
    for n in [1usize, 2, 4, 7, 12, 25, 40, 60] {
        let h = hamiltonian(n, &mut seed);
        let RealSchur { mut t, mut z, .. } = real_schur(&h).unwrap();
        let calls = Cell::new(0usize);
        let k = reorder_real_schur(&mut t, &mut z, |l| {
            calls.set(calls.get() + 1);
            l.re < 0.0
        })
        .unwrap();
        assert_eq!(k, n, "n = {n}");
        let blocks = (0..2 * n)
            .filter(|&i| i == 0 || t[(i, i - 1)] == 0.0)
            .count();
        assert_eq!(calls.get(), blocks, "select evaluated once per block");
        assert_standard_form(&t);
        let (rec, orth) = errors(&h, &t, &z);
        assert!(rec <= 1e-14 * (2 * n) as f64, "n = {n}: rec {rec:e}");
        assert!(orth <= 1e-14 * (2 * n) as f64, "n = {n}: orth {orth:e}");
        let ev = schur_eigenvalues(&t);
        assert!(ev[..n].iter().all(|l| l.re < 0.0));
        assert!(ev[n..].iter().all(|l| l.re > 0.0));
        if n < 2 * n {
            assert_eq!(
                t[(n, n - 1)],
                0.0,
                "leading block must not split a 2x2 block"
            );
        }
        let z1 = z.columns(0, n).into_owned();
        let t11 = t.view((0, 0), (n, n)).into_owned();
        let res = (&h * &z1 - &z1 * &t11).norm() / h.norm();
        assert!(res <= 1e-13 * n as f64, "n = {n}: invariance {res:e}");
    }
}

/// Quasi-triangular T from standardized diagonal blocks and a random upper part.
fn quasi_tri(blocks: &[(f64, f64)], seed: &mut u64) -> DMatrix<f64> {
    let n: usize = blocks.iter().map(|b| if b.1 == 0.0 { 1 } else { 2 }).sum();
    let mut t = DMatrix::zeros(n, n);
    for j in 0..n {
        for i in 0..j {
            t[(i, j)] = lcg(seed);
        }
    }
    let mut p = 0;
    for &(re, im) in blocks {
        if im == 0.0 {
            t[(p, p)] = re;
            p += 1;
        } else {
            // [re, 2 im; −im/2, re]: eigenvalues re ± i·im
            t[(p, p)] = re;
            t[(p + 1, p + 1)] = re;
            t[(p, p + 1)] = 2.0 * im;
            t[(p + 1, p)] = -im / 2.0;
            p += 2;
        }
    }
    t
}

fn reorder_case(blocks: &[(f64, f64)], seed: &mut u64, zrows: usize) {
    let t0 = quasi_tri(blocks, seed);
    let n = t0.nrows();
    let mut t = t0.clone();
    // Z with zrows rows: rows of an orthogonal matrix times a random matrix
    let w = rand_mat(zrows, n, seed, 1.0);
    let mut z = w.clone();
    let k = reorder_real_schur(&mut t, &mut z, |l| l.re < 0.0).unwrap();
    let nsel: usize = blocks
        .iter()
        .filter(|b| b.0 < 0.0)
        .map(|b| if b.1 == 0.0 { 1 } else { 2 })
        .sum();
    assert_eq!(k, nsel);
    assert_standard_form(&t);
    let ev = schur_eigenvalues(&t);
    assert!(ev[..k].iter().all(|l| l.re < 0.0), "{ev:?}");
    assert!(ev[k..].iter().all(|l| l.re >= 0.0), "{ev:?}");
    let expected: Vec<C64> = schur_eigenvalues(&t0);
    assert!(spectra_match(&ev, &expected, 1.0) <= 1e-13);
    // Z = W Q with Q orthogonal and T = Qᵀ T0 Q: recover Q by running on the identity
    let mut t2 = t0.clone();
    let mut q = DMatrix::<f64>::identity(n, n);
    reorder_real_schur(&mut t2, &mut q, |l| l.re < 0.0).unwrap();
    assert_eq!(t2, t);
    assert!((&w * &q - &z).norm() <= 1e-14 * (1.0 + w.norm()));
    let (rec, orth) = errors(&t0, &t, &q);
    assert!(rec <= 1e-14 * n as f64, "{rec:e}");
    assert!(orth <= 1e-14 * n as f64, "{orth:e}");
}

#[test]
fn reorder_block_swaps() {
    let mut seed = 31u64;
    // 2×2 ↔ 2×2
    reorder_case(&[(1.0, 2.0), (-1.0, 0.5)], &mut seed, 4);
    // 1×1 ↔ 2×2 (the 2×2 moves up past a 1×1) and 2×2 ↔ 1×1
    reorder_case(&[(1.0, 0.0), (-1.0, 0.5)], &mut seed, 3);
    reorder_case(&[(1.0, 2.0), (-1.0, 0.0)], &mut seed, 3);
    // 1×1 ↔ 1×1
    reorder_case(&[(1.0, 0.0), (-1.0, 0.0)], &mut seed, 2);
    // mixtures, Z with 0, fewer and more rows than n
    let mix = [
        (2.0, 1.0),
        (0.5, 0.0),
        (-0.3, 0.0),
        (1.5, 0.0),
        (-2.0, 3.0),
        (3.0, 0.7),
        (-0.1, 0.2),
        (-5.0, 0.0),
        (0.2, 4.0),
        (-1.0, 1.0),
    ];
    reorder_case(&mix, &mut seed, 0);
    reorder_case(&mix, &mut seed, 5);
    reorder_case(&mix, &mut seed, 25);
    // close eigenvalues
    reorder_case(
        &[(1e-9, 1.0), (-1e-9, 1.0), (1e-9, 0.0), (-1e-9, 0.0)],
        &mut seed,
        6,
    );
    reorder_case(&[(1e-7, 1.0), (-1e-7, 1.0 + 1e-7)], &mut seed, 4);
}

#[test]
fn reorder_nearly_equal_pairs_is_ok_or_reported() {
    // two complex pairs 1e-14 apart: the swap is ill-conditioned; it must either
    // succeed with a valid decomposition or be rejected with a NoConvergence error,
    // leaving a valid (partially reordered) Schur decomposition
    let mut seed = 41u64;
    let t0 = quasi_tri(&[(1.0 + 1e-14, 1.0), (1.0, 1.0)], &mut seed);
    let mut t = t0.clone();
    let mut q = DMatrix::<f64>::identity(4, 4);
    match reorder_real_schur(&mut t, &mut q, |l| l.re < 1.0 + 5e-15) {
        Ok(k) => assert_eq!(k, 2),
        Err(HinfError::NoConvergence(msg)) => assert!(msg.contains("rejected"), "{msg}"),
        Err(e) => panic!("unexpected error {e}"),
    }
    assert_standard_form(&t);
    let (rec, orth) = errors(&t0, &t, &q);
    assert!(rec <= 1e-13 && orth <= 1e-13);
}

#[test]
fn reorder_rejected_swap_reports() {
    // two 2×2 blocks with eigenvalues 1 ± 1e-7 i and 1 + 1e-7 ± 1e-7 i: the swap is too
    // ill-conditioned, DLAEXC's test rejects it and T, Z stay unchanged
    let e = 1e-7;
    let t0 = DMatrix::from_row_slice(
        4,
        4,
        &[
            1.0,
            1.0,
            0.3,
            -0.7, //
            -e * e,
            1.0,
            0.5,
            0.9, //
            0.0,
            0.0,
            1.0 + e,
            1.0, //
            0.0,
            0.0,
            -e * e,
            1.0 + e,
        ],
    );
    let mut t = t0.clone();
    let mut z = DMatrix::<f64>::identity(4, 4);
    match reorder_real_schur(&mut t, &mut z, |l| l.re > 1.0 + 0.5 * e) {
        Err(HinfError::NoConvergence(msg)) => {
            assert!(msg.contains("rejected") && msg.contains("row 2"), "{msg}")
        }
        other => panic!("expected a rejected swap, got {other:?}"),
    }
    assert_eq!(t, t0, "a rejected swap leaves T unchanged");
    assert_eq!(z, DMatrix::<f64>::identity(4, 4));
}

#[test]
fn reorder_edge_cases() {
    let mut t = DMatrix::<f64>::zeros(0, 0);
    let mut z = DMatrix::<f64>::zeros(0, 0);
    assert_eq!(reorder_real_schur(&mut t, &mut z, |_| true).unwrap(), 0);
    let mut seed = 2u64;
    let t0 = quasi_tri(&[(1.0, 0.0), (-1.0, 2.0), (3.0, 0.0)], &mut seed);
    let mut t = t0.clone();
    let mut z = DMatrix::<f64>::identity(4, 4);
    assert_eq!(reorder_real_schur(&mut t, &mut z, |_| false).unwrap(), 0);
    assert_eq!(t, t0);
    assert_eq!(reorder_real_schur(&mut t, &mut z, |_| true).unwrap(), 4);
    assert_eq!(t, t0);
    let mut z3 = DMatrix::<f64>::zeros(4, 3);
    assert!(matches!(
        reorder_real_schur(&mut t, &mut z3, |_| true),
        Err(HinfError::Dimension(_))
    ));
    let mut bad = t0.clone();
    bad[(3, 0)] = 1.0;
    assert!(matches!(
        reorder_real_schur(&mut bad, &mut z, |_| true),
        Err(HinfError::InvalidArgument(_))
    ));
    let mut rect = DMatrix::<f64>::zeros(3, 4);
    let mut z4 = DMatrix::<f64>::zeros(3, 3);
    assert!(matches!(
        reorder_real_schur(&mut rect, &mut z4, |_| true),
        Err(HinfError::Dimension(_))
    ));
}

#[test]
fn lyapunov_residual() {
    let mut seed = 7u64;
    for n in [1usize, 2, 3, 4, 6, 9, 16, 25, 40] {
        let a = rand_mat(n, n, &mut seed, 2.0 / (n as f64).sqrt())
            + DMatrix::<f64>::identity(n, n) * 3.0;
        let t = real_schur(&a).unwrap().t;
        assert!(schur_eigenvalues(&t).iter().all(|l| l.re > 0.0));
        let c0 = rand_mat(n, n, &mut seed, 1.0);
        let mut y = c0.clone();
        lyapunov_quasi_triangular(&t, &mut y).unwrap();
        let res = (t.transpose() * &y + &y * &t - &c0).norm();
        let bound = 1e-12 * (t.norm() * y.norm() + c0.norm());
        assert!(res <= bound, "n = {n}: {res:e} > {bound:e}");
    }
    // a T with many 2×2 blocks (a rotation-like spectrum, shifted to the right)
    let mut seed = 9u64;
    let blocks: Vec<(f64, f64)> = (0..8)
        .map(|i| (0.5 + 0.1 * i as f64, 1.0 + i as f64))
        .collect();
    let t = quasi_tri(&blocks, &mut seed);
    let c0 = rand_mat(16, 16, &mut seed, 1.0);
    let mut y = c0.clone();
    lyapunov_quasi_triangular(&t, &mut y).unwrap();
    let res = (t.transpose() * &y + &y * &t - &c0).norm();
    assert!(res <= 1e-12 * (t.norm() * y.norm() + c0.norm()), "{res:e}");
}

#[test]
fn lyapunov_singular() {
    // λ = 1 and −1 (1×1 blocks)
    let t = DMatrix::from_row_slice(2, 2, &[1.0, 0.3, 0.0, -1.0]);
    let mut c = DMatrix::from_element(2, 2, 1.0);
    match lyapunov_quasi_triangular(&t, &mut c) {
        Err(HinfError::Singular(msg)) => assert!(msg.contains("λ_i + λ_j"), "{msg}"),
        other => panic!("expected Singular, got {other:?}"),
    }
    // a pair ±2i (2×2 block with itself)
    let t = DMatrix::from_row_slice(3, 3, &[0.0, 4.0, 1.0, -1.0, 0.0, 1.0, 0.0, 0.0, 3.0]);
    let mut c = DMatrix::from_element(3, 3, 1.0);
    assert!(matches!(
        lyapunov_quasi_triangular(&t, &mut c),
        Err(HinfError::Singular(_))
    ));
    // 1 ± i and −1 ± 2i: λ_i + λ_j = 0 ± 3i, 0 ± i — singular only via real parts? no:
    // (1 + i) + (−1 − i) would need equal |imag|; here −1 ± i is required
    let t = quasi_tri(&[(1.0, 1.0), (-1.0, 1.0)], &mut 3u64);
    let mut c = DMatrix::from_element(4, 4, 1.0);
    assert!(matches!(
        lyapunov_quasi_triangular(&t, &mut c),
        Err(HinfError::Singular(_))
    ));
    // dimension errors
    let mut c = DMatrix::zeros(2, 3);
    assert!(matches!(
        lyapunov_quasi_triangular(&DMatrix::identity(2, 2), &mut c),
        Err(HinfError::Dimension(_))
    ));
    let mut c = DMatrix::zeros(0, 0);
    assert!(lyapunov_quasi_triangular(&DMatrix::zeros(0, 0), &mut c).is_ok());
}

/// `Tᵀ Y T − Y = C` on quasi-triangular T with 1×1 and 2×2 blocks (residual), and its
/// errors: λ_i λ_j = 1 within a block, across blocks and for a pair on the unit circle;
/// shapes; non-finite C; T not quasi-triangular.
#[test]
fn real_schur_blocks_of_reducible_matrices() {
    let mut seed = 77u64;
    for sizes in [vec![3usize, 1, 5, 2], vec![2, 40, 1, 3, 30], vec![6]] {
        let n: usize = sizes.iter().sum();
        let mut block = vec![];
        for (bi, &s) in sizes.iter().enumerate() {
            block.extend(std::iter::repeat_n(bi, s));
        }
        let m = DMatrix::from_fn(n, n, |i, j| {
            let x = lcg(&mut seed);
            if block[i] <= block[j] {
                x + 0.1
            } else {
                0.0
            }
        });
        // reversed order: the block structure is found, not given
        let a = DMatrix::from_fn(n, n, |i, j| m[(n - 1 - i, n - 1 - j)]);
        let s = real_schur_blocks(&a).unwrap();
        assert_standard_form(&s.t);
        let res = (&a - &s.z * &s.t * s.z.transpose()).norm() / a.norm();
        assert!(res < 1e-14, "{sizes:?}: residual {res:e}");
        let orth = (s.z.transpose() * &s.z - DMatrix::identity(n, n)).norm();
        assert!(orth < 1e-13, "{sizes:?}: orthogonality {orth:e}");
        let order = |x: &C64, y: &C64| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im));
        let mut e = schur_eigenvalues(&s.t);
        let mut f = schur_eigenvalues(&real_schur(&a).unwrap().t);
        e.sort_by(order);
        f.sort_by(order);
        for (x, y) in e.iter().zip(&f) {
            assert!((x - y).norm() < 1e-10 * a.norm(), "{sizes:?}: {x} vs {y}");
        }
    }
}

#[test]
fn stein_residual_and_errors() {
    let mut seed = 5u64;
    let t = quasi_tri(
        &[
            (0.5, 0.0),
            (0.3, 0.8),
            (-0.9, 0.0),
            (0.1, 0.2),
            (0.99, 0.05),
        ],
        &mut seed,
    );
    let n = t.nrows();
    let c0 = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
    let mut y = c0.clone();
    stein_quasi_triangular(&t, &mut y).unwrap();
    let r = t.transpose() * &y * &t - &y - &c0;
    assert!(r.norm() < 1e-13 * y.norm(), "residual {:e}", r.norm());
    // a symmetric C (the half-solved path) gives the symmetric Y of the general path
    let cs = &c0 + c0.transpose();
    let mut ys = cs.clone();
    stein_quasi_triangular(&t, &mut ys).unwrap();
    assert_eq!(ys, ys.transpose());
    let mut cg = cs.clone();
    cg[(0, n - 1)] += 1e-300; // not exactly symmetric: every block solved
    stein_quasi_triangular(&t, &mut cg).unwrap();
    let d = (&ys - &cg).norm() / cg.norm();
    assert!(d < 1e-14, "symmetric path against the general one: {d:e}");
    let r = t.transpose() * &ys * &t - &ys - &cs;
    assert!(
        r.norm() < 1e-13 * ys.norm(),
        "symmetric residual {:e}",
        r.norm()
    );
    let singular = |blocks: &[(f64, f64)]| {
        let t = quasi_tri(blocks, &mut 9u64);
        let mut c = DMatrix::from_element(t.nrows(), t.nrows(), 1.0);
        match stein_quasi_triangular(&t, &mut c) {
            Err(HinfError::Singular(m)) => assert!(m.contains("λ_i λ_j"), "{m}"),
            other => panic!("{blocks:?}: expected Singular, got {other:?}"),
        }
    };
    singular(&[(1.0, 0.0)]);
    singular(&[(2.0, 0.0), (0.5, 0.0)]);
    singular(&[(0.6, 0.8)]);
    singular(&[(0.2, 0.0), (0.3, 0.4), (1.2, 1.6)]);
    let mut c = DMatrix::zeros(2, 3);
    assert!(matches!(
        stein_quasi_triangular(&DMatrix::identity(2, 2), &mut c),
        Err(HinfError::Dimension(_))
    ));
    let mut c = DMatrix::from_element(2, 2, f64::NAN);
    assert!(matches!(
        stein_quasi_triangular(&(DMatrix::identity(2, 2) * 0.5), &mut c),
        Err(HinfError::InvalidArgument(_))
    ));
    let full = DMatrix::from_row_slice(3, 3, &[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]);
    let mut c = DMatrix::identity(3, 3);
    assert!(matches!(
        stein_quasi_triangular(&full, &mut c),
        Err(HinfError::InvalidArgument(_))
    ));
    let mut c = DMatrix::zeros(0, 0);
    assert!(stein_quasi_triangular(&DMatrix::zeros(0, 0), &mut c).is_ok());
}

#[test]
fn edge_cases() {
    // n = 0
    let rs = real_schur(&DMatrix::zeros(0, 0)).unwrap();
    assert_eq!(rs.t.shape(), (0, 0));
    assert!(schur_eigenvalues(&rs.t).is_empty());
    // n = 1
    let rs = real_schur(&DMatrix::from_element(1, 1, -3.5)).unwrap();
    assert_eq!(rs.t[(0, 0)], -3.5);
    assert_eq!(rs.z[(0, 0)], 1.0);
    // n = 2: complex pair, real pair, Jordan block, exactly equal diagonal
    for m in [
        [1.0, 2.0, -3.0, 4.0],
        [1.0, 2.0, 3.0, 4.0],
        [1.0, 1.0, 0.0, 1.0],
        [2.0, 0.0, 1.0, 2.0],
        [0.0, 1.0, -1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
    ] {
        let a = DMatrix::from_row_slice(2, 2, &m);
        let rs = check_schur(&a, 1e-15);
        let ev = schur_eigenvalues(&rs.t);
        let tr = m[0] + m[3];
        let det = m[0] * m[3] - m[1] * m[2];
        let s: C64 = ev[0] + ev[1];
        let p: C64 = ev[0] * ev[1];
        assert!((s.re - tr).abs() <= 1e-14 * (1.0 + tr.abs()) && s.im.abs() <= 1e-14);
        assert!((p.re - det).abs() <= 1e-14 * (1.0 + det.abs()) && p.im.abs() <= 1e-14);
    }
    // non-square, non-finite
    assert!(matches!(
        real_schur(&DMatrix::zeros(2, 3)),
        Err(HinfError::Dimension(_))
    ));
    let mut a = DMatrix::<f64>::identity(3, 3);
    a[(1, 2)] = f64::NAN;
    assert!(matches!(real_schur(&a), Err(HinfError::InvalidArgument(_))));
    a[(1, 2)] = f64::INFINITY;
    assert!(matches!(real_schur(&a), Err(HinfError::InvalidArgument(_))));
    // zero matrix
    let rs = check_schur(&DMatrix::zeros(7, 7), 1e-15);
    assert!(rs.t.iter().all(|&x| x == 0.0));
    // already upper triangular: T = A, eigenvalues = diagonal
    let mut seed = 13u64;
    let mut u = rand_mat(9, 9, &mut seed, 1.0);
    for j in 0..9 {
        for i in (j + 1)..9 {
            u[(i, j)] = 0.0;
        }
    }
    let rs = check_schur(&u, 1e-15);
    let mut d: Vec<f64> = (0..9).map(|i| u[(i, i)]).collect();
    let mut e: Vec<f64> = schur_eigenvalues(&rs.t).iter().map(|l| l.re).collect();
    d.sort_by(f64::total_cmp);
    e.sort_by(f64::total_cmp);
    assert_eq!(d, e);
    assert_eq!(rs.sweeps, 0);
    // exactly zero subdiagonal entries (block diagonal Hessenberg pieces)
    let mut b = rand_mat(10, 10, &mut seed, 1.0);
    for j in 0..10 {
        for i in (j + 2)..10 {
            b[(i, j)] = 0.0;
        }
    }
    b[(3, 2)] = 0.0;
    b[(7, 6)] = 0.0;
    b[(8, 7)] = 0.0;
    let rs = check_schur(&b, 1e-14);
    let d = spectra_match(
        &schur_eigenvalues(&rs.t),
        &crate::decomp::eigvals(&b).unwrap(),
        b.norm(),
    );
    assert!(d <= 1e-12);
    // Jordan-like defective block: J_5(2) ⊕ J_3(−1 ± i), similarity by a well-conditioned S
    let mut j = DMatrix::<f64>::zeros(11, 11);
    for i in 0..5 {
        j[(i, i)] = 2.0;
        if i + 1 < 5 {
            j[(i, i + 1)] = 1.0;
        }
    }
    for bk in 0..3 {
        let p = 5 + 2 * bk;
        j[(p, p)] = -1.0;
        j[(p + 1, p + 1)] = -1.0;
        j[(p, p + 1)] = 1.0;
        j[(p + 1, p)] = -1.0;
        if bk < 2 {
            j[(p, p + 2)] = 1.0;
            j[(p + 1, p + 3)] = 1.0;
        }
    }
    let s = DMatrix::<f64>::identity(11, 11) + rand_mat(11, 11, &mut seed, 0.1);
    let a = &s * &j * s.clone().try_inverse().unwrap();
    let rs = check_schur(&a, 1e-14);
    let ev = schur_eigenvalues(&rs.t);
    let mut expected = vec![C64::new(2.0, 0.0); 5];
    for _ in 0..3 {
        expected.push(C64::new(-1.0, 1.0));
        expected.push(C64::new(-1.0, -1.0));
    }
    // defective eigenvalues are only determined to about eps^(1/m)
    assert!(spectra_match(&ev, &expected, 1.0) <= 1e-2);
    // the sums over each cluster are accurate
    let s2: C64 = ev.iter().filter(|l| l.re > 0.5).sum();
    assert!((s2 - C64::new(10.0, 0.0)).norm() <= 1e-10);
}

#[test]
fn dlanv2_standardizes() {
    for m in [
        [1.0, 2.0, -3.0, 4.0],
        [4.0, -3.0, 2.0, 1.0],
        [1.0, 1e-20, -1e-20, 1.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [1.0, 2.0, 2.0, 1.0],
        [1e300, 1e300, -1e300, 1e300],
    ] {
        let ([a, b, c, d], cs, sn) = dlanv2(m[0], m[1], m[2], m[3]);
        assert!((cs * cs + sn * sn - 1.0).abs() <= 4.0 * EPS);
        assert!(c == 0.0 || (a == d && b * c < 0.0));
        // [m] = Q [a b; c d] Qᵀ with Q = [cs −sn; sn cs]
        let q = DMatrix::from_row_slice(2, 2, &[cs, -sn, sn, cs]);
        let s = DMatrix::from_row_slice(2, 2, &[a, b, c, d]);
        let r = &q * s * q.transpose() - DMatrix::from_row_slice(2, 2, &m);
        let nm = m.iter().fold(0.0f64, |x, v| x.hypot(*v));
        assert!(r.norm() <= 8.0 * EPS * nm, "{m:?}");
    }
}
