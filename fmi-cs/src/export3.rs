//! [`export_fmi3!`](crate::export_fmi3): the FMI 3.0 C API (`fmi3Functions.h`) of a model
//! type, each function a thin `extern "C"` wrapper around [`crate::abi3`].

/// Exports the complete FMI 3.0 C API (`fmi3Functions.h` of FMI 3.0.1: co-simulation, Model
/// Exchange when the model has it, and the scheduled-execution and clock functions as errors)
/// for the model type `$m`, plus the non-standard `fmi3csModelDescription()` that returns the
/// generated FMI 3.0 modelDescription.xml. Invoke it once, in the `cdylib` crate of the FMU,
/// beside [`export_fmi2!`](crate::export_fmi2): one binary serves both standards (every
/// symbol of FMI 3.0 has the prefix `fmi3`).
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
