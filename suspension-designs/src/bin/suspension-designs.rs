//! `suspension-designs [--dt SECONDS] [--resources DIR] [--designs DIR] [--only NAME]
//! [--threads N] [--weights FILE.json] [--fixed-kw1 K] [--tradeoff FILE.json]`
//!
//! Builds the designs (the paper's three and Occupants), continuous and for the sampled loop at `--dt`
//! (default 0.001 s), each with K_w1 tuned to 1000 N RMS force on the ISO 8608 class C road,
//! on `--threads` threads (default: all cores; the designs are independent), prints the tuning's progress and a summary
//! table, and writes
//! `DIR/controllers.json` (the controller FMU's resources) and `DIR/<design>.json` records;
//! `--tradeoff` also writes the Occupants design's head-1/head-2 trade-off curve
//! (`pipeline::occupants_tradeoff`, 12 tunings of the sampled loop).

use std::process::ExitCode;
use std::time::Instant;
use suspension_designs::design::{passive, DesignRecord};
use suspension_designs::output::{design_file, parse_design, resource_file};
use suspension_designs::pipeline::{
    build_designs, occupants_tradeoff, TARGET_RMS_FORCE_N, TRADEOFF_POINTS,
};
use suspension_designs::{Design, Weights};

struct Args {
    dt: f64,
    resources: Option<String>,
    designs: Option<String>,
    only: Option<Design>,
    fixed_kw1: Option<f64>,
    threads: usize,
    weights: Weights,
    tradeoff: Option<String>,
}

fn parse(args: &[String]) -> Result<Args, String> {
    let mut a = Args {
        dt: 1e-3,
        resources: None,
        designs: None,
        only: None,
        fixed_kw1: None,
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        weights: Weights::default(),
        tradeoff: None,
    };
    let mut it = args.iter();
    while let Some(x) = it.next() {
        let mut val = || {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{x} needs a value"))
        };
        match x.as_str() {
            "--dt" => a.dt = val()?.parse().map_err(|e| format!("--dt: {e}"))?,
            "--resources" => a.resources = Some(val()?),
            "--designs" => a.designs = Some(val()?),
            "--only" => {
                let v = val()?;
                a.only = Some(parse_design(&v).ok_or_else(|| format!("unknown design '{v}' (passenger, seat, cog, occupants)"))?);
            }
            "--weights" => {
                let f = val()?;
                let text = std::fs::read_to_string(&f).map_err(|e| format!("--weights {f}: {e}"))?;
                a.weights = Weights::with_overrides(&text).map_err(|e| format!("--weights {f}: {e}"))?;
            }
            "--threads" => {
                a.threads = val()?.parse().map_err(|e| format!("--threads: {e}"))?;
                if a.threads == 0 {
                    return Err("--threads must be at least 1".into());
                }
            }
            "--tradeoff" => a.tradeoff = Some(val()?),
            "--fixed-kw1" => a.fixed_kw1 = Some(val()?.parse().map_err(|e| format!("--fixed-kw1: {e}"))?),
            "-h" | "--help" => return Err("usage: suspension-designs [--dt SECONDS] [--resources DIR] [--designs DIR] [--only passenger|seat|cog|occupants] [--threads N (default: all cores)] [--weights FILE.json (fields replacing the default weights, e.g. {\"w1_zeta\": 1.0})] [--fixed-kw1 K (no tuning; quick builds for development)] [--tradeoff FILE.json (the Occupants design's head-1/head-2 trade-off, 12 tunings)]".into()),
            _ => return Err(format!("unknown argument '{x}' (see --help)")),
        }
    }
    if !(a.dt > 0.0 && a.dt.is_finite()) {
        return Err(format!("--dt must be positive, got {}", a.dt));
    }
    Ok(a)
}

fn write(path: &str, v: &serde_json::Value) -> Result<(), String> {
    if let Some(dir) = std::path::Path::new(path).parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(
        path,
        serde_json::to_string_pretty(v).map_err(|e| e.to_string())?,
    )
    .map_err(|e| format!("{path}: {e}"))
}

fn run(a: Args) -> Result<(), String> {
    let w = a.weights;
    let t0 = Instant::now();
    let designs: Vec<Design> = Design::ALL
        .into_iter()
        .filter(|d| a.only.is_none_or(|o| o == *d))
        .collect();
    eprintln!(
        "tuning K_w1 of {} to {TARGET_RMS_FORCE_N} N RMS force (continuous, then the sampled loop at {} s):",
        designs
            .iter()
            .map(|d| d.fmu_name())
            .collect::<Vec<_>>()
            .join(", "),
        a.dt
    );
    let pr = |s: &str| eprintln!("{s}");
    let (results, times): (Vec<(DesignRecord, DesignRecord)>, _) =
        build_designs(&designs, &w, a.dt, a.threads, a.fixed_kw1, &pr)?;
    println!(
        "{:<13} {:<10} {:>10} {:>10} {:>10} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "design",
        "kind",
        "K_w1",
        "gamma_opt",
        "norm",
        "order",
        "F_rms N",
        "head1 Wk",
        "cog Wk",
        "rho(1ms)",
        "K poles"
    );
    for (c, s) in &results {
        for r in [c, s] {
            println!(
                "{:<13} {:<10} {:>10.1} {:>10.2} {:>10.2} {:>6} {:>9.1} {:>9.4} {:>9.4} {:>9.5} {:>9.4}",
                r.design.fmu_name(),
                r.kind.key(),
                r.kw1,
                r.gamma_opt,
                r.closed_loop_norm,
                r.controller_order,
                r.stats.rms_force_n,
                r.stats.weighted_rms.get(3).copied().unwrap_or(f64::NAN),
                r.stats.weighted_rms.first().copied().unwrap_or(f64::NAN),
                r.cosim_spectral_radius_1ms,
                r.controller_pole_bound
            );
        }
    }
    println!(
        "{:<13} {:>6} {:>9} {:>9} {:>9} {:>10} {:>10}  car grid worst rho (delay 0/1/2)",
        "robustness", "delay", "rho", "F_rms N", "head1 Wk", "|K(1)| max", ""
    );
    for (_, s) in &results {
        let dc =
            suspension_designs::robustness::max_abs(&nalgebra::DMatrix::from_fn(4, 4, |i, j| {
                s.dc_gain_n_per_m_s2[i][j]
            }));
        for d in s.loop_delays.iter().flatten() {
            let grid = s
                .car_grid
                .iter()
                .flatten()
                .find(|g| g.delay == d.delay)
                .map(|g| {
                    format!(
                        "{:.6}{}",
                        g.worst_spectral_radius,
                        if g.unstable.is_empty() {
                            String::new()
                        } else {
                            format!(" ({} unstable, worst {})", g.unstable.len(), g.worst_car)
                        }
                    )
                })
                .unwrap_or_default();
            println!(
                "{:<13} {:>6} {:>9.6} {:>9.1} {:>9.4} {:>10.3e} {:>10}  {grid}",
                s.design.fmu_name(),
                d.delay,
                d.spectral_radius,
                d.rms_force_n.unwrap_or(f64::NAN),
                d.weighted_rms.as_ref().map_or(f64::NAN, |v| v[3]),
                dc,
                ""
            );
        }
    }
    let (ps, ppsd, prob) = passive(&w, a.dt).map_err(|e| format!("passive car: {e}"))?;
    println!(
        "{:<13} {:<10} {:>10} {:>10} {:>10} {:>6} {:>9.1} {:>9.4} {:>9.4}",
        "passive", "-", "-", "-", "-", 0, 0.0, ps.weighted_rms[3], ps.weighted_rms[0]
    );
    if let Some(dir) = &a.designs {
        let pj = serde_json::json!({
            "design": "passive",
            "sample_period": a.dt,
            "stats": ps,
            "psd_head1_4_7hz": ppsd,
            "robustness_head1_weighted_rms": prob,
        });
        write(&format!("{dir}/passive.json"), &pj)?;
        for (c, s) in &results {
            write(
                &format!("{dir}/{}.json", c.design.key()),
                &design_file(c, s),
            )?;
        }
    }
    if let Some(dir) = &a.resources {
        let discs: Vec<&DesignRecord> = results.iter().map(|(_, s)| s).collect();
        write(
            &format!("{dir}/controllers.json"),
            &resource_file(a.dt, &discs),
        )?;
    }
    if let Some(file) = &a.tradeoff {
        let start = results
            .iter()
            .find(|(_, s)| s.design == Design::Occupants)
            .map_or(30000.0, |(_, s)| s.kw1);
        let t1 = Instant::now();
        eprintln!(
            "the Occupants design's trade-off between the front heads ({TRADEOFF_POINTS} tunings):"
        );
        let pts = occupants_tradeoff(&w, a.dt, start, a.threads, &pr)?;
        write(
            file,
            &serde_json::json!({
                "what": "Occupants design: head weights (cos theta, sin theta) of seats 1 and 2, the sampled loop tuned to the target RMS force, analytic Wk-weighted RMS of the evaluation loop",
                "sample_period": a.dt,
                "target_rms_force_n": TARGET_RMS_FORCE_N,
                "points": pts,
            }),
        )?;
        eprintln!("trade-off computed in {:.1} s", t1.elapsed().as_secs_f64());
    }
    eprintln!(
        "designs built in {:.1} s: {} syntheses tuned in {:.1} s, evaluated in {:.1} s ({} threads)",
        t0.elapsed().as_secs_f64(),
        times.syntheses,
        times.tuning.as_secs_f64(),
        times.evaluation.as_secs_f64(),
        a.threads
    );
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match parse(&args).and_then(run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("suspension-designs: {e}");
            ExitCode::FAILURE
        }
    }
}
