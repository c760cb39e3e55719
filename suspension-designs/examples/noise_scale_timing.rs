//! Where the controller FMU's synthesis at another sample period spends its time:
//! `cargo run --release -p suspension-designs --example noise_scale_timing -- [DT_MS]`
//! (default 5). For each design at the shipped K_w1 and the Jacobi delay, every sensor-noise
//! scale of `checked::NOISE_SCALES` synthesized as the FMU's candidates are
//! (`hinf::Options::verify = false`, hinted from the scale below with its γ_opt,
//! `gamma_lower` and Cayley parameters): the candidate's synthesis, its spectral radii at
//! delays 0, 1, 2, the deferred γ test with the closed-loop verification
//! (`design::verify_design`) and the RMS force, in ms; then the whole search
//! (`checked::synthesize_checked`, from the FMU's guess) on one and on two threads.
use std::time::Instant;
use suspension_designs::analysis::{evaluation_system, SampledLoop, SampledPlant};
use suspension_designs::checked::{
    first_noise_scale, synthesize_checked, CheckedRequest, NOISE_SCALES,
};
use suspension_designs::design::{synthesize_loop, verify_design, Kind};
use suspension_designs::robustness::loop_radii;
use suspension_designs::*;

#[path = "common/shipped.rs"]
mod shipped;
use shipped::KW1;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dt = match std::env::args().nth(1) {
        Some(a) => a.parse::<f64>()? * 1e-3,
        None => 5e-3,
    };
    let w0 = Weights::default();
    let eval = evaluation_system(&vehicle_model::PlantParams::default(), &w0, None)?;
    let plant = SampledPlant::new(&eval, dt)?;
    for (d, kw1) in KW1 {
        println!("{d:?} at {} ms", dt * 1e3);
        let mut below: Option<hinf::HinfSolution> = None;
        for &scale in &NOISE_SCALES {
            let w = w0.with_sensor_noise_scaled(d, scale);
            let opts = hinf::Options {
                gamma_hint: below.as_ref().map(|s| s.gamma_opt),
                gamma_floor: below.as_ref().map(|s| s.gamma_lower),
                cayley: below.as_ref().map_or([None; 2], |s| s.cayley),
                verify: false,
                ..hinf::Options::default()
            };
            let t = Instant::now();
            let mut s = synthesize_loop(d, Kind::Sampled { dt }, 1, &w, kw1, &opts)?;
            let t_synth = ms(t);
            let t = Instant::now();
            let r = loop_radii(&plant, &s.implemented, &[0, 1, 2])?;
            let t_radii = ms(t);
            let t = Instant::now();
            let changed = verify_design(&mut s, &w, false)?;
            let t_verify = ms(t);
            let t = Instant::now();
            let f = SampledLoop::close(&plant, &s.implemented, 1)?
                .stats(false)?
                .rms_force_n;
            let t_force = ms(t);
            println!(
                "  x{scale}: {} states, {} γ tests; synthesis {t_synth:.1}, radii {t_radii:.1}, \
                 test + verification {t_verify:.1}{}, force {t_force:.1}; radii {:.4?}, {f:.0} N",
                s.plant.nstates(),
                s.solution.iterations.len(),
                if changed { " (controller changed)" } else { "" },
                r
            );
            below = Some(s.solution);
        }
        for threads in [1usize, 2] {
            let t = Instant::now();
            let c = synthesize_checked(&CheckedRequest {
                start: first_noise_scale(&NOISE_SCALES, dt, 1e-3),
                threads,
                ..CheckedRequest::new(d, w0, kw1, dt, 1)
            })?;
            println!(
                "  search on {threads} thread(s): x{} in {:.1}",
                c.noise_scale,
                ms(t)
            );
        }
    }
    Ok(())
}
