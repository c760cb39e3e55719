//! # fmu-plant: `VehiclePassenger.fmu`
//!
//! The vehicle–passenger plant of Suzuki & Takahashi (7-DOF full vehicle, 6-DOF seated
//! passengers) as an FMU for FMI 2.0 and 3.0, co-simulation and Model Exchange. The physics
//! and its state-space matrices are the library [`model`] (crate `vehicle-model`,
//! re-exported here); this crate adds the
//! variable table ([`variables`]) and the FMU behaviour ([`plant`]), and exports the C API
//! through the shared layer `fmi-cs`.
//!
//! Variables, units and the ModelStructure are documented in the generated
//! `documentation/index.html` of the FMU and in the crate's README.

#[cfg(feature = "fuzzing")]
pub mod fuzz_driver;
pub mod plant;
pub mod variables;

pub use plant::Plant;
pub use vehicle_model as model;

fmi_cs::export_fmi2!(
    crate::plant::Plant,
    embedded_description = include_bytes!(concat!(env!("OUT_DIR"), "/modelDescription.xml"))
);
fmi_cs::export_fmi3!(crate::plant::Plant);
