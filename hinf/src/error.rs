//! Error type of the crate.

use std::fmt;

/// Every failure of the crate's numerical routines.
///
/// Each variant names the assumption or numerical condition that failed and,
/// where meaningful, the frequency (rad/s) or the value that triggered it.
#[derive(Debug, Clone, PartialEq)]
pub enum HinfError {
    /// Matrix dimensions are inconsistent.
    Dimension(String),
    /// An argument is out of range (e.g. a non-positive sample time).
    InvalidArgument(String),
    /// Two systems cannot be combined (e.g. continuous with discrete, or different dt).
    IncompatibleSystems(String),
    /// A matrix that must be inverted is (numerically) singular.
    Singular(String),
    /// The interconnection is not well posed (I - D1 D2 singular).
    IllPosed(String),
    /// An iterative method did not converge.
    NoConvergence(String),
    /// The system is not stable but the routine requires stability.
    Unstable(String),
    /// (A, B2) is not stabilizable: the uncontrollable eigenvalue is reported.
    NotStabilizable {
        /// Real part of the uncontrollable eigenvalue.
        re: f64,
        /// Imaginary part of the uncontrollable eigenvalue.
        im: f64,
    },
    /// (C2, A) is not detectable: the unobservable eigenvalue is reported.
    NotDetectable {
        /// Real part of the unobservable eigenvalue.
        re: f64,
        /// Imaginary part of the unobservable eigenvalue.
        im: f64,
    },
    /// D12 does not have full column rank.
    D12RankDeficient {
        /// Numerical rank found.
        rank: usize,
        /// Number of columns (controls).
        cols: usize,
    },
    /// D21 does not have full row rank.
    D21RankDeficient {
        /// Numerical rank found.
        rank: usize,
        /// Number of rows (measurements).
        rows: usize,
    },
    /// [A - jwI, B2; C1, D12] loses column rank at frequency `omega` (rad/s).
    JwZeroP12 {
        /// Frequency of the zero in rad/s.
        omega: f64,
    },
    /// [A - jwI, B1; C2, D21] loses row rank at frequency `omega` (rad/s).
    JwZeroP21 {
        /// Frequency of the zero in rad/s.
        omega: f64,
    },
    /// The Hamiltonian matrix has an eigenvalue on (or numerically near) the imaginary axis.
    ImaginaryAxisEigenvalue {
        /// |Im λ| (rad/s).
        omega: f64,
        /// |Re λ|.
        re: f64,
        /// ‖H‖₁ used for the relative test.
        norm_h: f64,
    },
    /// No stabilizing controller with closed-loop norm < gamma was found for any gamma tried.
    Infeasible(String),
    /// The final closed-loop verification failed (instability or norm above gamma).
    VerificationFailed(String),
    /// Parse / IO errors (binary and JSON helpers).
    Io(String),
}

impl fmt::Display for HinfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HinfError::Dimension(s) => write!(f, "dimension mismatch: {s}"),
            HinfError::InvalidArgument(s) => write!(f, "invalid argument: {s}"),
            HinfError::IncompatibleSystems(s) => write!(f, "incompatible systems: {s}"),
            HinfError::Singular(s) => write!(f, "singular matrix: {s}"),
            HinfError::IllPosed(s) => write!(f, "ill-posed interconnection: {s}"),
            HinfError::NoConvergence(s) => write!(f, "no convergence: {s}"),
            HinfError::Unstable(s) => write!(f, "system is unstable: {s}"),
            HinfError::NotStabilizable { re, im } => write!(
                f,
                "assumption violated: (A,B2) is not stabilizable (uncontrollable eigenvalue {re:.6e}{im:+.6e}j)"
            ),
            HinfError::NotDetectable { re, im } => write!(
                f,
                "assumption violated: (C2,A) is not detectable (unobservable eigenvalue {re:.6e}{im:+.6e}j)"
            ),
            HinfError::D12RankDeficient { rank, cols } => write!(
                f,
                "assumption violated: D12 must have full column rank (rank {rank} < {cols} controls)"
            ),
            HinfError::D21RankDeficient { rank, rows } => write!(
                f,
                "assumption violated: D21 must have full row rank (rank {rank} < {rows} measurements)"
            ),
            HinfError::JwZeroP12 { omega } => write!(
                f,
                "assumption violated: P12 = (A,B2,C1,D12) has an invariant zero on the imaginary axis at omega = {omega:.6e} rad/s"
            ),
            HinfError::JwZeroP21 { omega } => write!(
                f,
                "assumption violated: P21 = (A,B1,C2,D21) has an invariant zero on the imaginary axis at omega = {omega:.6e} rad/s"
            ),
            HinfError::ImaginaryAxisEigenvalue { omega, re, norm_h } => write!(
                f,
                "Hamiltonian has an eigenvalue near the imaginary axis: {re:.3e}+{omega:.6e}j (||H|| = {norm_h:.3e})"
            ),
            HinfError::Infeasible(s) => write!(f, "infeasible: {s}"),
            HinfError::VerificationFailed(s) => write!(f, "closed-loop verification failed: {s}"),
            HinfError::Io(s) => write!(f, "io: {s}"),
        }
    }
}

impl std::error::Error for HinfError {}
