//! # hinf — H∞ output-feedback synthesis in pure Rust
//!
//! State-space utilities, Riccati/Lyapunov solvers, the H∞ norm, and a general
//! Glover–Doyle central H∞ controller (D11 ≠ 0, D22 ≠ 0) with γ-iteration, for
//! continuous and discrete plants. Built on `nalgebra` and `faer` (pure Rust, no LAPACK).
//!
//! See the crate README for method choices, references and measured numbers.
//!
//! ```
//! use hinf::{synthesize, hinf_norm, Options, StateSpace};
//! use nalgebra::DMatrix;
//!
//! // ẋ = x + w1 + u,  z = [x; u],  y = x + w2   (γ_opt = 1 + √3)
//! let p = StateSpace::new(
//!     DMatrix::from_row_slice(1, 1, &[1.0]),
//!     DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 1.0]),
//!     DMatrix::from_row_slice(3, 1, &[1.0, 0.0, 1.0]),
//!     DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0]),
//!     None,
//! )?;
//! let sol = synthesize(&p, 1, 1, &Options::default())?;
//! assert!((sol.gamma_opt - (1.0 + 3f64.sqrt())).abs() < 1e-3);
//! let cl = p.lft(&sol.controller, 1, 1)?;
//! let (norm, _omega) = hinf_norm(&cl, 1e-8)?;
//! assert!(norm <= sol.gamma * (1.0 + 1e-6));
//! # Ok::<(), hinf::HinfError>(())
//! ```

#![warn(missing_docs)]

pub mod balance;
pub mod convert;
pub mod decomp;
pub mod doubling;
pub mod error;
mod francis;
pub mod freq;
pub mod io;
pub mod linalg;
pub mod lyap;
pub mod norm;
pub mod observer;
pub mod realization;
pub mod riccati;
pub mod schur;
pub mod ss;
pub mod synth;
#[cfg(feature = "test-plants")]
pub mod test_plants;

pub use balance::balance_states;
pub use convert::{
    bilinear, c2d_tustin, c2d_zoh, d2c_tustin, expm_block_upper, unit_bilinear_c2d,
    unit_bilinear_d2c,
};
pub use error::HinfError;
pub use freq::FreqResponse;
pub use lyap::{dlyap, dlyap_doubling, h2_covariance, lyap, SteinSchur};
pub use norm::{hinf_norm, hinf_norm_below};
pub use riccati::{care, CareDiagnostics, CareOptions};
pub use ss::StateSpace;
pub use synth::{
    check_assumptions, confirm_gamma_opt, hinf_feasible, synthesize, synthesize_at,
    verify_closed_loop, verify_solution, HinfSolution, IterRecord, Options,
};
