//! [`export_fmi2!`](crate::export_fmi2): the FMI 2.0 C API (`fmi2Functions.h`) of a model
//! type, each function a thin `extern "C"` wrapper around [`crate::abi`].

/// Exports the complete FMI 2.0 C API (the co-simulation and the Model Exchange functions) for
/// the model type `$m`; a model without
/// [`Capabilities::model_exchange`](crate::Capabilities::model_exchange) refuses to be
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
