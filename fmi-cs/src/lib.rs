//! # fmi-cs: the FMI 2.0 co-simulation C ABI, written once
//!
//! A model implements the plain-Rust trait [`FmuModel`] (no pointers, no C types) and lists
//! its variables in a [`spec::ModelSpec`]; one invocation of [`export_fmi2!`] in the model's
//! `cdylib` crate then exports every function of `fmi2Functions.h` (FMI 2.0.4, chapters 2
//! and 4), plus the non-standard `fmi2csModelDescription()` that returns the generated
//! modelDescription.xml, so the XML that is packaged is the one the binary was built with.
//!
//! Layering (after jondo2010/rust-fmi and the Reference FMUs):
//! - [`abi`]: the `unsafe` C entry points: pointer and length checks, per-instance lock,
//!   `catch_unwind` around everything;
//! - [`instance`]: the FMI 2.0 co-simulation state machine (section 4.2.4), checked value
//!   access by value reference against the variable table, FMU state (de)serialization;
//! - [`model`]: the trait a model implements and its error type [`ModelError`];
//! - [`spec`]: the variable table (plain data);
//! - [`describe`]: modelDescription.xml generation from the variable table ([`Described`]:
//!   the table with its generated XML, what [`FmuModel::spec`] returns).
//!
//! There is no global mutable state: every instance owns its data, so several instances can
//! live in one process and run on different threads. The only process-wide value is each
//! model's immutable variable table (built once).
//!
//! ## Serialized FMU state format (version 1)
//! `"FMI2CSst"`, u32 format version, model identifier, GUID, u32 model state version,
//! u8 machine state, f64 time, start, stop (NaN: none), tolerance (NaN: none), u64 payload
//! length, the model's payload, u64 FNV-1a checksum of everything before it; integers
//! little-endian, strings as u64 length + UTF-8. A buffer of another FMU, another GUID (model
//! version) or another format version, and any truncated or altered buffer, is rejected.

pub mod abi;
pub mod bytes;
pub mod describe;
pub mod ffi;
pub mod instance;
pub mod log;
pub mod model;
pub mod spec;
pub mod uri;

pub use bytes::{ByteReader, ByteWrite, BytesError};
pub use describe::Described;
pub use log::Log;
pub use model::{Experiment, FmuModel, InstanceContext, ModelError, StepError, StepStatus};
pub use spec::{
    Capabilities, Causality, DefaultExperiment, EnumType, Initial, Kind, ModelSpec, UnitDef,
    Variability, Variable,
};

/// Exports the complete FMI 2.0 C API (co-simulation functions, and the Model Exchange ones
/// as functions that return `fmi2Error`) for the model type `$m`.
///
/// Invoke it exactly once, in the `cdylib` crate of the FMU. With
/// `embedded_description = BYTES` (a `&[u8; N]`, normally the `include_bytes!` of the file the
/// build script `fmi-cs/embed_description.rs` writes) it also
/// exports the data symbol `fmi2csEmbeddedModelDescription`: the NUL-terminated bytes of the
/// model description the binary was built to carry (a lone NUL: none), which `packaging check`
/// reads from ELF and PE files of every platform without loading them, and which the FMU's
/// on-platform tests compare with what `fmi2csModelDescription()` generates.
#[macro_export]
macro_rules! export_fmi2 {
    ($m:ty, embedded_description = $bytes:expr) => {
        $crate::export_fmi2!($m);
        /// The model description this binary was built to carry, NUL-terminated (a lone NUL:
        /// none); see [`fmi_cs::export_fmi2!`].
        #[no_mangle]
        pub static fmi2csEmbeddedModelDescription: [u8; $bytes.len()] = *$bytes;
    };
    ($m:ty) => {
        #[doc(hidden)]
        pub mod __fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use std::ffi::{c_char, c_int};
            use $crate::abi;
            use $crate::ffi::*;
            type M = $m;

            #[no_mangle]
            pub extern "C" fn fmi2csModelDescription() -> *const c_char {
                abi::model_description::<M>()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                abi::get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                abi::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                abi::set_debug_logging::<M>(c, on, n, cats)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: c_int,
                guid: fmi2String,
                res: fmi2String,
                f: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging: fmi2Boolean,
            ) -> fmi2Component {
                abi::instantiate::<M>(name, ty, guid, res, f, visible, logging)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                abi::free_instance::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                td: fmi2Boolean,
                tol: f64,
                t0: f64,
                sd: fmi2Boolean,
                t1: f64,
            ) -> fmi2Status {
                abi::setup_experiment::<M>(c, td, tol, t0, sd, t1)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                abi::enter_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                abi::exit_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                abi::terminate::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                abi::reset::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut f64,
            ) -> fmi2Status {
                abi::get_real::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut c_int,
            ) -> fmi2Status {
                abi::get_integer::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                abi::get_boolean::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                abi::get_string::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const f64,
            ) -> fmi2Status {
                abi::set_real::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const c_int,
            ) -> fmi2Status {
                abi::set_integer::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                abi::set_boolean::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                abi::set_string::<M>(c, vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                abi::get_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                abi::set_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                abi::free_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                n: *mut usize,
            ) -> fmi2Status {
                abi::serialized_fmu_state_size::<M>(c, s, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                n: usize,
            ) -> fmi2Status {
                abi::serialize_fmu_state::<M>(c, s, b, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                n: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                abi::deserialize_fmu_state::<M>(c, b, n, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                vu: *const u32,
                nu: usize,
                vk: *const u32,
                nk: usize,
                dk: *const f64,
                du: *mut f64,
            ) -> fmi2Status {
                abi::get_directional_derivative::<M>(c, vu, nu, vk, nk, dk, du)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                o: *const c_int,
                v: *const f64,
            ) -> fmi2Status {
                abi::set_real_input_derivatives::<M>(c, vr, n, o, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                o: *const c_int,
                v: *mut f64,
            ) -> fmi2Status {
                abi::get_real_output_derivatives::<M>(c, vr, n, o, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: f64,
                h: f64,
                np: fmi2Boolean,
            ) -> fmi2Status {
                abi::do_step::<M>(c, t, h, np)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                abi::cancel_step::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut c_int,
            ) -> fmi2Status {
                abi::get_status::<M>(c, k, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut f64,
            ) -> fmi2Status {
                abi::get_real_status::<M>(c, k, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut c_int,
            ) -> fmi2Status {
                abi::get_integer_status::<M>(c, k, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                abi::get_boolean_status::<M>(c, k, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut fmi2String,
            ) -> fmi2Status {
                abi::get_string_status::<M>(c, k, v)
            }
            // Model Exchange functions: exported so that every importer resolves them, and
            // rejected, since this is a co-simulation FMU.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2EnterEventMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                _e: *mut fmi2EventInfo,
            ) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2NewDiscreteStates")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2EnterContinuousTimeMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                _np: fmi2Boolean,
                _e: *mut fmi2Boolean,
                _t: *mut fmi2Boolean,
            ) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2CompletedIntegratorStep")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, _t: f64) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2SetTime")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                _x: *const f64,
                _n: usize,
            ) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2SetContinuousStates")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                _x: *mut f64,
                _n: usize,
            ) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2GetDerivatives")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                _x: *mut f64,
                _n: usize,
            ) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2GetEventIndicators")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                _x: *mut f64,
                _n: usize,
            ) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2GetContinuousStates")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                _x: *mut f64,
                _n: usize,
            ) -> fmi2Status {
                abi::model_exchange_only::<M>(c, "fmi2GetNominalsOfContinuousStates")
            }
        }
    };
}
