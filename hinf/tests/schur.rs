//! Tests of `hinf::decomp` (complex Schur form, reordering, balancing) and of the
//! Schur-method Riccati solver `hinf::care`, including the H∞ X/Y Riccati equations of the
//! vehicle suspension plants in `tests/data` (on which the sign-function oracle at the end
//! of this file fails).

use hinf::decomp::{balance, complex_schur, complex_schur_balanced, eigvals_robust, reorder_schur};
use hinf::linalg::{
    self, block, hstack, norm1, normf, orth_complement, sigma_max, svd, vstack, C64, EPS,
};
use hinf::lyap::lyap;
use hinf::{care, CareDiagnostics, CareOptions, HinfError, StateSpace};
use nalgebra::{DMatrix, SVD};
use std::time::Instant;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
}

fn rand_mat(r: usize, c: usize, seed: &mut u64) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| lcg(seed))
}

/// (‖A − QTQᴴ‖_F/‖A‖_F, ‖QᴴQ − I‖_F), and T strictly lower part must be exactly zero.
fn schur_errors(a: &DMatrix<f64>, t: &DMatrix<C64>, q: &DMatrix<C64>) -> (f64, f64) {
    let n = a.nrows();
    for j in 0..n {
        for i in (j + 1)..n {
            assert_eq!(
                t[(i, j)],
                C64::new(0.0, 0.0),
                "T not triangular at ({i},{j})"
            );
        }
    }
    let ac = a.map(|x| C64::new(x, 0.0));
    let res = (&ac - q * t * q.adjoint()).norm() / a.norm().max(f64::MIN_POSITIVE);
    let orth = (q.adjoint() * q - DMatrix::<C64>::identity(n, n)).norm();
    (res, orth)
}

#[test]
fn complex_schur_random_up_to_200() {
    let mut seed = 17u64;
    for n in [1usize, 2, 3, 5, 10, 31, 64, 122, 175, 200] {
        if cfg!(debug_assertions) && n > 122 {
            continue; // release only (slow unoptimised)
        }
        let a = rand_mat(n, n, &mut seed);
        let t0 = Instant::now();
        let (t, q) = complex_schur(&a).unwrap();
        let el = t0.elapsed();
        let (res, orth) = schur_errors(&a, &t, &q);
        println!("n={n:4}: ‖A−QTQᴴ‖/‖A‖ = {res:.2e}, ‖QᴴQ−I‖ = {orth:.2e}, {el:?}");
        assert!(res <= 1e-12, "n={n} res={res}");
        assert!(orth <= 1e-12, "n={n} orth={orth}");
        // trace check
        let tr: C64 = (0..n).map(|i| t[(i, i)]).sum();
        assert!((tr.re - a.trace()).abs() <= 1e-11 * (n as f64) && tr.im.abs() <= 1e-11 * n as f64);
    }
}

#[test]
fn complex_schur_special_matrices() {
    // Jordan block (defective), zero, identity, nilpotent, symmetric, skew
    let n = 12;
    let mut j = DMatrix::<f64>::identity(n, n) * 2.0;
    for i in 0..n - 1 {
        j[(i, i + 1)] = 1.0;
    }
    let mut seed = 99u64;
    let s = rand_mat(n, n, &mut seed);
    let skew = &s - s.transpose();
    let sym = &s + s.transpose();
    let mut shift = DMatrix::<f64>::zeros(n, n);
    for i in 0..n - 1 {
        shift[(i + 1, i)] = 1.0;
    }
    shift[(0, n - 1)] = 1.0; // cyclic permutation: eigenvalues = roots of unity
    for (name, a) in [
        ("jordan", j),
        ("zero", DMatrix::zeros(n, n)),
        ("identity", DMatrix::identity(n, n)),
        ("skew", skew),
        ("sym", sym),
        ("cyclic", shift.clone()),
    ] {
        let (t, q) = complex_schur(&a).unwrap();
        let (res, orth) = schur_errors(&a, &t, &q);
        assert!(res < 1e-13 && orth < 1e-13, "{name}: {res} {orth}");
    }
    let ev = eigvals_robust(&shift).unwrap();
    for z in ev {
        assert!((z.norm() - 1.0).abs() < 1e-12);
    }
}

/// Random non-normal, badly scaled matrices D A D⁻¹ with D spanning 1e±6 and a
/// non-normal core (closed-loop-like: stable, strongly coupled).
#[test]
fn complex_schur_badly_scaled_nonnormal() {
    let mut seed = 4242u64;
    let mut eigvals_failures = 0;
    for (trial, n) in [20usize, 61, 122, 175].iter().copied().enumerate() {
        // non-normal core: triangular with large off-diagonal part plus a random perturbation
        let mut core = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            for j in i..n {
                core[(i, j)] = if i == j {
                    -(1.0 + i as f64) * 0.5
                } else {
                    50.0 * lcg(&mut seed)
                };
            }
        }
        let core = core + rand_mat(n, n, &mut seed) * 1e-1;
        let d: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(-6.0 + 12.0 * ((i * 7919 + trial) % n) as f64 / (n - 1) as f64))
            .collect();
        let a = DMatrix::from_fn(n, n, |i, j| core[(i, j)] * d[i] / d[j]);
        let (t, q) = complex_schur(&a).unwrap();
        let (res, orth) = schur_errors(&a, &t, &q);
        assert!(res <= 1e-12 && orth <= 1e-12, "n={n}: {res} {orth}");
        // balanced version: A = D Q T Qᴴ D⁻¹, and eigenvalues agree with the core's
        let (tb, qb, db) = complex_schur_balanced(&a).unwrap();
        let dm = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                C64::new(db[i], 0.0)
            } else {
                C64::new(0.0, 0.0)
            }
        });
        let dmi = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                C64::new(1.0 / db[i], 0.0)
            } else {
                C64::new(0.0, 0.0)
            }
        });
        let rec = &dm * &qb * &tb * qb.adjoint() * &dmi;
        let ac = a.map(|x| C64::new(x, 0.0));
        let elem = (0..n * n)
            .map(|k| (rec[k] - ac[k]).norm() / (a[k].abs() + 1e-12 * a.norm()))
            .fold(0.0, f64::max);
        assert!(elem < 1e-6, "balanced reconstruction n={n}: {elem}");
        let (evb, _) = (0..n)
            .map(|i| tb[(i, i)])
            .fold((Vec::new(), 0), |(mut v, k), z| {
                v.push(z);
                (v, k)
            });
        let (tc, _) = complex_schur(&core).unwrap();
        let mut e1: Vec<C64> = evb;
        let mut e2: Vec<C64> = (0..n).map(|i| tc[(i, i)]).collect();
        let key = |z: &C64| (z.re * 1e6).round() as i64 * 1_000_000 + (z.im * 1e3).round() as i64;
        e1.sort_by_key(key);
        e2.sort_by_key(key);
        let sum1: C64 = e1.iter().sum();
        let sum2: C64 = e2.iter().sum();
        assert!(
            (sum1 - sum2).norm() < 1e-8 * n as f64,
            "trace of spectra n={n}"
        );
        if hinf::decomp::eigvals(&a).is_err() {
            eigvals_failures += 1;
        }
    }
    println!("decomp::eigvals failures on these: {eigvals_failures}/4");
}

#[test]
fn reorder_schur_keeps_decomposition() {
    let mut seed = 7u64;
    for n in [2usize, 9, 40, 122] {
        let a = rand_mat(n, n, &mut seed);
        let (mut t, mut q) = complex_schur(&a).unwrap();
        let before: Vec<C64> = (0..n).map(|i| t[(i, i)]).collect();
        let k = reorder_schur(&mut t, &mut q, |z| z.re < 0.0);
        let (res, orth) = schur_errors(&a, &t, &q);
        assert!(res < 1e-12 && orth < 1e-12, "n={n}: {res} {orth}");
        assert_eq!(k, before.iter().filter(|z| z.re < 0.0).count());
        for i in 0..n {
            assert_eq!(t[(i, i)].re < 0.0, i < k, "n={n} i={i}");
        }
        // the leading k columns span an invariant subspace: A Q1 = Q1 T11
        let ac = a.map(|x| C64::new(x, 0.0));
        let q1 = q.columns(0, k).into_owned();
        let t11 = t.view((0, 0), (k, k)).into_owned();
        let inv = (&ac * &q1 - &q1 * &t11).norm() / a.norm();
        assert!(inv < 1e-12, "n={n}: invariance {inv}");
        // eigenvalues preserved (as multisets, up to rounding)
        let s0: C64 = before.iter().sum();
        let s1: C64 = (0..n).map(|i| t[(i, i)]).sum();
        assert!((s0 - s1).norm() < 1e-10 * n as f64);
    }
}

#[test]
fn balance_reduces_norm() {
    let mut seed = 3u64;
    let n = 50;
    let a = rand_mat(n, n, &mut seed);
    let d: Vec<f64> = (0..n)
        .map(|i| 10f64.powf(-6.0 + 12.0 * i as f64 / (n - 1) as f64))
        .collect();
    let ab = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[i] / d[j]);
    let (b, s) = balance(&ab);
    assert!(b.norm() < 1e-8 * ab.norm(), "{} vs {}", b.norm(), ab.norm());
    for x in &s {
        assert_eq!(x.log2().fract(), 0.0, "scaling must be a power of 2");
    }
    let back = DMatrix::from_fn(n, n, |i, j| b[(i, j)] * s[i] / s[j]);
    assert_eq!(back, ab);
}

fn residual_rel(a: &DMatrix<f64>, r: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let f = a.transpose() * x + x * a + x * r * x + q;
    let nx = x.norm();
    f.norm() / (2.0 * a.norm() * nx + nx * nx * r.norm() + q.norm())
}

#[test]
fn care_scalar_closed_forms() {
    // 2 a x + r x² + q = 0, stabilising root: a + r x < 0
    for &(a, r, q) in &[
        (1.0, -1.0, 3.0),
        (-2.0, -0.5, 1.0),
        (3.0, -4.0, 0.0),
        (-1.0, 0.25, 1.0), // indefinite sign of R (H∞ case), x = (−a − sqrt(a² − r q))/r
        (1e-3, -1e6, 1e-6),
        (-5.0, 0.0, 2.0), // Lyapunov: x = q / (−2a)
    ] {
        let disc: f64 = a * a - r * q;
        let x_exact = if r == 0.0 {
            -q / (2.0 * a)
        } else {
            (-a - disc.sqrt()) / r
        };
        let (x, d) = care(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, r),
            &DMatrix::from_element(1, 1, q),
            &CareOptions::default(),
        )
        .unwrap();
        let err = (x[(0, 0)] - x_exact).abs() / x_exact.abs().max(1e-300);
        assert!(
            err < 1e-13 || (x_exact == 0.0 && x[(0, 0)].abs() < 1e-15),
            "a={a} r={r} q={q}: {} vs {x_exact} ({d:?})",
            x[(0, 0)]
        );
        assert!(a + r * x[(0, 0)] < 0.0);
    }
}

#[test]
fn care_decoupled_closed_form() {
    // block-diagonal (after a random orthogonal similarity): X = V diag(x_i) V'
    let mut seed = 11u64;
    let n = 8;
    let (ai, ri, qi): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        (0..n).map(|_| 2.0 * lcg(&mut seed)).collect(),
        (0..n).map(|_| -0.5 - lcg(&mut seed).abs()).collect(),
        (0..n).map(|_| lcg(&mut seed).abs() + 0.1).collect(),
    );
    let xi: Vec<f64> = (0..n)
        .map(|i| (-ai[i] - (ai[i] * ai[i] - ri[i] * qi[i]).sqrt()) / ri[i])
        .collect();
    let v = rand_mat(n, n, &mut seed).qr().q();
    let dg = |w: &[f64]| DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(w));
    let a = &v * dg(&ai) * v.transpose();
    let r = &v * dg(&ri) * v.transpose();
    let q = &v * dg(&qi) * v.transpose();
    let x_exact = &v * dg(&xi) * v.transpose();
    let (x, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
    let err = (&x - &x_exact).norm() / x_exact.norm();
    assert!(err < 1e-13, "err {err} {d:?}");
}

#[test]
fn care_random_vs_sign_function() {
    let mut seed = 2024u64;
    for n in [2usize, 5, 12, 30, 61] {
        for trial in 0..3 {
            let a = rand_mat(n, n, &mut seed);
            let b2 = rand_mat(n, 4, &mut seed);
            let b1 = rand_mat(n, 3, &mut seed);
            let c = rand_mat(4, n, &mut seed);
            let q = c.transpose() * &c;
            for g in [f64::INFINITY, 100.0] {
                // definite (g = ∞: R = −B2B2') and indefinite H∞-type R
                let r = &b1 * b1.transpose() / (g * g) - &b2 * b2.transpose();
                let (x, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
                assert!(d.residual_rel < 1e-13, "n={n} t={trial} g={g}: {d:?}");
                assert!(residual_rel(&a, &r, &q, &x) < 1e-13);
                assert!(d.closed_loop_abscissa < 0.0, "n={n} t={trial} g={g}: {d:?}");
                assert_eq!(x, x.transpose());
                if g.is_infinite() {
                    assert!(d.min_eig > -1e-10 * d.max_eig, "X must be PSD: {d:?}");
                }
                let (xs, ds) = care_sign_function(&a, &r, &q).unwrap();
                let rel = (&x - &xs).norm() / xs.norm();
                if rel > 1e-10 {
                    println!("n={n} t={trial} g={g}: ‖X_schur − X_sign‖/‖X‖ = {rel:.1e}, residuals {:.1e} / {:.1e}, rcond(U1) {:.1e}, abscissa {:.2e}", d.residual_rel, ds.residual_rel, d.rcond_u1, d.closed_loop_abscissa);
                }
                assert!(rel < 1e-6, "n={n} t={trial}: vs sign function {rel:.2e}");
            }
        }
    }
}

#[test]
fn care_errors() {
    // jω eigenvalue
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 2.0, -2.0, 0.0]);
    let r = DMatrix::<f64>::zeros(2, 2);
    let q = DMatrix::<f64>::identity(2, 2);
    match care(&a, &r, &q, &CareOptions::default()) {
        Err(HinfError::ImaginaryAxisEigenvalue { omega, .. }) => {
            assert!((omega - 2.0).abs() < 1e-6)
        }
        o => panic!("{o:?}"),
    }
    // unstabilisable unstable mode with R = 0 and Q = 0: H = diag(1, -1) ... stable subspace
    // is span(e2): U1 = 0, not a graph
    let a = DMatrix::from_element(1, 1, 1.0);
    let z = DMatrix::from_element(1, 1, 0.0);
    match care(&a, &z, &z, &CareOptions::default()) {
        Err(HinfError::Singular(s)) => assert!(s.contains("not a graph"), "{s}"),
        o => panic!("{o:?}"),
    }
    assert!(matches!(
        care(
            &DMatrix::zeros(2, 2),
            &DMatrix::zeros(3, 3),
            &DMatrix::zeros(2, 2),
            &CareOptions::default()
        ),
        Err(HinfError::Dimension(_))
    ));
    assert!(matches!(
        complex_schur(&DMatrix::from_element(2, 2, f64::NAN)),
        Err(HinfError::InvalidArgument(_))
    ));
}

// ---------------------------------------------------------------------------------------
// H∞ Riccati equations of the suspension plants
// ---------------------------------------------------------------------------------------

/// Normalised plant (D12 = [0; I], D21 = [0 I]) as in `hinf::synth` (SB10PD).
struct Norm {
    a: DMatrix<f64>,
    b1: DMatrix<f64>,
    b2: DMatrix<f64>,
    c1: DMatrix<f64>,
    c2: DMatrix<f64>,
    d11: DMatrix<f64>,
    m1: usize,
    m2: usize,
    p1: usize,
    p2: usize,
}

fn load_plant(name: &str) -> StateSpace {
    let path = format!("{}/tests/data/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    hinf::io::plant_from_json(&v).unwrap()
}

/// Same preprocessing as `hinf::synthesize` with default options: bilinear map for a
/// discrete plant, state balancing, partition, normalisation.
fn normalized(p: &StateSpace, nmeas: usize, ncon: usize) -> Norm {
    let c = match p.dt {
        None => p.clone(),
        // balance first: the bilinear map of the raw discrete plant is badly conditioned
        Some(_) => hinf::unit_bilinear_d2c(&hinf::balance_states(p).unwrap().0).unwrap(),
    };
    let p = hinf::balance_states(&c).unwrap().0;
    let (pp, mm) = (p.noutputs(), p.ninputs());
    let (m1, p1) = (mm - ncon, pp - nmeas);
    let b1 = p.b.columns(0, m1).into_owned();
    let b2 = p.b.columns(m1, ncon).into_owned();
    let c1 = p.c.rows(0, p1).into_owned();
    let c2 = p.c.rows(p1, nmeas).into_owned();
    let d11 = p.d.view((0, 0), (p1, m1)).into_owned();
    let d12 = p.d.view((0, m1), (p1, ncon)).into_owned();
    let d21 = p.d.view((p1, 0), (nmeas, m1)).into_owned();
    let (m2, p2) = (ncon, nmeas);
    let (u12, s12, vt12) = svd(&d12).unwrap();
    let u1 = hstack(&[&orth_complement(&u12).unwrap(), &u12]).unwrap();
    let s12i = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        m2,
        s12.iter().map(|x| 1.0 / x),
    ));
    let tu = vt12.transpose() * &s12i;
    let (u21, s21, vt21) = svd(&d21).unwrap();
    let v21 = vt21.transpose();
    let v2 = hstack(&[&orth_complement(&v21).unwrap(), &v21]).unwrap();
    let s21i = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        p2,
        s21.iter().map(|x| 1.0 / x),
    ));
    let ty = &s21i * u21.transpose();
    Norm {
        a: p.a.clone(),
        b1: &b1 * &v2,
        b2: &b2 * &tu,
        c1: u1.transpose() * &c1,
        c2: &ty * &c2,
        d11: u1.transpose() * &d11 * &v2,
        m1,
        m2,
        p1,
        p2,
    }
}

fn d11_bound(nz: &Norm) -> f64 {
    let (r0, c0) = (nz.p1 - nz.m2, nz.m1 - nz.p2);
    sigma_max(&nz.d11.rows(0, r0).into_owned())
        .unwrap()
        .max(sigma_max(&nz.d11.columns(0, c0).into_owned()).unwrap())
}

fn sym(m: DMatrix<f64>) -> DMatrix<f64> {
    (&m + m.transpose()) * 0.5
}

/// (A, R, Q) of the X and Y Riccati equations at γ (formulas of `hinf::synth::feasible_at`).
#[allow(clippy::type_complexity)]
fn riccati_data(nz: &Norm, gamma: f64) -> [(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>); 2] {
    let (m1, m2, p1, p2) = (nz.m1, nz.m2, nz.p1, nz.p2);
    let g2 = gamma * gamma;
    let mut d12n = DMatrix::<f64>::zeros(p1, m2);
    for i in 0..m2 {
        d12n[(p1 - m2 + i, i)] = 1.0;
    }
    let d1dot = hstack(&[&nz.d11, &d12n]).unwrap();
    let bb = hstack(&[&nz.b1, &nz.b2]).unwrap();
    let mut rx = d1dot.transpose() * &d1dot;
    for i in 0..m1 {
        rx[(i, i)] -= g2;
    }
    let rxi = linalg::inv_equilibrated(&rx, "Rx").unwrap();
    let ax = &nz.a - &bb * &rxi * d1dot.transpose() * &nz.c1;
    let rr = -(&bb * &rxi * bb.transpose());
    let qx = nz.c1.transpose()
        * (DMatrix::<f64>::identity(p1, p1) - &d1dot * &rxi * d1dot.transpose())
        * &nz.c1;
    let mut d21n = DMatrix::<f64>::zeros(p2, m1);
    for i in 0..p2 {
        d21n[(i, m1 - p2 + i)] = 1.0;
    }
    let ddot1 = vstack(&[&nz.d11, &d21n]).unwrap();
    let cc = vstack(&[&nz.c1, &nz.c2]).unwrap();
    let mut ry = &ddot1 * ddot1.transpose();
    for i in 0..p1 {
        ry[(i, i)] -= g2;
    }
    let ryi = linalg::inv_equilibrated(&ry, "Ry").unwrap();
    let ay = &nz.a - &nz.b1 * ddot1.transpose() * &ryi * &cc;
    let ry_ = -(cc.transpose() * &ryi * &cc);
    let qy = &nz.b1
        * (DMatrix::<f64>::identity(m1, m1) - ddot1.transpose() * &ryi * &ddot1)
        * nz.b1.transpose();
    [(ax, sym(rr), sym(qx)), (ay.transpose(), sym(ry_), sym(qy))]
}

/// Feasibility at γ with `care` (same tests as `hinf::synth::feasible_at`).
fn feasible_schur(
    nz: &Norm,
    gamma: f64,
) -> Result<(f64, CareDiagnostics, CareDiagnostics), String> {
    if gamma <= d11_bound(nz) * (1.0 + 1e-12) {
        return Err("below D11 bound".into());
    }
    let data = riccati_data(nz, gamma);
    let mut xs = Vec::new();
    let mut ds = Vec::new();
    for (k, (a, r, q)) in data.iter().enumerate() {
        let name = ["X", "Y"][k];
        let (x, d) = care(a, r, q, &CareOptions::default()).map_err(|e| format!("{name}: {e}"))?;
        if d.closed_loop_abscissa.is_nan() || d.closed_loop_abscissa >= 0.0 {
            return Err(format!("{name} not stabilising"));
        }
        if d.residual_rel > 1e-6 {
            return Err(format!("{name} residual {:.1e}", d.residual_rel));
        }
        let scale = q.norm() / (2.0 * a.norm());
        if d.min_eig < -1e-8 * d.max_eig.abs().max(scale) {
            return Err(format!(
                "{name} not PSD ({:.2e}, {:.2e})",
                d.min_eig, d.max_eig
            ));
        }
        xs.push(x);
        ds.push(d);
    }
    let rho = eigvals_robust(&(&xs[0] * &xs[1]))
        .map_err(|e| e.to_string())?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    if rho >= gamma * gamma {
        return Err(format!("rho(XY)/γ² = {:.4}", rho / (gamma * gamma)));
    }
    let dy = ds.pop().unwrap();
    let dx = ds.pop().unwrap();
    Ok((rho / (gamma * gamma), dx, dy))
}

/// γ_opt by the same bracket/bisection as `hinf::synthesize` (tol 1e-4) with `care`.
fn gamma_opt_schur(nz: &Norm) -> f64 {
    let g0 = d11_bound(nz);
    let mut g = (2.0 * g0).max(1.0);
    let (mut lo, mut hi);
    if feasible_schur(nz, g).is_ok() {
        hi = g;
        lo = g0;
        loop {
            let gn = 0.5 * hi;
            if gn <= g0 * (1.0 + 1e-4) {
                break;
            }
            if feasible_schur(nz, gn).is_ok() {
                hi = gn;
            } else {
                lo = gn;
                break;
            }
        }
    } else {
        lo = g;
        loop {
            g *= 2.0;
            assert!(g < 1e12, "no feasible γ");
            if feasible_schur(nz, g).is_ok() {
                hi = g;
                break;
            }
            lo = g;
        }
    }
    while hi - lo > 1e-4 * hi {
        let mid = 0.5 * (lo + hi);
        if feasible_schur(nz, mid).is_ok() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// (case, SLICOT sb10fd γ_opt as reported by the caller (NaN: not available),
///  γ_opt found here with care, bisection tolerance 1e-4).
/// sb10fd's values are NOT achievable: its controllers at γ = 80 / 90 / 99 on
/// passenger_cont_kw1_1000 give closed-loop norms 114.4 / 104.7 / 100.6 (> γ), while
/// at γ = 101 the norm is 100.93 < γ; at γ < γ_opt the X Hamiltonian has simple eigenvalues
/// with |Re λ| ~ 1e-16‖H‖ moving along the axis with γ (a genuine jω crossing), which
/// SLICOT's Schur solver splits by rounding.
const CASES: [(&str, f64, f64); 4] = [
    ("passenger_cont_kw1_1000", 79.96, 100.3984),
    ("passenger_cont_kw1_3000", 215.4, 221.5781),
    ("seat_cont_kw1_3000", 264.5, 290.3750),
    ("passenger_disc_kw1_3000", f64::NAN, 221.4688),
];

/// The X and Y Riccati equations of the plants at several γ: care must solve all of
/// them with a small residual, agree with the sign-function oracle where that succeeds,
/// and succeed where it fails.
#[test]
fn suspension_riccati_equations() {
    let mut sign_failures = Vec::new();
    let mut eigvals_failures = Vec::new();
    for (name, _gref, gopt) in CASES {
        let nz = normalized(&load_plant(name), 4, 4);
        let base = gopt;
        // fewer γ without optimisation (the sign-function reference is slow in debug builds)
        let facs: &[f64] = if cfg!(debug_assertions) {
            &[1.01, 10.0]
        } else {
            &[1.001, 1.01, 1.2, 2.0, 10.0]
        };
        for &fac in facs {
            let gamma = base * fac;
            for (k, (a, r, q)) in riccati_data(&nz, gamma).iter().enumerate() {
                let which = ["X", "Y"][k];
                let t0 = Instant::now();
                let res = care(a, r, q, &CareOptions::default());
                let el = t0.elapsed();
                let (x, d) = match res {
                    Ok(v) => v,
                    Err(e) => panic!("{name} γ={gamma:.4} {which}: care failed: {e}"),
                };
                println!(
                    "{name} γ={gamma:9.3} {which}: n={} iso {:.1e} ‖H‖={:.1e} ‖Hb‖={:.1e} min|Reλ|/‖Hb‖={:.1e} rcond(U1)={:.1e} res schur {:.1e} -> {:.1e} ({} Newton) eig X [{:.2e},{:.2e}] abscissa {:.2e} imag {:.1e} sym {:.1e} [{el:?}]",
                    a.nrows(), d.lagrangian_err, d.norm_h, d.norm_h_balanced, d.min_real_rel, d.rcond_u1, d.residual_rel_schur, d.residual_rel,
                    d.newton_steps, d.min_eig, d.max_eig, d.closed_loop_abscissa, d.imag_rel, d.symmetry_err
                );
                assert!(d.residual_rel < 1e-10, "{name} γ={gamma} {which}: {d:?}");
                assert!(residual_rel(a, r, q, &x) < 1e-10);
                assert!(
                    d.closed_loop_abscissa < 0.0,
                    "{name} γ={gamma} {which}: {d:?}"
                );
                // the crate's real Hessenberg QR on the same (unscaled) Hamiltonian
                let n = a.nrows();
                let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
                h.view_mut((0, 0), (n, n)).copy_from(a);
                h.view_mut((0, n), (n, n)).copy_from(r);
                h.view_mut((n, 0), (n, n)).copy_from(&(-q));
                h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
                if let Err(e) = hinf::decomp::eigvals(&h) {
                    println!("    decomp::eigvals(H) FAILS: {e}");
                    eigvals_failures.push(format!("{name} γ={gamma:.3} {which}: {e}"));
                }
                assert_eq!(eigvals_robust(&h).unwrap().len(), 2 * n);
                match care_sign_function(a, r, q) {
                    Ok((xs, ds)) => {
                        let rel = (&x - &xs).norm() / xs.norm();
                        println!("    sign-function care: ok, residual {:.1e}, ‖X_schur − X_sign‖/‖X‖ = {rel:.1e}", ds.residual_rel);
                        if ds.residual_rel < 1e-10 && ds.closed_loop_abscissa < 0.0 {
                            assert!(rel < 1e-8, "{name} γ={gamma} {which}: differ {rel}");
                        }
                    }
                    Err(e) => {
                        println!("    sign-function care FAILS: {e}");
                        sign_failures.push(format!("{name} γ={gamma:.3} {which}: {e}"));
                    }
                }
            }
        }
    }
    println!(
        "sign-function failures solved by care ({}):",
        sign_failures.len()
    );
    for f in &sign_failures {
        println!("  {f}");
    }
    println!(
        "decomp::eigvals failures on these Hamiltonians ({}):",
        eigvals_failures.len()
    );
    for f in &eigvals_failures {
        println!("  {f}");
    }
    assert!(
        !sign_failures.is_empty(),
        "expected the sign-function solver to fail on some of these"
    );
}

/// γ_opt of the suspension plants by bisection with care, compared with SLICOT
/// sb10fd (slycot) values.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow without optimisation: run with --release"
)]
fn suspension_gamma_opt_vs_slicot() {
    for (name, gref, gopt) in CASES {
        let nz = normalized(&load_plant(name), 4, 4);
        let t0 = Instant::now();
        let g = gamma_opt_schur(&nz);
        let el = t0.elapsed();
        println!("{name}: γ_opt(care) = {g:.4}  (sb10fd: {gref})  [{el:?}]");
        assert!((g - gopt).abs() <= 2e-4 * gopt, "{name}: {g} vs {gopt}");
        // just below γ_opt the X (or Y) Hamiltonian has jω eigenvalues or ρ(XY) ≥ γ²
        let below = feasible_schur(&nz, 0.995 * gopt);
        println!("   at 0.995 γ_opt: {:?}", below.as_ref().map(|r| r.0));
        assert!(below.is_err());
        if !gref.is_nan() {
            println!(
                "   at sb10fd's γ_opt {gref}: {:?}",
                feasible_schur(&nz, gref).map(|r| r.0)
            );
        }
        let (rho, dx, dy) = feasible_schur(&nz, 1.01 * g).unwrap();
        println!(
            "   at 1.01 γ_opt: ρ(XY)/γ² = {rho:.4}, residuals X {:.1e} Y {:.1e}",
            dx.residual_rel, dy.residual_rel
        );
    }
}

/// Timing of care at n = 61 (2n = 122 Hamiltonian): run with --release --nocapture.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "slow without optimisation: run with --release"
)]
fn timing_n61() {
    let mut seed = 61u64;
    let n = 61;
    let a = rand_mat(n, n, &mut seed);
    let b1 = rand_mat(n, 4, &mut seed);
    let b2 = rand_mat(n, 4, &mut seed);
    let c = rand_mat(6, n, &mut seed);
    let r = &b1 * b1.transpose() / 1e4 - &b2 * b2.transpose();
    let q = c.transpose() * &c;
    let _ = care(&a, &r, &q, &CareOptions::default()).unwrap();
    let reps = 5;
    let t0 = Instant::now();
    for _ in 0..reps {
        let (_, d) = care(&a, &r, &q, &CareOptions::default()).unwrap();
        assert!(d.residual_rel < 1e-12);
    }
    let per = t0.elapsed() / reps;
    let t0 = Instant::now();
    let h = DMatrix::from_fn(2 * n, 2 * n, |_, _| lcg(&mut seed));
    let _ = complex_schur(&h).unwrap();
    let ts = t0.elapsed();
    println!("care n=61: {per:?} per call; complex_schur 122x122: {ts:?}");
    // plant Hamiltonian
    let nz = normalized(&load_plant("passenger_cont_kw1_3000"), 4, 4);
    let [(a, r, q), _] = riccati_data(&nz, 300.0);
    let t0 = Instant::now();
    for _ in 0..reps {
        care(&a, &r, &q, &CareOptions::default()).unwrap();
    }
    println!(
        "care passenger plant n={}: {:?} per call",
        a.nrows(),
        t0.elapsed() / reps
    );
}

/// X with eigenvalues spread over ~12 decades (rcond(X) ~ 3e-13), from a well-conditioned
/// CARE by a diagonal state similarity (‖H‖ ~ 3e6): stabilising, positive definite,
/// rounding-level residual, with and without balancing (without it, Newton refinement must
/// repair the Schur-method result).
#[test]
fn care_ill_conditioned_solution() {
    let n = 6;
    let a0 = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            -1.0 - i as f64
        } else {
            0.3 * ((i * 3 + j * 5) % 7) as f64 / 7.0
        }
    });
    let b = DMatrix::from_fn(n, 2, |i, j| ((i + 2 * j) % 3) as f64 - 1.0 + 0.1);
    let c = DMatrix::from_fn(2, n, |i, j| ((2 * i + j) % 4) as f64 - 1.5);
    let t: Vec<f64> = (0..n).map(|i| 10f64.powf(i as f64 * 1.2 - 3.0)).collect();
    let a = DMatrix::from_fn(n, n, |i, j| a0[(i, j)] * t[j] / t[i]);
    let bb = DMatrix::from_fn(n, 2, |i, j| b[(i, j)] / t[i]);
    let cc = DMatrix::from_fn(2, n, |i, j| c[(i, j)] * t[j]);
    let r = -(&bb * bb.transpose());
    let q = cc.transpose() * &cc;
    for bal in [true, false] {
        let opts = CareOptions {
            balance: bal,
            ..Default::default()
        };
        let (x, d) = care(&a, &r, &q, &opts).unwrap();
        let rc = linalg::rcond(&x);
        println!("balance={bal}: rcond(X) = {rc:.1e}, {d:?}");
        assert!(rc < 1e-8, "the solution is ill-conditioned");
        assert!(d.residual_rel < 1e-14, "{d:?}");
        assert!(d.closed_loop_abscissa < 0.0);
        assert!(d.min_eig > 0.0);
    }
}

/// Test oracle: stabilizing CARE solution `A'X + XA + XRX + Q = 0` by the scaled matrix
/// sign function, an independent method to compare [`care`] (Laub's Schur method) with.
///
/// Method: Hamiltonian scaling `H_σ = [A σR; −Q/σ −A']`, σ = sqrt(‖Q‖_F/‖R‖_F); imaginary-axis
/// test on the eigenvalues of H_σ ([`hinf::decomp::eigvals`]: `|Re λ| ≤ 1e-10‖H‖₁` and
/// `|Re λ| ≤ 1e-6|λ|`); Newton iteration `Z ← (cZ + (cZ)⁻¹)/2`, `Z₀ = H_σ`, with
/// determinantal scaling `c = |det Z|^{-1/2n}` for the first 10 steps, converging to
/// `W = sign(H_σ)`; X is the least-squares (SVD) solution of
/// `[W12; W22 + I] X̃ = −[W11 + I; W21]`, `X = σX̃`, symmetrised, then at most 6 Newton
/// (Kleinman) steps with [`hinf::lyap`], each accepted only if the residual decreases.
///
/// References: R. Byers, Linear Algebra Appl. 85 (1987) 267–279; J. D. Roberts, Int. J.
/// Control 32 (1980); D. L. Kleinman, IEEE TAC 13 (1968) 114–115.
fn care_sign_function(
    a: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, SignDiagnostics), HinfError> {
    const JW_TOL: f64 = 1e-10;
    const JW_TOL_ANGLE: f64 = 1e-6;
    const MAX_SIGN_ITER: usize = 100;
    const NEWTON_STEPS: usize = 6;
    let n = a.nrows();
    if a.ncols() != n || r.shape() != (n, n) || q.shape() != (n, n) {
        return Err(HinfError::Dimension("care: A, R, Q must be n x n".into()));
    }
    let mut diag = SignDiagnostics {
        min_real_rel: f64::NAN,
        ..Default::default()
    };
    if n == 0 {
        diag.closed_loop_abscissa = f64::NEG_INFINITY;
        return Ok((DMatrix::zeros(0, 0), diag));
    }
    // Hamiltonian scaling X = σ X̃: H_σ = [A σR; −Q/σ −A'] is similar to H (same
    // eigenvalues) but has balanced off-diagonal blocks when ‖R‖ and ‖Q‖ differ by
    // orders of magnitude (physical units), which helps the sign iteration.
    let (nr, nq) = (normf(r), normf(q));
    let sigma = if nr > 0.0 && nq > 0.0 {
        (nq / nr).sqrt()
    } else {
        1.0
    };
    diag.sigma = sigma;
    let h = block(&[&[a, &(r * sigma)], &[&(-q / sigma), &(-a.transpose())]])?;
    let nh = norm1(&h);
    diag.norm_h = nh;
    {
        let ev = hinf::decomp::eigvals(&h)?;
        let mut worst = (f64::INFINITY, 0.0);
        for z in &ev {
            if z.re.abs() < worst.0 {
                worst = (z.re.abs(), z.im.abs());
            }
            if z.re.abs() <= JW_TOL * nh && z.re.abs() <= JW_TOL_ANGLE * z.norm() {
                return Err(HinfError::ImaginaryAxisEigenvalue {
                    omega: z.im.abs(),
                    re: z.re.abs(),
                    norm_h: nh,
                });
            }
        }
        diag.min_real_rel = worst.0 / nh.max(f64::MIN_POSITIVE);
    }
    // --- scaled Newton iteration for the sign function
    let nn = 2 * n;
    let mut z = h;
    let mut converged = false;
    let mut extra = 0;
    for it in 0..MAX_SIGN_ITER {
        diag.sign_iterations = it + 1;
        let lu = z.clone().lu();
        let zi = lu.try_inverse().ok_or(HinfError::ImaginaryAxisEigenvalue {
            omega: 0.0,
            re: 0.0,
            norm_h: nh,
        })?;
        let rc = 1.0 / (norm1(&z) * norm1(&zi));
        if rc.is_nan() || rc <= 1e-2 * EPS {
            return Err(HinfError::NoConvergence(format!(
                "sign function: iterate numerically singular (rcond {rc:.1e}); Hamiltonian eigenvalue near the imaginary axis"
            )));
        }
        let c = if it < 10 {
            let logdet: f64 = lu.u().diagonal().iter().map(|x| x.abs().ln()).sum();
            let c = (-logdet / nn as f64).exp();
            if c.is_finite() && c > 0.0 {
                c
            } else {
                1.0
            }
        } else {
            1.0
        };
        let zn = (&z * c + &zi * (1.0 / c)) * 0.5;
        let d = norm1(&(&zn - &z));
        let zn1 = norm1(&zn);
        z = zn;
        if !zn1.is_finite() {
            return Err(HinfError::NoConvergence("sign function diverged".into()));
        }
        if d <= 1e-12 * zn1 || converged {
            converged = true;
            extra += 1;
            if extra >= 2 || d <= 10.0 * nn as f64 * EPS * zn1 {
                break;
            }
        }
    }
    if !converged {
        return Err(HinfError::NoConvergence(format!(
            "matrix sign function did not converge in {} iterations (Hamiltonian eigenvalues near the imaginary axis?)",
            MAX_SIGN_ITER
        )));
    }
    let id = DMatrix::<f64>::identity(n, n);
    let w11 = z.view((0, 0), (n, n)).into_owned();
    let w12 = z.view((0, n), (n, n)).into_owned();
    let w21 = z.view((n, 0), (n, n)).into_owned();
    let w22 = z.view((n, n), (n, n)).into_owned();
    let lhs = linalg::vstack(&[&w12, &(&w22 + &id)])?;
    let rhs = -linalg::vstack(&[&(&w11 + &id), &w21])?;
    let svd = SVD::try_new(lhs, true, true, EPS, 10_000)
        .ok_or_else(|| HinfError::NoConvergence("SVD in Riccati least squares".into()))?;
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let smin = svd
        .singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if smin.is_nan() || smin <= 1e3 * EPS * smax {
        return Err(HinfError::Singular(format!(
            "stable invariant subspace of the Hamiltonian is not a graph [I; X] (sigma_min/sigma_max = {:.1e}): no stabilising solution",
            smin / smax
        )));
    }
    let x0 = svd
        .solve(&rhs, 0.0)
        .map_err(|e| HinfError::NoConvergence(format!("Riccati least squares: {e}")))?;
    let x0 = x0 * sigma;
    let xn = normf(&x0).max(f64::MIN_POSITIVE);
    diag.symmetry_err = normf(&(&x0 - x0.transpose())) / xn;
    let mut x = (&x0 + x0.transpose()) * 0.5;
    let resid = |x: &DMatrix<f64>| -> (DMatrix<f64>, f64) {
        let f = a.transpose() * x + x * a + x * r * x + q;
        let f = (&f + f.transpose()) * 0.5;
        let nx = normf(x);
        let scale = 2.0 * normf(a) * nx + nx * nx * normf(r) + normf(q);
        let rel = normf(&f) / scale.max(f64::MIN_POSITIVE);
        (f, rel)
    };
    let (mut f, mut rel) = resid(&x);
    for _ in 0..NEWTON_STEPS {
        if rel < 1e-15 {
            break;
        }
        let acl = a + r * &x;
        let delta = match lyap(&acl.transpose(), &f) {
            Ok(d) => d,
            Err(_) => break,
        };
        let xt = &x + (&delta + delta.transpose()) * 0.5;
        let (ft, relt) = resid(&xt);
        if relt < rel {
            x = xt;
            f = ft;
            rel = relt;
            diag.newton_steps += 1;
        } else {
            break;
        }
    }
    diag.residual_rel = rel;
    let (ev, _) = linalg::sym_eig(&x)?;
    diag.min_eig = ev.first().copied().unwrap_or(0.0);
    diag.max_eig = ev.last().copied().unwrap_or(0.0);
    let acl = a + r * &x;
    diag.closed_loop_abscissa = hinf::decomp::eigvals(&acl)?
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok((x, diag))
}

/// Diagnostics of [`care_sign_function`].
#[derive(Debug, Clone, Default)]
struct SignDiagnostics {
    sigma: f64,
    norm_h: f64,
    min_real_rel: f64,
    residual_rel: f64,
    symmetry_err: f64,
    min_eig: f64,
    max_eig: f64,
    closed_loop_abscissa: f64,
    sign_iterations: usize,
    newton_steps: usize,
}
