//! The trait a model implements to become an FMI 2.0 co-simulation FMU.
//!
//! The trait is plain Rust: no pointers, no C types. The layer ([`crate::instance`]) checks
//! every call against the FMI 2.0 state machine and the variable table before it reaches the
//! model, so a model sees only value references that exist, with the right type, in a state
//! where the access is allowed, and finite real values.

use crate::bytes::ByteReader;
use crate::describe::Described;
use crate::log::Log;
use crate::spec::BaseType;
use std::path::PathBuf;

/// What the importer told `fmi2Instantiate` (FMI 2.0 section 2.1.5).
#[derive(Debug, Clone)]
pub struct InstanceContext {
    pub instance_name: String,
    /// The decoded `fmuResourceLocation`: `Ok(dir)`, or why it could not be used.
    pub resource_dir: Result<PathBuf, String>,
    pub visible: bool,
}

/// The experiment set by `fmi2SetupExperiment` (FMI 2.0 section 2.1.6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub tolerance: Option<f64>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

/// Why a model rejected a call. The layer logs it (category `logStatusError` or, for a
/// discarded step, `logStatusWarning`) after the name of the FMI function and, for value
/// access, the name of the variable; its `Display` text is the message.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// A value given to a parameter is outside what it accepts; rejected when it is set. Message: `"{name} {requirement}, got {value}"`.
    InvalidValue {
        name: String,
        value: f64,
        /// What the value must satisfy, e.g. "must be > 0".
        requirement: String,
    },
    /// The parameters do not form a valid model; found when the model is built.
    /// Message: `"invalid parameter {name} = {value}: {reason}"`.
    InvalidParameter {
        name: String,
        value: f64,
        reason: String,
    },
    /// A structural parameter was set after initialization.
    ChangeAfterInitialization,
    /// The variable is not of the base type of the access (the layer checks this first).
    WrongType { expected: BaseType },
    /// The variable cannot be set (the layer checks causality first).
    NotSettable,
    /// A directional derivative the model does not define.
    NoDerivative { reason: &'static str },
    /// A communication step size the model cannot take.
    InvalidStepSize { h: f64, reason: String },
    /// A state or output is no longer finite after a step (`fmi2Discard`).
    NotFinite { what: &'static str },
    /// The FMU's resources/ folder cannot be used (from `fmuResourceLocation`).
    ResourceLocation { reason: String },
    /// A resource file cannot be read or is invalid.
    Resource { path: PathBuf, reason: String },
    /// A controller synthesis at initialization failed.
    Synthesis {
        design: String,
        sample_period: f64,
        reason: String,
    },
    /// A numerical computation failed (discretization, anti-windup gain, ...).
    Numerical { reason: String },
    /// A serialized FMU state is truncated, corrupt or of another model.
    InvalidState { reason: String },
    /// An internal inconsistency (a bug of the model).
    Internal(&'static str),
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelError::InvalidValue {
                name,
                value,
                requirement,
            } => write!(f, "{name} {requirement}, got {value}"),
            ModelError::InvalidParameter {
                name,
                value,
                reason,
            } => write!(f, "invalid parameter {name} = {value}: {reason}"),
            ModelError::ChangeAfterInitialization => {
                write!(f, "the model structure cannot change after initialization")
            }
            ModelError::WrongType { expected } => write!(f, "not a {expected:?} variable"),
            ModelError::NotSettable => write!(f, "this variable cannot be set"),
            ModelError::NoDerivative { reason } => write!(f, "{reason}"),
            ModelError::InvalidStepSize { h, reason } => {
                write!(f, "communicationStepSize {h} s {reason}")
            }
            ModelError::NotFinite { what } => {
                write!(f, "{what} is no longer finite (inputs too large?)")
            }
            ModelError::ResourceLocation { reason } => {
                write!(f, "the model reads its resources/ folder, but {reason}")
            }
            ModelError::Resource { path, reason } => write!(f, "{}: {reason}", path.display()),
            ModelError::Synthesis {
                design,
                sample_period,
                reason,
            } => write!(
                f,
                "synthesis of the {design} controller at sample_period {sample_period} s failed: {reason}"
            ),
            ModelError::Numerical { reason } => write!(f, "{reason}"),
            ModelError::InvalidState { reason } => write!(f, "{reason}"),
            ModelError::Internal(what) => write!(f, "internal: {what}"),
        }
    }
}

impl std::error::Error for ModelError {}

impl From<crate::bytes::BytesError> for ModelError {
    fn from(e: crate::bytes::BytesError) -> Self {
        ModelError::InvalidState { reason: e.0 }
    }
}

/// The outcome of a completed `doStep`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepStatus {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`: the step was completed, but the results may not be what the master
    /// expects; the model has logged why (category `logStatusWarning`).
    Warning,
}

/// The outcome of a failed `doStep`.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// `fmi2Discard`: the step could not be completed (e.g. a result would not be finite);
    /// the instance goes to the *stepFailed* state.
    Discard(ModelError),
    /// `fmi2Error`: the call was invalid (e.g. a step that is not a multiple of a period).
    Error(ModelError),
}

/// What `fmi2NewDiscreteStates` reports after a model's event update (FMI 2.0 section 3.2.2,
/// `fmi2EventInfo`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventUpdate {
    /// The next time event, if any (`nextEventTimeDefined`, `nextEventTime`).
    pub next_event_time: Option<f64>,
    /// The update changed continuous states (`valuesOfContinuousStatesChanged`).
    pub states_changed: bool,
}

/// Periodic time events for a sampled model in Model Exchange: sample instants at
/// `t0 + k·period`, k = 0, 1, 2, … (computed from k, so they do not drift).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleClock {
    t0: f64,
    period: f64,
    /// Index of the next sample instant.
    next: u64,
}

impl SampleClock {
    /// A clock whose first instant is `t0` (`period` > 0 and finite, checked by the model).
    pub fn new(t0: f64, period: f64) -> Self {
        SampleClock {
            t0,
            period,
            next: 0,
        }
    }

    /// Appends an optional clock to a serialized model state (tag byte, t0, period, next).
    pub fn write_optional(clock: Option<&SampleClock>, out: &mut Vec<u8>) {
        use crate::bytes::ByteWrite;
        match clock {
            None => out.put_u8(0),
            Some(c) => {
                out.put_u8(1);
                out.put_f64(c.t0);
                out.put_f64(c.period);
                out.put_u64(c.next);
            }
        }
    }

    /// Reads what [`SampleClock::write_optional`] wrote; a corrupt clock is an error.
    pub fn read_optional(r: &mut ByteReader<'_>) -> Result<Option<SampleClock>, ModelError> {
        match r.u8()? {
            0 => Ok(None),
            1 => {
                let (t0, period, next) = (r.f64()?, r.f64()?, r.u64()?);
                let ok = t0.is_finite() && period.is_finite() && period > 0.0;
                if ok {
                    Ok(Some(SampleClock { t0, period, next }))
                } else {
                    Err(ModelError::InvalidState {
                        reason: format!("state has an invalid sample clock ({t0}, {period})"),
                    })
                }
            }
            b => Err(ModelError::InvalidState {
                reason: format!("state has an invalid sample clock tag {b}"),
            }),
        }
    }

    /// The next sample instant.
    pub fn next_time(&self) -> f64 {
        self.t0 + self.next as f64 * self.period
    }

    /// Whether a sample instant is due at `t` (reached within rounding); if so the clock moves
    /// past `t`, so that an event iteration at the same instant samples once.
    pub fn take_due(&mut self, t: f64) -> bool {
        let tol = 1e-9 * self.period.max(t.abs() * 1e-3);
        if t < self.next_time() - tol {
            return false;
        }
        while self.next_time() <= t + tol {
            self.next += 1;
        }
        true
    }
}

/// A model served through the FMI 2.0 co-simulation interface and, if its
/// [`crate::Capabilities::model_exchange`] is set, the Model Exchange interface.
///
/// Errors are [`ModelError`]s: the layer logs them (category `logStatusError`) with the name
/// of the function and returns `fmi2Error`.
pub trait FmuModel: Sized + Send + 'static {
    /// Per-variable data the model uses to dispatch a value reference.
    type Binding: Copy + Send + Sync + 'static;

    /// Version of the model's serialized state; a buffer of another version is rejected.
    const STATE_VERSION: u32;

    /// The variable table with its generated XML (built once per process; immutable).
    fn spec() -> &'static Described<Self::Binding>;

    /// Creates an instance with all variables at their start values (`fmi2Instantiate`).
    fn instantiate(ctx: &InstanceContext, log: &Log) -> Result<Self, ModelError>;

    /// `fmi2Reset`: every variable back at its start value, as after `fmi2Instantiate`. The
    /// default instantiates the model again; a model that read resources at instantiation may
    /// keep them. On an error the model is left as it was.
    fn reset(&mut self, ctx: &InstanceContext, log: &Log) -> Result<(), ModelError> {
        *self = Self::instantiate(ctx, log)?;
        Ok(())
    }

    /// Reads a real; an `Err` (e.g. outputs before the parameters form a valid model) is
    /// reported as `fmi2Error`.
    fn get_real(&mut self, b: Self::Binding) -> Result<f64, ModelError>;
    fn set_real(&mut self, b: Self::Binding, value: f64) -> Result<(), ModelError>;

    fn get_integer(&mut self, _b: Self::Binding) -> Result<i32, ModelError> {
        Err(ModelError::WrongType {
            expected: BaseType::Integer,
        })
    }
    fn set_integer(&mut self, _b: Self::Binding, _value: i32) -> Result<(), ModelError> {
        Err(ModelError::WrongType {
            expected: BaseType::Integer,
        })
    }
    fn get_boolean(&mut self, _b: Self::Binding) -> Result<bool, ModelError> {
        Err(ModelError::WrongType {
            expected: BaseType::Boolean,
        })
    }
    fn set_boolean(&mut self, _b: Self::Binding, _value: bool) -> Result<(), ModelError> {
        Err(ModelError::WrongType {
            expected: BaseType::Boolean,
        })
    }
    fn get_string(&mut self, _b: Self::Binding) -> Result<String, ModelError> {
        Err(ModelError::WrongType {
            expected: BaseType::String,
        })
    }
    fn set_string(&mut self, _b: Self::Binding, _value: &str) -> Result<(), ModelError> {
        Err(ModelError::WrongType {
            expected: BaseType::String,
        })
    }

    /// `fmi2EnterInitializationMode`.
    fn enter_initialization(&mut self, _exp: &Experiment, _log: &Log) -> Result<(), ModelError> {
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: validate the parameters and prepare the simulation.
    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError>;

    /// `fmi2DoStep` from `t` to `t + h` (`h > 0`, finite, checked by the layer).
    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<StepStatus, StepError>;

    /// ∂unknown/∂known at the current point (`fmi2GetDirectionalDerivative`).
    fn partial_derivative(
        &mut self,
        _unknown: Self::Binding,
        _known: Self::Binding,
    ) -> Result<f64, ModelError> {
        Err(ModelError::NoDerivative {
            reason: "directional derivatives are not provided",
        })
    }

    // ---- Model Exchange (FMI 2.0 chapter 3). The layer checks the state machine, the array
    // lengths (the number of states is `Self::spec().states().len()`) and finiteness, and
    // calls the state methods only with nonempty arrays: a model without continuous states
    // (a sampled controller) keeps their defaults.

    /// The continuous states in the order of [`crate::ModelSpec::states`]
    /// (`fmi2GetContinuousStates`).
    fn continuous_states(&mut self, _x: &mut [f64]) -> Result<(), ModelError> {
        Err(ModelError::Internal("no continuous states"))
    }

    /// `fmi2SetContinuousStates` (finite values, checked by the layer).
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), ModelError> {
        Err(ModelError::Internal("no continuous states"))
    }

    /// The state derivatives at the current time, states and inputs (`fmi2GetDerivatives`).
    fn derivatives(&mut self, _dx: &mut [f64]) -> Result<(), ModelError> {
        Err(ModelError::Internal("no continuous states"))
    }

    /// Nominal magnitudes of the states (`fmi2GetNominalsOfContinuousStates`); default 1.
    fn nominals(&mut self, out: &mut [f64]) -> Result<(), ModelError> {
        out.fill(1.0);
        Ok(())
    }

    /// `fmi2SetTime` (finite, checked by the layer).
    fn set_time(&mut self, _t: f64) {}

    /// `fmi2ExitInitializationMode` of a Model Exchange instance, after
    /// [`FmuModel::exit_initialization`]: the model enters Event Mode at `t`.
    fn start_model_exchange(&mut self, _t: f64, _log: &Log) -> Result<(), ModelError> {
        Ok(())
    }

    /// `fmi2EnterEventMode` at time `t`: the values of the left limit are the current ones.
    fn enter_event_mode(&mut self, _t: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// `fmi2NewDiscreteStates` at time `t`: the model updates its discrete states (e.g. those
    /// of a time event that is due) and says when its next time event is.
    fn update_discrete_states(&mut self, _t: f64, _log: &Log) -> Result<EventUpdate, ModelError> {
        Ok(EventUpdate {
            next_event_time: None,
            states_changed: false,
        })
    }

    /// Appends the complete model state (parameters, inputs, states) to `out`; a model
    /// declared with `#[derive(FmiVariables)]` writes its variables with
    /// [`crate::declare::Variables::save`] and adds its own internal state.
    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), ModelError>;

    /// Restores a state written by [`FmuModel::save_state`] of the same `STATE_VERSION`,
    /// refusing a value the set functions would refuse ([`crate::declare::Variables::load`]).
    fn load_state(&mut self, input: &mut ByteReader<'_>) -> Result<(), ModelError>;
}
