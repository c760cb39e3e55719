//! Lyapunov equations and stationary covariances.

use crate::decomp::{balance, complex_schur};
use crate::error::HinfError;
use crate::linalg::{self, from_faer, inv, norm1_c, normf, to_faer, C64, EPS};
use crate::schur::{
    lyapunov_quasi_triangular, real_schur, real_schur_blocks, schur_eigenvalues,
    stein_quasi_triangular, RealSchur,
};
use crate::ss::StateSpace;
use nalgebra::DMatrix;

/// Continuous Lyapunov equation `A X + X A' + Q = 0`.
///
/// # Arguments
/// * `a` – n x n state matrix.
/// * `q` – n x n right-hand side (symmetric in the usual use; not required).
///
/// # Method
/// Bartels–Stewart on the real Schur form of the balanced matrix `Â = D⁻¹ A D` ([`balance`],
/// D of powers of 2): `Âᵀ = Z T Zᵀ` ([`real_schur_blocks`]), `Tᵀ Y + Y T = −Zᵀ Q̂ Z` with
/// `Q̂ = D⁻¹ Q D⁻¹` by block back substitution over the 1×1/2×2 blocks
/// ([`lyapunov_quasi_triangular`]), `X = D Z Y Zᵀ D`, one step of iterative refinement when
/// the residual exceeds 1e-14·(2‖Â‖_F‖X̂‖_F + ‖Q̂‖_F). A need not be Hurwitz, only
/// `λ_i + λ_j ≠ 0`. On a 190-state continuous suspension loop the stationary statistics take
/// 16 ms this way against 55 ms with the sign iteration below (`cargo run --release -p
/// suspension-designs --example eval_parts`, 2-vCPU AMD EPYC VM at 2.25 GHz).
/// If that fails: for a Hurwitz A the matrix-sign-function (Newton) iteration of Roberts
/// (1971) with determinantal scaling, `A_{k+1} = (c A_k + (c A_k)^{-1})/2`,
/// `Q_{k+1} = (c Q_k + A_k^{-1} Q_k A_k^{-T} / c)/2`, so that `A_k → −I` and
/// `X = Q_∞ / 2`, with one refinement step; otherwise Bartels–Stewart on the unbalanced real
/// Schur form, then on the complex Schur form ([`lyap_schur`]); for n ≤ 40 the Kronecker
/// form `(I ⊗ A + A ⊗ I) vec X = −vec Q` is the last fallback.
///
/// # References
/// J. D. Roberts, "Linear model reduction and solution of the algebraic Riccati
/// equation by use of the sign function", Int. J. Control 32 (1980) (TR 1971);
/// R. H. Bartels, G. W. Stewart, "Solution of the matrix equation AX + XB = C",
/// Comm. ACM 15 (1972) 820–826;
/// P. Benner, E. S. Quintana-Ortí, "Solving stable generalized Lyapunov equations
/// with the matrix sign function", Numer. Algorithms 20 (1999).
///
/// # Errors
/// [`HinfError::Dimension`] for non-square input, [`HinfError::Singular`] if
/// λi + λj = 0 for some eigenvalues (no unique solution), [`HinfError::NoConvergence`].
pub fn lyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let n = a.nrows();
    if a.ncols() != n || q.shape() != (n, n) {
        return Err(HinfError::Dimension("lyap: A and Q must be n x n".into()));
    }
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    if let Ok(x) = BalancedSchur::new(a, "lyap").and_then(|s| s.solve(q, Equation::Lyapunov)) {
        return Ok(x);
    }
    // The sign iteration converges to −I exactly when A is Hurwitz and needs no eigenvalues;
    // a non-Hurwitz A takes the unbalanced real, then the complex Schur form.
    let hurwitz_x = match lyap_sign_hurwitz(a, q) {
        Ok(Some(x)) => Some(x),
        _ => None,
    };
    let Some(x) = hurwitz_x else {
        return match lyap_bartels_stewart(a, q).or_else(|_| lyap_schur(a, q)) {
            Ok(x) => Ok(x),
            Err(e) if n <= 40 => lyap_kron(a, q).map_err(|_| e),
            Err(e) => Err(e),
        };
    };
    // one refinement step: A E + E A' + R = 0 with R the residual
    let r = a * &x + &x * a.transpose() + q;
    let scale = 2.0 * normf(a) * normf(&x) + normf(q);
    if normf(&r) > 1e-14 * scale {
        let e = lyap_sign(a, &r)?;
        return Ok(x + e);
    }
    Ok(x)
}

/// The sign-function solution if the iteration shows A to be Hurwitz (sign(A) = −I).
fn lyap_sign_hurwitz(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<Option<DMatrix<f64>>, HinfError> {
    let (x, s) = lyap_sign_full(a, q)?;
    let n = a.nrows();
    let dev = normf(&(s + DMatrix::<f64>::identity(n, n)));
    Ok((dev < 1e-8 * (n as f64).sqrt()).then_some(x))
}

fn lyap_sign(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    lyap_sign_full(a, q).map(|(x, _)| x)
}

/// Sign iteration for A X + X A' + Q = 0; returns X and the converged sign iterate.
fn lyap_sign_full(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), HinfError> {
    let n = a.nrows();
    let mut ak = a.clone();
    let mut qk = q.clone();
    let id = DMatrix::<f64>::identity(n, n);
    for it in 0..100 {
        let ai = inv(&ak, "A_k in Lyapunov sign iteration")?;
        // determinantal scaling for the first iterations
        let c = if it < 8 {
            let lu = ak.clone().lu();
            let logdet: f64 = lu.u().diagonal().iter().map(|x| x.abs().ln()).sum();
            (-logdet / n as f64).exp()
        } else {
            1.0
        };
        let c = if c.is_finite() && c > 0.0 { c } else { 1.0 };
        let an = (&ak * c + &ai * (1.0 / c)) * 0.5;
        qk = (&qk * c + &ai * &qk * ai.transpose() * (1.0 / c)) * 0.5;
        let diff = normf(&(&an - &ak));
        ak = an;
        if normf(&(&ak + &id)) < 1e-13 * (n as f64).sqrt() || diff < 1e-14 * normf(&ak) {
            let x = &qk * 0.5;
            return Ok((x, ak));
        }
    }
    Err(HinfError::NoConvergence("Lyapunov sign iteration".into()))
}

/// Bartels–Stewart on the real Schur form: `A' = Z T Zᵀ` ([`real_schur`]), then
/// `Tᵀ Y + Y T = −Zᵀ Q Z` by block back substitution over the 1×1 / 2×2 diagonal blocks
/// ([`lyapunov_quasi_triangular`]), `X = Z Y Zᵀ` (A X + X A' = Z(TᵀY + YT)Zᵀ).
fn lyap_bartels_stewart(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let s = real_schur(&a.transpose())?;
    let mut c = -(s.z.transpose() * q * &s.z);
    lyapunov_quasi_triangular(&s.t, &mut c)?;
    Ok(&s.z * c * s.z.transpose())
}

fn lyap_kron(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let n = a.nrows();
    let nn = n * n;
    // vec(A X + X A') = (I ⊗ A + A ⊗ I) vec X  (column-major vec)
    let mut k = DMatrix::<f64>::zeros(nn, nn);
    for j in 0..n {
        for i in 0..n {
            let row = i + j * n;
            for l in 0..n {
                // (A X)_{ij} = sum_l A_il X_lj
                k[(row, l + j * n)] += a[(i, l)];
                // (X A')_{ij} = sum_l X_il A_jl
                k[(row, i + l * n)] += a[(j, l)];
            }
        }
    }
    let rhs = DMatrix::from_fn(nn, 1, |r, _| -q[(r % n, r / n)]);
    let sol = linalg::solve(&k, &rhs, "Lyapunov operator (eigenvalues with λi + λj = 0)")?;
    Ok(DMatrix::from_fn(n, n, |i, j| sol[(i + j * n, 0)]))
}

/// Continuous Lyapunov equation `A X + X A' + Q = 0` by Bartels–Stewart on the complex
/// Schur form (same convention as [`lyap`]).
///
/// # Purpose
/// Lyapunov solver on the complex Schur form of [`complex_schur`]; A need not be
/// Hurwitz, only `λ_i + λ̄_j ≠ 0` for all eigenvalue pairs.
///
/// # Method
/// `A' = V U Vᴴ` ([`complex_schur`]); `Uᴴ Z + Z U = −Vᴴ Q V` is solved column by column
/// (forward substitution with the lower-triangular Uᴴ), `X = Re(V Z Vᴴ)`, symmetrised if
/// Q is symmetric.
///
/// # Errors
/// [`HinfError::Dimension`], [`HinfError::Singular`] if `|λ_i + λ̄_j| ≤ eps‖A‖₁`,
/// errors of [`complex_schur`].
pub fn lyap_schur(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let n = a.nrows();
    if a.ncols() != n || q.shape() != (n, n) {
        return Err(HinfError::Dimension(
            "lyap_schur: A and Q must be n x n".into(),
        ));
    }
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    // A X + X A' = (A')' X + X (A') : the form solved by lyap_from_schur with S = A'
    let (u, v) = complex_schur(&a.transpose())?;
    let sym = (q - q.transpose()).norm() <= 1e-14 * q.norm();
    lyap_from_schur_general(&u, &v, q, sym)
}

fn lyap_from_schur_general(
    u: &DMatrix<C64>,
    v: &DMatrix<C64>,
    f: &DMatrix<f64>,
    symmetrize: bool,
) -> Result<DMatrix<f64>, HinfError> {
    let n = u.nrows();
    let fc = f.map(|x| C64::new(-x, 0.0));
    let c = v.adjoint() * fc * v;
    let mut z = DMatrix::<C64>::zeros(n, n);
    let scale = norm1_c(u).max(f64::MIN_POSITIVE);
    let mut rhs = vec![C64::new(0.0, 0.0); n];
    for j in 0..n {
        // (Uᴴ + u_jj I) z_j = c_j − Σ_{k<j} z_k u_kj
        for i in 0..n {
            rhs[i] = c[(i, j)];
        }
        for k in 0..j {
            let ukj = u[(k, j)];
            if ukj != C64::new(0.0, 0.0) {
                for i in 0..n {
                    rhs[i] -= z[(i, k)] * ukj;
                }
            }
        }
        let ujj = u[(j, j)];
        for i in 0..n {
            let mut s = rhs[i];
            for l in 0..i {
                s -= u[(l, i)].conj() * z[(l, j)];
            }
            let den = u[(i, i)].conj() + ujj;
            if den.norm() <= EPS * scale {
                return Err(HinfError::Singular(format!(
                    "Lyapunov operator singular: λ_i + λ_j ≈ 0 ({:.3e})",
                    den.norm()
                )));
            }
            z[(i, j)] = s / den;
        }
    }
    let d = v * z * v.adjoint();
    let dr = d.map(|x| x.re);
    if symmetrize {
        Ok((&dr + dr.transpose()) * 0.5)
    } else {
        Ok(dr)
    }
}

/// Discrete Lyapunov (Stein) equation `A X A' − X + Q = 0`.
///
/// # Method
/// Bartels–Stewart on the real Schur form of A with one refinement step ([`SteinSchur`]);
/// A need not be stable, only `λ_i λ_j ≠ 1` for all eigenvalue pairs (the solution is a
/// stationary covariance only when ρ(A) < 1). If the Schur form cannot be computed
/// (QR iteration without convergence) and ρ(A) < 1: the squared Smith iteration
/// (doubling), `X_{k+1} = X_k + A_k X_k A_k'`, `A_{k+1} = A_k²`, which converges
/// quadratically (≈ log2(1/(1−ρ)) + 6 steps), followed by a refinement step; for n ≤ 40
/// the Kronecker form `(A ⊗ A − I) vec X = −vec Q` is the last fallback. On the sampled
/// suspension loops (199 states, ρ = 0.9996) the Schur method takes 19 ms (10.6 ms for the
/// Schur form, 8.2 ms for the solve) against 44 ms for the doubling iteration
/// ([`dlyap_doubling`]), and the two agree to 4e-10 relative (`cargo run --release -p
/// suspension-designs --example eval_parts`, 2-vCPU AMD EPYC 2.25 GHz).
///
/// # References
/// A. Y. Barraud, IEEE TAC 22 (1977) 883–885; R. A. Smith, "Matrix equation XA + BX = C",
/// SIAM J. Appl. Math. 16 (1968).
///
/// # Errors
/// [`HinfError::Dimension`], [`HinfError::InvalidArgument`] for non-finite input,
/// [`HinfError::Singular`] if λi λj ≈ 1, [`HinfError::Unstable`] if the Schur form fails,
/// ρ(A) ≥ 1 and n > 40, [`HinfError::NoConvergence`].
pub fn dlyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let n = a.nrows();
    if a.ncols() != n || q.shape() != (n, n) {
        return Err(HinfError::Dimension("dlyap: A and Q must be n x n".into()));
    }
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    if a.iter().chain(q.iter()).any(|x| !x.is_finite()) {
        return Err(HinfError::InvalidArgument(
            "dlyap: A or Q has non-finite entries".into(),
        ));
    }
    match SteinSchur::new(a) {
        Ok(s) => return s.solve(q),
        Err(HinfError::NoConvergence(_)) => {}
        Err(e) => return Err(e),
    }
    match dlyap_doubling(a, q) {
        Ok(x) => Ok(x),
        Err(_) if n <= 40 => dlyap_kron(a, q),
        Err(_) => Err(HinfError::Unstable(
            "dlyap: no Schur form, the doubling iteration does not converge (spectral radius >= 1?) and n > 40"
                .into(),
        )),
    }
}

/// The Stein equation `A X Aᵀ − X + Q = 0` for a Schur-stable A (ρ(A) < 1) by the squared
/// Smith iteration (doubling), `X_{k+1} = X_k + A_k X_k A_kᵀ`, `A_{k+1} = A_k²`, which
/// converges quadratically in about log2(1/(1−ρ)) + 6 steps of three matrix products,
/// followed by one refinement step on the residual. [`dlyap`] falls back to it when the
/// Schur form cannot be computed; it needs no eigenvalues.
///
/// # References
/// R. A. Smith, "Matrix equation XA + BX = C", SIAM J. Appl. Math. 16 (1968).
///
/// # Errors
/// [`HinfError::Dimension`]; [`HinfError::NoConvergence`] if the iteration does not
/// converge in 200 steps or diverges (ρ(A) ≥ 1).
pub fn dlyap_doubling(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let n = a.nrows();
    if a.ncols() != n || q.shape() != (n, n) {
        return Err(HinfError::Dimension(
            "dlyap_doubling: A and Q must be n x n".into(),
        ));
    }
    let x = dlyap_smith(a, q)?;
    let r = a * &x * a.transpose() - &x + q;
    if normf(&r) > 1e-14 * (normf(&x) + normf(q)) {
        let e = dlyap_smith(a, &r)?;
        return Ok(x + e);
    }
    Ok(x)
}

/// Squared Smith iteration `X ← X + A_k X A_kᵀ`, `A_k ← A_k²` in faer's products (twice as
/// fast as nalgebra's at the 100–200 states of the sampled loops; README, "Building blocks").
fn dlyap_smith(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let mut ak = to_faer(a);
    let mut x = to_faer(q);
    let finite = |m: &faer::Mat<f64>| {
        (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m.read(i, j).is_finite()))
    };
    for _ in 0..200 {
        let inc = &ak * &x * ak.transpose();
        x = &x + &inc;
        ak = &ak * &ak;
        let nak = ak.norm_l2();
        if inc.norm_l2() <= EPS * x.norm_l2() && nak < 1.0 {
            return Ok(from_faer(x.as_ref()));
        }
        if !finite(&x) || nak.is_nan() || nak > 1e150 {
            break;
        }
    }
    Err(HinfError::NoConvergence("Smith iteration for dlyap".into()))
}

/// The Stein equation `A X Aᵀ − X + Q = 0` on one real Schur form of A, which also gives
/// A's eigenvalues: one factorization serves a stability test and any number of right-hand
/// sides.
///
/// # Method
/// Bartels–Stewart for the discrete equation (Barraud 1977, Kitagawa 1977) on the balanced
/// matrix `Â = D⁻¹ A D` ([`balance`], D of powers of 2): `Âᵀ = Z T Zᵀ` ([`real_schur_blocks`]:
/// the Schur forms of the diagonal blocks of Â's block triangular form, when it has one),
/// `Tᵀ Y T − Y = −Zᵀ Q̂ Z` with `Q̂ = D⁻¹ Q D⁻¹` by block forward substitution
/// ([`stein_quasi_triangular`]), `X̂ = Z Y Zᵀ`, `X = D X̂ D`; one step of iterative
/// refinement on the residual `R = Â X̂ Âᵀ − X̂ + Q̂` with the same factorization when
/// ‖R‖_F exceeds 1e-14·(‖X̂‖_F + ‖Q̂‖_F). On the sampled suspension loops (entries of A
/// from 1e-4 to 7e5) balancing takes the error of one solve from 7e-8 to 4e-10 relative to
/// the refined solution. Cost about 25n³ flops for the Schur form (once) and 14n³ per
/// solve (four products for the transformations, two for the residual, 2n³ for the
/// quasi-triangular equation, 1.5n³ for a symmetric Q), independent of the spectral radius
/// (the doubling iteration, [`dlyap_doubling`], needs about log2(1/(1−ρ)) steps of three
/// products each); 10n³ for an output covariance ([`SteinSchur::output_covariance`]).
///
/// # References
/// A. Y. Barraud, IEEE TAC 22 (1977) 883–885; G. Kitagawa, Int. J. Control 25 (1977)
/// 745–753; SLICOT SB03MD (DICO = 'D').
#[derive(Debug, Clone)]
pub struct SteinSchur(BalancedSchur);

impl SteinSchur {
    /// Balances and factorizes A.
    ///
    /// # Errors
    /// [`HinfError::Dimension`] for a non-square A, the errors of [`real_schur_blocks`] (non-finite
    /// entries, no convergence).
    pub fn new(a: &DMatrix<f64>) -> Result<Self, HinfError> {
        BalancedSchur::new(a, "SteinSchur").map(SteinSchur)
    }

    /// The eigenvalues of A (from the Schur form, in its diagonal order).
    pub fn eigenvalues(&self) -> Vec<C64> {
        schur_eigenvalues(&self.0.schur.t)
    }

    /// The spectral radius of A.
    pub fn spectral_radius(&self) -> f64 {
        self.eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// Solves `A X Aᵀ − X + Q = 0` (symmetrized when Q is symmetric).
    ///
    /// # Errors
    /// [`HinfError::Dimension`] if Q is not n×n, [`HinfError::InvalidArgument`] for
    /// non-finite Q, [`HinfError::Singular`] if `λ_i λ_j ≈ 1` for some eigenvalues of A (no
    /// unique solution).
    pub fn solve(&self, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
        self.0.solve(q, Equation::Stein)
    }

    /// `C X Cᵀ` for the solution X of `A X Aᵀ − X + Q = 0` (symmetrized when Q is
    /// symmetric): the output covariance of `x_{k+1} = A x_k + w_k`, `y_k = C x_k` with
    /// `E[w wᵀ] = Q`, without forming X: `C X Cᵀ = P Y Pᵀ` with `P = C D Z` (4pn² flops
    /// for p rows of C, against 4n³ for `X = Z Y Zᵀ`). The residual checked is that of the
    /// quasi-triangular equation (two products, as for the balanced equation's in
    /// [`Self::solve`]); when it exceeds 1e-14 times its terms, the product is taken from the
    /// refined [`Self::solve`]. On the 199-state Passenger loop at 1 ms (18 outputs) it
    /// agrees with `C X Cᵀ` to 1e-17 relative (`cargo run --release -p suspension-designs
    /// --example eval_parts`, 2-vCPU AMD EPYC VM).
    ///
    /// # Errors
    /// Those of [`Self::solve`]; [`HinfError::Dimension`] if C does not have n columns.
    pub fn output_covariance(
        &self,
        q: &DMatrix<f64>,
        c: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>, HinfError> {
        self.0.output_covariance(q, c, Equation::Stein)
    }
}

/// The two equations solved on a [`BalancedSchur`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Equation {
    /// `A X + X Aᵀ + Q = 0`.
    Lyapunov,
    /// `A X Aᵀ − X + Q = 0`.
    Stein,
}

/// The balanced matrix `Â = D⁻¹ A D` ([`balance`], D of powers of 2) and the real Schur
/// form `Âᵀ = Z T Zᵀ` on which [`lyap`] and [`SteinSchur`] solve their equations.
#[derive(Debug, Clone)]
struct BalancedSchur {
    ab: DMatrix<f64>,
    d: Vec<f64>,
    schur: RealSchur,
}

impl BalancedSchur {
    fn new(a: &DMatrix<f64>, who: &str) -> Result<Self, HinfError> {
        if a.nrows() != a.ncols() {
            return Err(HinfError::Dimension(format!(
                "{who}: A is {} x {}, must be square",
                a.nrows(),
                a.ncols()
            )));
        }
        if a.iter().any(|x| !x.is_finite()) {
            return Err(HinfError::InvalidArgument(format!(
                "{who}: A has non-finite entries"
            )));
        }
        let (ab, d) = balance(a);
        let schur = real_schur_blocks(&ab.transpose())?;
        Ok(BalancedSchur { ab, d, schur })
    }

    /// `X̂ = Z Y Zᵀ` with Y from the quasi-triangular equation of `eq` with right-hand side
    /// `−Zᵀ Q̂ Z`: the balanced equation in Â, X̂, Q̂.
    fn solve_once(
        &self,
        q: &DMatrix<f64>,
        eq: Equation,
        sym: bool,
    ) -> Result<DMatrix<f64>, HinfError> {
        let z = to_faer(&self.schur.z);
        let y = to_faer(&self.quasi_triangular_solution(q, eq, sym)?.0);
        let x = &z * &y * z.transpose();
        Ok(from_faer(x.as_ref()))
    }

    /// Y of the quasi-triangular equation of `eq` with right-hand side `C = −Zᵀ Q̂ Z`
    /// (made exactly symmetric when `sym`, so that the Stein kernel solves half of it), and C.
    fn quasi_triangular_solution(
        &self,
        q: &DMatrix<f64>,
        eq: Equation,
        sym: bool,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>), HinfError> {
        let z = to_faer(&self.schur.z);
        let qf = to_faer(q);
        let c = z.transpose() * &qf * &z;
        let mut c = -from_faer(c.as_ref());
        if sym {
            c = (&c + c.transpose()) * 0.5;
        }
        let rhs = c.clone();
        match eq {
            Equation::Lyapunov => lyapunov_quasi_triangular(&self.schur.t, &mut c)?,
            Equation::Stein => stein_quasi_triangular(&self.schur.t, &mut c)?,
        }
        Ok((c, rhs))
    }

    /// `Q̂ = D⁻¹ Q D⁻¹` and whether Q is exactly symmetric, after the checks of [`Self::solve`].
    fn balanced_rhs(&self, q: &DMatrix<f64>) -> Result<(DMatrix<f64>, bool), HinfError> {
        let n = self.ab.nrows();
        if q.shape() != (n, n) {
            return Err(HinfError::Dimension(format!(
                "the right-hand side Q is {} x {}, A is {n} x {n}",
                q.nrows(),
                q.ncols()
            )));
        }
        if q.iter().any(|x| !x.is_finite()) {
            return Err(HinfError::InvalidArgument(
                "the right-hand side Q has non-finite entries".into(),
            ));
        }
        let d = &self.d;
        let sym = q == &q.transpose();
        Ok((
            DMatrix::from_fn(n, n, |i, j| q[(i, j)] / (d[i] * d[j])),
            sym,
        ))
    }

    /// `C X Cᵀ` for the solution X of the equation `eq` in A for Q, without forming X:
    /// `C X Cᵀ = P Y Pᵀ` with `P = C D Z` and Y of the quasi-triangular equation. The
    /// residual of that equation (`Tᵀ Y T − Y − C̃` or `Tᵀ Y + Y T − C̃` with `C̃ = −Zᵀ Q̂ Z`)
    /// is checked as [`Self::solve`] checks the balanced equation's; above 1e-14 times its
    /// terms' size the product is taken from the refined [`Self::solve`] instead.
    fn output_covariance(
        &self,
        q: &DMatrix<f64>,
        c: &DMatrix<f64>,
        eq: Equation,
    ) -> Result<DMatrix<f64>, HinfError> {
        let n = self.ab.nrows();
        if c.ncols() != n {
            return Err(HinfError::Dimension(format!(
                "the output matrix C has {} columns, A is {n} x {n}",
                c.ncols()
            )));
        }
        let (qb, sym) = self.balanced_rhs(q)?;
        let fin = |x: DMatrix<f64>| if sym { (&x + x.transpose()) * 0.5 } else { x };
        if n == 0 {
            return Ok(DMatrix::zeros(c.nrows(), c.nrows()));
        }
        let (y, rhs) = self.quasi_triangular_solution(&qb, eq, sym)?;
        let (tf, yf) = (to_faer(&self.schur.t), to_faer(&y));
        let (r, size) = match eq {
            Equation::Lyapunov => {
                let ty = from_faer((tf.transpose() * &yf).as_ref());
                let yt = from_faer((&yf * &tf).as_ref());
                let size = 2.0 * normf(&self.schur.t) * normf(&y) + normf(&rhs);
                (ty + yt - &rhs, size)
            }
            Equation::Stein => {
                let tyt = from_faer((tf.transpose() * &yf * &tf).as_ref());
                (tyt - &y - &rhs, normf(&y) + normf(&rhs))
            }
        };
        let res = normf(&r);
        if res.is_nan() || res > 1e-14 * size {
            let x = self.solve(q, eq)?;
            return Ok(fin(c * x * c.transpose()));
        }
        let d = &self.d;
        let cd = DMatrix::from_fn(c.nrows(), n, |i, j| c[(i, j)] * d[j]);
        let p = to_faer(&cd) * to_faer(&self.schur.z);
        let out = &p * &yf * p.transpose();
        Ok(fin(from_faer(out.as_ref())))
    }

    /// Solves the equation `eq` in A for Q (symmetrized when Q is symmetric): on the
    /// balanced equation (`Q̂ = D⁻¹ Q D⁻¹`, `X = D X̂ D`, exact), with one refinement step
    /// on its residual when that exceeds 1e-14 times the size of the equation's terms.
    fn solve(&self, q: &DMatrix<f64>, eq: Equation) -> Result<DMatrix<f64>, HinfError> {
        let n = self.ab.nrows();
        let (qb, sym) = self.balanced_rhs(q)?;
        if n == 0 {
            return Ok(DMatrix::zeros(0, 0));
        }
        let d = &self.d;
        let fin = |x: DMatrix<f64>| if sym { (&x + x.transpose()) * 0.5 } else { x };
        let mut x = fin(self.solve_once(&qb, eq, sym)?);
        let af = to_faer(&self.ab);
        let xf = to_faer(&x);
        let (r, size) = match eq {
            Equation::Lyapunov => {
                let ax = from_faer((&af * &xf).as_ref());
                let r = &ax + ax.transpose() + &qb;
                (r, 2.0 * normf(&self.ab) * normf(&x) + normf(&qb))
            }
            Equation::Stein => {
                let axa = from_faer((&af * &xf * af.transpose()).as_ref());
                (axa - &x + &qb, normf(&x) + normf(&qb))
            }
        };
        if normf(&r) > 1e-14 * size {
            x += fin(self.solve_once(&r, eq, false)?);
        }
        Ok(DMatrix::from_fn(n, n, |i, j| x[(i, j)] * d[i] * d[j]))
    }
}

fn dlyap_kron(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    let n = a.nrows();
    let nn = n * n;
    let mut k = DMatrix::<f64>::zeros(nn, nn);
    // vec(A X A') = (A ⊗ A) vec X
    for j in 0..n {
        for i in 0..n {
            let row = i + j * n;
            for l in 0..n {
                for m in 0..n {
                    k[(row, l + m * n)] += a[(i, l)] * a[(j, m)];
                }
            }
            k[(row, row)] -= 1.0;
        }
    }
    let rhs = DMatrix::from_fn(nn, 1, |r, _| -q[(r % n, r / n)]);
    let sol = linalg::solve(&k, &rhs, "Stein operator (eigenvalues with λi λj = 1)")?;
    Ok(DMatrix::from_fn(n, n, |i, j| sol[(i + j * n, 0)]))
}

/// Stationary output covariance of a stable system driven by white noise of intensity `w`.
///
/// * Continuous: `E[y y'] = C P C'` with `A P + P A' + B W B' = 0`; requires D = 0
///   (otherwise the output variance is infinite) and A Hurwitz.
/// * Discrete: `C P C' + D W D'` with `A P A' − P + B W B' = 0`; requires ρ(A) < 1.
///
/// `w` is the m x m (symmetric PSD) noise intensity (continuous: spectral density,
/// E[w(t)w(s)'] = W δ(t−s); discrete: covariance of w_k). RMS values are the square
/// roots of the diagonal.
///
/// # Errors
/// [`HinfError::Unstable`] if not stable, [`HinfError::InvalidArgument`] if D ≠ 0 in
/// continuous time, [`HinfError::Dimension`].
pub fn h2_covariance(sys: &StateSpace, w: &DMatrix<f64>) -> Result<DMatrix<f64>, HinfError> {
    sys.validate()?;
    let m = sys.ninputs();
    if w.shape() != (m, m) {
        return Err(HinfError::Dimension(format!(
            "noise intensity must be {m}x{m}, got {}x{}",
            w.nrows(),
            w.ncols()
        )));
    }
    if !sys.is_stable()? {
        return Err(HinfError::Unstable(
            "h2_covariance needs a stable system".into(),
        ));
    }
    let bwb = &sys.b * w * sys.b.transpose();
    let bwb = (&bwb + bwb.transpose()) * 0.5;
    match sys.dt {
        None => {
            if sys.d.iter().any(|&x| x != 0.0) {
                return Err(HinfError::InvalidArgument(
                    "continuous-time output covariance is infinite when D != 0".into(),
                ));
            }
            let p = lyap(&sys.a, &bwb)?;
            let y = &sys.c * p * sys.c.transpose();
            Ok((&y + y.transpose()) * 0.5)
        }
        Some(_) => {
            let p = dlyap(&sys.a, &bwb)?;
            let y = &sys.c * p * sys.c.transpose() + &sys.d * w * sys.d.transpose();
            Ok((&y + y.transpose()) * 0.5)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::tests_support::lcg;

    #[test]
    fn lyap_schur_residual() {
        let mut seed = 9u64;
        for n in [1usize, 4, 20, 61] {
            let a = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed))
                - DMatrix::identity(n, n) * (n as f64).sqrt() * 1.5;
            let c = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
            let q = &c * c.transpose();
            let x = lyap_schur(&a, &q).unwrap();
            let res =
                (&a * &x + &x * a.transpose() + &q).norm() / (2.0 * a.norm() * x.norm() + q.norm());
            assert!(res < 1e-14, "n={n} {res}");
            // non-symmetric right-hand side, non-Hurwitz A (λi + λj != 0)
            let a2 = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed)) + DMatrix::identity(n, n) * 0.3;
            let x2 = lyap_schur(&a2, &c).unwrap();
            let res = (&a2 * &x2 + &x2 * a2.transpose() + &c).norm()
                / (2.0 * a2.norm() * x2.norm() + c.norm());
            assert!(res < 1e-12, "n={n} {res}");
        }
    }

    fn stable_random(n: usize, seed: &mut u64, shift: f64) -> DMatrix<f64> {
        let m = DMatrix::from_fn(n, n, |_, _| lcg(seed));
        let ev = crate::decomp::eigvals(&m).unwrap();
        let amax = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        m - DMatrix::identity(n, n) * (amax + shift)
    }

    #[test]
    fn lyap_random_residuals() {
        let mut seed = 11u64;
        for n in [1usize, 3, 10, 40, 80] {
            let a = stable_random(n, &mut seed, 0.1);
            let g = DMatrix::from_fn(n, 2, |_, _| lcg(&mut seed));
            let q = &g * g.transpose();
            let t = std::time::Instant::now();
            let x = lyap(&a, &q).unwrap();
            let el = t.elapsed().as_secs_f64();
            let r = &a * &x + &x * a.transpose() + &q;
            let rel = r.norm() / (2.0 * a.norm() * x.norm() + q.norm());
            assert!(rel < 1e-13, "n={n} rel={rel}");
            assert!(el < 1.0, "n={n} took {el}s");
            // discrete
            let ad = &a * (0.9 / linalg::sigma_max(&a).unwrap());
            let xd = dlyap(&ad, &q).unwrap();
            let rd = &ad * &xd * ad.transpose() - &xd + &q;
            assert!(rd.norm() / (xd.norm() + q.norm()) < 1e-13, "n={n}");
        }
        // non-Hurwitz A, n = 60: Bartels–Stewart
        let m60 = DMatrix::from_fn(60, 60, |_, _| lcg(&mut seed));
        let q60 = DMatrix::<f64>::identity(60, 60);
        let x = lyap(&m60, &q60).unwrap();
        let r = &m60 * &x + &x * m60.transpose() + &q60;
        assert!(
            r.norm() < 1e-9 * (1.0 + m60.norm() * x.norm()),
            "BS residual {}",
            r.norm()
        );
        // unstable A, small n: Kronecker fallback
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, -3.0]);
        let q = DMatrix::identity(2, 2);
        let x = lyap(&a, &q).unwrap();
        assert!((&a * &x + &x * a.transpose() + &q).norm() < 1e-12);
    }

    /// Relative residual of `A X Aᵀ − X + Q = 0`, normalized by the sizes of its terms.
    fn stein_residual(a: &DMatrix<f64>, x: &DMatrix<f64>, q: &DMatrix<f64>) -> f64 {
        let r = a * x * a.transpose() - x + q;
        r.norm() / (a.norm().powi(2) * x.norm() + x.norm() + q.norm())
    }

    /// Random A scaled to spectral radius `rho` (complex pairs included).
    fn with_radius(n: usize, seed: &mut u64, rho: f64) -> DMatrix<f64> {
        let m = DMatrix::from_fn(n, n, |_, _| lcg(seed));
        let r = crate::decomp::spectral_radius(&m).unwrap();
        m * (rho / r)
    }

    #[test]
    fn stein_schur_solves_stable_and_unstable_equations() {
        let mut seed = 21u64;
        for n in [1usize, 2, 5, 17, 40, 120] {
            for rho in [0.5, 0.9999, 1.7] {
                let a = with_radius(n, &mut seed, rho);
                let g = DMatrix::from_fn(n, 3, |_, _| lcg(&mut seed));
                let q = &g * g.transpose();
                let s = SteinSchur::new(&a).unwrap();
                let r = crate::decomp::spectral_radius(&a).unwrap();
                assert!((s.spectral_radius() - r).abs() <= 1e-12 * r, "n={n}");
                let x = s.solve(&q).unwrap();
                let res = stein_residual(&a, &x, &q);
                assert!(res < 1e-15, "n={n} rho={rho}: residual {res:e}");
                assert_eq!(x, x.transpose(), "symmetric Q gives a symmetric X");
                // a non-symmetric right-hand side
                let c = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
                let xc = s.solve(&c).unwrap();
                let res = stein_residual(&a, &xc, &c);
                assert!(
                    res < 1e-15,
                    "n={n} rho={rho}: residual {res:e} (non-symmetric)"
                );
                if rho < 1.0 {
                    // the same solution as the doubling iteration
                    let xs = dlyap_smith(&a, &q).unwrap();
                    let d = (&x - &xs).norm() / xs.norm();
                    assert!(d < 1e-9, "n={n} rho={rho}: Schur vs Smith {d:e}");
                }
                if n <= 17 {
                    // and as the Kronecker form
                    let xk = dlyap_kron(&a, &c).unwrap();
                    let d = (&xc - &xk).norm() / xk.norm();
                    assert!(d < 1e-9, "n={n} rho={rho}: Schur vs Kronecker {d:e}");
                }
                assert_eq!(dlyap(&a, &q).unwrap(), x);
            }
        }
    }

    #[test]
    fn stein_output_covariance_is_c_x_ct() {
        let mut seed = 33u64;
        for n in [1usize, 2, 9, 40, 120] {
            for rho in [0.5, 0.9999, 1.7] {
                let a = with_radius(n, &mut seed, rho);
                let g = DMatrix::from_fn(n, 3, |_, _| lcg(&mut seed));
                let q = &g * g.transpose();
                let q = (&q + q.transpose()) * 0.5;
                let qn = DMatrix::from_fn(n, n, |_, _| lcg(&mut seed));
                let c = DMatrix::from_fn(5, n, |_, _| lcg(&mut seed));
                let s = SteinSchur::new(&a).unwrap();
                for (q, sym) in [(&q, true), (&qn, false)] {
                    let want = &c * s.solve(q).unwrap() * c.transpose();
                    let got = s.output_covariance(q, &c).unwrap();
                    let d = (&got - &want).norm() / want.norm();
                    assert!(d < 1e-12, "n={n} rho={rho} sym={sym}: {d:e}");
                    if sym {
                        assert_eq!(got, got.transpose(), "n={n}: symmetric");
                    }
                }
            }
        }
        let s = SteinSchur::new(&DMatrix::from_element(3, 3, 0.1)).unwrap();
        let q = DMatrix::identity(3, 3);
        assert!(matches!(
            s.output_covariance(&q, &DMatrix::zeros(2, 4)),
            Err(HinfError::Dimension(_))
        ));
        assert!(matches!(
            s.output_covariance(&DMatrix::identity(2, 2), &DMatrix::zeros(2, 3)),
            Err(HinfError::Dimension(_))
        ));
        let mut bad = q.clone();
        bad[(1, 2)] = f64::NAN;
        assert!(matches!(
            s.output_covariance(&bad, &DMatrix::zeros(2, 3)),
            Err(HinfError::InvalidArgument(_))
        ));
        let e = SteinSchur::new(&DMatrix::zeros(0, 0)).unwrap();
        let z = e
            .output_covariance(&DMatrix::zeros(0, 0), &DMatrix::zeros(2, 0))
            .unwrap();
        assert_eq!(z, DMatrix::zeros(2, 2));
    }

    #[test]
    fn stein_without_unique_solution_is_an_error() {
        // λ1 λ2 = 2 · 0.5 = 1
        let a = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 0.0, 0.5]);
        let q = DMatrix::identity(2, 2);
        assert!(matches!(dlyap(&a, &q), Err(HinfError::Singular(_))));
        // a rotation: λ λ̄ = 1
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let rot = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
        assert!(matches!(dlyap(&rot, &q), Err(HinfError::Singular(_))));
        let mut nan = q.clone();
        nan[(0, 1)] = f64::NAN;
        assert!(matches!(
            dlyap(&rot, &nan),
            Err(HinfError::InvalidArgument(_))
        ));
        assert!(matches!(
            SteinSchur::new(&nan),
            Err(HinfError::InvalidArgument(_))
        ));
        let s = SteinSchur::new(&(rot * 0.5)).unwrap();
        assert!(matches!(
            s.solve(&DMatrix::identity(3, 3)),
            Err(HinfError::Dimension(_))
        ));
    }

    /// A badly scaled Hurwitz A = S⁻¹ A₀ S (S over 1e±4): the balanced Bartels–Stewart
    /// solution has a small residual in the scale of each entry and is S⁻¹ X₀ S⁻¹ with X₀ the
    /// sign iteration's solution for A₀ (the sign iteration on A itself stops with a singular
    /// iterate, rcond 1e-17).
    #[test]
    fn lyap_of_a_badly_scaled_matrix() {
        let mut seed = 31u64;
        let n = 60;
        let a0 = stable_random(n, &mut seed, 0.05);
        let s: Vec<f64> = (0..n).map(|i| 10f64.powi((i % 9) as i32 - 4)).collect();
        let a = DMatrix::from_fn(n, n, |i, j| a0[(i, j)] * s[j] / s[i]);
        let g0 = DMatrix::from_fn(n, 2, |_, _| lcg(&mut seed));
        let q0 = &g0 * g0.transpose();
        let q = DMatrix::from_fn(n, n, |i, j| q0[(i, j)] / (s[i] * s[j]));
        let x = lyap(&a, &q).unwrap();
        let r = &a * &x + &x * a.transpose() + &q;
        let rb = DMatrix::from_fn(n, n, |i, j| r[(i, j)] * s[i] * s[j]);
        let xb = DMatrix::from_fn(n, n, |i, j| x[(i, j)] * s[i] * s[j]);
        let res = rb.norm() / (a0.norm() * xb.norm());
        assert!(res < 1e-13, "residual {res:e}");
        let x0 = lyap_sign(&a0, &q0).unwrap();
        let d = (&xb - &x0).norm() / x0.norm();
        assert!(d < 1e-9, "against the sign iteration on A0: {d:e}");
    }

    #[test]
    fn covariance_first_order() {
        // dx = -a x + w, E[w w] = W δ: var = W / (2a)
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, -2.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 3.0),
            DMatrix::zeros(1, 1),
            None,
        )
        .unwrap();
        let w = DMatrix::from_element(1, 1, 0.5);
        let p = h2_covariance(&sys, &w).unwrap();
        assert!((p[(0, 0)] - 9.0 * 0.5 / 4.0).abs() < 1e-14);
        // discrete x+ = 0.5 x + w, y = x + 2 w : var x = W/(1-0.25), y = var x + 4W
        let sd = StateSpace::new(
            DMatrix::from_element(1, 1, 0.5),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 2.0),
            Some(0.01),
        )
        .unwrap();
        let p = h2_covariance(&sd, &w).unwrap();
        assert!((p[(0, 0)] - (0.5 / 0.75 + 4.0 * 0.5)).abs() < 1e-13);
        let mut bad = sys.clone();
        bad.d[(0, 0)] = 1.0;
        assert!(matches!(
            h2_covariance(&bad, &w),
            Err(HinfError::InvalidArgument(_))
        ));
    }
}
