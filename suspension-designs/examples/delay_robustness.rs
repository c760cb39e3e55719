//! Loop-delay robustness of the tuned designs: delay_robustness DESIGN [WEIGHTS_JSON]
//! tunes DESIGN (passenger|seat|cog) to 1000 N and prints, for loop delays of 0..3 samples,
//! the spectral radius of the sampled loop, the RMS force and the head-1 Wk RMS, and the
//! controller's DC gain (largest |K(1)| entry, N per m/s²).
use suspension_designs::analysis::{evaluation_system, SampledLoop};
use suspension_designs::design::wk;
use suspension_designs::output::parse_design;
use suspension_designs::pipeline::tune_design;
use suspension_designs::Weights;
use vehicle_model::PlantParams;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let design = parse_design(args.get(1).ok_or("design?")?).ok_or("unknown design")?;
    let w = match args.get(2) {
        Some(t) => Weights::with_overrides(t)?,
        None => Weights::default(),
    };
    let t0 = std::time::Instant::now();
    let (_c, s) = tune_design(design, &w, 1e-3, &mut |_| {})?;
    let k = &s.controller;
    let n = k.a.nrows();
    let i_a = nalgebra::DMatrix::<f64>::identity(n, n) - &k.a;
    let dc = &k.d + &k.c * i_a.lu().solve(&k.b).ok_or("singular")?;
    let dcmax = dc.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    println!(
        "{} kw1 {:.1} gamma {:.2} order {} |K|poles {:.4} DC {:.3e} ({:.1} s)",
        design.key(),
        s.kw1,
        s.gamma_opt,
        n,
        s.controller_pole_bound,
        dcmax,
        t0.elapsed().as_secs_f64()
    );
    let eval = evaluation_system(&PlantParams::default(), &w, Some(&wk().map_err(|e| e.to_string())?))
        .map_err(|e| e.to_string())?;
    for d in 0..4 {
        let lp = SampledLoop::with_delay(&eval, k, 1e-3, d).map_err(|e| e.to_string())?;
        let rho = lp.spectral_radius().map_err(|e| e.to_string())?;
        if rho < 1.0 {
            let st = lp.stats(true).map_err(|e| e.to_string())?;
            println!(
                "  delay {d}: rho {rho:.6}  F {:.1} N  head1 Wk {:.4}  head2 Wk {:.4}",
                st.rms_force_n, st.weighted_rms[3], st.weighted_rms[6]
            );
        } else {
            println!("  delay {d}: rho {rho:.6}  UNSTABLE");
        }
    }
    Ok(())
}
