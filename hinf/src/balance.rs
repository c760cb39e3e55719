//! State-space balancing by diagonal similarity (SLICOT TB01ID style).

use crate::decomp::{balance_leading, BalanceNorm};
use crate::error::HinfError;
use crate::ss::StateSpace;
use nalgebra::DMatrix;

/// Balance the state coordinates of a system.
///
/// # Purpose
/// Reduces the 1-norm of the system matrix `S = [A B; C 0]` by a diagonal state
/// similarity `x = D x̃` with D = diag(2^k): `Ã = D⁻¹AD`, `B̃ = D⁻¹B`, `C̃ = CD`.
/// The transfer function is unchanged. Powers of 2 make the scaling exact in floating
/// point.
///
/// # Returns
/// `Ok((balanced system, d))` where `d` is the diagonal of D; undo with `x = D x̃`.
///
/// # Method
/// [`balance_leading`] on S with k = n and the 1-norm: for each state i the off-diagonal
/// column norm `c = Σ|A(:,i)| + Σ|C(:,i)|` and row norm `r = Σ|A(i,:)| + Σ|B(i,:)|` are
/// balanced by a power of 2; sweeps repeat until no scaling reduces `c + r` by more than
/// 5 % (at most 100 sweeps).
///
/// # References
/// SLICOT TB01ID; B. N. Parlett, C. Reinsch, Numer. Math. 13 (1969) 293–304.
pub fn balance_states(sys: &StateSpace) -> Result<(StateSpace, Vec<f64>), HinfError> {
    sys.validate()?;
    let n = sys.nstates();
    let (p, m) = (sys.noutputs(), sys.ninputs());
    // S = [A B; C 0]; only the n state rows/columns are scaled
    let mut s = DMatrix::<f64>::zeros(n + p, n + m);
    s.view_mut((0, 0), (n, n)).copy_from(&sys.a);
    s.view_mut((0, n), (n, m)).copy_from(&sys.b);
    s.view_mut((n, 0), (p, n)).copy_from(&sys.c);
    let d = balance_leading(&mut s, n, BalanceNorm::One);
    Ok((
        StateSpace {
            a: s.view((0, 0), (n, n)).into_owned(),
            b: s.view((0, n), (n, m)).into_owned(),
            c: s.view((n, 0), (p, n)).into_owned(),
            d: sys.d.clone(),
            dt: sys.dt,
        },
        d,
    ))
}

/// Undo a state balancing: returns the system in the original coordinates given the
/// balanced system and the scaling `d` from [`balance_states`].
pub fn unbalance_states(sys: &StateSpace, d: &[f64]) -> StateSpace {
    let dm = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(d));
    let di = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        d.len(),
        d.iter().map(|x| 1.0 / x),
    ));
    // x̃ = D^{-1} x: A = D Ã D^{-1}
    sys.similarity(&di, &dm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::C64;

    #[test]
    fn balancing_preserves_transfer_function() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 1e6, 0.0, 1e-6, -2.0, 1e4, 0.0, 1e-4, -3.0]);
        let b = DMatrix::from_row_slice(3, 1, &[1e3, 1.0, 1e-3]);
        let c = DMatrix::from_row_slice(1, 3, &[1e-3, 1.0, 1e3]);
        let s = StateSpace::new(a, b, c, DMatrix::zeros(1, 1), None).unwrap();
        let (sb, d) = balance_states(&s).unwrap();
        let n0 = s.a.abs().sum();
        let n1 = sb.a.abs().sum();
        assert!(n1 < n0 * 1e-2, "{n0} -> {n1}");
        let x = C64::new(0.3, 1.1);
        let g0 = s.eval(x).unwrap();
        let g1 = sb.eval(x).unwrap();
        assert!((g0[(0, 0)] - g1[(0, 0)]).norm() < 1e-10 * g0[(0, 0)].norm());
        let su = unbalance_states(&sb, &d);
        assert!((su.a - s.a).norm() < 1e-9);
    }
}
