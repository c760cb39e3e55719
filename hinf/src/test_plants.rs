//! Plants shared by the crate's examples and benchmarks (feature `test-plants`, which the
//! package's dev-dependency on itself enables for them; not part of the normal library):
//! - [`bench_plant`]: the deterministic random plants of `benches/synthesis.rs`,
//!   `examples/random_plants.rs` (which writes them as JSON for `bench_vs_slycot.py`) and
//!   `examples/profile_parts.rs`;
//! - [`paper_plants`]: the paper's six generalized plants from `dist/designs`, for
//!   `benches/paper_plants.rs`, `examples/paper_timing.rs` and `examples/verify_timing.rs`.

use crate::{HinfError, StateSpace};
use nalgebra::DMatrix;
use std::path::PathBuf;

/// (name, generalized plant, nmeas, ncon).
pub type Plant = (String, StateSpace, usize, usize);

/// A deterministic random generalized plant with `n` states, 4 disturbances, 4 errors,
/// 2 controls and 2 measurements; returns (plant, nmeas, ncon).
///
/// Entries are uniform in [-1, 1) from a 64-bit linear congruential generator (Knuth's MMIX
/// constants) seeded with 1234 + n, in the order A, B, C, D (column-major within each). A is
/// scaled by 2/√n and shifted by a multiple of the identity so that its rightmost eigenvalue
/// has real part +0.2 (a few unstable modes); the disturbance-to-error block D11 is scaled
/// by 0.2; D22 ≠ 0.
pub fn bench_plant(n: usize) -> Result<(StateSpace, usize, usize), HinfError> {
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
    let amax = crate::decomp::eigvals(&a)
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
    Ok((StateSpace::new(a, b, c, d, None)?, ny, nu))
}

/// The paper's six generalized plants (`dist/designs/<passenger|seat|cog>.json`,
/// `continuous|discrete.generalized_plant`, with their `nmeas` and `ncon`), named
/// `<design>_<kind>`, or why they cannot be read (e.g. `dist/` not built yet).
pub fn paper_plants() -> Result<Vec<Plant>, String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../dist/designs");
    let mut out = Vec::new();
    for design in ["passenger", "seat", "cog"] {
        let path = dir.join(format!("{design}.json"));
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let nmeas = v["nmeas"].as_u64().unwrap_or(4) as usize;
        let ncon = v["ncon"].as_u64().unwrap_or(4) as usize;
        for kind in ["continuous", "discrete"] {
            let p = crate::io::plant_from_json(&v[kind]["generalized_plant"])
                .map_err(|e| format!("{}: {kind}: {e}", path.display()))?;
            out.push((format!("{design}_{kind}"), p, nmeas, ncon));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_plant_is_deterministic_with_the_documented_shape_and_shift() {
        let (p, ny, nu) = bench_plant(10).unwrap_or_else(|e| panic!("{e}"));
        let (q, _, _) = bench_plant(10).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((ny, nu), (2, 2));
        assert_eq!((p.nstates(), p.ninputs(), p.noutputs()), (10, 6, 6));
        assert_eq!(p.a, q.a);
        let re = crate::decomp::eigvals(&p.a)
            .unwrap_or_else(|e| panic!("{e}"))
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((re - 0.2).abs() < 1e-9, "rightmost eigenvalue {re}");
        assert!(p.d.view((0, 0), (4, 4)).iter().all(|x| x.abs() <= 0.2));
    }
}
