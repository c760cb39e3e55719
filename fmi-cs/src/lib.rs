//! # fmi-cs: the FMI 2.0 and 3.0 C ABIs, co-simulation and Model Exchange, written once
//!
//! A model implements the plain-Rust trait [`FmuModel`] (no pointers, no C types) and lists
//! its variables in a [`spec::ModelSpec`], normally declared as a struct with
//! `#[derive(FmiVariables)]` ([`declare`]); one invocation of [`export_fmi2!`] in the model's
//! `cdylib` crate then exports every function of `fmi2Functions.h` (FMI 2.0.4, chapters 2,
//! 3 and 4), plus the non-standard `fmi2csModelDescription()` that returns the generated
//! modelDescription.xml, so the XML that is packaged is the one the binary was built with.
//! [`export_fmi3!`] beside it exports `fmi3Functions.h` (FMI 3.0.1) and
//! `fmi3csModelDescription()` ([`describe3`]) from the same table and the same instances
//! ([`abi3`]): one binary, both standards.
//!
//! Model Exchange (chapter 3) is served when the spec's [`Capabilities::model_exchange`] is
//! set: the continuous states are the variables its derivatives (rows with
//! [`Variable::derivative_of`]) point to, in their order; the model implements the state,
//! derivative and event methods of [`FmuModel`]; a sampled model schedules time events with
//! [`SampleClock`]. One archive carries both interfaces, from the same variable table.
//!
//! Layering (after jondo2010/rust-fmi and the Reference FMUs):
//! - [`export_fmi2!`] (module `export2`), [`export_fmi3!`] (module `export3`): the exported
//!   `extern "C"` symbols of each standard, thin wrappers around
//! - [`abi`], [`abi3`]: the `unsafe` C entry points of FMI 2.0 and 3.0: pointer and length
//!   checks, per-instance lock, `catch_unwind` around everything;
//! - [`instance`]: the FMI 2.0 state machines of co-simulation (section 4.2.4) and Model
//!   Exchange (section 3.2.3), checked value access by value reference against the variable
//!   table, FMU state (de)serialization;
//! - [`model`]: the trait a model implements and its error type [`ModelError`];
//! - [`spec`]: the variable table (plain data);
//! - [`declare`]: the table declared as the fields of a struct, `#[derive(FmiVariables)]`
//!   (the rows, the binding enum, start values, checked typed get/set and the variables'
//!   FMU-state save/load through the same checks), and
//!   `#[derive(Parameters)]` for a model's own parameter structs;
//! - [`describe`], [`describe3`]: modelDescription.xml generation (FMI 2.0, 3.0) from the
//!   variable table ([`Described`]: the table with its generated XML, what
//!   [`FmuModel::spec`] returns).
//!
//! There is no global mutable state: every instance owns its data, so several instances can
//! live in one process and run on different threads. The only process-wide value is each
//! model's immutable variable table (built once).
//!
//! ## Serialized FMU state format (version 2)
//! `"FMI2CSst"`, u32 format version, model identifier, GUID, u32 model state version,
//! u8 machine state, u8 interface (0 Model Exchange, 1 co-simulation: a state restores only
//! into an instance of its interface), f64 time, start, stop (NaN: none), tolerance (NaN:
//! none), u64 payload length, the model's payload (for a model declared with
//! `#[derive(FmiVariables)]`: the block of [`declare::Variables::save`], then the model's own
//! state), u64 FNV-1a checksum of everything before it; integers little-endian, strings as
//! u64 length + UTF-8. A buffer of another FMU, another GUID (model version) or another format
//! version, any truncated or altered buffer, and a payload holding a value the set functions
//! would refuse, is rejected.

// the derive's generated code names `::fmi_cs`, also inside this crate's own tests
extern crate self as fmi_cs;

pub mod abi;
pub mod abi3;
pub mod bytes;
pub mod declare;
pub mod describe;
pub mod describe3;
mod export2;
mod export3;
pub mod ffi;
pub mod instance;
pub mod log;
pub mod model;
pub mod spec;
pub mod uri;

pub use bytes::{ByteReader, ByteWrite, BytesError};
pub use declare::{FmiVariables, Variables};
pub use describe::Described;
pub use log::Log;
pub use model::{
    EventUpdate, Experiment, FmuModel, InstanceContext, ModelError, SampleClock, StepError,
    StepStatus,
};
pub use spec::{
    Capabilities, Causality, DefaultExperiment, EnumType, Initial, Kind, ModelSpec, UnitDef,
    Variability, Variable,
};
