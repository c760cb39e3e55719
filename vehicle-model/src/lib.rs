//! Linear vehicle–passenger plant of Suzuki & Takahashi, "Robust Active Suspension Control
//! for Vibration Reduction of Passenger's Body" (§2), with the corrections of the project's
//! MODEL.md. Plain Rust on nalgebra; the single source of the plant matrices.
//!
//! * [`PlantParams`] (vehicle + 4 seats) → [`PlantParams::build`] → [`LinearPlant`]
//!   with `ẋ = A x + B u`, `y = C x + D u`, named states/inputs/outputs and the structural
//!   direct feedthrough.
//! * [`ZohDiscretization`] (exact zero-order hold) and [`Rk4`] steppers for inputs held
//!   constant over a step.
//! * [`kernel::Fused`]: the dense matrix–vector product of the FMUs' steps (the plant's fused
//!   exact step here, the controller's sample in `fmu-controller`).
//!
//! See MODEL.md beside Cargo.toml for the equations, tables and choices.
//!
//! ```
//! use nalgebra::DVector;
//! use vehicle_model::{PlantParams, ZohDiscretization};
//!
//! let plant = PlantParams::default().build()?; // 38 states, 8 inputs, 52 outputs
//! let zoh = ZohDiscretization::new(&plant.a, &plant.b, 1e-3)?;
//! let mut x = DVector::zeros(plant.n_states());
//! let mut scratch = DVector::zeros(plant.n_states());
//! let mut y = DVector::zeros(plant.n_outputs());
//! let mut u = DVector::zeros(plant.n_inputs());
//! u[plant.input_index("F1")?] = 1000.0;
//! zoh.step(&mut x, &u, &mut scratch)?;
//! plant.outputs(&x, &u, &mut y)?;
//! let head = y[plant.output_index("head1.az")?];
//! assert!(head.abs() < 1.0);
//! // inputs that head1.az depends on directly (none: no feedthrough)
//! assert!(plant.direct_feedthrough[plant.output_index("head1.az")?].is_empty());
//! # Ok::<(), vehicle_model::ModelError>(())
//! ```

mod error;
mod integrate;
pub mod names;
mod params;
mod plant;

pub use error::ModelError;
pub use integrate::{kernel, Rk4, ZohDiscretization};
pub use params::{
    PassengerParams, PlantParams, Seat, Subject, VehicleParams, FRONT_SEAT_PX, REAR_SEAT_PX,
    SEAT_PY, SEAT_PZ,
};
pub use plant::{
    eigenvalues, LinearPlant, SeatDrivenPassenger, INPUT_F, INPUT_ZR, N_INPUTS, N_OUTPUTS,
    N_PASSENGER_STATES, N_VEHICLE_STATES, PHI, PHIH, THETA, THETAH, XB, YB, ZB, ZCG, ZH, ZU,
};
