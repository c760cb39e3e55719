//! The FMI 2.0 C functions, generic over the model. [`crate::export_fmi2!`] instantiates each
//! of them as an `extern "C"` symbol of the FMU's shared library.
//!
//! Every function: checks its pointer arguments (a NULL component or a NULL array with a
//! nonzero length is an `fmi2Error`, logged when the instance is known), locks the instance
//! (a concurrent or re-entrant call on the same instance gets `fmi2Error` instead of a data
//! race), and runs behind `catch_unwind` (a panic becomes `fmi2Fatal`, never an unwinding
//! across the C boundary).
//!
//! # Safety
//! All functions here are `unsafe`: the caller (the importer) must pass pointers that are
//! either NULL or valid for the lengths it passes, as the FMI 2.0 standard requires.

#![allow(clippy::missing_safety_doc)] // one contract for all: see the module docs

use crate::ffi::*;
use crate::instance::{Failure, Instance, Interface, Standard};
use crate::log::Log;
use crate::model::{FmuModel, InstanceContext};
use std::ffi::{c_char, c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

use fmi2Status::*;

/// The object behind an `fmi2Component`.
pub struct Component<M: FmuModel + Clone> {
    magic: u64,
    inner: Mutex<Instance<M>>,
}

/// The object behind an `fmi2FMUstate`.
struct SavedState {
    magic: u64,
    bytes: Vec<u8>,
}

const SAVED_STATE_SALT: u64 = 0x5a5a_0f0f_1234_8765;

fn magic<M: FmuModel>() -> u64 {
    M::spec().magic()
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_string()
    }
}

/// Runs `f` on the instance behind `c`, with all the guards described in the module docs.
unsafe fn with_instance<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &str,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    let comp = &*(c as *const Component<M>);
    if comp.magic != magic::<M>() {
        return fmi2Error;
    }
    let Ok(mut inst) = comp.inner.try_lock() else {
        return fmi2Error;
    };
    if inst.log.calls_enabled() {
        inst.log.call(fname);
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut inst))) {
        Ok(s) => s,
        Err(p) => {
            let t = panic_text(p.as_ref());
            inst.fatal(fname, &t)
        }
    }
}

/// Checks an array argument: NULL is allowed only with length 0.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Failure::Error(format!(
            "{what} is NULL but its length is {n}"
        )))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

pub(crate) unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    what: &str,
) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Failure::Error(format!(
            "{what} is NULL but its length is {n}"
        )))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

pub(crate) unsafe fn opt_str<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// Runs a checked operation and converts its result to a status.
pub(crate) unsafe fn run<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    f: impl FnOnce(&mut Instance<M>) -> Result<fmi2Status, Failure>,
) -> fmi2Status {
    with_instance::<M>(c, fname, |inst| {
        let r = f(inst);
        inst.finish(fname, r)
    })
}

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate` (FMI 2.0 section 2.1.5).
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: FmuModel + Clone>(
    instance_name: fmi2String,
    fmu_type: c_int,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    let r = catch_unwind(AssertUnwindSafe(|| {
        let fns = &*functions;
        let name = opt_str(instance_name).unwrap_or("");
        let log = Log::new(fns.logger, fns.componentEnvironment, name, logging_on != 0);
        let spec = M::spec();
        let fail = |m: String| {
            log.error(&format!("fmi2Instantiate: {m}"));
            std::ptr::null_mut()
        };
        if instance_name.is_null() || name.is_empty() {
            return fail("instanceName must be a non-empty string".into());
        }
        let interface = match fmu_type {
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE if spec.capabilities.model_exchange => Interface::ModelExchange,
            FMI2_MODEL_EXCHANGE => {
                return fail(format!(
                    "fmuType 0 (fmi2ModelExchange) is not supported: '{}' is a co-simulation FMU only (fmi2CoSimulation = 1)",
                    spec.model_identifier
                ))
            }
            _ => {
                return fail(format!(
                    "fmuType {fmu_type} is not an fmi2Type (fmi2ModelExchange = 0, fmi2CoSimulation = 1)"
                ))
            }
        };
        let expected = match spec.xml_and_guid() {
            Ok((_, g)) => g,
            Err(e) => return fail(format!("cannot generate the model description: {e}")),
        };
        match opt_str(guid) {
            Some(g) if g == expected => {}
            Some(g) => {
                return fail(format!(
                    "GUID '{g}' does not match this FMU's GUID '{expected}'"
                ))
            }
            None => return fail("fmuGUID is NULL".into()),
        }
        let resource_dir = match opt_str(resource_location) {
            None => Err("no fmuResourceLocation was given".to_string()),
            Some(uri) => crate::uri::resource_dir_from_uri(uri),
        };
        let ctx = InstanceContext {
            instance_name: name.to_string(),
            resource_dir,
            visible: visible != 0,
        };
        let report = || Log::new(fns.logger, fns.componentEnvironment, name, true);
        create::<M>(
            "fmi2Instantiate",
            ctx,
            log,
            interface,
            Standard::Fmi2,
            report,
        )
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// The instance of a checked instantiation (both standards): the model is instantiated,
/// boxed behind its magic number, and returned as the C handle; on a model error, the error
/// is logged through a new `report` logger (the first one was moved into the failed
/// constructor) and NULL returned.
pub(crate) fn create<M: FmuModel + Clone>(
    fname: &str,
    ctx: InstanceContext,
    log: Log,
    interface: Interface,
    standard: Standard,
    report: impl FnOnce() -> Log,
) -> fmi2Component {
    if let Err(e) = &ctx.resource_dir {
        log.info(&format!("{fname}: {e}"));
    }
    match Instance::<M>::new(ctx, log, interface) {
        Ok(mut inst) => {
            inst.set_standard(standard);
            let b = Box::new(Component {
                magic: magic::<M>(),
                inner: Mutex::new(inst),
            });
            Box::into_raw(b) as fmi2Component
        }
        Err(e) => {
            report().error(&format!("{fname}: {e}"));
            std::ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance`.
pub unsafe fn free_instance<M: FmuModel + Clone>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let comp = c as *mut Component<M>;
    if (*comp).magic != magic::<M>() {
        return;
    }
    (*comp).magic = 0;
    let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(comp))));
}

pub unsafe fn set_debug_logging<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    on: fmi2Boolean,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    run::<M>(c, fname, |inst| {
        let cats = slice(cats, n, "categories")?;
        let mut names = Vec::with_capacity(n);
        for p in cats {
            names.push(
                opt_str(*p)
                    .ok_or_else(|| Failure::Error("a category is NULL or not UTF-8".into()))?,
            );
        }
        inst.set_debug_logging(on != 0, &names)
    })
}

pub unsafe fn setup_experiment<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    tol_defined: fmi2Boolean,
    tol: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    run::<M>(c, fname, |inst| {
        inst.setup_experiment(
            (tol_defined != 0).then_some(tol),
            start,
            (stop_defined != 0).then_some(stop),
        )
    })
}

pub unsafe fn enter_initialization_mode<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
) -> fmi2Status {
    run::<M>(c, fname, |i| i.enter_initialization_mode())
}

pub unsafe fn exit_initialization_mode<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
) -> fmi2Status {
    run::<M>(c, fname, |i| i.exit_initialization_mode())
}

pub unsafe fn terminate<M: FmuModel + Clone>(c: fmi2Component, fname: &'static str) -> fmi2Status {
    run::<M>(c, fname, |i| i.terminate())
}

pub unsafe fn reset<M: FmuModel + Clone>(c: fmi2Component, fname: &'static str) -> fmi2Status {
    run::<M>(c, fname, |i| i.reset())
}

pub unsafe fn get_real<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    v: *mut f64,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        i.get_real(slice(vr, n, "vr")?, slice_mut(v, n, "value")?)
    })
}

pub unsafe fn set_real<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    v: *const f64,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        i.set_real(slice(vr, n, "vr")?, slice(v, n, "value")?)
    })
}

pub unsafe fn get_integer<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    v: *mut c_int,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        i.get_integer(slice(vr, n, "vr")?, slice_mut(v, n, "value")?)
    })
}

pub unsafe fn set_integer<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    v: *const c_int,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        i.set_integer(slice(vr, n, "vr")?, slice(v, n, "value")?)
    })
}

pub unsafe fn get_boolean<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        let vrs = slice(vr, n, "vr")?;
        let out = slice_mut(v, n, "value")?;
        let mut tmp = vec![false; n];
        let s = i.get_boolean(vrs, &mut tmp)?;
        for (o, b) in out.iter_mut().zip(tmp) {
            *o = b as fmi2Boolean;
        }
        Ok(s)
    })
}

pub unsafe fn set_boolean<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        let vals: Vec<bool> = slice(v, n, "value")?.iter().map(|b| *b != 0).collect();
        i.set_boolean(slice(vr, n, "vr")?, &vals)
    })
}

pub unsafe fn get_string<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    v: *mut fmi2String,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        let vrs = slice(vr, n, "vr")?;
        let out = slice_mut(v, n, "value")?;
        let ptrs = i.get_string(vrs)?;
        out.copy_from_slice(&ptrs);
        Ok(fmi2OK)
    })
}

pub unsafe fn set_string<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    v: *const fmi2String,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        let mut vals = Vec::with_capacity(n);
        for p in slice(v, n, "value")? {
            vals.push(
                opt_str(*p)
                    .ok_or_else(|| Failure::Error("a string value is NULL or not UTF-8".into()))?,
            );
        }
        i.set_string(slice(vr, n, "vr")?, &vals)
    })
}

pub unsafe fn do_step<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    t: f64,
    h: f64,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    run::<M>(c, fname, |i| i.do_step(t, h))
}

pub unsafe fn cancel_step<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        Err(Failure::Error(
            "fmi2DoStep always completes synchronously; there is no step to cancel".into(),
        ))
    })
}

#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    vu: *const u32,
    nu: usize,
    vk: *const u32,
    nk: usize,
    dvk: *const f64,
    dvu: *mut f64,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        i.directional_derivative(
            slice(vu, nu, "vUnknown_ref")?,
            slice(vk, nk, "vKnown_ref")?,
            slice(dvk, nk, "dvKnown")?,
            slice_mut(dvu, nu, "dvUnknown")?,
        )
    })
}

pub unsafe fn set_real_input_derivatives<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    _vr: *const u32,
    _n: usize,
    _o: *const c_int,
    _v: *const f64,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        Err(Failure::Error(
            "input derivatives are not supported (canInterpolateInputs=false)".into(),
        ))
    })
}

pub unsafe fn get_real_output_derivatives<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    _vr: *const u32,
    _n: usize,
    _o: *const c_int,
    _v: *mut f64,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        Err(Failure::Error(
            "output derivatives are not provided (maxOutputDerivativeOrder=0)".into(),
        ))
    })
}

pub unsafe fn get_status<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    kind: c_int,
    _v: *mut c_int,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        Err(Failure::Error(format!(
            "status kind {kind}: fmi2DoStep never returns fmi2Pending, no status to query"
        )))
    })
}

pub unsafe fn get_real_status<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    kind: c_int,
    v: *mut f64,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        if kind != FMI2_LAST_SUCCESSFUL_TIME {
            return Err(Failure::Error(format!(
                "status kind {kind} is not a real status (fmi2LastSuccessfulTime = 2)"
            )));
        }
        let out = slice_mut(v, 1, "value")?;
        out[0] = i.last_successful_time()?;
        Ok(fmi2OK)
    })
}

pub unsafe fn get_integer_status<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    kind: c_int,
    _v: *mut c_int,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        Err(Failure::Error(format!(
            "status kind {kind} is not an integer status"
        )))
    })
}

pub unsafe fn get_boolean_status<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    kind: c_int,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        if kind != FMI2_TERMINATED {
            return Err(Failure::Error(format!(
                "status kind {kind} is not a boolean status (fmi2Terminated = 3)"
            )));
        }
        let out = slice_mut(v, 1, "value")?;
        out[0] = i.terminated_status()? as fmi2Boolean;
        Ok(fmi2OK)
    })
}

pub unsafe fn get_string_status<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    kind: c_int,
    _v: *mut fmi2String,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        Err(Failure::Error(format!(
            "status kind {kind}: fmi2DoStep never returns fmi2Pending, no status string"
        )))
    })
}

/// Reads the saved state behind an `fmi2FMUstate` handle.
unsafe fn saved<'a, M: FmuModel>(s: fmi2FMUstate) -> Result<&'a mut SavedState, Failure> {
    if s.is_null() {
        return Err(Failure::Error("FMUstate is NULL".into()));
    }
    let st = &mut *(s as *mut SavedState);
    if st.magic != magic::<M>() ^ SAVED_STATE_SALT {
        return Err(Failure::Error(
            "FMUstate was not created by this FMU (or was freed)".into(),
        ));
    }
    Ok(st)
}

pub unsafe fn get_fmu_state<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        if s.is_null() {
            return Err(Failure::Error("FMUstate pointer is NULL".into()));
        }
        let bytes = i.save_state()?;
        if (*s).is_null() {
            let b = Box::new(SavedState {
                magic: magic::<M>() ^ SAVED_STATE_SALT,
                bytes,
            });
            *s = Box::into_raw(b) as fmi2FMUstate;
        } else {
            saved::<M>(*s)?.bytes = bytes;
        }
        Ok(fmi2OK)
    })
}

pub unsafe fn set_fmu_state<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    s: fmi2FMUstate,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        let st = saved::<M>(s)?;
        i.restore_state(&st.bytes)
    })
}

pub unsafe fn free_fmu_state<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        if s.is_null() || (*s).is_null() {
            return Ok(fmi2OK);
        }
        let st = saved::<M>(*s)?;
        st.magic = 0;
        drop(Box::from_raw(st as *mut SavedState));
        *s = std::ptr::null_mut();
        Ok(fmi2OK)
    })
}

pub unsafe fn serialized_fmu_state_size<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        let st = saved::<M>(s)?;
        if size.is_null() {
            return Err(Failure::Error("size pointer is NULL".into()));
        }
        *size = st.bytes.len();
        Ok(fmi2OK)
    })
}

pub unsafe fn serialize_fmu_state<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    s: fmi2FMUstate,
    buf: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    run::<M>(c, fname, |_| {
        let st = saved::<M>(s)?;
        if size < st.bytes.len() {
            return Err(Failure::Error(format!(
                "buffer of {size} bytes is too small for the state ({} bytes, see fmi2SerializedFMUstateSize)",
                st.bytes.len()
            )));
        }
        let out = slice_mut(buf as *mut u8, st.bytes.len(), "serializedState")?;
        out.copy_from_slice(&st.bytes);
        Ok(fmi2OK)
    })
}

pub unsafe fn deserialize_fmu_state<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    buf: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        if s.is_null() {
            return Err(Failure::Error("FMUstate pointer is NULL".into()));
        }
        let bytes = slice(buf as *const u8, size, "serializedState")?;
        i.check_state(bytes)?;
        if (*s).is_null() {
            let b = Box::new(SavedState {
                magic: magic::<M>() ^ SAVED_STATE_SALT,
                bytes: bytes.to_vec(),
            });
            *s = Box::into_raw(b) as fmi2FMUstate;
        } else {
            saved::<M>(*s)?.bytes = bytes.to_vec();
        }
        Ok(fmi2OK)
    })
}

// ---- Model Exchange (FMI 2.0 section 3.2)

pub unsafe fn enter_event_mode<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
) -> fmi2Status {
    run::<M>(c, fname, |i| i.enter_event_mode())
}

pub unsafe fn new_discrete_states<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        if info.is_null() {
            return Err(Failure::Error("eventInfo is NULL".into()));
        }
        let u = i.new_discrete_states()?;
        let info = &mut *info;
        info.newDiscreteStatesNeeded = fmi2False;
        info.terminateSimulation = fmi2False;
        info.nominalsOfContinuousStatesChanged = fmi2False;
        info.valuesOfContinuousStatesChanged = u.states_changed as fmi2Boolean;
        info.nextEventTimeDefined = u.next_event_time.is_some() as fmi2Boolean;
        info.nextEventTime = u.next_event_time.unwrap_or(0.0);
        Ok(fmi2OK)
    })
}

pub unsafe fn enter_continuous_time_mode<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
) -> fmi2Status {
    run::<M>(c, fname, |i| i.enter_continuous_time_mode())
}

pub unsafe fn completed_integrator_step<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    _no_set_fmu_state_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        if enter_event_mode.is_null() || terminate_simulation.is_null() {
            return Err(Failure::Error(
                "enterEventMode or terminateSimulation is NULL".into(),
            ));
        }
        let (event, terminate) = i.completed_integrator_step()?;
        *enter_event_mode = event as fmi2Boolean;
        *terminate_simulation = terminate as fmi2Boolean;
        Ok(fmi2OK)
    })
}

pub unsafe fn set_time<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    t: f64,
) -> fmi2Status {
    run::<M>(c, fname, |i| i.set_time(t))
}

pub unsafe fn set_continuous_states<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    x: *const f64,
    nx: usize,
) -> fmi2Status {
    run::<M>(c, fname, |i| i.set_continuous_states(slice(x, nx, "x")?))
}

pub unsafe fn get_derivatives<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    dx: *mut f64,
    nx: usize,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        i.get_derivatives(slice_mut(dx, nx, "derivatives")?)
    })
}

pub unsafe fn get_event_indicators<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    z: *mut f64,
    ni: usize,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        slice_mut(z, ni, "eventIndicators")?;
        i.get_event_indicators(ni)
    })
}

pub unsafe fn get_continuous_states<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    x: *mut f64,
    nx: usize,
) -> fmi2Status {
    run::<M>(c, fname, |i| {
        i.get_continuous_states(slice_mut(x, nx, "x")?)
    })
}

pub unsafe fn get_nominals_of_continuous_states<M: FmuModel + Clone>(
    c: fmi2Component,
    fname: &'static str,
    x: *mut f64,
    nx: usize,
) -> fmi2Status {
    run::<M>(c, fname, |i| i.get_nominals(slice_mut(x, nx, "x_nominal")?))
}

/// The generated modelDescription.xml (the non-standard export `fmi2csModelDescription`),
/// NUL-terminated and owned by the model's spec; NULL if it cannot be generated.
pub fn model_description<M: FmuModel>() -> *const c_char {
    match M::spec().xml_c() {
        Some(c) => c.as_ptr(),
        None => std::ptr::null(),
    }
}
