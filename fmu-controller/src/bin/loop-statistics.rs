//! `loop-statistics IN.json OUT.json`: the analytic stationary statistics of the 1 ms Jacobi
//! loop of the plant and a shipped controller for many configurations at once (the design
//! studies' `analytic_*` columns, suspension_tools.study).
//!
//! IN.json: `{"resources": DIR, "cases": [{"design": "Passenger"|null, "params":
//! {"passenger1.kp3": 57600, ...}, "speed": 16.6, "gd_n0": 2.56e-4}, ...]}` (design null: the
//! passive car; params named as the plant FMU names its parameters, the others at their
//! defaults; speed [m/s] and gd_n0 [m³] of the ISO 8608 road with the designs' low-frequency
//! cut-off). OUT.json: `{"cases": [{"spectral_radius": ρ, "weighted_rms": {"head1.az": ...,
//! ...}, "rms_force_n": ...}, ...]}` in the order of the cases; `weighted_rms` and
//! `rms_force_n` are null for an unstable loop (ρ ≥ 1), and a case that cannot be evaluated
//! (an unknown parameter, a value the plant refuses) is `{"error": "..."}`.
//!
//! Method: the evaluation system of `suspension_designs::analysis` (the plant at the case's
//! parameters, the road model, the ISO 2631-1 Wk filters) closed with the controller at the
//! sample instants (`SampledLoop`, delay 1: the Jacobi loop the designs are for), and the
//! discrete Lyapunov equation of that loop: the statistics of the design records, for other
//! cars and roads.

use fmu_controller::Resources;
use nalgebra::DMatrix;
use serde_json::{json, Value};
use std::process::ExitCode;
use suspension_designs::analysis::{evaluation_system, SampledLoop, SIGNALS};
use suspension_designs::design::wk;
use suspension_designs::output::parse_design;
use suspension_designs::Design;
use vehicle_model::PlantParams;

/// The loop's controllers, built once: the passive car's (no states, zero gain) and each
/// shipped design's, as discrete systems at the resources' sample period.
struct Controllers {
    passive: hinf::StateSpace,
    designs: Vec<(Design, hinf::StateSpace)>,
}

impl Controllers {
    fn new(res: &Resources) -> Result<Self, String> {
        let dt = Some(res.sample_period);
        let passive = hinf::StateSpace::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 4),
            DMatrix::zeros(4, 0),
            DMatrix::zeros(4, 4),
            dt,
        )
        .map_err(|e| e.to_string())?;
        let designs = res
            .designs
            .iter()
            .map(|(d, s)| {
                let k = &s.k;
                hinf::StateSpace::new(k.a.clone(), k.b.clone(), k.c.clone(), k.d.clone(), dt)
                    .map(|ss| (*d, ss))
                    .map_err(|e| e.to_string())
            })
            .collect::<Result<_, _>>()?;
        Ok(Controllers { passive, designs })
    }

    /// The controller of a case's `design` (null: the passive car).
    fn of(&self, design: Option<&str>) -> Result<&hinf::StateSpace, String> {
        let Some(name) = design else {
            return Ok(&self.passive);
        };
        let d = parse_design(name).ok_or_else(|| format!("unknown design {name:?}"))?;
        self.designs
            .iter()
            .find(|(x, _)| *x == d)
            .map(|(_, k)| k)
            .ok_or_else(|| format!("no shipped controller for {name}"))
    }
}

fn case(
    v: &Value,
    res: &Resources,
    controllers: &Controllers,
    wkf: &hinf::StateSpace,
) -> Result<Value, String> {
    let dt = res.sample_period;
    let mut p = PlantParams::default();
    if let Some(params) = v.get("params").and_then(Value::as_object) {
        for (name, x) in params {
            let x = x
                .as_f64()
                .ok_or_else(|| format!("parameter {name}: not a number"))?;
            *p.by_name_mut(name)
                .ok_or_else(|| format!("the plant has no parameter {name:?}"))? = x;
        }
    }
    p.validate().map_err(|e| e.to_string())?;
    let mut w = res.weights;
    if let Some(s) = v.get("speed").and_then(Value::as_f64) {
        w.speed = s;
    }
    if let Some(g) = v.get("gd_n0").and_then(Value::as_f64) {
        w.road_gd_n0 = g;
    }
    let k = controllers.of(v.get("design").and_then(Value::as_str))?;
    let eval = evaluation_system(&p, &w, Some(wkf)).map_err(|e| e.to_string())?;
    let lp = SampledLoop::new(&eval, k, dt).map_err(|e| e.to_string())?;
    let rho = lp.spectral_radius().map_err(|e| e.to_string())?;
    if rho >= 1.0 {
        return Ok(json!({"spectral_radius": rho, "weighted_rms": null, "rms_force_n": null}));
    }
    let st = lp.stats(true).map_err(|e| e.to_string())?;
    let wrms: serde_json::Map<String, Value> = SIGNALS
        .iter()
        .zip(&st.weighted_rms)
        .map(|(s, x)| (s.to_string(), json!(x)))
        .collect();
    Ok(json!({"spectral_radius": rho, "weighted_rms": wrms, "rms_force_n": st.rms_force_n}))
}

fn run(args: &[String]) -> Result<(), String> {
    let [inp, out] = args else {
        return Err("usage: loop-statistics IN.json OUT.json".into());
    };
    let text = std::fs::read_to_string(inp).map_err(|e| format!("{inp}: {e}"))?;
    let v: Value = serde_json::from_str(&text).map_err(|e| format!("{inp}: {e}"))?;
    let dir = v["resources"].as_str().ok_or("resources missing")?;
    let res = Resources::load(std::path::Path::new(dir)).map_err(|e| e.to_string())?;
    let cases = v["cases"].as_array().ok_or("cases missing")?;
    let wkf = wk().map_err(|e| e.to_string())?;
    let controllers = Controllers::new(&res)?;
    let results: Vec<Value> = cases
        .iter()
        .map(|c| case(c, &res, &controllers, &wkf).unwrap_or_else(|e| json!({"error": e})))
        .collect();
    std::fs::write(out, json!({"cases": results}).to_string()).map_err(|e| format!("{out}: {e}"))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("loop-statistics: {e}");
            ExitCode::from(1)
        }
    }
}
