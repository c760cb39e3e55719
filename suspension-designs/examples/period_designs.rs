//! Controllers for other sample periods at the shipped K_w1, with the sensor-noise weight
//! scaled: `period_designs DT_MS...`.
use suspension_designs::analysis::{evaluation_system, SampledLoop};
use suspension_designs::design::{synthesize_design_with_delay, Kind};
use suspension_designs::robustness::delay_radii;
use suspension_designs::*;
const KW1: [(Design, f64); 3] = [
    (Design::Passenger, 133373.7),
    (Design::SeatPosition, 31879.8),
    (Design::VehicleCoG, 43657.4),
];
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let periods: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse::<f64>().map(|x| x * 1e-3))
        .collect::<Result<_, _>>()?;
    for dt in periods {
        for (d, kw1) in KW1 {
            for scale in [1.0, 1.5, 2.0, 3.0] {
                let mut w = Weights::default();
                w.sensor_noise_passenger *= scale;
                w.sensor_noise_seat *= scale;
                w.sensor_noise_cog *= scale;
                let eval = evaluation_system(
                    &vehicle_model::PlantParams::default(),
                    &w,
                    Some(&suspension_designs::design::wk()?),
                )?;
                let s =
                    match synthesize_design_with_delay(d, Kind::Sampled { dt }, 1, &w, kw1, None) {
                        Ok(s) => s,
                        Err(e) => {
                            println!("{dt} {d:?} x{scale}: {e}");
                            continue;
                        }
                    };
                let r = delay_radii(&eval, &s.implemented, dt, &[0, 1, 2])?;
                let st = SampledLoop::with_delay(&eval, &s.implemented, dt, 1)
                    .and_then(|l| l.stats(true));
                println!(
                    "{} ms {d:?} noise x{scale}: radii {:?} {}",
                    dt * 1e3,
                    r.iter().map(|(_, x)| format!("{x:.5}")).collect::<Vec<_>>(),
                    st.map(|s| format!("F {:.0} head1 {:.4}", s.rms_force_n, s.weighted_rms[3]))
                        .unwrap_or_else(|e| e.to_string())
                );
            }
        }
    }
    Ok(())
}
