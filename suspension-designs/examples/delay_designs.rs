//! Controllers synthesized for other loop delays, at the shipped designs' K_w1 (1 ms):
//! `cargo run --release -p suspension-designs --example delay_designs -- DELAY...` prints, per
//! design and delay, the synthesis time, γ, the order, the nominal loop's spectral radius at
//! delays 0–3, the RMS force and head-1 Wk RMS at the delay synthesized for and at the Jacobi
//! master's delay 1, and the number of unstable cars of the robustness grid at delays 0, 1, 2.
use suspension_designs::analysis::{evaluation_system, SampledLoop};
use suspension_designs::design::{synthesize_design_with_delay, wk, Kind};
use suspension_designs::robustness::{delay_radii, grid_stability};
use suspension_designs::*;

#[path = "common/shipped.rs"]
mod shipped;
use shipped::KW1;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let delays: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let w = Weights::default();
    let dt = 1e-3;
    let eval = evaluation_system(&vehicle_model::PlantParams::default(), &w, Some(&wk()?))?;
    for (d, kw1) in KW1 {
        for &del in &delays {
            let t0 = std::time::Instant::now();
            let s = synthesize_design_with_delay(d, Kind::Sampled { dt }, del, &w, kw1, None)?;
            let el = t0.elapsed().as_secs_f64();
            let radii = delay_radii(&eval, &s.implemented, dt, &[0, 1, 2, 3])?;
            let at = |delay| {
                SampledLoop::with_delay(&eval, &s.implemented, dt, delay)
                    .and_then(|l| l.stats(true))
                    .map(|st| format!("F {:.1} N head-1 {:.4}", st.rms_force_n, st.weighted_rms[3]))
                    .unwrap_or_else(|_| "unstable".into())
            };
            let grid = grid_stability(&w, &s.implemented, dt, &[0, 1, 2])?;
            println!(
                "{d:?} for delay {del}: {el:.2} s, gamma {:.1}, order {}, radius at 0-3 {:?}; \
                 at {del}: {}; at 1: {}; unstable grid cars at 0/1/2: {:?}",
                s.solution.gamma,
                s.implemented.nstates(),
                radii
                    .iter()
                    .map(|(_, r)| format!("{r:.5}"))
                    .collect::<Vec<_>>(),
                at(del),
                at(1),
                grid.iter().map(|g| g.unstable.len()).collect::<Vec<_>>()
            );
        }
    }
    Ok(())
}
