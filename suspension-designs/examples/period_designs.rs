//! Controllers for other sample periods at the shipped designs' K_w1 and the Jacobi delay,
//! with each sensor-noise weight factor of `checked::NOISE_SCALES`:
//! `cargo run --release -p suspension-designs --example period_designs -- DT_MS...` prints the
//! spectral radius at loop delays 0, 1, 2 and the RMS force and head-1 Wk RMS at delay 1.
use suspension_designs::analysis::{evaluation_system, SampledLoop};
use suspension_designs::checked::NOISE_SCALES;
use suspension_designs::design::{synthesize_design_with_delay, wk, Kind};
use suspension_designs::robustness::delay_radii;
use suspension_designs::*;

#[path = "common/shipped.rs"]
mod shipped;
use shipped::KW1;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let periods: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse::<f64>().map(|x| x * 1e-3))
        .collect::<Result<_, _>>()?;
    let w0 = Weights::default();
    let eval = evaluation_system(&vehicle_model::PlantParams::default(), &w0, Some(&wk()?))?;
    for dt in periods {
        for (d, kw1) in KW1 {
            for scale in NOISE_SCALES {
                let w = w0.with_sensor_noise_scaled(d, scale);
                let s =
                    match synthesize_design_with_delay(d, Kind::Sampled { dt }, 1, &w, kw1, None) {
                        Ok(s) => s,
                        Err(e) => {
                            println!("{} ms {d:?} noise x{scale}: {e}", dt * 1e3);
                            continue;
                        }
                    };
                let r = delay_radii(&eval, &s.implemented, dt, &[0, 1, 2])?;
                let st = SampledLoop::with_delay(&eval, &s.implemented, dt, 1)
                    .and_then(|l| l.stats(true))
                    .map(|s| format!("F {:.0} N head-1 {:.4}", s.rms_force_n, s.weighted_rms[3]))
                    .unwrap_or_else(|e| e.to_string());
                println!(
                    "{} ms {d:?} noise x{scale}: radius at 0/1/2 {:?}; at 1: {st}",
                    dt * 1e3,
                    r.iter().map(|(_, x)| format!("{x:.5}")).collect::<Vec<_>>()
                );
            }
        }
    }
    Ok(())
}
