//! # fmu-controller: `HinfController.fmu`
//!
//! The discrete-time H∞ controllers of the designs (crate `suspension-designs`) as an FMU for
//! FMI 2.0 and 3.0, co-simulation and Model Exchange. The controllers for the default sample
//! period are synthesized at build time and shipped in `resources/controllers.json`; another
//! `sample_period` or a `loop_delay` other than one sample makes the FMU synthesize its
//! controller during initialization (the synthesis is in the binary).
//!
//! Timing: in `fmi2DoStep` from t_k with the measurement y_k set at t_k, the FMU computes
//! v_k = C x_k + D y_k and x_{k+1} = A x_k + B y_k; its outputs F then hold v_k, which
//! a Jacobi master applies to the plant from t_{k+1} on — the one-sample delay the shipped
//! designs model (`loop_delay` = 1). On another communication grid the controller samples at
//! the instants k·T inside each step and holds its forces in between
//! ([`controller::INSTANT_TOLERANCE`] says where an instant near a step's end belongs).
//! The recursion runs in real Schur coordinates of A (same input–output map, half the
//! multiply–adds). With `force_limit > 0` the outputs are clipped, and an open-loop unstable
//! controller (the Passenger design) gets the model-recovery anti-windup of [`anti_windup`]
//! (it reads its measurements minus a plant model's response to the clipping error) unless
//! `anti_windup` is false.

pub mod anti_windup;
pub mod controller;
pub mod variables;

pub use controller::{Controller, Resources};

fmi_cs::export_fmi2!(
    crate::controller::Controller,
    embedded_description = include_bytes!(concat!(env!("OUT_DIR"), "/modelDescription.xml"))
);
fmi_cs::export_fmi3!(crate::controller::Controller);
