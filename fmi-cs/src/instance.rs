//! One FMU instance: the FMI 2.0 state machines of co-simulation (FMI 2.0 section 4.2.4) and
//! Model Exchange (section 3.2.3), and the checked dispatch of every call to the model. This module is safe Rust; [`crate::abi`] turns
//! the C arguments into slices and calls it.
//!
//! Every failure is logged (category `logStatusError`/`logStatusWarning`) with the name of the
//! function and the reason, and moves the instance to the state the standard prescribes:
//! `fmi2Error` → *error* (only get, reset, free, state and logging functions allowed),
//! `fmi2Discard` from `fmi2DoStep` → *stepFailed*, a caught panic → *fatal*. A Model Exchange
//! instance has no *stepComplete*/*stepFailed*: it leaves initialization into *eventMode* and
//! alternates between it and *continuousTimeMode*; a co-simulation instance never enters
//! those two.

use crate::bytes::{fnv1a, ByteReader, ByteWrite};
use crate::declare::Value;
use crate::ffi::fmi2Status;
use crate::log::Log;
use crate::model::{
    EventUpdate, Experiment, FmuModel, InstanceContext, ModelError, StepError, StepStatus,
};
use crate::spec::{BaseType, Causality, EnumType, Initial, Variability, Variable};
use std::ffi::CString;

/// The interface an instance was created for (`fmuType` of `fmi2Instantiate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    fn code(self) -> u8 {
        match self {
            Interface::CoSimulation => 1,
            Interface::ModelExchange => 0,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "co-simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// The standard whose C API an instance was created through: the state machines of FMI 2.0
/// and 3.0 differ in a few functions (see [`Instance::set_standard`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

/// The states of the FMI 2.0 state machines: a synchronous co-simulation slave's
/// (section 4.2.4) and a Model Exchange FMU's (section 3.2.3, *eventMode* and
/// *continuousTimeMode*).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
    EventMode,
    ContinuousTimeMode,
}

impl State {
    fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepFailed => "stepFailed",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
            State::EventMode => "eventMode",
            State::ContinuousTimeMode => "continuousTimeMode",
        }
    }

    /// The state's name in FMI 3.0 (sections 2.3, 3.2, 4.2): *Step Mode* for FMI 2.0's
    /// stepComplete and stepFailed, *Terminated* for its error state (2.3.1: after `fmi3Error`
    /// the FMU is in Terminated, from which an FMU state can be restored).
    fn name3(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "Initialization Mode",
            State::StepComplete => "Step Mode",
            State::StepFailed => "Step Mode",
            State::Terminated => "Terminated",
            State::Error => "Terminated",
            State::Fatal => "fatal",
            State::EventMode => "Event Mode",
            State::ContinuousTimeMode => "Continuous-Time Mode",
        }
    }

    fn code(self) -> u8 {
        self as u8
    }

    fn from_code(c: u8) -> Option<State> {
        use State::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
            Fatal,
            EventMode,
            ContinuousTimeMode,
        ]
        .get(c as usize)
        .copied()
    }
}

use State::*;

// The state sets below are those of both machines: a co-simulation instance never is in
// *eventMode*/*continuousTimeMode*, a Model Exchange one never in *stepComplete*/*stepFailed*.

/// States in which values may be read (FMI 2.0 tables of sections 3.2.3 and 4.2.4).
const GET_STATES: &[State] = &[
    InitializationMode,
    StepComplete,
    StepFailed,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
];
/// States in which values may be set (subject to per-variable rules).
const SET_STATES: &[State] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
];
/// Every state but *fatal*: FMU states may be got, set and serialized, debug logging set,
/// and the instance reset.
const LIVE_STATES: &[State] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
];
/// Model Exchange: where the states may be read (`fmi2GetContinuousStates`).
const ME_STATES_GET: &[State] = &[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
];
/// Model Exchange: where the derivatives may be read (`fmi2GetDerivatives`).
const ME_DERIVATIVES_GET: &[State] = &[EventMode, ContinuousTimeMode, Terminated, Error];
/// FMI 3.0 Model Exchange: where the states, derivatives, nominals and event indicators may
/// be read (sections 2.3.3 to 2.3.8, 3.2.1: Initialization, Event, Continuous-Time Mode,
/// Terminated).
const ME3_GET: &[State] = &[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
];
/// FMI 3.0: where `fmi3GetNumberOfContinuousStates`/`…EventIndicators` may be called
/// (sections 2.3.2 and 2.3.5: Instantiated and Event Mode, where a structural change could
/// have changed them).
const ME3_NUMBER_OF: &[State] = &[Instantiated, EventMode];
/// Model Exchange: where the nominals may be read.
const ME_NOMINALS_GET: &[State] = &[
    Instantiated,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
];

/// Why a call failed.
#[derive(Debug)]
pub enum Failure {
    Error(String),
    Discard(String),
}

type Res<T = ()> = Result<T, Failure>;

fn err<T>(msg: impl Into<String>) -> Res<T> {
    Err(Failure::Error(msg.into()))
}

/// What the set functions refuse of a value before the model sees it (a real that is not
/// finite, an enumeration value outside its items): [`Value::check`], the check the derived
/// `load` of an FMU state makes too.
fn layer_check<B, T: Value>(v: &Variable<B>, x: T, enum_types: &[EnumType]) -> Res {
    x.check(v, enum_types).map_err(Failure::Error)
}

/// A model's error about variable `v`, prefixed with its name.
fn named<B>(v: &Variable<B>, m: ModelError) -> Failure {
    Failure::Error(format!("'{}': {m}", v.name))
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Failure::Error(e.to_string())
    }
}

const STATE_MAGIC: &[u8; 8] = b"FMI2CSst";
/// 2: with the interface after the machine state.
const STATE_FORMAT: u32 = 2;

/// An instance of model `M` with its FMI bookkeeping.
pub struct Instance<M: FmuModel + Clone> {
    pub log: Log,
    ctx: InstanceContext,
    model: M,
    interface: Interface,
    standard: Standard,
    state: State,
    time: f64,
    experiment: Experiment,
    strings: Vec<CString>,
}

impl<M: FmuModel + Clone> Instance<M> {
    /// `fmi2Instantiate` after the C arguments were checked.
    pub fn new(ctx: InstanceContext, log: Log, interface: Interface) -> Result<Self, ModelError> {
        let model = M::instantiate(&ctx, &log)?;
        Ok(Instance {
            log,
            ctx,
            model,
            interface,
            standard: Standard::Fmi2,
            state: Instantiated,
            time: 0.0,
            experiment: Experiment {
                tolerance: None,
                start_time: 0.0,
                stop_time: None,
            },
            strings: Vec::new(),
        })
    }

    pub fn state(&self) -> State {
        self.state
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Makes this an instance of the FMI 3.0 API (created by `fmi3Instantiate…`). The
    /// differences from FMI 2.0's state machines (FMI 3.0.1 sections 2.3, 3.2.1): values with
    /// a start value may be read in Instantiated; Model Exchange enters Event Mode only from
    /// Continuous-Time Mode, sets the time only there and not before the start time, reads
    /// derivatives and nominals from Initialization Mode on (nominals not in Instantiated),
    /// and the numbers of states and event indicators are Model Exchange functions of
    /// Instantiated and Event Mode; messages use FMI 3.0's state names.
    pub fn set_standard(&mut self, standard: Standard) {
        self.standard = standard;
    }

    fn state_name(&self, s: State) -> &'static str {
        match self.standard {
            Standard::Fmi2 => s.name(),
            Standard::Fmi3 => s.name3(),
        }
    }

    /// Fails unless this instance was created for `interface` (the interface of the function
    /// called, which the logged message names before this text).
    fn require_interface(&self, interface: Interface) -> Res {
        if self.interface == interface {
            Ok(())
        } else {
            err(format!(
                "this is a {} function; this instance was instantiated for {}",
                interface.name(),
                self.interface.name()
            ))
        }
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Direct access to the model (for tests and tools, not used by the ABI).
    pub fn model(&mut self) -> &mut M {
        &mut self.model
    }

    /// Turns a result into a status, logging failures and moving to the error states.
    pub fn finish(&mut self, fname: &str, r: Res<fmi2Status>) -> fmi2Status {
        match r {
            Ok(s) => s,
            Err(Failure::Error(m)) => {
                self.log.error(&format!("{fname}: {m}"));
                if self.state != Fatal {
                    self.state = Error;
                }
                fmi2Status::fmi2Error
            }
            Err(Failure::Discard(m)) => {
                self.log.discard(&format!("{fname}: {m}"));
                // a Model Exchange discard (non-finite derivatives) asks the integrator for a
                // smaller step and leaves the state as it is
                if self.interface == Interface::CoSimulation {
                    self.state = StepFailed;
                }
                fmi2Status::fmi2Discard
            }
        }
    }

    /// Marks the instance as fatally broken (a caught panic).
    pub fn fatal(&mut self, fname: &str, what: &str) -> fmi2Status {
        self.state = Fatal;
        self.log.fatal(&format!(
            "{fname}: internal error ({what}); the instance can only be freed"
        ));
        fmi2Status::fmi2Fatal
    }

    fn require(&self, allowed: &[State]) -> Res {
        if allowed.contains(&self.state) {
            Ok(())
        } else {
            let mut names: Vec<&str> = allowed.iter().map(|s| self.state_name(*s)).collect();
            names.dedup();
            err(format!(
                "not allowed in state '{}' (allowed in: {})",
                self.state_name(self.state),
                names.join(", ")
            ))
        }
    }

    fn var(&self, vr: u32, ty: BaseType) -> Res<&'static Variable<M::Binding>> {
        let v = M::spec()
            .variable(vr)
            .ok_or_else(|| Failure::Error(format!("unknown value reference {vr}")))?;
        if v.kind.base_type() != ty {
            return err(format!(
                "variable '{}' (value reference {vr}) is of type {:?}, not {:?}",
                v.name,
                v.kind.base_type(),
                ty
            ));
        }
        Ok(v)
    }

    /// The per-variable rules of fmi2SetXXX (FMI 2.0 section 4.2.4, footnotes of the table).
    fn check_settable(&self, v: &Variable<M::Binding>) -> Res {
        let ok = match self.state {
            Instantiated => {
                v.variability != Variability::Constant
                    && (matches!(v.initial, Some(Initial::Exact) | Some(Initial::Approx))
                        || v.causality == Causality::Input)
            }
            InitializationMode => {
                v.variability != Variability::Constant
                    && (v.initial == Some(Initial::Exact) || v.causality == Causality::Input)
            }
            StepComplete | EventMode => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter
                        && v.variability == Variability::Tunable)
            }
            // FMI 2.0 section 3.2.3: only continuous inputs (states go through
            // fmi2SetContinuousStates)
            ContinuousTimeMode => {
                v.causality == Causality::Input && v.variability == Variability::Continuous
            }
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            err(format!(
                "variable '{}' ({:?}, {:?}) cannot be set in state '{}'",
                v.name,
                v.causality,
                v.variability,
                self.state_name(self.state)
            ))
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Res<fmi2Status> {
        self.require(LIVE_STATES)?;
        if categories.is_empty() {
            self.log.set_all(on);
        } else {
            for c in categories {
                self.log.set_category(c, on).map_err(Failure::Error)?;
            }
        }
        Ok(fmi2Status::fmi2OK)
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Res<fmi2Status> {
        self.require(&[Instantiated])?;
        if !start.is_finite() {
            return err(format!("startTime {start} is not finite"));
        }
        if let Some(s) = stop {
            if !s.is_finite() || s < start {
                return err(format!(
                    "stopTime {s} is not a finite time at or after startTime {start}"
                ));
            }
        }
        if let Some(t) = tolerance {
            if !t.is_finite() || t <= 0.0 {
                return err(format!("tolerance {t} is not positive and finite"));
            }
        }
        self.experiment = Experiment {
            tolerance,
            start_time: start,
            stop_time: stop,
        };
        self.time = start;
        Ok(fmi2Status::fmi2OK)
    }

    pub fn enter_initialization_mode(&mut self) -> Res<fmi2Status> {
        self.require(&[Instantiated])?;
        self.time = self.experiment.start_time;
        self.model
            .enter_initialization(&self.experiment, &self.log)?;
        self.state = InitializationMode;
        Ok(fmi2Status::fmi2OK)
    }

    pub fn exit_initialization_mode(&mut self) -> Res<fmi2Status> {
        self.require(&[InitializationMode])?;
        self.model.exit_initialization(&self.log)?;
        self.state = match self.interface {
            Interface::CoSimulation => StepComplete,
            Interface::ModelExchange => {
                self.model.start_model_exchange(self.time, &self.log)?;
                EventMode
            }
        };
        Ok(fmi2Status::fmi2OK)
    }

    pub fn terminate(&mut self) -> Res<fmi2Status> {
        self.require(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode])?;
        self.state = Terminated;
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2Reset`: back to the state after `fmi2Instantiate`, all values at their starts.
    pub fn reset(&mut self) -> Res<fmi2Status> {
        self.require(LIVE_STATES)?;
        self.model.reset(&self.ctx, &self.log)?;
        self.state = Instantiated;
        self.time = 0.0;
        self.experiment = Experiment {
            tolerance: None,
            start_time: 0.0,
            stop_time: None,
        };
        Ok(fmi2Status::fmi2OK)
    }

    /// Reads `vrs` (all of base type `ty`) through the model's accessor `get`.
    fn get_values<T>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        ty: BaseType,
        get: fn(&mut M, M::Binding) -> Result<T, ModelError>,
    ) -> Res<fmi2Status> {
        // FMI 3.0 section 2.3.2: in Instantiated the variables with a start value can be read
        let start_values = self.standard == Standard::Fmi3 && self.state == Instantiated;
        if !start_values {
            self.require(GET_STATES)?;
        }
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            let v = self.var(*vr, ty)?;
            if start_values
                && !(matches!(v.initial, Some(Initial::Exact) | Some(Initial::Approx))
                    || v.causality == Causality::Input)
            {
                return err(format!(
                    "variable '{}' has no start value, so it cannot be read in state '{}'",
                    v.name,
                    self.state_name(self.state)
                ));
            }
            *o = get(&mut self.model, v.binding).map_err(|m| named(v, m))?;
        }
        Ok(fmi2Status::fmi2OK)
    }

    /// Writes `vals` to `vrs` (base type `ty`) after the state rules of
    /// [`Instance::check_settable`] and the value check `check`, through the model's `set`.
    fn set_values<T: Copy>(
        &mut self,
        vrs: &[u32],
        vals: &[T],
        ty: BaseType,
        check: fn(&Variable<M::Binding>, T, &[EnumType]) -> Res,
        set: fn(&mut M, M::Binding, T) -> Result<(), ModelError>,
    ) -> Res<fmi2Status> {
        self.require(SET_STATES)?;
        for (vr, x) in vrs.iter().zip(vals) {
            let v = self.var(*vr, ty)?;
            self.check_settable(v)?;
            check(v, *x, &M::spec().enum_types)?;
            set(&mut self.model, v.binding, *x).map_err(|m| named(v, m))?;
        }
        Ok(fmi2Status::fmi2OK)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Res<fmi2Status> {
        self.get_values(vrs, out, BaseType::Real, M::get_real)
    }

    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Res<fmi2Status> {
        self.set_values(vrs, vals, BaseType::Real, layer_check, M::set_real)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Res<fmi2Status> {
        self.get_values(vrs, out, BaseType::Integer, M::get_integer)
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Res<fmi2Status> {
        self.set_values(vrs, vals, BaseType::Integer, layer_check, M::set_integer)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Res<fmi2Status> {
        self.get_values(vrs, out, BaseType::Boolean, M::get_boolean)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> Res<fmi2Status> {
        self.set_values(vrs, vals, BaseType::Boolean, layer_check, M::set_boolean)
    }

    /// Reads strings; the returned pointers stay valid until the next `get_string` call.
    pub fn get_string(&mut self, vrs: &[u32]) -> Res<Vec<*const std::ffi::c_char>> {
        self.require(GET_STATES)?;
        self.strings.clear();
        for vr in vrs {
            let v = self.var(*vr, BaseType::String)?;
            let s = self
                .model
                .get_string(v.binding)
                .map_err(|m| named(v, m))?
                .replace('\0', "?");
            self.strings.push(CString::new(s).unwrap_or_default());
        }
        Ok(self.strings.iter().map(|s| s.as_ptr()).collect())
    }

    pub fn set_string(&mut self, vrs: &[u32], vals: &[&str]) -> Res<fmi2Status> {
        self.require(SET_STATES)?;
        for (vr, x) in vrs.iter().zip(vals) {
            let v = self.var(*vr, BaseType::String)?;
            self.check_settable(v)?;
            self.model
                .set_string(v.binding, x)
                .map_err(|m| named(v, m))?;
        }
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2DoStep` (FMI 2.0 section 4.2.2).
    pub fn do_step(&mut self, t: f64, h: f64) -> Res<fmi2Status> {
        self.require_interface(Interface::CoSimulation)?;
        self.require(&[StepComplete])?;
        if !h.is_finite() || h <= 0.0 {
            return err(format!(
                "communicationStepSize {h} must be positive and finite"
            ));
        }
        if !t.is_finite() {
            return err(format!("currentCommunicationPoint {t} is not finite"));
        }
        let tol = 1e-9 * self.time.abs().max(h).max(1e-3);
        if (t - self.time).abs() > tol {
            return err(format!(
                "currentCommunicationPoint {t} does not continue the FMU's time {} (steps must neither skip nor repeat time)",
                self.time
            ));
        }
        if let Some(stop) = self.experiment.stop_time {
            if t + h > stop + 1e-9 * stop.abs().max(h).max(1e-3) {
                return err(format!("the step to {} passes the stopTime {stop}", t + h));
            }
        }
        match self.model.do_step(t, h, &self.log) {
            Ok(status) => {
                self.time = t + h;
                Ok(match status {
                    StepStatus::Ok => fmi2Status::fmi2OK,
                    StepStatus::Warning => fmi2Status::fmi2Warning,
                })
            }
            Err(StepError::Discard(m)) => Err(Failure::Discard(m.to_string())),
            Err(StepError::Error(m)) => Err(m.into()),
        }
    }

    /// `fmi2GetDirectionalDerivative`: dvUnknown = J · dvKnown.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Res<fmi2Status> {
        self.require(GET_STATES)?;
        if !M::spec().capabilities.provides_directional_derivative {
            return err("this FMU does not provide directional derivatives");
        }
        let kv: Vec<_> = knowns
            .iter()
            .map(|k| self.var(*k, BaseType::Real))
            .collect::<Res<_>>()?;
        for (u, out) in unknowns.iter().zip(dv_unknown.iter_mut()) {
            let uv = self.var(*u, BaseType::Real)?;
            let mut acc = 0.0;
            for (k, dk) in kv.iter().zip(dv_known) {
                acc += self
                    .model
                    .partial_derivative(uv.binding, k.binding)
                    .map_err(|m| {
                        Failure::Error(format!("d '{}' / d '{}': {m}", uv.name, k.name))
                    })?
                    * dk;
            }
            *out = acc;
        }
        Ok(fmi2Status::fmi2OK)
    }

    /// The complete instance state as a self-describing byte string (format in the crate docs).
    pub fn save_state(&self) -> Res<Vec<u8>> {
        self.require(LIVE_STATES)?;
        let spec = M::spec();
        let (_, guid) = spec.xml_and_guid().map_err(Failure::Error)?;
        let mut out = Vec::with_capacity(1024);
        out.extend_from_slice(STATE_MAGIC);
        out.put_u32(STATE_FORMAT);
        out.put_str(&spec.model_identifier);
        out.put_str(guid);
        out.put_u32(M::STATE_VERSION);
        out.put_u8(self.state.code());
        out.put_u8(self.interface.code());
        out.put_f64(self.time);
        out.put_f64(self.experiment.start_time);
        out.put_f64(self.experiment.stop_time.unwrap_or(f64::NAN));
        out.put_f64(self.experiment.tolerance.unwrap_or(f64::NAN));
        let mut payload = Vec::new();
        self.model.save_state(&mut payload)?;
        out.put_u64(payload.len() as u64);
        out.extend_from_slice(&payload);
        let sum = fnv1a(&out);
        out.put_u64(sum);
        Ok(out)
    }

    /// Parses a state buffer and applies it to a copy of the model; nothing changes on error.
    fn parse_state(&self, bytes: &[u8]) -> Result<(M, State, f64, Experiment), ModelError> {
        let spec = M::spec();
        let bad = |reason: String| ModelError::InvalidState { reason };
        let (_, guid) = spec.xml_and_guid().map_err(|e| ModelError::InvalidState {
            reason: format!("cannot generate the model description: {e}"),
        })?;
        if bytes.len() < STATE_MAGIC.len() + 8 || &bytes[..8] != STATE_MAGIC {
            return Err(bad("not an FMU state of this FMI layer (bad magic)".into()));
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        let mut sb = [0u8; 8];
        sb.copy_from_slice(sum);
        if fnv1a(body) != u64::from_le_bytes(sb) {
            return Err(bad(
                "FMU state checksum mismatch (truncated or corrupted buffer)".into(),
            ));
        }
        let mut r = ByteReader::new(&body[8..]);
        let fmt = r.u32()?;
        if fmt != STATE_FORMAT {
            return Err(bad(format!(
                "FMU state format {fmt} is not supported (expected {STATE_FORMAT})"
            )));
        }
        let id = r.str()?;
        if id != spec.model_identifier {
            return Err(bad(format!(
                "FMU state belongs to FMU '{id}', not '{}'",
                spec.model_identifier
            )));
        }
        let g = r.str()?;
        if g != guid {
            return Err(bad(format!(
                "FMU state was written by another version of '{id}' (guid {g}, expected {guid})"
            )));
        }
        let ver = r.u32()?;
        if ver != M::STATE_VERSION {
            return Err(bad(format!(
                "FMU state version {ver} is not supported (expected {})",
                M::STATE_VERSION
            )));
        }
        // Only states in which a state can be saved: a buffer claiming 'fatal' would leave an
        // instance that not even fmi2Reset can recover.
        let code = r.u8()?;
        let st = State::from_code(code)
            .filter(|s| LIVE_STATES.contains(s))
            .ok_or_else(|| bad(format!("FMU state: invalid machine state {code}")))?;
        let interface = r.u8()?;
        if interface != self.interface.code() {
            return Err(bad(format!(
                "FMU state of a {} instance cannot be set in a {} instance",
                if interface == Interface::ModelExchange.code() {
                    Interface::ModelExchange.name()
                } else {
                    Interface::CoSimulation.name()
                },
                self.interface.name()
            )));
        }
        let (co_simulation_only, model_exchange_only) = (
            matches!(st, StepComplete | StepFailed),
            matches!(st, EventMode | ContinuousTimeMode),
        );
        if (self.interface == Interface::ModelExchange && co_simulation_only)
            || (self.interface == Interface::CoSimulation && model_exchange_only)
        {
            return Err(bad(format!(
                "FMU state: machine state '{}' is not one of a {} instance",
                st.name(),
                self.interface.name()
            )));
        }
        let time = r.f64()?;
        let start = r.f64()?;
        let stop = r.f64()?;
        let tol = r.f64()?;
        // The checksum only detects accidents: check what the state machine relies on (a NaN
        // time would pass every "does not continue the FMU's time" comparison of fmi2DoStep).
        if !time.is_finite() || !start.is_finite() {
            return Err(bad(format!(
                "FMU state: time {time} or start time {start} is not finite"
            )));
        }
        if !(stop.is_nan() || stop.is_finite()) || !(tol.is_nan() || (tol.is_finite() && tol > 0.0))
        {
            return Err(bad(format!(
                "FMU state: stop time {stop} or tolerance {tol} is invalid"
            )));
        }
        let n = r.u64()? as usize;
        let payload = r.take(n)?;
        if r.remaining() != 0 {
            return Err(bad("FMU state: trailing bytes".into()));
        }
        let mut model = self.model.clone();
        let mut pr = ByteReader::new(payload);
        model.load_state(&mut pr)?;
        if pr.remaining() != 0 {
            return Err(bad("FMU state: trailing bytes in the model payload".into()));
        }
        let exp = Experiment {
            tolerance: (!tol.is_nan()).then_some(tol),
            start_time: start,
            stop_time: (!stop.is_nan()).then_some(stop),
        };
        Ok((model, st, time, exp))
    }

    /// Checks a state buffer without applying it (`fmi2DeSerializeFMUstate`).
    pub fn check_state(&self, bytes: &[u8]) -> Res {
        self.require(LIVE_STATES)?;
        self.parse_state(bytes).map(|_| ()).map_err(Failure::from)
    }

    /// `fmi2SetFMUstate`.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Res<fmi2Status> {
        self.require(LIVE_STATES)?;
        let (model, st, time, exp) = self.parse_state(bytes)?;
        self.model = model;
        self.state = st;
        self.time = time;
        self.experiment = exp;
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&self) -> Res<f64> {
        self.require_interface(Interface::CoSimulation)?;
        self.require(&[StepComplete, StepFailed, Terminated])?;
        Ok(self.time)
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: this slave never asks to terminate.
    pub fn terminated_status(&self) -> Res<bool> {
        self.require_interface(Interface::CoSimulation)?;
        self.require(&[StepComplete, StepFailed, Terminated])?;
        Ok(false)
    }

    // ---- Model Exchange (FMI 2.0 sections 3.2.1-3.2.3)

    /// Checks that an ME array has one entry per continuous state.
    fn require_states_len(&self, n: usize, what: &str) -> Res {
        let nx = M::spec().states().len();
        if n == nx {
            Ok(())
        } else {
            err(format!(
                "{what} has {n} elements, but the FMU has {nx} continuous states (nx = {nx})"
            ))
        }
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Res<fmi2Status> {
        if self.standard == Standard::Fmi3 && self.interface == Interface::CoSimulation {
            return err(
                "co-simulation without event mode (eventModeUsed = false; the FMUs declare hasEventMode = false) has no Event Mode",
            );
        }
        self.require_interface(Interface::ModelExchange)?;
        match self.standard {
            Standard::Fmi2 => self.require(&[EventMode, ContinuousTimeMode])?,
            Standard::Fmi3 => self.require(&[ContinuousTimeMode])?,
        }
        self.model.enter_event_mode(self.time)?;
        self.state = EventMode;
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2NewDiscreteStates`: the model's event update at the current time.
    pub fn new_discrete_states(&mut self) -> Res<EventUpdate> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(&[EventMode])?;
        let u = self.model.update_discrete_states(self.time, &self.log)?;
        if let Some(t) = u.next_event_time {
            if !t.is_finite() || t < self.time {
                return err(format!(
                    "internal: next event time {t} is not a finite time at or after {}",
                    self.time
                ));
            }
        }
        Ok(u)
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Res<fmi2Status> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(&[EventMode])?;
        self.state = ContinuousTimeMode;
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2CompletedIntegratorStep`: this layer's models have no step events; returns
    /// (enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&mut self) -> Res<(bool, bool)> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(&[ContinuousTimeMode])?;
        Ok((false, false))
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, t: f64) -> Res<fmi2Status> {
        self.require_interface(Interface::ModelExchange)?;
        match self.standard {
            Standard::Fmi2 => self.require(&[EventMode, ContinuousTimeMode])?,
            Standard::Fmi3 => self.require(&[ContinuousTimeMode])?,
        }
        if !t.is_finite() {
            return err(format!("time {t} is not finite"));
        }
        // FMI 3.0 section 3.2.1: time >= startTime
        if self.standard == Standard::Fmi3 && t < self.experiment.start_time {
            return err(format!(
                "time {t} is before startTime {}",
                self.experiment.start_time
            ));
        }
        self.time = t;
        self.model.set_time(t);
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Res<fmi2Status> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(&[ContinuousTimeMode])?;
        self.require_states_len(x.len(), "x")?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let name = M::spec()
                .variable(M::spec().states()[i])
                .map_or("?", |v| v.name.as_str());
            return err(format!("x[{i}] ('{name}') = {} is not finite", x[i]));
        }
        if !x.is_empty() {
            self.model.set_continuous_states(x)?;
        }
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Res<fmi2Status> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(ME_STATES_GET)?;
        self.require_states_len(x.len(), "x")?;
        if !x.is_empty() {
            self.model.continuous_states(x)?;
        }
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2GetDerivatives`; non-finite derivatives are an `fmi2Discard` (the integrator may
    /// retry with a smaller step).
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Res<fmi2Status> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(match self.standard {
            Standard::Fmi2 => ME_DERIVATIVES_GET,
            Standard::Fmi3 => ME3_GET,
        })?;
        self.require_states_len(dx.len(), "derivatives")?;
        if !dx.is_empty() {
            self.model.derivatives(dx)?;
        }
        if dx.iter().any(|v| !v.is_finite()) {
            return Err(Failure::Discard(
                "the derivatives are not finite (states or inputs too large?)".into(),
            ));
        }
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2GetNominalsOfContinuousStates`.
    pub fn get_nominals(&mut self, out: &mut [f64]) -> Res<fmi2Status> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(match self.standard {
            Standard::Fmi2 => ME_NOMINALS_GET,
            Standard::Fmi3 => ME3_GET,
        })?;
        self.require_states_len(out.len(), "x_nominal")?;
        if !out.is_empty() {
            self.model.nominals(out)?;
        }
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi2GetEventIndicators`: the models of this layer have none.
    pub fn get_event_indicators(&mut self, n: usize) -> Res<fmi2Status> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(ME_STATES_GET)?;
        if n != 0 {
            return err(format!(
                "ni = {n}, but the FMU has no event indicators (numberOfEventIndicators = 0)"
            ));
        }
        Ok(fmi2Status::fmi2OK)
    }

    /// `fmi3GetNumberOfContinuousStates` (`states`) and `fmi3GetNumberOfEventIndicators`
    /// (this layer's models have none).
    pub fn number_of(&mut self, states: bool) -> Res<usize> {
        self.require_interface(Interface::ModelExchange)?;
        self.require(ME3_NUMBER_OF)?;
        Ok(if states { M::spec().states().len() } else { 0 })
    }
}
