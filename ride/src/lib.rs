//! Ride-comfort models for the analytic (Lyapunov) evaluation of closed loops and for the
//! H∞ design of the Suzuki & Takahashi active suspension.
//!
//! * [`iso2631`]: the frequency weightings Wk (vertical) and Wd (horizontal) of
//!   ISO 2631-1:1997 Annex A as analogue transfer functions, well-scaled state-space
//!   realizations and magnitudes.
//! * [`iso8608`]: the ISO 8608 road roughness classes A–H and the first-order road shaping
//!   filter driven by unit-intensity white noise, with its stationary variance.
//!
//! The library code does not panic: invalid arguments are reported as [`RideError`].

pub mod iso2631;
pub mod iso8608;

use nalgebra::DMatrix;

/// A continuous-time state-space realization `(A, B, C, D)`:
/// `ẋ = A x + B u`, `y = C x + D u`.
pub type StateSpace = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

/// Errors of this crate (invalid arguments).
#[derive(Debug, Clone, PartialEq)]
pub enum RideError {
    /// An argument that must be finite and strictly positive was not.
    NotPositive {
        /// The argument's name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// An unknown ISO 8608 road class (expected `A`..`H` or 1..8).
    UnknownRoadClass(String),
}

impl std::fmt::Display for RideError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RideError::NotPositive { name, value } => {
                write!(f, "{name} must be finite and > 0, got {value}")
            }
            RideError::UnknownRoadClass(s) => {
                write!(f, "unknown ISO 8608 road class {s:?} (expected A..H)")
            }
        }
    }
}

impl std::error::Error for RideError {}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, RideError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(RideError::NotPositive { name, value })
    }
}
