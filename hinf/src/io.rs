//! JSON I/O of plants and controllers (used by the `hinfsyn` binary).

use crate::error::HinfError;
use crate::ss::StateSpace;
use nalgebra::DMatrix;
use serde_json::{json, Value};

fn rows(v: Option<&Value>, name: &str) -> Result<Vec<Vec<f64>>, HinfError> {
    let Some(v) = v else {
        return Ok(vec![]);
    };
    if v.is_null() {
        return Ok(vec![]);
    }
    let arr = v
        .as_array()
        .ok_or_else(|| HinfError::Io(format!("{name} must be an array of rows")))?;
    let mut out = Vec::new();
    for (i, r) in arr.iter().enumerate() {
        let ra = r
            .as_array()
            .ok_or_else(|| HinfError::Io(format!("{name}[{i}] must be an array")))?;
        let mut row = Vec::new();
        for (j, x) in ra.iter().enumerate() {
            row.push(
                x.as_f64()
                    .ok_or_else(|| HinfError::Io(format!("{name}[{i}][{j}] is not a number")))?,
            );
        }
        out.push(row);
    }
    Ok(out)
}

fn to_mat(r: &[Vec<f64>], nr: usize, nc: usize, name: &str) -> Result<DMatrix<f64>, HinfError> {
    if r.is_empty() || r.iter().all(|x| x.is_empty()) {
        if nr == 0 || nc == 0 {
            return Ok(DMatrix::zeros(nr, nc));
        }
        if r.is_empty() {
            return Err(HinfError::Io(format!(
                "{name} is empty but must be {nr}x{nc}"
            )));
        }
    }
    if r.len() != nr || r.iter().any(|x| x.len() != nc) {
        return Err(HinfError::Io(format!(
            "{name} must be {nr}x{nc} (got {} rows)",
            r.len()
        )));
    }
    Ok(DMatrix::from_fn(nr, nc, |i, j| r[i][j]))
}

/// Parse `{"A","B","C","D", "dt"?}` (arrays of rows; empty matrices as `[]`,
/// the dimensions implied by the other matrices).
pub fn plant_from_json(v: &Value) -> Result<StateSpace, HinfError> {
    let a = rows(v.get("A"), "A")?;
    let b = rows(v.get("B"), "B")?;
    let c = rows(v.get("C"), "C")?;
    let d = rows(v.get("D"), "D")?;
    let n = a.len();
    let m = if !d.is_empty() {
        d[0].len()
    } else if !b.is_empty() {
        b[0].len()
    } else {
        0
    };
    let p = if !d.is_empty() { d.len() } else { c.len() };
    let dt = match v.get("dt") {
        None | Some(Value::Null) => None,
        Some(x) => Some(
            x.as_f64()
                .ok_or_else(|| HinfError::Io("dt must be a number".into()))?,
        ),
    };
    let dt = match dt {
        Some(0.0) => None,
        o => o,
    };
    StateSpace::new(
        to_mat(&a, n, n, "A")?,
        to_mat(&b, n, m, "B")?,
        to_mat(&c, p, n, "C")?,
        to_mat(&d, p, m, "D")?,
        dt,
    )
}

/// Matrix as array of rows.
pub fn mat_to_json(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect()))
            .collect(),
    )
}

/// System as `{"A","B","C","D","dt"?}`.
pub fn ss_to_json(s: &StateSpace) -> Value {
    let mut v = json!({
        "A": mat_to_json(&s.a),
        "B": mat_to_json(&s.b),
        "C": mat_to_json(&s.c),
        "D": mat_to_json(&s.d),
    });
    if let Some(t) = s.dt {
        v["dt"] = json!(t);
    }
    v
}
