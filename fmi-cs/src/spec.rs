//! The variable table of a model: the one source of truth from which the
//! modelDescription.xml, the value-reference dispatch and the ModelStructure are generated.
//!
//! A model builds one [`ModelSpec`] (once per process, immutable) listing every variable with
//! its FMI attributes and a model-specific *binding* (`B`), a small `Copy` value that tells the
//! model which field a value reference means. Value references are assigned in table order
//! (0, 1, 2, …), so the dispatch is an index into the table and the XML lists exactly the
//! variables the binary serves (FMI 2.0 section 2.2.7).
//!
//! The table is plain data: [`crate::describe`] turns it into the XML.

/// `causality`, `variability` and `initial` of a variable: the model description's own
/// enums (their attribute names, `as_str`, are the same in FMI 2.0 and 3.0).
pub use modeldescription::{Causality, Initial, Variability};

/// The base type of a variable and its type-specific attributes.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    Real {
        unit: Option<String>,
        start: Option<f64>,
        min: Option<f64>,
        max: Option<f64>,
        /// Typical magnitude (`nominal`): for a continuous state, what
        /// `fmi2GetNominalsOfContinuousStates` returns and the integrator scales by.
        nominal: Option<f64>,
    },
    Integer {
        start: Option<i32>,
        min: Option<i32>,
        max: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    /// An enumeration: `type_name` names an [`EnumType`] of the spec; values are accessed
    /// with `fmi2GetInteger`/`fmi2SetInteger` (FMI 2.0 section 2.2.3).
    Enumeration {
        type_name: String,
        start: Option<i32>,
    },
    String {
        start: Option<String>,
    },
}

/// The four FMI base types the C API distinguishes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl Kind {
    /// The C API type used to access a variable of this kind (enumerations are integers).
    pub fn base_type(&self) -> BaseType {
        match self {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } | Kind::Enumeration { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
            Kind::String { .. } => BaseType::String,
        }
    }
}

/// One row of the variable table.
#[derive(Debug, Clone)]
pub struct Variable<B> {
    pub name: String,
    pub description: String,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub kind: Kind,
    /// For outputs and state derivatives: the value references of the knowns (inputs and
    /// continuous states) it depends on *directly* (`Some(vec![])`: on none; `None`: on all
    /// knowns). FMI 2.0 section 2.2.8.
    pub dependencies: Option<Vec<u32>>,
    /// For the derivative of a continuous state: the value reference of that state (the
    /// `derivative` attribute, FMI 2.0 section 2.2.7). The derivatives in table order define
    /// the state vector of Model Exchange.
    pub derivative_of: Option<u32>,
    pub binding: B,
}

impl<B> Variable<B> {
    /// A real parameter (`causality="parameter" variability="fixed" initial="exact"`).
    pub fn real_parameter(
        name: &str,
        unit: &str,
        start: f64,
        description: &str,
        binding: B,
    ) -> Self {
        Self::real(
            name,
            unit,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            Some(start),
            description,
            binding,
        )
    }

    /// A real input with a start value (`causality="input" variability="continuous"`).
    pub fn real_input(name: &str, unit: &str, start: f64, description: &str, binding: B) -> Self {
        Self::real(
            name,
            unit,
            Causality::Input,
            Variability::Continuous,
            None,
            Some(start),
            description,
            binding,
        )
    }

    /// A continuous real output computed by the model (`initial="calculated"`).
    pub fn real_output(
        name: &str,
        unit: &str,
        description: &str,
        dependencies: Vec<u32>,
        binding: B,
    ) -> Self {
        let mut v = Self::real(
            name,
            unit,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            None,
            description,
            binding,
        );
        v.dependencies = Some(dependencies);
        v
    }

    /// A continuous state (`causality="local" variability="continuous" initial="exact"`,
    /// start 0) of typical magnitude `nominal`: its start value can be set before
    /// initialization.
    pub fn real_state(name: &str, unit: &str, nominal: f64, description: &str, binding: B) -> Self {
        let mut v = Self::real(
            name,
            unit,
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Exact),
            Some(0.0),
            description,
            binding,
        );
        if let Kind::Real { nominal: n, .. } = &mut v.kind {
            *n = Some(nominal);
        }
        v
    }

    /// The derivative of the state with value reference `state` (`causality="local"
    /// variability="continuous"`, calculated), depending on the knowns `dependencies`.
    pub fn real_derivative(
        name: &str,
        unit: &str,
        description: &str,
        state: u32,
        dependencies: Vec<u32>,
        binding: B,
    ) -> Self {
        let mut v = Self::real(
            name,
            unit,
            Causality::Local,
            Variability::Continuous,
            None,
            None,
            description,
            binding,
        );
        v.dependencies = Some(dependencies);
        v.derivative_of = Some(state);
        v
    }

    /// The same row with its binding mapped by `f` (rows a model makes for a field of a
    /// derived struct, [`crate::declare::Rows`]).
    pub fn map_binding<C>(self, f: impl FnOnce(B) -> C) -> Variable<C> {
        Variable {
            name: self.name,
            description: self.description,
            causality: self.causality,
            variability: self.variability,
            initial: self.initial,
            kind: self.kind,
            dependencies: self.dependencies,
            derivative_of: self.derivative_of,
            binding: f(self.binding),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn real(
        name: &str,
        unit: &str,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        start: Option<f64>,
        description: &str,
        binding: B,
    ) -> Self {
        Variable {
            name: name.to_string(),
            description: description.to_string(),
            causality,
            variability,
            initial,
            kind: Kind::Real {
                unit: (!unit.is_empty()).then(|| unit.to_string()),
                start,
                min: None,
                max: None,
                nominal: None,
            },
            dependencies: None,
            derivative_of: None,
            binding,
        }
    }
}

/// A unit of `UnitDefinitions`: its name and SI base-unit exponents
/// `[kg, m, s, A, K, mol, cd, rad]` (FMI 2.0 section 2.2.2).
#[derive(Debug, Clone, PartialEq)]
pub struct UnitDef {
    pub name: String,
    pub exponents: [i32; 8],
}

impl UnitDef {
    pub fn new(name: &str, exponents: [i32; 8]) -> Self {
        UnitDef {
            name: name.to_string(),
            exponents,
        }
    }
}

/// An enumeration type of `TypeDefinitions`: items are numbered 1, 2, 3, … in order.
#[derive(Debug, Clone, PartialEq)]
pub struct EnumType {
    pub name: String,
    pub items: Vec<(String, String)>,
}

/// The capability flags of the `<CoSimulation>` element (FMI 2.0 section 4.3.1); the FMU
/// state and directional-derivative flags apply to `<ModelExchange>` as well.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capabilities {
    /// The FMU also has a Model Exchange interface (`<ModelExchange>`, FMI 2.0 chapter 3):
    /// `fmi2Instantiate` accepts `fmi2ModelExchange` and the model implements the ME methods
    /// of [`crate::FmuModel`].
    pub model_exchange: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub tolerance: Option<f64>,
}

/// Everything the modelDescription.xml says about a model.
#[derive(Debug)]
pub struct ModelSpec<B> {
    pub model_identifier: String,
    pub model_name: String,
    pub description: String,
    pub version: String,
    pub author: String,
    pub capabilities: Capabilities,
    pub default_experiment: Option<DefaultExperiment>,
    pub units: Vec<UnitDef>,
    pub enum_types: Vec<EnumType>,
    pub variables: Vec<Variable<B>>,
    /// Value references of the continuous states, in the order of their derivatives.
    states: Vec<u32>,
    /// Value references of the derivatives (same order).
    derivatives: Vec<u32>,
    magic: u64,
}

/// The log categories every FMU of this layer declares (FMI 2.0 section 2.2.4).
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logStatusError",
        "Calls that return fmi2Error or fmi2Fatal, with the reason",
    ),
    (
        "logStatusWarning",
        "Calls that return fmi2Warning or fmi2Discard, with the reason",
    ),
    (
        "logEvents",
        "Informational messages: initialization, synthesis, timing",
    ),
    ("logCalls", "Every call of the FMI API (verbose)"),
];

impl<B> ModelSpec<B> {
    /// Creates a spec; the value reference of `variables[i]` is `i`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model_identifier: &str,
        model_name: &str,
        description: &str,
        version: &str,
        capabilities: Capabilities,
        default_experiment: Option<DefaultExperiment>,
        units: Vec<UnitDef>,
        enum_types: Vec<EnumType>,
        variables: Vec<Variable<B>>,
    ) -> Self {
        let derivatives: Vec<u32> = variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.derivative_of.is_some())
            .map(|(i, _)| i as u32)
            .collect();
        let states = variables.iter().filter_map(|v| v.derivative_of).collect();
        ModelSpec {
            model_identifier: model_identifier.to_string(),
            model_name: model_name.to_string(),
            description: description.to_string(),
            version: version.to_string(),
            author: "fmu-hinf-suspension project".to_string(),
            capabilities,
            default_experiment,
            units,
            enum_types,
            variables,
            states,
            derivatives,
            magic: crate::bytes::fnv1a(model_identifier.as_bytes()) ^ 0x464d_4932_4353_0001,
        }
    }

    /// The variable with value reference `vr`, if any.
    #[inline]
    pub fn variable(&self, vr: u32) -> Option<&Variable<B>> {
        self.variables.get(vr as usize)
    }

    /// The value reference of the variable called `name`.
    pub fn vr(&self, name: &str) -> Option<u32> {
        self.variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32)
    }

    /// Value references of the continuous states (Model Exchange's state vector order).
    pub fn states(&self) -> &[u32] {
        &self.states
    }

    /// Value references of the state derivatives, in the order of [`ModelSpec::states`].
    pub fn derivatives(&self) -> &[u32] {
        &self.derivatives
    }

    /// A number identifying objects (components, FMU states) created for this model.
    pub fn magic(&self) -> u64 {
        self.magic
    }
}
