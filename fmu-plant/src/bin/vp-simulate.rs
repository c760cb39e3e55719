//! `vp-simulate IN.json OUT.json`: the reference response of the plant library (crate
//! `vehicle-model`, no FMI code) for inputs held over uniform steps, so that tests can check
//! an importer's step-by-step run of `VehiclePassenger.fmu` against it.
//!
//! IN.json: `{"dt": 0.001, "u": [[zr1, zr2, zr3, zr4, F1, F2, F3, F4], ...],
//! "occupied": [true, true, false, false]}` (occupied optional). OUT.json:
//! `{"names": [...], "y": [[...], ...]}` where row k holds every output after step k
//! (state after the step, inputs of the step), and `sensor.a1..4` last.

use fmu_plant::model::{PlantParams, ZohDiscretization};
use nalgebra::DVector;
use std::process::ExitCode;

fn run(args: &[String]) -> Result<(), String> {
    let [inp, out] = args else {
        return Err("usage: vp-simulate IN.json OUT.json".into());
    };
    let text = std::fs::read_to_string(inp).map_err(|e| format!("{inp}: {e}"))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{inp}: {e}"))?;
    let dt = v["dt"].as_f64().ok_or("dt missing")?;
    let rows = v["u"].as_array().ok_or("u missing")?;
    let mut p = PlantParams::default();
    if let Some(occ) = v["occupied"].as_array() {
        for (k, o) in occ.iter().enumerate().take(4) {
            p.seats[k].occupied = o.as_bool().ok_or("occupied must be booleans")?;
        }
    }
    let lin = p.build().map_err(|e| e.to_string())?;
    let zoh = ZohDiscretization::new(&lin.a, &lin.b, dt).map_err(|e| e.to_string())?;
    let n = lin.a.nrows();
    let mut x = DVector::zeros(n);
    let mut scratch = DVector::zeros(n);
    let a_rows: Vec<usize> = (1..=4)
        .map(|i| lin.output_index(&format!("a{i}")))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let mut ys = Vec::with_capacity(rows.len());
    for r in rows {
        let u: Vec<f64> = r
            .as_array()
            .ok_or("u rows must be arrays")?
            .iter()
            .map(|x| x.as_f64().unwrap_or(f64::NAN))
            .collect();
        if u.len() != 8 {
            return Err("each u row needs 8 values".into());
        }
        let u = DVector::from_vec(u);
        zoh.step(&mut x, &u, &mut scratch)
            .map_err(|e| e.to_string())?;
        let y = &lin.c * &x + &lin.d * &u;
        let mut row: Vec<f64> = y.iter().copied().collect();
        row.extend(a_rows.iter().map(|&j| y[j]));
        ys.push(row);
    }
    let mut names = lin.output_names.clone();
    names.extend((1..=4).map(|i| format!("sensor.a{i}")));
    let j = serde_json::json!({"names": names, "y": ys});
    std::fs::write(out, j.to_string()).map_err(|e| format!("{out}: {e}"))?;
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("vp-simulate: {e}");
            ExitCode::FAILURE
        }
    }
}
