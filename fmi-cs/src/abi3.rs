//! The FMI 3.0 C functions (FMI 3.0.1 chapters 2–4), generic over the model:
//! [`crate::export_fmi3!`] instantiates each as an `extern "C"` symbol of the FMU's shared
//! library, beside the FMI 2.0 ones.
//!
//! An FMI 3.0 instance is the same object as an FMI 2.0 one ([`crate::instance::Instance`]):
//! the same state machines (FMI 3.0's *Step Mode* is co-simulation's *stepComplete*; Model
//! Exchange's modes are those of FMI 2.0), the same checks, the same guards (NULL and magic
//! check, per-instance lock, `catch_unwind`), the same FMU state format. What differs is the
//! C surface: typed get/set (`Float64` for Real, `Int32` for Integer, `Int64` for
//! enumerations, `Boolean` as C `bool`), `fmi3EnterInitializationMode` carrying the
//! experiment, the resource *path* instead of a URI, the non-variadic logger, adjoint
//! derivatives. What the models do not have (clocks, configuration mode, event mode in
//! co-simulation, scheduled execution, Float32/Int8/…/Binary variables) is an `fmi3Error`
//! naming why.
//!
//! # Safety
//! As for [`crate::abi`]: the caller must pass pointers that are NULL or valid for the lengths
//! it passes. A C `bool` the importer passes is read as a byte (any nonzero byte is true), so
//! a malformed one cannot become an invalid Rust `bool`.

#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use crate::abi::{self, opt_str, run, slice, slice_mut};
use crate::describe3::time_vr;
use crate::ffi::*;
use crate::instance::{Failure, Interface, Standard};
use crate::log::Log;
use crate::model::{FmuModel, InstanceContext};
use crate::spec::Kind;
use std::ffi::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// An FMI 2.0 status as the FMI 3.0 one of the same meaning.
fn st(s: fmi2Status) -> fmi3Status {
    s.into()
}

pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// The generated FMI 3.0 modelDescription.xml (the non-standard export
/// `fmi3csModelDescription`), NUL-terminated and owned by the model's spec; NULL if it
/// cannot be generated.
pub fn model_description<M: FmuModel>() -> *const c_char {
    match M::spec().xml3_c() {
        Ok(c) => c.as_ptr(),
        Err(_) => std::ptr::null(),
    }
}

/// `fmi3InstantiateModelExchange` / `fmi3InstantiateCoSimulation` after their specific
/// arguments were checked.
unsafe fn instantiate<M: FmuModel + Clone>(
    fname: &'static str,
    interface: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    visible: u8,
    logging_on: u8,
    env: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
    refuse: Option<String>,
) -> fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let name = opt_str(instance_name).unwrap_or("");
        let log = Log::new_fmi3(callback, env, name, logging_on != 0);
        let spec = M::spec();
        let fail = |m: String| {
            log.error(&format!("{fname}: {m}"));
            std::ptr::null_mut()
        };
        if instance_name.is_null() || name.is_empty() {
            return fail("instanceName must be a non-empty string".into());
        }
        if let Some(why) = refuse {
            return fail(why);
        }
        if interface == Interface::ModelExchange && !spec.capabilities.model_exchange {
            return fail(format!(
                "'{}' has no Model Exchange interface",
                spec.model_identifier
            ));
        }
        let expected = match spec.xml_and_guid() {
            Ok((_, g)) => g,
            Err(e) => return fail(format!("cannot generate the model description: {e}")),
        };
        match opt_str(token) {
            Some(g) if g == expected => {}
            Some(g) => {
                return fail(format!(
                    "instantiationToken '{g}' does not match this FMU's '{expected}'"
                ))
            }
            None => return fail("instantiationToken is NULL".into()),
        }
        // FMI 3.0 section 2.3.1: an absolute path with a trailing separator, or NULL
        let resource_dir = match opt_str(resource_path) {
            None => Err("no resourcePath was given".to_string()),
            Some("") => Err("resourcePath is empty".to_string()),
            Some(p) => Ok(PathBuf::from(p)),
        };
        let ctx = InstanceContext {
            instance_name: name.to_string(),
            resource_dir,
            visible: visible != 0,
        };
        let report = || Log::new_fmi3(callback, env, name, true);
        abi::create::<M>(fname, ctx, log, interface, Standard::Fmi3, report)
    }));
    r.unwrap_or(std::ptr::null_mut())
}

pub unsafe fn instantiate_model_exchange<M: FmuModel + Clone>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    visible: u8,
    logging_on: u8,
    env: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
) -> fmi3Instance {
    instantiate::<M>(
        "fmi3InstantiateModelExchange",
        Interface::ModelExchange,
        instance_name,
        token,
        resource_path,
        visible,
        logging_on,
        env,
        callback,
        None,
    )
}

pub unsafe fn instantiate_co_simulation<M: FmuModel + Clone>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    visible: u8,
    logging_on: u8,
    event_mode_used: u8,
    _early_return_allowed: u8,
    _required_intermediate: *const fmi3ValueReference,
    _n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let refuse = (event_mode_used != 0).then(|| {
        "eventModeUsed = true, but the FMU has no event mode in co-simulation (hasEventMode = false)"
            .to_string()
    });
    instantiate::<M>(
        "fmi3InstantiateCoSimulation",
        Interface::CoSimulation,
        instance_name,
        token,
        resource_path,
        visible,
        logging_on,
        env,
        callback,
        refuse,
    )
}

/// `fmi3InstantiateScheduledExecution`: not supported (no clocks); logs why, returns NULL.
pub unsafe fn instantiate_scheduled_execution(
    instance_name: fmi3String,
    env: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let name = opt_str(instance_name).unwrap_or("");
        Log::new_fmi3(callback, env, name, true).error(
            "fmi3InstantiateScheduledExecution: the FMU has no ScheduledExecution interface (no clocks)",
        );
    }));
    std::ptr::null_mut()
}

pub unsafe fn free_instance<M: FmuModel + Clone>(c: fmi3Instance) {
    abi::free_instance::<M>(c)
}

pub unsafe fn set_debug_logging<M: FmuModel + Clone>(
    c: fmi3Instance,
    on: u8,
    n: usize,
    cats: *const fmi3String,
) -> fmi3Status {
    st(abi::set_debug_logging::<M>(
        c,
        "fmi3SetDebugLogging",
        (on != 0) as c_int,
        n,
        cats,
    ))
}

pub unsafe fn enter_initialization_mode<M: FmuModel + Clone>(
    c: fmi3Instance,
    tol_defined: u8,
    tol: f64,
    start: f64,
    stop_defined: u8,
    stop: f64,
) -> fmi3Status {
    st(run::<M>(c, "fmi3EnterInitializationMode", |i| {
        i.setup_experiment(
            (tol_defined != 0).then_some(tol),
            start,
            (stop_defined != 0).then_some(stop),
        )?;
        i.enter_initialization_mode()
    }))
}

pub unsafe fn exit_initialization_mode<M: FmuModel + Clone>(c: fmi3Instance) -> fmi3Status {
    st(abi::exit_initialization_mode::<M>(
        c,
        "fmi3ExitInitializationMode",
    ))
}

pub unsafe fn enter_event_mode<M: FmuModel + Clone>(c: fmi3Instance) -> fmi3Status {
    st(abi::enter_event_mode::<M>(c, "fmi3EnterEventMode"))
}

pub unsafe fn terminate<M: FmuModel + Clone>(c: fmi3Instance) -> fmi3Status {
    st(abi::terminate::<M>(c, "fmi3Terminate"))
}

pub unsafe fn reset<M: FmuModel + Clone>(c: fmi3Instance) -> fmi3Status {
    st(abi::reset::<M>(c, "fmi3Reset"))
}

/// Checks the `nValues` of a typed get/set: every variable of this FMU is a scalar.
fn scalar_values(nvr: usize, n_values: usize) -> Result<(), Failure> {
    if nvr == n_values {
        Ok(())
    } else {
        Err(Failure::Error(format!(
            "nValues = {n_values}, but the {nvr} variables are scalars (nValues must be {nvr})"
        )))
    }
}

/// A typed get/set (`fname`) of `nvr` scalars with `nv` values: the nValues check, then `f`.
unsafe fn typed<M: FmuModel + Clone>(
    c: fmi3Instance,
    fname: &'static str,
    nvr: usize,
    nv: usize,
    f: impl FnOnce(&mut crate::instance::Instance<M>) -> Result<fmi2Status, Failure>,
) -> fmi3Status {
    st(run::<M>(c, fname, |i| {
        scalar_values(nvr, nv)?;
        f(i)
    }))
}

/// Checks that every value reference of an Int32 (`enumeration` false) or Int64
/// (`enumeration` true) access is a variable of that FMI 3.0 type.
fn integer_kind<M: FmuModel>(vrs: &[u32], enumeration: bool) -> Result<(), Failure> {
    let spec = M::spec();
    for vr in vrs {
        let Some(v) = spec.variable(*vr) else {
            return Err(Failure::Error(format!("unknown value reference {vr}")));
        };
        let ok = match v.kind {
            Kind::Integer { .. } => !enumeration,
            Kind::Enumeration { .. } => enumeration,
            _ => false,
        };
        if !ok {
            return Err(Failure::Error(format!(
                "variable '{}' (value reference {vr}) is not of type {}",
                v.name,
                if enumeration {
                    "Enumeration (Int64 access)"
                } else {
                    "Int32"
                }
            )));
        }
    }
    Ok(())
}

pub unsafe fn get_float64<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut f64,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3GetFloat64", nvr, nv, |i| {
        let vrs = slice(vr, nvr, "valueReferences")?;
        let out = slice_mut(v, nv, "values")?;
        // the independent variable `time` (after the table's variables) is the instance's time
        let time = time_vr(M::spec());
        if !vrs.contains(&time) {
            return i.get_real(vrs, out);
        }
        for (r, o) in vrs.iter().zip(out.iter_mut()) {
            if *r == time {
                *o = i.time();
            } else {
                i.get_real(&[*r], std::slice::from_mut(o))?;
            }
        }
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn set_float64<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const f64,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3SetFloat64", nvr, nv, |i| {
        i.set_real(slice(vr, nvr, "valueReferences")?, slice(v, nv, "values")?)
    })
}

pub unsafe fn get_int32<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut i32,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3GetInt32", nvr, nv, |i| {
        let vrs = slice(vr, nvr, "valueReferences")?;
        integer_kind::<M>(vrs, false)?;
        i.get_integer(vrs, slice_mut(v, nv, "values")?)
    })
}

pub unsafe fn set_int32<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const i32,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3SetInt32", nvr, nv, |i| {
        let vrs = slice(vr, nvr, "valueReferences")?;
        integer_kind::<M>(vrs, false)?;
        i.set_integer(vrs, slice(v, nv, "values")?)
    })
}

pub unsafe fn get_int64<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut i64,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3GetInt64", nvr, nv, |i| {
        let vrs = slice(vr, nvr, "valueReferences")?;
        integer_kind::<M>(vrs, true)?;
        let out = slice_mut(v, nv, "values")?;
        let mut tmp = vec![0i32; nvr];
        let s = i.get_integer(vrs, &mut tmp)?;
        for (o, x) in out.iter_mut().zip(tmp) {
            *o = x.into();
        }
        Ok(s)
    })
}

pub unsafe fn set_int64<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const i64,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3SetInt64", nvr, nv, |i| {
        let vrs = slice(vr, nvr, "valueReferences")?;
        integer_kind::<M>(vrs, true)?;
        let mut vals = Vec::with_capacity(nvr);
        for x in slice(v, nv, "values")? {
            // out of the Int32 range is out of every enumeration of the FMU: let the
            // enumeration check name the variable and the valid items
            vals.push(i32::try_from(*x).unwrap_or(i32::MAX));
        }
        i.set_integer(vrs, &vals)
    })
}

pub unsafe fn get_boolean<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut u8,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3GetBoolean", nvr, nv, |i| {
        let vrs = slice(vr, nvr, "valueReferences")?;
        let out = slice_mut(v, nv, "values")?;
        let mut tmp = vec![false; nvr];
        let s = i.get_boolean(vrs, &mut tmp)?;
        for (o, b) in out.iter_mut().zip(tmp) {
            *o = b as u8;
        }
        Ok(s)
    })
}

pub unsafe fn set_boolean<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const u8,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3SetBoolean", nvr, nv, |i| {
        let vals: Vec<bool> = slice(v, nv, "values")?.iter().map(|b| *b != 0).collect();
        i.set_boolean(slice(vr, nvr, "valueReferences")?, &vals)
    })
}

pub unsafe fn get_string<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut fmi3String,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3GetString", nvr, nv, |i| {
        let vrs = slice(vr, nvr, "valueReferences")?;
        let out = slice_mut(v, nv, "values")?;
        let ptrs = i.get_string(vrs)?;
        out.copy_from_slice(&ptrs);
        Ok(fmi2Status::fmi2OK)
    })
}

pub unsafe fn set_string<M: FmuModel + Clone>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const fmi3String,
    nv: usize,
) -> fmi3Status {
    typed::<M>(c, "fmi3SetString", nvr, nv, |i| {
        let mut vals = Vec::with_capacity(nv);
        for p in slice(v, nv, "values")? {
            vals.push(
                opt_str(*p)
                    .ok_or_else(|| Failure::Error("a string value is NULL or not UTF-8".into()))?,
            );
        }
        i.set_string(slice(vr, nvr, "valueReferences")?, &vals)
    })
}

/// A typed get/set of a type the FMU has no variables of (Float32, Int8, …, Binary, Clock):
/// fine for no variables, an error naming the type otherwise.
pub unsafe fn no_variables_of_type<M: FmuModel + Clone>(
    c: fmi3Instance,
    fname: &'static str,
    type_name: &'static str,
    nvr: usize,
) -> fmi3Status {
    st(run::<M>(c, fname, |_| {
        if nvr == 0 {
            Ok(fmi2Status::fmi2OK)
        } else {
            Err(Failure::Error(format!(
                "the FMU has no variables of type {type_name} (its variables are Float64, Int32, Enumeration (Int64), Boolean and String)"
            )))
        }
    }))
}

/// A function for a capability the FMU does not have: an error with the reason.
pub unsafe fn unsupported<M: FmuModel + Clone>(
    c: fmi3Instance,
    fname: &'static str,
    reason: &'static str,
) -> fmi3Status {
    st(run::<M>(c, fname, |_| Err(Failure::Error(reason.into()))))
}

pub unsafe fn do_step<M: FmuModel + Clone>(
    c: fmi3Instance,
    t: f64,
    h: f64,
    _no_set_prior: u8,
    event_handling_needed: *mut u8,
    terminate_simulation: *mut u8,
    early_return: *mut u8,
    last_successful_time: *mut f64,
) -> fmi3Status {
    st(run::<M>(c, "fmi3DoStep", |i| {
        if event_handling_needed.is_null()
            || terminate_simulation.is_null()
            || early_return.is_null()
            || last_successful_time.is_null()
        {
            return Err(Failure::Error(
                "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL"
                    .into(),
            ));
        }
        *event_handling_needed = 0;
        *terminate_simulation = 0;
        *early_return = 0;
        let r = i.do_step(t, h);
        *last_successful_time = i.time();
        r
    }))
}

pub unsafe fn get_directional_derivative<M: FmuModel + Clone>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> fmi3Status {
    st(run::<M>(c, "fmi3GetDirectionalDerivative", |i| {
        if n_seed != n_knowns || n_sensitivity != n_unknowns {
            return Err(Failure::Error(format!(
                "nSeed = {n_seed} and nSensitivity = {n_sensitivity} must equal nKnowns = {n_knowns} and nUnknowns = {n_unknowns} (scalar variables)"
            )));
        }
        i.directional_derivative(
            slice(unknowns, n_unknowns, "unknowns")?,
            slice(knowns, n_knowns, "knowns")?,
            slice(seed, n_seed, "seed")?,
            slice_mut(sensitivity, n_sensitivity, "sensitivity")?,
        )
    }))
}

/// `fmi3GetAdjointDerivative`: sensitivity = Jᵀ · seed, J = ∂unknowns/∂knowns.
pub unsafe fn get_adjoint_derivative<M: FmuModel + Clone>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> fmi3Status {
    st(run::<M>(c, "fmi3GetAdjointDerivative", |i| {
        if n_seed != n_unknowns || n_sensitivity != n_knowns {
            return Err(Failure::Error(format!(
                "nSeed = {n_seed} and nSensitivity = {n_sensitivity} must equal nUnknowns = {n_unknowns} and nKnowns = {n_knowns} (scalar variables)"
            )));
        }
        let u = slice(unknowns, n_unknowns, "unknowns")?;
        let k = slice(knowns, n_knowns, "knowns")?;
        let w = slice(seed, n_seed, "seed")?;
        let out = slice_mut(sensitivity, n_sensitivity, "sensitivity")?;
        // one column J[:, j] per known: the directional derivative along e_j
        let mut col = vec![0.0; u.len()];
        for (j, o) in k.iter().zip(out.iter_mut()) {
            i.directional_derivative(u, &[*j], &[1.0], &mut col)?;
            *o = col.iter().zip(w).map(|(a, b)| a * b).sum();
        }
        Ok(fmi2Status::fmi2OK)
    }))
}

pub unsafe fn get_fmu_state<M: FmuModel + Clone>(
    c: fmi3Instance,
    s: *mut fmi3FMUState,
) -> fmi3Status {
    st(abi::get_fmu_state::<M>(c, "fmi3GetFMUState", s))
}

pub unsafe fn set_fmu_state<M: FmuModel + Clone>(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
    st(abi::set_fmu_state::<M>(c, "fmi3SetFMUState", s))
}

pub unsafe fn free_fmu_state<M: FmuModel + Clone>(
    c: fmi3Instance,
    s: *mut fmi3FMUState,
) -> fmi3Status {
    st(abi::free_fmu_state::<M>(c, "fmi3FreeFMUState", s))
}

pub unsafe fn serialized_fmu_state_size<M: FmuModel + Clone>(
    c: fmi3Instance,
    s: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    st(abi::serialized_fmu_state_size::<M>(
        c,
        "fmi3SerializedFMUStateSize",
        s,
        size,
    ))
}

pub unsafe fn serialize_fmu_state<M: FmuModel + Clone>(
    c: fmi3Instance,
    s: fmi3FMUState,
    buf: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    st(abi::serialize_fmu_state::<M>(
        c,
        "fmi3SerializeFMUState",
        s,
        buf as *mut fmi2Byte,
        size,
    ))
}

pub unsafe fn deserialize_fmu_state<M: FmuModel + Clone>(
    c: fmi3Instance,
    buf: *const fmi3Byte,
    size: usize,
    s: *mut fmi3FMUState,
) -> fmi3Status {
    st(abi::deserialize_fmu_state::<M>(
        c,
        "fmi3DeserializeFMUState",
        buf as *const fmi2Byte,
        size,
        s,
    ))
}

// ---- Model Exchange (FMI 3.0 chapter 3)

pub unsafe fn update_discrete_states<M: FmuModel + Clone>(
    c: fmi3Instance,
    need_update: *mut u8,
    terminate_simulation: *mut u8,
    nominals_changed: *mut u8,
    values_changed: *mut u8,
    next_defined: *mut u8,
    next_time: *mut f64,
) -> fmi3Status {
    st(run::<M>(c, "fmi3UpdateDiscreteStates", |i| {
        if need_update.is_null()
            || terminate_simulation.is_null()
            || nominals_changed.is_null()
            || values_changed.is_null()
            || next_defined.is_null()
            || next_time.is_null()
        {
            return Err(Failure::Error("an output argument is NULL".into()));
        }
        let u = i.new_discrete_states()?;
        *need_update = 0;
        *terminate_simulation = 0;
        *nominals_changed = 0;
        *values_changed = u.states_changed as u8;
        *next_defined = u.next_event_time.is_some() as u8;
        *next_time = u.next_event_time.unwrap_or(0.0);
        Ok(fmi2Status::fmi2OK)
    }))
}

pub unsafe fn enter_continuous_time_mode<M: FmuModel + Clone>(c: fmi3Instance) -> fmi3Status {
    st(abi::enter_continuous_time_mode::<M>(
        c,
        "fmi3EnterContinuousTimeMode",
    ))
}

pub unsafe fn completed_integrator_step<M: FmuModel + Clone>(
    c: fmi3Instance,
    _no_set_prior: u8,
    enter_event_mode: *mut u8,
    terminate_simulation: *mut u8,
) -> fmi3Status {
    st(run::<M>(c, "fmi3CompletedIntegratorStep", |i| {
        if enter_event_mode.is_null() || terminate_simulation.is_null() {
            return Err(Failure::Error(
                "enterEventMode or terminateSimulation is NULL".into(),
            ));
        }
        let (event, terminate) = i.completed_integrator_step()?;
        *enter_event_mode = event as u8;
        *terminate_simulation = terminate as u8;
        Ok(fmi2Status::fmi2OK)
    }))
}

pub unsafe fn set_time<M: FmuModel + Clone>(c: fmi3Instance, t: f64) -> fmi3Status {
    st(abi::set_time::<M>(c, "fmi3SetTime", t))
}

pub unsafe fn set_continuous_states<M: FmuModel + Clone>(
    c: fmi3Instance,
    x: *const f64,
    n: usize,
) -> fmi3Status {
    st(abi::set_continuous_states::<M>(
        c,
        "fmi3SetContinuousStates",
        x,
        n,
    ))
}

pub unsafe fn get_continuous_state_derivatives<M: FmuModel + Clone>(
    c: fmi3Instance,
    dx: *mut f64,
    n: usize,
) -> fmi3Status {
    st(abi::get_derivatives::<M>(
        c,
        "fmi3GetContinuousStateDerivatives",
        dx,
        n,
    ))
}

pub unsafe fn get_event_indicators<M: FmuModel + Clone>(
    c: fmi3Instance,
    z: *mut f64,
    n: usize,
) -> fmi3Status {
    st(abi::get_event_indicators::<M>(
        c,
        "fmi3GetEventIndicators",
        z,
        n,
    ))
}

pub unsafe fn get_continuous_states<M: FmuModel + Clone>(
    c: fmi3Instance,
    x: *mut f64,
    n: usize,
) -> fmi3Status {
    st(abi::get_continuous_states::<M>(
        c,
        "fmi3GetContinuousStates",
        x,
        n,
    ))
}

pub unsafe fn get_nominals_of_continuous_states<M: FmuModel + Clone>(
    c: fmi3Instance,
    x: *mut f64,
    n: usize,
) -> fmi3Status {
    st(abi::get_nominals_of_continuous_states::<M>(
        c,
        "fmi3GetNominalsOfContinuousStates",
        x,
        n,
    ))
}

/// `fmi3GetNumberOfEventIndicators` (0) and `fmi3GetNumberOfContinuousStates`.
pub unsafe fn get_number_of<M: FmuModel + Clone>(
    c: fmi3Instance,
    fname: &'static str,
    states: bool,
    n: *mut usize,
) -> fmi3Status {
    st(run::<M>(c, fname, |i| {
        if n.is_null() {
            return Err(Failure::Error("the output pointer is NULL".into()));
        }
        *n = i.number_of(states)?;
        Ok(fmi2Status::fmi2OK)
    }))
}
