//! The trait a model implements to become an FMI 2.0 co-simulation FMU.
//!
//! The trait is plain Rust: no pointers, no C types. The layer ([`crate::instance`]) checks
//! every call against the FMI 2.0 state machine and the variable table before it reaches the
//! model, so a model sees only value references that exist, with the right type, in a state
//! where the access is allowed, and finite real values.

use crate::bytes::ByteReader;
use crate::log::Log;
use crate::spec::ModelSpec;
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

/// The outcome of a failed `doStep`.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// `fmi2Discard`: the step could not be completed (e.g. a result would not be finite);
    /// the instance goes to the *stepFailed* state.
    Discard(String),
    /// `fmi2Error`: the call was invalid (e.g. a step that is not a multiple of a period).
    Error(String),
}

/// A model served through the FMI 2.0 co-simulation interface.
///
/// Errors are `String`s: the layer logs them (category `logStatusError`) with the name of the
/// function and returns `fmi2Error`.
pub trait FmuModel: Sized + Send + 'static {
    /// Per-variable data the model uses to dispatch a value reference.
    type Binding: Copy + Send + Sync + 'static;

    /// Version of the model's serialized state; a buffer of another version is rejected.
    const STATE_VERSION: u32;

    /// The variable table (built once per process; immutable).
    fn spec() -> &'static ModelSpec<Self::Binding>;

    /// Creates an instance with all variables at their start values (`fmi2Instantiate`; also
    /// used by `fmi2Reset`).
    fn instantiate(ctx: &InstanceContext, log: &Log) -> Result<Self, String>;

    /// Reads a real; an `Err` (e.g. outputs before the parameters form a valid model) is
    /// reported as `fmi2Error`.
    fn get_real(&mut self, b: Self::Binding) -> Result<f64, String>;
    fn set_real(&mut self, b: Self::Binding, value: f64) -> Result<(), String>;

    fn get_integer(&mut self, _b: Self::Binding) -> Result<i32, String> {
        Err("the model has no integer variables".into())
    }
    fn set_integer(&mut self, _b: Self::Binding, _value: i32) -> Result<(), String> {
        Err("the model has no integer variables".into())
    }
    fn get_boolean(&mut self, _b: Self::Binding) -> Result<bool, String> {
        Err("the model has no boolean variables".into())
    }
    fn set_boolean(&mut self, _b: Self::Binding, _value: bool) -> Result<(), String> {
        Err("the model has no boolean variables".into())
    }
    fn get_string(&mut self, _b: Self::Binding) -> Result<String, String> {
        Err("the model has no string variables".into())
    }
    fn set_string(&mut self, _b: Self::Binding, _value: &str) -> Result<(), String> {
        Err("the model has no string variables".into())
    }

    /// `fmi2EnterInitializationMode`.
    fn enter_initialization(&mut self, _exp: &Experiment, _log: &Log) -> Result<(), String> {
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: validate the parameters and prepare the simulation.
    fn exit_initialization(&mut self, log: &Log) -> Result<(), String>;

    /// `fmi2DoStep` from `t` to `t + h` (`h > 0`, finite, checked by the layer).
    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), StepError>;

    /// ∂unknown/∂known at the current point (`fmi2GetDirectionalDerivative`).
    fn partial_derivative(
        &mut self,
        _unknown: Self::Binding,
        _known: Self::Binding,
    ) -> Result<f64, String> {
        Err("directional derivatives are not provided".into())
    }

    /// Appends the complete model state (parameters, inputs, states) to `out`.
    fn save_state(&self, out: &mut Vec<u8>);

    /// Restores a state written by [`FmuModel::save_state`] of the same `STATE_VERSION`.
    fn load_state(&mut self, input: &mut ByteReader<'_>) -> Result<(), String>;
}
