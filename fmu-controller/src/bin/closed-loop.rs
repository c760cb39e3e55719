//! `closed-loop IN.json OUT.json`: the monolithic Rust simulation of the co-simulated loop
//! (plant `vehicle-model` with exact ZOH at the step, shipped discrete controller), with the
//! exchange of a Jacobi master: at every communication point both FMUs' outputs are read,
//! then all inputs set, then both step. Used to check fmpy and libcosim runs of the FMUs.
//!
//! IN.json: `{"resources": DIR, "design": "Passenger"|null, "dt": 0.001,
//! "road": [[zr1, zr2, zr3, zr4], ...], "occupied": [true, true, false, false],
//! "passenger1_kp3": optional, "passenger1_cp3": optional, "force_limit": 0,
//! "anti_windup": true}` (as the FMU: with force_limit > 0 and anti_windup, an open-loop
//! unstable controller reads its measurements minus the model-recovery correction of
//! `fmu_controller::anti_windup`)
//! (design null: passive car, F = 0). OUT.json: `{"names": [...], "y": [[...], ...]}`: at each
//! communication point t_k (before the steps), every plant output as the mean of its values
//! just before and just after the exchange, `sensor.a1..4`, then the forces F1..F4 applied from
//! t_k.

use fmu_controller::anti_windup::for_controller;
use fmu_controller::Resources;
use nalgebra::DVector;
use std::process::ExitCode;
use suspension_designs::output::parse_design;
use vehicle_model::{PlantParams, ZohDiscretization};

fn run(args: &[String]) -> Result<(), String> {
    let [inp, out] = args else {
        return Err("usage: closed-loop IN.json OUT.json".into());
    };
    let text = std::fs::read_to_string(inp).map_err(|e| format!("{inp}: {e}"))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{inp}: {e}"))?;
    let dt = v["dt"].as_f64().unwrap_or(1e-3);
    let mut p = PlantParams::default();
    if let Some(occ) = v["occupied"].as_array() {
        for (k, o) in occ.iter().enumerate().take(4) {
            p.seats[k].occupied = o.as_bool().ok_or("occupied must be booleans")?;
        }
    }
    if let Some(k3) = v["passenger1_kp3"].as_f64() {
        p.seats[0].passenger.kp[2] = k3;
    }
    if let Some(c3) = v["passenger1_cp3"].as_f64() {
        p.seats[0].passenger.cp[2] = c3;
    }
    let lin = p.build().map_err(|e| e.to_string())?;
    let zoh = ZohDiscretization::new(&lin.a, &lin.b, dt).map_err(|e| e.to_string())?;
    let k = match v["design"].as_str() {
        None => None,
        Some(name) => {
            let d = parse_design(name).ok_or_else(|| format!("unknown design '{name}'"))?;
            let dir = v["resources"].as_str().ok_or("resources missing")?;
            let res = Resources::load(std::path::Path::new(dir)).map_err(|e| e.to_string())?;
            if (res.sample_period - dt).abs() > 1e-12 * dt {
                return Err(format!(
                    "the shipped controllers are for {} s, not {dt} s",
                    res.sample_period
                ));
            }
            let s = res
                .designs
                .into_iter()
                .find(|(x, _)| *x == d)
                .ok_or("design missing")?;
            Some(s.1.k)
        }
    };
    let lim = v["force_limit"].as_f64().unwrap_or(0.0);
    let mut aw = match (&k, lim > 0.0 && v["anti_windup"].as_bool().unwrap_or(true)) {
        (Some(k), true) => for_controller(&k.a, dt, suspension_designs::DESIGN_DELAY)?, // a Jacobi loop
        _ => None,
    };
    let road = v["road"].as_array().ok_or("road missing")?;
    let n = lin.a.nrows();
    let a_rows: Vec<usize> = (1..=4)
        .map(|i| lin.output_index(&format!("a{i}")))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let mut x = DVector::zeros(n);
    let mut scratch = DVector::zeros(n);
    let nk = k.as_ref().map_or(0, |k| k.a.nrows());
    let mut xk = DVector::zeros(nk);
    let mut f = [0.0; 4];
    let mut sensor = DVector::zeros(4);
    let mut u = DVector::zeros(8);
    let mut u_prev = DVector::zeros(8);
    let mut rows = Vec::with_capacity(road.len());
    for r in road {
        let zr: Vec<f64> = r
            .as_array()
            .ok_or("road rows must be arrays")?
            .iter()
            .map(|x| x.as_f64().unwrap_or(f64::NAN))
            .collect();
        if zr.len() != 4 {
            return Err("road rows need 4 values".into());
        }
        // Jacobi exchange: inputs from the outputs at t_k
        for i in 0..4 {
            u[i] = zr[i];
            u[4 + i] = f[i];
        }
        let mut y_in = sensor.clone();
        if let Some(m) = &aw {
            for (y, c) in y_in.iter_mut().zip(m.correction()) {
                *y -= c;
            }
        }
        // record at t_k: the mean of the outputs just before (inputs of the last step) and
        // just after the exchange (outputs with direct feedthrough jump there)
        let y = (&lin.c * &x) + (&lin.d * (&u + &u_prev)) * 0.5;
        u_prev.copy_from(&u);
        let mut row: Vec<f64> = y.iter().copied().collect();
        row.extend(sensor.iter());
        row.extend(f);
        // both step
        zoh.step(&mut x, &u, &mut scratch)
            .map_err(|e| e.to_string())?;
        let y_end = &lin.c * &x + &lin.d * &u;
        for (i, &j) in a_rows.iter().enumerate() {
            sensor[i] = y_end[j];
        }
        if let Some(k) = &k {
            let v = &k.c * &xk + &k.d * &y_in;
            xk = &k.a * &xk + &k.b * &y_in;
            for i in 0..4 {
                f[i] = if lim > 0.0 {
                    v[i].clamp(-lim, lim)
                } else {
                    v[i]
                };
            }
            if let Some(m) = aw.as_mut() {
                let vv: [f64; 4] = std::array::from_fn(|i| v[i]);
                m.advance(&vv, &f).map_err(|e| e.to_string())?;
            }
        }
        rows.push(row);
    }
    let mut names = lin.output_names.clone();
    names.extend((1..=4).map(|i| format!("sensor.a{i}")));
    names.extend((1..=4).map(|i| format!("F{i}")));
    std::fs::write(
        out,
        serde_json::json!({"names": names, "y": rows}).to_string(),
    )
    .map_err(|e| format!("{out}: {e}"))?;
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("closed-loop: {e}");
            ExitCode::FAILURE
        }
    }
}
