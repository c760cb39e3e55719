//! JSON I/O of plants and controllers (used by the `hinfsyn` binary).

use crate::error::HinfError;
use crate::ss::StateSpace;
use nalgebra::DMatrix;
use serde::Deserialize;
use serde_json::{json, Value};

/// The rows of matrix field `name` of `v` (serde: an array of arrays of numbers); a missing
/// field or `null` is an empty matrix.
fn rows(v: &Value, name: &str) -> Result<Vec<Vec<f64>>, HinfError> {
    match v.get(name) {
        None | Some(Value::Null) => Ok(Vec::new()),
        Some(x) => Vec::<Vec<f64>>::deserialize(x)
            .map_err(|e| HinfError::Io(format!("{name} must be an array of rows of numbers: {e}"))),
    }
}

/// `r` as an `nr` × `nc` matrix; an empty `r` is accepted for a matrix with no entries.
fn to_mat(r: &[Vec<f64>], nr: usize, nc: usize, name: &str) -> Result<DMatrix<f64>, HinfError> {
    if r.iter().all(|x| x.is_empty()) && (nr == 0 || nc == 0) {
        return Ok(DMatrix::zeros(nr, nc));
    }
    if r.len() != nr {
        return Err(HinfError::Io(format!(
            "{name} must be {nr}x{nc}, got {} rows",
            r.len()
        )));
    }
    if let Some((i, x)) = r.iter().enumerate().find(|(_, x)| x.len() != nc) {
        return Err(HinfError::Io(format!(
            "{name} must be {nr}x{nc}, row {i} has {} entries",
            x.len()
        )));
    }
    Ok(DMatrix::from_fn(nr, nc, |i, j| r[i][j]))
}

/// Matrix field `name` of the JSON object `v` (an array of rows, as written by
/// [`mat_to_json`]), checked to be `nr` × `nc`.
pub fn matrix_from_json(
    v: &Value,
    name: &str,
    nr: usize,
    nc: usize,
) -> Result<DMatrix<f64>, HinfError> {
    to_mat(&rows(v, name)?, nr, nc, name)
}

/// A state-space system as it is written in JSON (`{"A","B","C","D","dt"?}`, arrays of rows),
/// for typed deserialization inside a larger document (`serde_json::from_str` of a struct
/// holding it is several times faster than going through a [`Value`] tree). Convert it with
/// [`StateSpaceJson::into_state_space`].
#[derive(Debug, Clone, Default, Deserialize)]
pub struct StateSpaceJson {
    #[serde(rename = "A", default)]
    a: Option<Vec<Vec<f64>>>,
    #[serde(rename = "B", default)]
    b: Option<Vec<Vec<f64>>>,
    #[serde(rename = "C", default)]
    c: Option<Vec<Vec<f64>>>,
    #[serde(rename = "D", default)]
    d: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    dt: Option<f64>,
}

impl StateSpaceJson {
    /// The system: empty matrices as `[]` (or absent), the dimensions implied by the other
    /// matrices; `dt` 0 or absent: continuous time. The dimensions and the entries are checked
    /// by [`StateSpace::new`].
    pub fn into_state_space(self) -> Result<StateSpace, HinfError> {
        let [a, b, c, d] = [self.a, self.b, self.c, self.d].map(Option::unwrap_or_default);
        let n = a.len();
        let m = d.first().or(b.first()).map_or(0, Vec::len);
        let p = if !d.is_empty() { d.len() } else { c.len() };
        let dt = match self.dt {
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
}

/// Parse `{"A","B","C","D", "dt"?}` (arrays of rows, as written by [`ss_to_json`]; empty
/// matrices as `[]`, the dimensions implied by the other matrices; `dt` 0 or absent:
/// continuous time). The dimensions and the entries are checked by [`StateSpace::new`].
pub fn plant_from_json(v: &Value) -> Result<StateSpace, HinfError> {
    if !v.is_object() {
        return Err(HinfError::Io(
            "a state-space system must be a JSON object with the matrices A, B, C, D".into(),
        ));
    }
    let dt = match v.get("dt") {
        None | Some(Value::Null) => None,
        Some(x) => Some(
            x.as_f64()
                .ok_or_else(|| HinfError::Io("dt must be a number".into()))?,
        ),
    };
    StateSpaceJson {
        a: Some(rows(v, "A")?),
        b: Some(rows(v, "B")?),
        c: Some(rows(v, "C")?),
        d: Some(rows(v, "D")?),
        dt,
    }
    .into_state_space()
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

#[cfg(test)]
mod tests {
    use super::*;

    fn sys() -> StateSpace {
        StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[0.5, 0.1, -0.2, 0.25]),
            DMatrix::from_row_slice(2, 1, &[1.0, 0.0]),
            DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
            DMatrix::from_row_slice(3, 1, &[0.0, 1e-300, -7.5]),
            Some(1e-3),
        )
        .unwrap()
    }

    #[test]
    fn state_space_round_trips_through_json_text() {
        let s = sys();
        let text = ss_to_json(&s).to_string();
        let back = plant_from_json(&serde_json::from_str(&text).unwrap()).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn empty_matrices_take_the_implied_dimensions() {
        let v = json!({"A": [], "B": [], "C": [], "D": [[1.0, 2.0]]});
        let s = plant_from_json(&v).unwrap();
        assert_eq!(
            (s.a.shape(), s.b.shape(), s.c.shape()),
            ((0, 0), (0, 2), (1, 0))
        );
        assert_eq!(s.dt, None);
    }

    fn io_error(v: Value) -> String {
        match plant_from_json(&v) {
            Err(HinfError::Io(m)) => m,
            other => panic!("expected an Io error, got {other:?}"),
        }
    }

    #[test]
    fn errors_name_the_field_and_the_shape() {
        let mut v = ss_to_json(&sys());
        v["B"] = json!([[1.0], "x"]);
        let m = io_error(v.clone());
        assert!(
            m.starts_with("B must be an array of rows of numbers"),
            "{m}"
        );
        v["B"] = json!([[1.0], [2.0, 3.0]]);
        assert_eq!(io_error(v.clone()), "B must be 2x1, row 1 has 2 entries");
        v["B"] = json!([[1.0]]);
        assert_eq!(io_error(v.clone()), "B must be 2x1, got 1 rows");
        v["B"] = json!([[1.0], [0.0]]);
        v["dt"] = json!("fast");
        assert_eq!(io_error(v), "dt must be a number");
        assert!(io_error(json!([1, 2])).contains("JSON object"));
        let a = matrix_from_json(&json!({"K": [[1.0, 2.0]]}), "K", 1, 2).unwrap();
        assert_eq!(a, DMatrix::from_row_slice(1, 2, &[1.0, 2.0]));
        assert!(matrix_from_json(&json!({"K": [[1.0, 2.0]]}), "K", 2, 1).is_err());
    }
}
