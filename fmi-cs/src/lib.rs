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
//! - [`abi`], [`abi3`]: the `unsafe` C entry points of FMI 2.0 and 3.0: pointer and length
//!   checks, per-instance lock, `catch_unwind` around everything;
//! - [`instance`]: the FMI 2.0 state machines of co-simulation (section 4.2.4) and Model
//!   Exchange (section 3.2.3), checked value access by value reference against the variable
//!   table, FMU state (de)serialization;
//! - [`model`]: the trait a model implements and its error type [`ModelError`];
//! - [`spec`]: the variable table (plain data);
//! - [`declare`]: the table declared as the fields of a struct, `#[derive(FmiVariables)]`
//!   (the rows, the binding enum, start values and checked typed get/set), and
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
//! into an instance of its interface), f64 time, start, stop (NaN: none), tolerance (NaN: none), u64 payload
//! length, the model's payload, u64 FNV-1a checksum of everything before it; integers
//! little-endian, strings as u64 length + UTF-8. A buffer of another FMU, another GUID (model
//! version) or another format version, and any truncated or altered buffer, is rejected.

// the derive's generated code names `::fmi_cs`, also inside this crate's own tests
extern crate self as fmi_cs;

pub mod abi;
pub mod abi3;
pub mod bytes;
pub mod declare;
pub mod describe;
pub mod describe3;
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

/// Exports the complete FMI 2.0 C API (the co-simulation and the Model Exchange functions) for
/// the model type `$m`; a model without [`Capabilities::model_exchange`] refuses to be
/// instantiated as `fmi2ModelExchange`.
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
                abi::set_debug_logging::<M>(c, "fmi2SetDebugLogging", on, n, cats)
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
                abi::setup_experiment::<M>(c, "fmi2SetupExperiment", td, tol, t0, sd, t1)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                abi::enter_initialization_mode::<M>(c, "fmi2EnterInitializationMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                abi::exit_initialization_mode::<M>(c, "fmi2ExitInitializationMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                abi::terminate::<M>(c, "fmi2Terminate")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                abi::reset::<M>(c, "fmi2Reset")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut f64,
            ) -> fmi2Status {
                abi::get_real::<M>(c, "fmi2GetReal", vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut c_int,
            ) -> fmi2Status {
                abi::get_integer::<M>(c, "fmi2GetInteger", vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                abi::get_boolean::<M>(c, "fmi2GetBoolean", vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                abi::get_string::<M>(c, "fmi2GetString", vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const f64,
            ) -> fmi2Status {
                abi::set_real::<M>(c, "fmi2SetReal", vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const c_int,
            ) -> fmi2Status {
                abi::set_integer::<M>(c, "fmi2SetInteger", vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                abi::set_boolean::<M>(c, "fmi2SetBoolean", vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                abi::set_string::<M>(c, "fmi2SetString", vr, n, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                abi::get_fmu_state::<M>(c, "fmi2GetFMUstate", s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                abi::set_fmu_state::<M>(c, "fmi2SetFMUstate", s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                abi::free_fmu_state::<M>(c, "fmi2FreeFMUstate", s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                n: *mut usize,
            ) -> fmi2Status {
                abi::serialized_fmu_state_size::<M>(c, "fmi2SerializedFMUstateSize", s, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                n: usize,
            ) -> fmi2Status {
                abi::serialize_fmu_state::<M>(c, "fmi2SerializeFMUstate", s, b, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                n: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                abi::deserialize_fmu_state::<M>(c, "fmi2DeSerializeFMUstate", b, n, s)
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
                abi::get_directional_derivative::<M>(
                    c,
                    "fmi2GetDirectionalDerivative",
                    vu,
                    nu,
                    vk,
                    nk,
                    dk,
                    du,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                o: *const c_int,
                v: *const f64,
            ) -> fmi2Status {
                abi::set_real_input_derivatives::<M>(c, "fmi2SetRealInputDerivatives", vr, n, o, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const u32,
                n: usize,
                o: *const c_int,
                v: *mut f64,
            ) -> fmi2Status {
                abi::get_real_output_derivatives::<M>(
                    c,
                    "fmi2GetRealOutputDerivatives",
                    vr,
                    n,
                    o,
                    v,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: f64,
                h: f64,
                np: fmi2Boolean,
            ) -> fmi2Status {
                abi::do_step::<M>(c, "fmi2DoStep", t, h, np)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                abi::cancel_step::<M>(c, "fmi2CancelStep")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut c_int,
            ) -> fmi2Status {
                abi::get_status::<M>(c, "fmi2GetStatus", k, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut f64,
            ) -> fmi2Status {
                abi::get_real_status::<M>(c, "fmi2GetRealStatus", k, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut c_int,
            ) -> fmi2Status {
                abi::get_integer_status::<M>(c, "fmi2GetIntegerStatus", k, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                abi::get_boolean_status::<M>(c, "fmi2GetBooleanStatus", k, v)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: c_int,
                v: *mut fmi2String,
            ) -> fmi2Status {
                abi::get_string_status::<M>(c, "fmi2GetStringStatus", k, v)
            }
            // Model Exchange (FMI 2.0 section 3.2); a co-simulation-only FMU rejects
            // fmuType fmi2ModelExchange, so these reach only instances created for it
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                abi::enter_event_mode::<M>(c, "fmi2EnterEventMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                e: *mut fmi2EventInfo,
            ) -> fmi2Status {
                abi::new_discrete_states::<M>(c, "fmi2NewDiscreteStates", e)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                abi::enter_continuous_time_mode::<M>(c, "fmi2EnterContinuousTimeMode")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                np: fmi2Boolean,
                e: *mut fmi2Boolean,
                t: *mut fmi2Boolean,
            ) -> fmi2Status {
                abi::completed_integrator_step::<M>(c, "fmi2CompletedIntegratorStep", np, e, t)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: f64) -> fmi2Status {
                abi::set_time::<M>(c, "fmi2SetTime", t)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const f64,
                n: usize,
            ) -> fmi2Status {
                abi::set_continuous_states::<M>(c, "fmi2SetContinuousStates", x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                x: *mut f64,
                n: usize,
            ) -> fmi2Status {
                abi::get_derivatives::<M>(c, "fmi2GetDerivatives", x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                x: *mut f64,
                n: usize,
            ) -> fmi2Status {
                abi::get_event_indicators::<M>(c, "fmi2GetEventIndicators", x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut f64,
                n: usize,
            ) -> fmi2Status {
                abi::get_continuous_states::<M>(c, "fmi2GetContinuousStates", x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut f64,
                n: usize,
            ) -> fmi2Status {
                abi::get_nominals_of_continuous_states::<M>(
                    c,
                    "fmi2GetNominalsOfContinuousStates",
                    x,
                    n,
                )
            }
        }
    };
}

/// Exports the complete FMI 3.0 C API (`fmi3Functions.h` of FMI 3.0.1: co-simulation, Model
/// Exchange when the model has it, and the scheduled-execution and clock functions as errors)
/// for the model type `$m`, plus the non-standard `fmi3csModelDescription()` that returns the
/// generated FMI 3.0 modelDescription.xml. Invoke it once, in the `cdylib` crate of the FMU,
/// beside [`export_fmi2!`]: one binary serves both standards (every symbol of FMI 3.0 has the
/// prefix `fmi3`).
#[macro_export]
macro_rules! export_fmi3 {
    ($m:ty) => {
        #[doc(hidden)]
        pub mod __fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use std::ffi::c_char;
            use $crate::abi3;
            use $crate::ffi::*;
            type M = $m;

            #[no_mangle]
            pub extern "C" fn fmi3csModelDescription() -> *const c_char {
                abi3::model_description::<M>()
            }
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                abi3::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                on: u8,
                n: usize,
                cats: *const fmi3String,
            ) -> fmi3Status {
                abi3::set_debug_logging::<M>(c, on, n, cats)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                token: fmi3String,
                res: fmi3String,
                visible: u8,
                logging: u8,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                abi3::instantiate_model_exchange::<M>(name, token, res, visible, logging, env, log)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                res: fmi3String,
                visible: u8,
                logging: u8,
                event_mode_used: u8,
                early_return_allowed: u8,
                required: *const u32,
                n_required: usize,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                intermediate: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                abi3::instantiate_co_simulation::<M>(
                    name,
                    token,
                    res,
                    visible,
                    logging,
                    event_mode_used,
                    early_return_allowed,
                    required,
                    n_required,
                    env,
                    log,
                    intermediate,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: fmi3String,
                _token: fmi3String,
                _res: fmi3String,
                _visible: u8,
                _logging: u8,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback,
                _lock: fmi3PreemptionCallback,
                _unlock: fmi3PreemptionCallback,
            ) -> fmi3Instance {
                abi3::instantiate_scheduled_execution(name, env, log)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                abi3::free_instance::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                td: u8,
                tol: f64,
                t0: f64,
                sd: u8,
                t1: f64,
            ) -> fmi3Status {
                abi3::enter_initialization_mode::<M>(c, td, tol, t0, sd, t1)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                abi3::exit_initialization_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                abi3::enter_event_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                abi3::terminate::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                abi3::reset::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *mut f32,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetFloat32", "Float32", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *const f32,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetFloat32", "Float32", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *mut i8,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetInt8", "Int8", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *const i8,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetInt8", "Int8", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *mut u8,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetUInt8", "UInt8", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *const u8,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetUInt8", "UInt8", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *mut i16,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetInt16", "Int16", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *const i16,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetInt16", "Int16", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *mut u16,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetUInt16", "UInt16", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *const u16,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetUInt16", "UInt16", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *mut u32,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetUInt32", "UInt32", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *const u32,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetUInt32", "UInt32", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *mut u64,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetUInt64", "UInt64", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *const u64,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetUInt64", "UInt64", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *mut f64,
                nv: usize,
            ) -> fmi3Status {
                abi3::get_float64::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *const f64,
                nv: usize,
            ) -> fmi3Status {
                abi3::set_float64::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *mut i32,
                nv: usize,
            ) -> fmi3Status {
                abi3::get_int32::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *const i32,
                nv: usize,
            ) -> fmi3Status {
                abi3::set_int32::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *mut i64,
                nv: usize,
            ) -> fmi3Status {
                abi3::get_int64::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *const i64,
                nv: usize,
            ) -> fmi3Status {
                abi3::set_int64::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *mut u8,
                nv: usize,
            ) -> fmi3Status {
                abi3::get_boolean::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *const u8,
                nv: usize,
            ) -> fmi3Status {
                abi3::set_boolean::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *mut fmi3String,
                nv: usize,
            ) -> fmi3Status {
                abi3::get_string::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                c: fmi3Instance,
                vr: *const u32,
                n: usize,
                v: *const fmi3String,
                nv: usize,
            ) -> fmi3Status {
                abi3::set_string::<M>(c, vr, n, v, nv)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _sizes: *mut usize,
                _v: *mut fmi3Binary,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetBinary", "Binary", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _sizes: *const usize,
                _v: *const fmi3Binary,
                _nv: usize,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetBinary", "Binary", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *mut u8,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3GetClock", "Clock", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                c: fmi3Instance,
                _vr: *const u32,
                n: usize,
                _v: *const u8,
            ) -> fmi3Status {
                abi3::no_variables_of_type::<M>(c, "fmi3SetClock", "Clock", n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3EnterConfigurationMode", "the FMU has no structural parameters (no configuration mode)")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3ExitConfigurationMode", "the FMU has no structural parameters (no configuration mode)")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates = false")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3EnterStepMode", "the co-simulation interface has no event mode (hasEventMode = false): it is in step mode after initialization")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(c: fmi3Instance, _vr: *const u32, _n: usize, _i: *mut f64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3GetIntervalDecimal", "the FMU has no clocks")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(c: fmi3Instance, _vr: *const u32, _n: usize, _counters: *mut u64, _r: *mut u64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3GetIntervalFraction", "the FMU has no clocks")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(c: fmi3Instance, _vr: *const u32, _n: usize, _s: *mut f64) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3GetShiftDecimal", "the FMU has no clocks")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(c: fmi3Instance, _vr: *const u32, _n: usize, _counters: *mut u64, _r: *mut u64) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3GetShiftFraction", "the FMU has no clocks")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: fmi3Instance, _vr: *const u32, _n: usize, _i: *const f64) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3SetIntervalDecimal", "the FMU has no clocks")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(c: fmi3Instance, _vr: *const u32, _n: usize, _counters: *const u64, _r: *const u64) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3SetIntervalFraction", "the FMU has no clocks")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(c: fmi3Instance, _vr: *const u32, _n: usize, _s: *const f64) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3SetShiftDecimal", "the FMU has no clocks")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(c: fmi3Instance, _vr: *const u32, _n: usize, _counters: *const u64, _r: *const u64) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3SetShiftFraction", "the FMU has no clocks")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(c: fmi3Instance, _clock: u32, _t: f64) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3ActivateModelPartition", "the FMU has no ScheduledExecution interface (no clocks)")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: fmi3Instance, _vr: u32, _n: *mut usize) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3GetNumberOfVariableDependencies", "providesPerElementDependencies = false: the dependencies are those of the ModelStructure")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(c: fmi3Instance, _dep: u32, _ed: *mut usize, _ind: *mut u32, _ei: *mut usize, _k: *mut fmi3DependencyKind, _n: usize) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3GetVariableDependencies", "providesPerElementDependencies = false: the dependencies are those of the ModelStructure")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: fmi3Instance, _vr: *const u32, _n: usize, _o: *const i32, _v: *mut f64, _nv: usize) -> fmi3Status {
                abi3::unsupported::<M>(c, "fmi3GetOutputDerivatives", "output derivatives are not provided (maxOutputDerivativeOrder = 0)")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(
                c: fmi3Instance,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                abi3::get_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                abi3::set_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                c: fmi3Instance,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                abi3::free_fmu_state::<M>(c, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                s: fmi3FMUState,
                n: *mut usize,
            ) -> fmi3Status {
                abi3::serialized_fmu_state_size::<M>(c, s, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
                b: *mut u8,
                n: usize,
            ) -> fmi3Status {
                abi3::serialize_fmu_state::<M>(c, s, b, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                b: *const u8,
                n: usize,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                abi3::deserialize_fmu_state::<M>(c, b, n, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                u: *const u32,
                nu: usize,
                k: *const u32,
                nk: usize,
                seed: *const f64,
                ns: usize,
                sens: *mut f64,
                nsens: usize,
            ) -> fmi3Status {
                abi3::get_directional_derivative::<M>(c, u, nu, k, nk, seed, ns, sens, nsens)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                u: *const u32,
                nu: usize,
                k: *const u32,
                nk: usize,
                seed: *const f64,
                ns: usize,
                sens: *mut f64,
                nsens: usize,
            ) -> fmi3Status {
                abi3::get_adjoint_derivative::<M>(c, u, nu, k, nk, seed, ns, sens, nsens)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                need: *mut u8,
                term: *mut u8,
                nominals: *mut u8,
                values: *mut u8,
                defined: *mut u8,
                next: *mut f64,
            ) -> fmi3Status {
                abi3::update_discrete_states::<M>(c, need, term, nominals, values, defined, next)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                abi3::enter_continuous_time_mode::<M>(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                np: u8,
                e: *mut u8,
                t: *mut u8,
            ) -> fmi3Status {
                abi3::completed_integrator_step::<M>(c, np, e, t)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: f64) -> fmi3Status {
                abi3::set_time::<M>(c, t)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                c: fmi3Instance,
                x: *const f64,
                n: usize,
            ) -> fmi3Status {
                abi3::set_continuous_states::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                c: fmi3Instance,
                x: *mut f64,
                n: usize,
            ) -> fmi3Status {
                abi3::get_continuous_state_derivatives::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                c: fmi3Instance,
                x: *mut f64,
                n: usize,
            ) -> fmi3Status {
                abi3::get_event_indicators::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                c: fmi3Instance,
                x: *mut f64,
                n: usize,
            ) -> fmi3Status {
                abi3::get_continuous_states::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: fmi3Instance,
                x: *mut f64,
                n: usize,
            ) -> fmi3Status {
                abi3::get_nominals_of_continuous_states::<M>(c, x, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                c: fmi3Instance,
                n: *mut usize,
            ) -> fmi3Status {
                abi3::get_number_of::<M>(c, "fmi3GetNumberOfEventIndicators", false, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                c: fmi3Instance,
                n: *mut usize,
            ) -> fmi3Status {
                abi3::get_number_of::<M>(c, "fmi3GetNumberOfContinuousStates", true, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: f64,
                h: f64,
                np: u8,
                event: *mut u8,
                term: *mut u8,
                early: *mut u8,
                last: *mut f64,
            ) -> fmi3Status {
                abi3::do_step::<M>(c, t, h, np, event, term, early, last)
            }
        }
    };
}
