//! Accuracy and speed of the eigenvalue routines of the workspace against `faer`.
//!
//! Routines compared on each matrix:
//! * `eigvals`  — [`hinf::decomp::eigvals`] ([`hinf::decomp::balance`] + the DLAHQR kernel for
//!   the eigenvalues alone, EISPACK hqr as its fallback; also behind
//!   [`hinf::decomp::spectral_radius`] and [`hinf::decomp::spectral_abscissa`]);
//! * `faer_bal` — faer after [`hinf::decomp::balance`];
//! * `robust`   — [`hinf::decomp::eigvals_robust`] (balancing + complex Schur, ZLAHQR);
//! * `vm`       — [`vehicle_model::eigenvalues`] (nalgebra balancing + faer);
//! * `faer`     — `faer::Mat::eigenvalues` alone (faer 0.19, no balancing).
//!
//! The eigenvalue table of hinf's README is measured with this example (the command is
//! beside the table); the README says which of its columns are routines the crate rejected
//! and no longer has.
//!
//! Matrices: `known_N` — `A = T⁻¹ J T` formed exactly in integer arithmetic (J real block
//! diagonal with 1×1 and 2×2 blocks `[a b; −b a]`, T = (I+U)(I+L) unimodular with unit
//! bidiagonal U, L), so the spectrum is exactly that of J; `known_N_scaled` — the same after
//! an exact power-of-2 diagonal similarity (entries spread over 2^±20); and from the design
//! pipeline's output (`--designs DIR`, files `passenger.json`, `seat.json`, `cog.json`): the
//! generalized plants' A (53 continuous, 61 discrete states), the controllers' A and the
//! closed loops' A (106 and 122 states). For the latter, a high-precision reference comes
//! from `eigen_reference.py` (mpmath, 30 digits): `--dump DIR` writes the matrices, the
//! script writes `reference.json`, `--reference FILE` reads it.
//!
//! Accuracy: `eig` — max over the reference eigenvalues μ of |λ − μ|/ρ(A) after greedy
//! one-to-one nearest matching; `rho`/`alpha` — relative error of the spectral radius /
//! abscissa (relative to max(|α|, 1e-300)). Time: median of repeated calls.
//!
//! ```text
//! cargo run --release -p hinf --example eigen_compare -- --designs /tmp/d --dump /tmp/eig
//! /tmp/mpvenv/bin/python hinf/examples/eigen_reference.py /tmp/eig
//! cargo run --release -p hinf --example eigen_compare -- --designs /tmp/d --reference /tmp/eig/reference.json
//! ```

use hinf::linalg::C64;
use nalgebra::DMatrix;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::time::Instant;

type Spectrum = Vec<C64>;

struct Case {
    name: String,
    a: DMatrix<f64>,
    /// exact or high-precision eigenvalues, if known
    reference: Option<Spectrum>,
    /// singular values reference (high precision), if known
    sv_reference: Option<Vec<f64>>,
}

fn known(n: usize, scaled: bool) -> Case {
    // J: 2x2 blocks [a b; -b a] (eigenvalues a ± ib) and 1x1 blocks a, integer entries
    let mut j = vec![vec![0i128; n]; n];
    let mut ev = Vec::new();
    let mut k = 0usize;
    let mut blk = 0i128;
    while k < n {
        let a = -(1 + (blk * 37) % 400);
        if k + 1 < n && blk % 3 != 2 {
            let b = 1 + (blk * 53) % 900;
            j[k][k] = a;
            j[k][k + 1] = b;
            j[k + 1][k] = -b;
            j[k + 1][k + 1] = a;
            ev.push(C64::new(a as f64, b as f64));
            ev.push(C64::new(a as f64, -(b as f64)));
            k += 2;
        } else {
            j[k][k] = a;
            ev.push(C64::new(a as f64, 0.0));
            k += 1;
        }
        blk += 1;
    }
    // T = (I+U)(I+L); T⁻¹ = (I+L)⁻¹(I+U)⁻¹ with (I+U)⁻¹_ij = (−1)^(j−i), j ≥ i
    let sgn = |d: usize| if d.is_multiple_of(2) { 1i128 } else { -1 };
    let iu = |i: usize, jj: usize| if jj >= i { sgn(jj - i) } else { 0 };
    let il = |i: usize, jj: usize| if i >= jj { sgn(i - jj) } else { 0 };
    let mm = |x: &dyn Fn(usize, usize) -> i128, y: &dyn Fn(usize, usize) -> i128| {
        let mut r = vec![vec![0i128; n]; n];
        for (i, row) in r.iter_mut().enumerate() {
            for (jj, v) in row.iter_mut().enumerate() {
                *v = (0..n).map(|l| x(i, l) * y(l, jj)).sum();
            }
        }
        r
    };
    let u1 = |i: usize, jj: usize| i128::from(i == jj) + i128::from(jj == i + 1);
    let l1 = |i: usize, jj: usize| i128::from(i == jj) + i128::from(i == jj + 1);
    let t = mm(&u1, &l1);
    let ti = mm(&il, &iu);
    let jt = mm(&|i, jj| j[i][jj], &|i, jj| t[i][jj]);
    let a = mm(&|i, jj| ti[i][jj], &|i, jj| jt[i][jj]);
    let maxabs = a.iter().flatten().map(|x| x.abs()).max().unwrap_or(0);
    assert!(maxabs < 1i128 << 53, "entries not exact in f64");
    let mut am = DMatrix::from_fn(n, n, |i, jj| a[i][jj] as f64);
    let mut name = format!("known_{n}");
    if scaled {
        let d: Vec<f64> = (0..n)
            .map(|i| 2f64.powi(((i * 7) % 41) as i32 - 20))
            .collect();
        am = DMatrix::from_fn(n, n, |i, jj| am[(i, jj)] * d[jj] / d[i]);
        name.push_str("_scaled");
    }
    Case {
        name,
        a: am,
        reference: Some(ev),
        sv_reference: None,
    }
}

fn from_designs(dir: &str) -> Vec<Case> {
    let mut out = Vec::new();
    for f in ["passenger", "seat", "cog"] {
        let path = format!("{dir}/{f}.json");
        let Ok(text) = std::fs::read_to_string(&path) else {
            eprintln!("skipping {path} (not found)");
            continue;
        };
        let v: Value = serde_json::from_str(&text).expect("design JSON");
        let nmeas = v["nmeas"].as_u64().unwrap_or(4) as usize;
        let ncon = v["ncon"].as_u64().unwrap_or(4) as usize;
        for kind in ["continuous", "discrete"] {
            let p = hinf::io::plant_from_json(&v[kind]["generalized_plant"]).expect("plant");
            let k = hinf::io::plant_from_json(&v[kind]["controller"]).expect("controller");
            let cl = p.lft(&k, nmeas, ncon).expect("closed loop");
            let tag = &kind[..4];
            for (what, m) in [("P", p.a.clone()), ("K", k.a.clone()), ("CL", cl.a.clone())] {
                out.push(Case {
                    name: format!("{f}_{tag}_{what}_{}", m.nrows()),
                    a: m,
                    reference: None,
                    sv_reference: None,
                });
            }
        }
    }
    out
}

/// Greedy one-to-one matching: max over μ of |λ − μ| / ρ(A).
fn eig_err(got: &[C64], reference: &[C64]) -> f64 {
    if got.len() != reference.len() {
        return f64::INFINITY;
    }
    let scale = rho(reference).max(1e-300);
    let mut used = vec![false; got.len()];
    let mut worst = 0.0f64;
    let mut order: Vec<usize> = (0..reference.len()).collect();
    order.sort_by(|&i, &j| reference[j].norm().total_cmp(&reference[i].norm()));
    for i in order {
        let mu = reference[i];
        let mut best = (f64::INFINITY, usize::MAX);
        for (j, l) in got.iter().enumerate() {
            if !used[j] {
                let d = (l - mu).norm();
                if d < best.0 {
                    best = (d, j);
                }
            }
        }
        if best.1 == usize::MAX {
            return f64::INFINITY;
        }
        used[best.1] = true;
        worst = worst.max(best.0 / scale);
    }
    worst
}

fn rho(s: &[C64]) -> f64 {
    s.iter().map(|z| z.norm()).fold(0.0, f64::max)
}

fn alpha(s: &[C64]) -> f64 {
    s.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
}

fn to_faer(a: &DMatrix<f64>) -> faer::Mat<f64> {
    faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

fn faer_eig(a: &DMatrix<f64>) -> Result<Spectrum, String> {
    let m = to_faer(a);
    std::panic::catch_unwind(|| m.eigenvalues::<faer::complex_native::c64>())
        .map(|v| v.iter().map(|z| C64::new(z.re, z.im)).collect())
        .map_err(|_| "faer panicked".to_string())
}

const ROUTINES: [&str; 5] = ["eigvals", "faer_bal", "robust", "vm", "faer"];

fn run(r: &str, a: &DMatrix<f64>) -> Result<Spectrum, String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    Ok(match r {
        "eigvals" => hinf::decomp::eigvals(a).map_err(|x| e(&x))?,
        "faer_bal" => faer_eig(&hinf::decomp::balance(a).0)?,
        "robust" => hinf::decomp::eigvals_robust(a).map_err(|x| e(&x))?,
        "vm" => vehicle_model::eigenvalues(a).map_err(|x| e(&x))?,
        "faer" => faer_eig(a)?,
        _ => return Err("unknown routine".into()),
    })
}

fn median_time(f: &mut dyn FnMut(), budget_s: f64) -> f64 {
    let mut ts = Vec::new();
    let t_all = Instant::now();
    while ts.len() < 3 || (t_all.elapsed().as_secs_f64() < budget_s && ts.len() < 200) {
        let t = Instant::now();
        f();
        ts.push(t.elapsed().as_secs_f64());
    }
    ts.sort_by(f64::total_cmp);
    ts[ts.len() / 2]
}

fn parse_c(v: &Value) -> C64 {
    let p = |x: &Value| {
        x.as_str()
            .and_then(|s| s.parse::<f64>().ok())
            .or_else(|| x.as_f64())
            .unwrap_or(f64::NAN)
    };
    C64::new(p(&v[0]), p(&v[1]))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let get = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let designs = get("--designs").unwrap_or_else(|| "/tmp/d".into());
    let budget: f64 = get("--budget").and_then(|s| s.parse().ok()).unwrap_or(0.3);
    let values = args.iter().any(|a| a == "--values");
    let mut cases = Vec::new();
    for n in [53, 61, 122] {
        cases.push(known(n, false));
        cases.push(known(n, true));
    }
    cases.extend(from_designs(&designs));
    if let Some(dir) = get("--dump") {
        std::fs::create_dir_all(&dir).expect("dump dir");
        let mut m = serde_json::Map::new();
        for c in cases.iter().filter(|c| c.reference.is_none()) {
            if c.name.starts_with("passenger") {
                m.insert(c.name.clone(), json!({ "a": hinf::io::mat_to_json(&c.a) }));
            }
        }
        std::fs::write(format!("{dir}/matrices.json"), Value::Object(m).to_string())
            .expect("write");
        println!("wrote {dir}/matrices.json");
        return;
    }
    if let Some(f) = get("--reference") {
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(&f).expect("reference")).expect("json");
        for c in cases.iter_mut() {
            if let Some(r) = v.get(&c.name) {
                if let Some(e) = r["eig"].as_array() {
                    c.reference = Some(e.iter().map(parse_c).collect());
                }
                if let Some(s) = r["sv"].as_array() {
                    c.sv_reference = Some(s.iter().map(|x| parse_c(&json!([x, "0"])).re).collect());
                }
            }
        }
    }
    let mut table: BTreeMap<String, Vec<String>> = BTreeMap::new();
    println!(
        "{:<22} {:>4} | {}",
        "matrix",
        "n",
        ROUTINES
            .iter()
            .map(|r| format!("{r:>26}"))
            .collect::<String>()
    );
    println!(
        "{:<22} {:>4} | each cell: eig err / rho-or-alpha err / median time",
        "", ""
    );
    for c in &cases {
        let discrete = c.name.contains("_disc_");
        let mut cells = Vec::new();
        let (ref_rho, ref_alpha) = match &c.reference {
            Some(r) => (rho(r), alpha(r)),
            None => (f64::NAN, f64::NAN),
        };
        for r in ROUTINES {
            let out = run(r, &c.a);
            let t = median_time(
                &mut || {
                    let _ = run(r, &c.a);
                },
                budget,
            );
            let cell = match out {
                Err(e) => format!("FAIL({})", e.chars().take(12).collect::<String>()),
                Ok(o) => {
                    let s = o;
                    let ee = c.reference.as_ref().map(|rf| eig_err(&s, rf));
                    let q = if discrete {
                        (rho(&s) - ref_rho).abs() / ref_rho
                    } else {
                        (alpha(&s) - ref_alpha).abs() / ref_alpha.abs().max(1e-300)
                    };
                    let ee = ee.map_or("-".to_string(), |x| format!("{x:.0e}"));
                    let q = if q.is_nan() {
                        "-".to_string()
                    } else {
                        format!("{q:.0e}")
                    };
                    format!("{ee}/{q}")
                }
            };
            cells.push(format!("{cell} {:>7.0}µs", t * 1e6));
        }
        println!(
            "{:<22} {:>4} | {}",
            c.name,
            c.a.nrows(),
            cells.iter().map(|s| format!("{s:>26}")).collect::<String>()
        );
        if values {
            let v: Vec<String> = ROUTINES
                .iter()
                .map(|r| match run(r, &c.a) {
                    Ok(s) if discrete => format!("{:.12e}", rho(&s)),
                    Ok(s) => format!("{:.12e}", alpha(&s)),
                    Err(_) => "FAIL".into(),
                })
                .collect();
            println!(
                "{:<22} {:>4} | {} = {}",
                "",
                "",
                if discrete { "rho" } else { "alpha" },
                v.join("  ")
            );
        }
        table.insert(c.name.clone(), cells);
        if let Some(sv) = &c.sv_reference {
            let ours = hinf::linalg::singular_values(&c.a).unwrap_or_default();
            let fa = to_faer(&c.a).singular_values();
            let err = |s: &[f64]| {
                if s.len() != sv.len() {
                    return f64::INFINITY;
                }
                s.iter()
                    .zip(sv)
                    .map(|(x, y)| (x - y).abs() / sv[0])
                    .fold(0.0, f64::max)
            };
            let t_ours = median_time(
                &mut || {
                    let _ = hinf::linalg::singular_values(&c.a);
                },
                budget,
            );
            let m = to_faer(&c.a);
            let t_faer = median_time(
                &mut || {
                    let _ = m.singular_values();
                },
                budget,
            );
            println!(
                "{:<22} {:>4} | SVD max|σ−σ_ref|/σ_max: nalgebra {:.0e} ({:.0}µs), faer {:.0e} ({:.0}µs)",
                c.name,
                c.a.nrows(),
                err(&ours),
                t_ours * 1e6,
                err(&fa),
                t_faer * 1e6
            );
        }
    }
}
