//! Small transfer-function helpers for the weights.

use hinf::{HinfError, StateSpace};
use nalgebra::DMatrix;

/// Observable-canonical realization of the proper SISO transfer function `num(s)/den(s)`
/// (coefficients in descending powers, `den` monic after normalization, `deg num ≤ deg den`).
///
/// Method: polynomial division `num/den = d + r(s)/den(s)`, then the observable canonical
/// form of the strictly proper remainder (Kailath, *Linear Systems*, 1980, §2.1).
pub fn tf2ss(num: &[f64], den: &[f64]) -> Result<StateSpace, HinfError> {
    let lead = *den
        .first()
        .ok_or_else(|| HinfError::InvalidArgument("empty denominator".into()))?;
    if lead == 0.0 || num.len() > den.len() {
        return Err(HinfError::InvalidArgument(
            "improper or invalid transfer function".into(),
        ));
    }
    let n = den.len() - 1;
    let den: Vec<f64> = den.iter().map(|c| c / lead).collect();
    let mut nm = vec![0.0; den.len() - num.len()];
    nm.extend(num.iter().map(|c| c / lead));
    let d = nm[0];
    // remainder r = nm - d*den (degree < n), coefficients r[1..=n]
    let r: Vec<f64> = (1..=n).map(|i| nm[i] - d * den[i]).collect();
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 1);
    let mut c = DMatrix::zeros(1, n);
    for i in 0..n {
        a[(i, 0)] = -den[i + 1];
        if i + 1 < n {
            a[(i, i + 1)] = 1.0;
        }
        b[(i, 0)] = r[i];
    }
    if n > 0 {
        c[(0, 0)] = 1.0;
    }
    StateSpace::new(a, b, c, DMatrix::from_element(1, 1, d), None)
}

/// Block-diagonal append of many systems (inputs and outputs stacked in order).
pub fn append_all(parts: &[StateSpace]) -> Result<StateSpace, HinfError> {
    let mut it = parts.iter();
    let first = it
        .next()
        .ok_or_else(|| HinfError::InvalidArgument("nothing to append".into()))?
        .clone();
    it.try_fold(first, |acc, p| acc.append(p))
}
