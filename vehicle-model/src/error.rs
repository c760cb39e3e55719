//! Error type of the crate.

use std::fmt;

/// Every error the crate reports. Parameter errors name the parameter with its
/// FMU-style name (`Mb`, `Kf`, `seat1.px`, `passenger2.kp3`, ...).
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// A parameter is non-finite or outside its physical range.
    InvalidParameter {
        /// FMU-style parameter name, e.g. `passenger2.kp3`.
        name: String,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy, e.g. "must be finite and > 0".
        requirement: &'static str,
    },
    /// A vector or matrix has the wrong size.
    DimensionMismatch {
        /// What was checked, e.g. `"x"` or `"b.nrows"`.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Size found.
        found: usize,
    },
    /// A step size (integration or discretization) is non-finite, zero or negative.
    InvalidStepSize {
        /// Which step size, e.g. `"h"`, `"h_int"`, `"dt"`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A numerical computation failed (non-finite result, no convergence, singular matrix).
    Numerical(String),
    /// A state, input or output name is unknown.
    UnknownName(String),
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::InvalidParameter {
                name,
                value,
                requirement,
            } => write!(f, "invalid parameter {name} = {value}: {requirement}"),
            ModelError::DimensionMismatch {
                what,
                expected,
                found,
            } => write!(
                f,
                "dimension mismatch for {what}: expected {expected}, found {found}"
            ),
            ModelError::InvalidStepSize { name, value } => {
                write!(
                    f,
                    "invalid step size {name} = {value}: must be finite and > 0"
                )
            }
            ModelError::Numerical(msg) => write!(f, "numerical failure: {msg}"),
            ModelError::UnknownName(name) => write!(f, "unknown variable name {name:?}"),
        }
    }
}

impl std::error::Error for ModelError {}
