//! # suspension-designs
//!
//! The paper's three H∞ designs ("Passenger", "Seat Position", "Vehicle CoG"), their
//! generalized plants built from `vehicle-model`'s matrices, K_w1 tuning to 1000 N RMS on the
//! ISO 8608 class C road, and controllers for continuous time and for the sampled loop of a
//! co-simulation at a given communication step.

pub mod analysis;
pub mod checked;
pub mod design;
pub mod output;
pub mod parallel;
pub mod pipeline;
pub mod plant;
pub mod robustness;
pub mod tf;
pub mod weights;

pub use plant::{
    generalized_continuous, generalized_discrete, generalized_discrete_with_delay, DESIGN_DELAY,
    MAX_DELAY,
};
pub use weights::{Design, Weights};
