//! `hinfsyn` command-line tool: H∞ synthesis of a plant stored as JSON.

use hinf::io::{plant_from_json, ss_to_json};
use hinf::{synthesize, Options};
use serde_json::json;
use std::process::ExitCode;

const HELP: &str = "\
hinfsyn - H-infinity output-feedback synthesis (central controller, gamma-iteration)

USAGE:
    hinfsyn PLANT.json --nmeas P2 --ncon M2 [--tol T] [--margin R] [--gamma-hint G] [--riccati M] [-o OUT.json]

PLANT.json holds {\"A\",\"B\",\"C\",\"D\"} as arrays of rows ([] for empty matrices) and
optionally \"dt\" (seconds) for a discrete plant. The last P2 outputs are measurements,
the last M2 inputs are controls (python-control / MATLAB convention).

OPTIONS:
    --nmeas P2     number of measurements (required)
    --ncon M2      number of controls (required)
    --tol T        relative tolerance of the gamma bisection (default 1e-4)
    --margin R     controller computed at R * gamma_opt (default 1.01)
    --gamma-hint G an estimate of gamma_opt (e.g. from a neighbouring design): the
                   bracket starts there and widens by 1.01, 1.01^2, ... (fewer gamma tests
                   when close; a wrong hint costs tests, not accuracy)
    --no-balance   do not balance the plant states
    --riccati M    Riccati solver: auto (default: doubling algorithm, accepted after its
                   residual and stability checks, else the ordered Schur method) or schur
    -o OUT.json    write the result there instead of stdout
    -h, --help     this help

OUTPUT (JSON): gamma_opt, gamma, controller {A,B,C,D,dt?}, closed_loop_norm,
peak_frequency_rad_s (null if the peak is at infinite frequency), iterations
[{gamma, feasible, reason}], elapsed_s.
";

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() || args.iter().any(|a| a == "-h" || a == "--help") {
        print!("{HELP}");
        if args.is_empty() {
            return Err("missing arguments".into());
        }
        return Ok(());
    }
    let mut plant_path = None;
    let mut nmeas = None;
    let mut ncon = None;
    let mut out = None;
    let mut opts = Options::default();
    let mut i = 0;
    let val = |i: usize, name: &str| -> Result<String, String> {
        args.get(i + 1)
            .cloned()
            .ok_or_else(|| format!("{name} needs a value"))
    };
    while i < args.len() {
        let a = args[i].as_str();
        match a {
            "--nmeas" => {
                nmeas = Some(
                    val(i, a)?
                        .parse::<usize>()
                        .map_err(|e| format!("--nmeas: {e}"))?,
                );
                i += 1;
            }
            "--ncon" => {
                ncon = Some(
                    val(i, a)?
                        .parse::<usize>()
                        .map_err(|e| format!("--ncon: {e}"))?,
                );
                i += 1;
            }
            "--tol" => {
                opts.tol = val(i, a)?
                    .parse::<f64>()
                    .map_err(|e| format!("--tol: {e}"))?;
                i += 1;
            }
            "--margin" => {
                opts.margin = val(i, a)?
                    .parse::<f64>()
                    .map_err(|e| format!("--margin: {e}"))?;
                i += 1;
            }
            "--gamma-hint" => {
                let g = val(i, a)?
                    .parse::<f64>()
                    .map_err(|e| format!("--gamma-hint: {e}"))?;
                if !(g.is_finite() && g > 0.0) {
                    return Err(format!("--gamma-hint must be positive and finite, got {g}"));
                }
                opts.gamma_hint = Some(g);
                i += 1;
            }
            "--no-balance" => opts.balance = false,
            "--riccati" => {
                opts.care.doubling = match val(i, a)?.as_str() {
                    "auto" => true,
                    "schur" => false,
                    m => return Err(format!("--riccati must be auto or schur, got {m}")),
                };
                i += 1;
            }
            "-o" | "--output" => {
                out = Some(val(i, a)?);
                i += 1;
            }
            s if s.starts_with('-') => return Err(format!("unknown option {s} (see --help)")),
            s => {
                if plant_path.is_some() {
                    return Err(format!("unexpected argument {s}"));
                }
                plant_path = Some(s.to_string());
            }
        }
        i += 1;
    }
    let plant_path = plant_path.ok_or("missing PLANT.json")?;
    let nmeas = nmeas.ok_or("--nmeas is required")?;
    let ncon = ncon.ok_or("--ncon is required")?;
    let text = std::fs::read_to_string(&plant_path)
        .map_err(|e| format!("cannot read {plant_path}: {e}"))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{plant_path}: invalid JSON: {e}"))?;
    let plant = plant_from_json(&v).map_err(|e| format!("{plant_path}: {e}"))?;
    let sol =
        synthesize(&plant, nmeas, ncon, &opts).map_err(|e| format!("synthesis failed: {e}"))?;
    let res = json!({
        "gamma_opt": sol.gamma_opt,
        "gamma_lower": sol.gamma_lower,
        "gamma": sol.gamma,
        "controller": ss_to_json(&sol.controller),
        "closed_loop_norm": sol.closed_loop_norm,
        "peak_frequency_rad_s": if sol.peak_frequency.is_finite() { json!(sol.peak_frequency) } else { serde_json::Value::Null },
        "iterations": sol.iterations,
        "elapsed_s": sol.elapsed.as_secs_f64(),
    });
    let s = serde_json::to_string_pretty(&res).map_err(|e| e.to_string())?;
    match out {
        Some(p) => std::fs::write(&p, s).map_err(|e| format!("cannot write {p}: {e}"))?,
        None => println!("{s}"),
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hinfsyn: error: {e}");
            ExitCode::from(2)
        }
    }
}
