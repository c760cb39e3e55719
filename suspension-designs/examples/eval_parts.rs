//! Where the evaluation of a sampled design goes: the parts of one loop of the shipped
//! Passenger design at 1 ms (minimum of 5 runs each), the Stein equation by the Schur method
//! (the whole solution and the output covariance alone) against the doubling iteration (with
//! their agreement), and one whole evaluation.
//!
//! `cargo run --release -p suspension-designs --example eval_parts`
use std::time::Instant;
use suspension_designs::analysis::{
    evaluation_system, loop_from_sampled, SampledLoop, SampledPlant,
};
use suspension_designs::design::{evaluate_with, synthesize_design, wk, EvaluationPlants, Kind};
use suspension_designs::{Design, Weights};

#[path = "common/shipped.rs"]
mod shipped;

/// Minimum wall time of `runs` calls [ms] and the last result.
fn time<T>(name: &str, runs: usize, f: impl Fn() -> T) -> T {
    let mut best = f64::MAX;
    let mut out = None;
    for _ in 0..runs {
        let t = Instant::now();
        out = Some(f());
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("{name:34} {:8.2} ms", best * 1e3);
    out.expect("runs > 0")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let w = Weights::default();
    let dt = 1e-3;
    let kw1 = shipped::KW1
        .iter()
        .find(|(d, _)| *d == Design::Passenger)
        .map(|(_, k)| *k)
        .ok_or("no shipped K_w1")?;
    let s = synthesize_design(Design::Passenger, Kind::Sampled { dt }, &w, kw1, None)?;
    let k = s.implemented.clone();
    let eval = evaluation_system(&vehicle_model::PlantParams::default(), &w, Some(&wk()?))?;
    let plant = time("SampledPlant::new", 5, || SampledPlant::new(&eval, dt));
    let plant = plant?;
    time("loop_from_sampled", 5, || loop_from_sampled(&plant, &k, 1))?;
    let lp = time("SampledLoop::close", 5, || {
        SampledLoop::close(&plant, &k, 1)
    })?;
    println!(
        "evaluation plant {} states, controller {}, loop {}",
        eval.nstates(),
        k.nstates(),
        lp.a.nrows()
    );
    time("spectral_radius (Hessenberg QR)", 5, || {
        lp.spectral_radius()
    })?;
    let ss = time("SteinSchur::new", 5, || hinf::SteinSchur::new(&lp.a))?;
    let x = time("SteinSchur::solve", 5, || ss.solve(&lp.q))?;
    let c = nalgebra::DMatrix::from_fn(lp.c_f.nrows() + lp.c_s.nrows(), lp.a.nrows(), |i, j| {
        if i < 4 {
            lp.c_f[(i, j)]
        } else {
            lp.c_s[(i - 4, j)]
        }
    });
    let cov = time("SteinSchur::output_covariance", 5, || {
        ss.output_covariance(&lp.q, &c)
    })?;
    let cov_x = &c * &x * c.transpose();
    println!(
        "output covariance ({} outputs) against C X Cᵀ: {:.1e} relative",
        c.nrows(),
        (&cov - &cov_x).norm() / cov_x.norm()
    );
    let xd = time("dlyap_doubling", 5, || hinf::dlyap_doubling(&lp.a, &lp.q))?;
    let res =
        |x: &nalgebra::DMatrix<f64>| (&lp.a * x * lp.a.transpose() - x + &lp.q).norm() / x.norm();
    println!(
        "Schur vs doubling {:.1e} relative; residuals {:.1e} and {:.1e}; spectral radius {}",
        (&x - &xd).norm() / xd.norm(),
        res(&x),
        res(&xd),
        ss.spectral_radius()
    );
    let sc = synthesize_design(Design::Passenger, Kind::Continuous, &w, kw1, None)?;
    time("continuous_stats (continuous loop)", 3, || {
        suspension_designs::analysis::continuous_stats(&eval, &sc.implemented, true)
    })?;
    let plants = time("EvaluationPlants::new (1 thread)", 1, || {
        EvaluationPlants::new(&w, dt, 1)
    })?;
    time("evaluate_with (1 thread)", 1, || {
        evaluate_with(s.clone(), &plants, 1)
    })?;
    time("evaluate_with (2 threads)", 1, || {
        evaluate_with(s.clone(), &plants, 2)
    })?;
    Ok(())
}
