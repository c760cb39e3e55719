//! Rust model of the FMI 2.0 `modelDescription.xml`.
//!
//! The types mirror the FMI 2.0 XML schema (`fmi2ModelDescription.xsd`,
//! `fmi2ScalarVariable.xsd`, `fmi2Unit.xsd`, `fmi2Type.xsd`,
//! `fmi2VariableDependency.xsd`); attribute names are the XSD names (serde
//! renames). The XML is generated with [`FmiModelDescription::to_xml`] and
//! parsed with [`FmiModelDescription::from_xml`]; [`FmiModelDescription::validate`]
//! checks the rules of the standard that the schema alone cannot express, and
//! [`guid_from_content`] derives a deterministic GUID. The FMI 3.0 description has its own
//! types, serialisation and rules in [`fmi3`].
//!
//! ```
//! use modeldescription::*;
//! let mut md = FmiModelDescription {
//!     model_name: "Demo".into(),
//!     co_simulation: Some(CoSimulation { model_identifier: "demo".into(), ..Default::default() }),
//!     model_variables: ModelVariables { variables: vec![ScalarVariable {
//!         name: "y".into(), value_reference: 0,
//!         causality: Causality::Output, variability: Variability::Discrete,
//!         kind: VariableKind::Real(RealVariable::default()),
//!         ..Default::default()
//!     }]},
//!     model_structure: ModelStructure {
//!         outputs: vec![Unknown { index: 1, dependencies: Some(vec![]), dependencies_kind: None }],
//!         derivatives: vec![],
//!         initial_unknowns: vec![Unknown { index: 1, dependencies: Some(vec![]), dependencies_kind: None }],
//!     },
//!     ..Default::default()
//! };
//! md.guid = guid_from_content(&md);
//! assert!(md.validate().is_empty(), "{:?}", md.validate());
//! let xml = md.to_xml().unwrap();
//! assert_eq!(FmiModelDescription::from_xml(&xml).unwrap(), md);
//! ```

use serde::{Deserialize, Serialize};

pub mod fmi3;
pub mod fmt;
mod guid;
mod validate;

pub use guid::{guid_from_content, try_guid_from_content};
pub use validate::default_initial;

/// Errors of serialisation / parsing.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    // The cause is part of the message (not exposed as `source()`), so an
    // error chain prints it once.
    #[error("cannot serialise modelDescription.xml: {0}")]
    Serialize(quick_xml::SeError),
    #[error("cannot parse modelDescription.xml: {0}")]
    Parse(quick_xml::DeError),
}

impl From<quick_xml::SeError> for Error {
    fn from(e: quick_xml::SeError) -> Self {
        Error::Serialize(e)
    }
}

impl From<quick_xml::DeError> for Error {
    fn from(e: quick_xml::DeError) -> Self {
        Error::Parse(e)
    }
}

fn fmi_version_default() -> String {
    "2.0".to_string()
}

/// Root element `<fmiModelDescription>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct FmiModelDescription {
    /// Always `"2.0"`.
    #[serde(rename = "@fmiVersion", default = "fmi_version_default")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    #[serde(rename = "@author", default, skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    #[serde(rename = "@version", default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    #[serde(
        rename = "@copyright",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub copyright: Option<String>,
    #[serde(rename = "@license", default, skip_serializing_if = "Option::is_none")]
    pub license: Option<String>,
    #[serde(
        rename = "@generationTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_tool: Option<String>,
    #[serde(
        rename = "@generationDateAndTime",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_date_and_time: Option<String>,
    #[serde(
        rename = "@variableNamingConvention",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variable_naming_convention: Option<VariableNamingConvention>,
    #[serde(
        rename = "@numberOfEventIndicators",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub number_of_event_indicators: Option<u32>,
    /// The Model Exchange interface (FMI 2.0 section 3.3.1), if the FMU has one.
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub model_exchange: Option<ModelExchange>,
    #[serde(
        rename = "CoSimulation",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub co_simulation: Option<CoSimulation>,
    #[serde(
        rename = "UnitDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unit_definitions: Option<UnitDefinitions>,
    #[serde(
        rename = "TypeDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub type_definitions: Option<TypeDefinitions>,
    #[serde(
        rename = "LogCategories",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub log_categories: Option<LogCategories>,
    #[serde(
        rename = "DefaultExperiment",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables", default)]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure", default)]
    pub model_structure: ModelStructure,
}

impl Default for FmiModelDescription {
    fn default() -> Self {
        FmiModelDescription {
            fmi_version: fmi_version_default(),
            model_name: String::new(),
            guid: String::new(),
            description: None,
            author: None,
            version: None,
            copyright: None,
            license: None,
            generation_tool: None,
            generation_date_and_time: None,
            variable_naming_convention: None,
            number_of_event_indicators: None,
            model_exchange: None,
            co_simulation: None,
            unit_definitions: None,
            type_definitions: None,
            log_categories: None,
            default_experiment: None,
            model_variables: ModelVariables::default(),
            model_structure: ModelStructure::default(),
        }
    }
}

/// XML declaration written at the top of every generated file.
pub const XML_HEADER: &str = r#"<?xml version="1.0" encoding="UTF-8"?>"#;

impl FmiModelDescription {
    /// Serialises to the `modelDescription.xml` text: XML declaration, two-space
    /// indentation, elements in XSD order, trailing newline. Deterministic.
    pub fn to_xml(&self) -> Result<String, Error> {
        let mut body = String::new();
        let mut ser = quick_xml::se::Serializer::with_root(&mut body, Some("fmiModelDescription"))?;
        ser.indent(' ', 2);
        self.serialize(ser)?;
        let mut out = String::with_capacity(body.len() + XML_HEADER.len() + 2);
        out.push_str(XML_HEADER);
        out.push('\n');
        out.push_str(&body);
        out.push('\n');
        Ok(out)
    }

    /// Parses a `modelDescription.xml` text. Unknown elements (`SourceFiles`,
    /// `VendorAnnotations`, ...) are ignored.
    pub fn from_xml(xml: &str) -> Result<Self, Error> {
        Ok(quick_xml::de::from_str(xml)?)
    }

    /// Checks internal consistency against the rules of the FMI 2.0 standard;
    /// returns one human-readable message per problem (empty = valid).
    pub fn validate(&self) -> Vec<String> {
        validate::validate(self)
    }

    /// Replaces `guid` with [`guid_from_content`] of `self`.
    pub fn set_guid_from_content(&mut self) {
        self.guid = guid_from_content(self);
    }

    /// The variable with the 1-based `index` used by `ModelStructure`.
    pub fn variable_by_index(&self, index: u32) -> Option<&ScalarVariable> {
        if index == 0 {
            return None;
        }
        self.model_variables.variables.get(index as usize - 1)
    }

    /// The `modelIdentifier` of the co-simulation interface, if any.
    pub fn model_identifier(&self) -> Option<&str> {
        self.co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.as_str())
    }
}

/// The `fmiVersion` attribute of the root element of a modelDescription.xml text (`"2.0"`,
/// `"3.0"`, ...), read without mapping the rest of the document to types: which of
/// [`FmiModelDescription`] and [`fmi3::FmiModelDescription`] describes it.
pub fn fmi_version_of(xml: &str) -> Result<String, Error> {
    #[derive(Deserialize)]
    struct Root {
        #[serde(rename = "@fmiVersion")]
        fmi_version: String,
    }
    Ok(quick_xml::de::from_str::<Root>(xml)?.fmi_version)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum VariableNamingConvention {
    Flat,
    Structured,
}

/// `<ModelExchange>` (FMI 2.0 section 3.3.1).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelExchange {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(
        rename = "@needsExecutionTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub needs_execution_tool: Option<bool>,
    #[serde(
        rename = "@completedIntegratorStepNotNeeded",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub completed_integrator_step_not_needed: Option<bool>,
    #[serde(
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(
        rename = "@canNotUseMemoryManagementFunctions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_not_use_memory_management_functions: Option<bool>,
    #[serde(
        rename = "@canGetAndSetFMUstate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    #[serde(
        rename = "@canSerializeFMUstate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_serialize_fmu_state: Option<bool>,
    #[serde(
        rename = "@providesDirectionalDerivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_directional_derivative: Option<bool>,
}

/// `<CoSimulation>`. `SourceFiles` is not modelled (binary-only FMUs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(
        rename = "@needsExecutionTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub needs_execution_tool: Option<bool>,
    #[serde(
        rename = "@canHandleVariableCommunicationStepSize",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_handle_variable_communication_step_size: Option<bool>,
    #[serde(
        rename = "@canInterpolateInputs",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_interpolate_inputs: Option<bool>,
    #[serde(
        rename = "@maxOutputDerivativeOrder",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub max_output_derivative_order: Option<u32>,
    /// Spelled `canRunAsynchronuously` in the FMI 2.0 XSD.
    #[serde(
        rename = "@canRunAsynchronuously",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_run_asynchronuously: Option<bool>,
    #[serde(
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(
        rename = "@canNotUseMemoryManagementFunctions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_not_use_memory_management_functions: Option<bool>,
    #[serde(
        rename = "@canGetAndSetFMUstate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    #[serde(
        rename = "@canSerializeFMUstate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_serialize_fmu_state: Option<bool>,
    #[serde(
        rename = "@providesDirectionalDerivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_directional_derivative: Option<bool>,
}

/// `<UnitDefinitions>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `<Unit>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    #[serde(rename = "DisplayUnit", default)]
    pub display_units: Vec<DisplayUnit>,
}

/// `<BaseUnit>`: exponents of the SI base units plus `factor`/`offset`.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BaseUnit {
    #[serde(rename = "@kg", default, skip_serializing_if = "Option::is_none")]
    pub kg: Option<i32>,
    #[serde(rename = "@m", default, skip_serializing_if = "Option::is_none")]
    pub m: Option<i32>,
    #[serde(rename = "@s", default, skip_serializing_if = "Option::is_none")]
    pub s: Option<i32>,
    #[serde(rename = "@A", default, skip_serializing_if = "Option::is_none")]
    pub A: Option<i32>,
    #[serde(rename = "@K", default, skip_serializing_if = "Option::is_none")]
    pub K: Option<i32>,
    #[serde(rename = "@mol", default, skip_serializing_if = "Option::is_none")]
    pub mol: Option<i32>,
    #[serde(rename = "@cd", default, skip_serializing_if = "Option::is_none")]
    pub cd: Option<i32>,
    #[serde(rename = "@rad", default, skip_serializing_if = "Option::is_none")]
    pub rad: Option<i32>,
    #[serde(
        rename = "@factor",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub factor: Option<f64>,
    #[serde(
        rename = "@offset",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub offset: Option<f64>,
}

/// `<DisplayUnit>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DisplayUnit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@factor",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub factor: Option<f64>,
    #[serde(
        rename = "@offset",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub offset: Option<f64>,
}

/// `<TypeDefinitions>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

/// `<SimpleType>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    #[serde(rename = "$value")]
    pub kind: SimpleTypeKind,
}

/// The one child element of `<SimpleType>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SimpleTypeKind {
    Real(RealType),
    Integer(IntegerType),
    Boolean(BooleanType),
    String(StringType),
    Enumeration(EnumerationType),
}

/// `<SimpleType><Real .../>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RealType {
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    #[serde(
        rename = "@displayUnit",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub display_unit: Option<String>,
    #[serde(
        rename = "@relativeQuantity",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub relative_quantity: Option<bool>,
    #[serde(
        rename = "@min",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub min: Option<f64>,
    #[serde(
        rename = "@max",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub max: Option<f64>,
    #[serde(
        rename = "@nominal",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub nominal: Option<f64>,
    #[serde(
        rename = "@unbounded",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unbounded: Option<bool>,
}

/// `<SimpleType><Integer .../>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct IntegerType {
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
}

/// `<SimpleType><Boolean/>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BooleanType {}

/// `<SimpleType><String/>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StringType {}

/// `<SimpleType><Enumeration>` with its `<Item>`s.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `<Item>` of an enumeration type.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Item {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `<LogCategories>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LogCategories {
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// `<Category>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DefaultExperiment {
    #[serde(
        rename = "@startTime",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub start_time: Option<f64>,
    #[serde(
        rename = "@stopTime",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub stop_time: Option<f64>,
    #[serde(
        rename = "@tolerance",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub tolerance: Option<f64>,
    #[serde(
        rename = "@stepSize",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub step_size: Option<f64>,
}

/// `<ModelVariables>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `causality` attribute (default `local`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// `variability` attribute (default `continuous`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    #[default]
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ScalarVariableXml")]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    /// Always written (the XSD default is `local`).
    #[serde(rename = "@causality", default)]
    pub causality: Causality,
    /// Always written (the XSD default is `continuous`).
    #[serde(rename = "@variability", default)]
    pub variability: Variability,
    /// `None` = attribute absent (the standard's default applies, see
    /// [`default_initial`] and [`ScalarVariable::effective_initial`]).
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Initial>,
    #[serde(
        rename = "@canHandleMultipleSetPerTimeInstant",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    /// The one type element (`<Real>`, `<Integer>`, ...).
    #[serde(rename = "$value")]
    pub kind: VariableKind,
}

/// Parsing form of [`ScalarVariable`]: additionally accepts (and drops) the
/// optional `<Annotations>` element that the XSD allows after the type element.
#[derive(Deserialize)]
struct ScalarVariableXml {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "@causality", default)]
    causality: Causality,
    #[serde(rename = "@variability", default)]
    variability: Variability,
    #[serde(rename = "@initial", default)]
    initial: Option<Initial>,
    #[serde(rename = "@canHandleMultipleSetPerTimeInstant", default)]
    can_handle_multiple_set_per_time_instant: Option<bool>,
    #[serde(rename = "Annotations", default)]
    _annotations: Option<serde::de::IgnoredAny>,
    #[serde(rename = "$value")]
    kind: VariableKind,
}

impl From<ScalarVariableXml> for ScalarVariable {
    fn from(x: ScalarVariableXml) -> Self {
        ScalarVariable {
            name: x.name,
            value_reference: x.value_reference,
            description: x.description,
            causality: x.causality,
            variability: x.variability,
            initial: x.initial,
            can_handle_multiple_set_per_time_instant: x.can_handle_multiple_set_per_time_instant,
            kind: x.kind,
        }
    }
}

impl Default for ScalarVariable {
    fn default() -> Self {
        ScalarVariable {
            name: String::new(),
            value_reference: 0,
            description: None,
            causality: Causality::Local,
            variability: Variability::Continuous,
            initial: None,
            can_handle_multiple_set_per_time_instant: None,
            kind: VariableKind::Real(RealVariable::default()),
        }
    }
}

impl ScalarVariable {
    /// `initial` if given, otherwise the standard's default for the
    /// causality/variability combination (`None` for inputs and the
    /// independent variable).
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial
            .or_else(|| default_initial(self.causality, self.variability))
    }

    /// The start value as the text written to the XML, if any.
    pub fn start_text(&self) -> Option<String> {
        self.kind.start_text()
    }
}

/// The type element of a `<ScalarVariable>` (exactly one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VariableKind {
    Real(RealVariable),
    Integer(IntegerVariable),
    Boolean(BooleanVariable),
    String(StringVariable),
    Enumeration(EnumerationVariable),
}

impl VariableKind {
    /// `"Real"`, `"Integer"`, `"Boolean"`, `"String"` or `"Enumeration"`.
    pub fn type_name(&self) -> &'static str {
        match self {
            VariableKind::Real(_) => "Real",
            VariableKind::Integer(_) => "Integer",
            VariableKind::Boolean(_) => "Boolean",
            VariableKind::String(_) => "String",
            VariableKind::Enumeration(_) => "Enumeration",
        }
    }

    /// The value-reference namespace (the `fmi2Get*` function family):
    /// enumerations share the Integer one.
    pub fn vr_namespace(&self) -> &'static str {
        match self {
            VariableKind::Real(_) => "Real",
            VariableKind::Integer(_) | VariableKind::Enumeration(_) => "Integer",
            VariableKind::Boolean(_) => "Boolean",
            VariableKind::String(_) => "String",
        }
    }

    /// The start value formatted as in the XML.
    pub fn start_text(&self) -> Option<String> {
        match self {
            VariableKind::Real(r) => r.start.map(fmt::format_f64),
            VariableKind::Integer(i) => i.start.map(|v| v.to_string()),
            VariableKind::Boolean(b) => b.start.map(|v| v.to_string()),
            VariableKind::String(s) => s.start.clone(),
            VariableKind::Enumeration(e) => e.start.map(|v| v.to_string()),
        }
    }

    pub fn has_start(&self) -> bool {
        match self {
            VariableKind::Real(r) => r.start.is_some(),
            VariableKind::Integer(i) => i.start.is_some(),
            VariableKind::Boolean(b) => b.start.is_some(),
            VariableKind::String(s) => s.start.is_some(),
            VariableKind::Enumeration(e) => e.start.is_some(),
        }
    }

    /// The `declaredType` attribute, if any.
    pub fn declared_type(&self) -> Option<&str> {
        match self {
            VariableKind::Real(r) => r.declared_type.as_deref(),
            VariableKind::Integer(i) => i.declared_type.as_deref(),
            VariableKind::Boolean(b) => b.declared_type.as_deref(),
            VariableKind::String(s) => s.declared_type.as_deref(),
            VariableKind::Enumeration(e) => Some(e.declared_type.as_str()),
        }
    }
}

/// `<ScalarVariable><Real .../>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RealVariable {
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    #[serde(
        rename = "@displayUnit",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub display_unit: Option<String>,
    #[serde(
        rename = "@relativeQuantity",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub relative_quantity: Option<bool>,
    #[serde(
        rename = "@min",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub min: Option<f64>,
    #[serde(
        rename = "@max",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub max: Option<f64>,
    #[serde(
        rename = "@nominal",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub nominal: Option<f64>,
    #[serde(
        rename = "@unbounded",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unbounded: Option<bool>,
    #[serde(
        rename = "@start",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub start: Option<f64>,
    /// 1-based index of the state variable this is the derivative of.
    #[serde(
        rename = "@derivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivative: Option<u32>,
    #[serde(rename = "@reinit", default, skip_serializing_if = "Option::is_none")]
    pub reinit: Option<bool>,
}

/// `<ScalarVariable><Integer .../>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct IntegerVariable {
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<ScalarVariable><Boolean .../>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BooleanVariable {
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

/// `<ScalarVariable><String .../>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StringVariable {
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

/// `<ScalarVariable><Enumeration .../>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EnumerationVariable {
    /// Required: the name of an enumeration `SimpleType`.
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `<ModelStructure>`. Empty lists are not written (the XSD requires at
/// least one `<Unknown>` in each list element that is present).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "ModelStructureXml", into = "ModelStructureXml")]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct UnknownList {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<Unknown>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct ModelStructureXml {
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    outputs: Option<UnknownList>,
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    derivatives: Option<UnknownList>,
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    initial_unknowns: Option<UnknownList>,
}

fn non_empty(v: Vec<Unknown>) -> Option<UnknownList> {
    if v.is_empty() {
        None
    } else {
        Some(UnknownList { unknowns: v })
    }
}

impl From<ModelStructure> for ModelStructureXml {
    fn from(m: ModelStructure) -> Self {
        ModelStructureXml {
            outputs: non_empty(m.outputs),
            derivatives: non_empty(m.derivatives),
            initial_unknowns: non_empty(m.initial_unknowns),
        }
    }
}

impl From<ModelStructureXml> for ModelStructure {
    fn from(m: ModelStructureXml) -> Self {
        ModelStructure {
            outputs: m.outputs.map(|l| l.unknowns).unwrap_or_default(),
            derivatives: m.derivatives.map(|l| l.unknowns).unwrap_or_default(),
            initial_unknowns: m.initial_unknowns.map(|l| l.unknowns).unwrap_or_default(),
        }
    }
}

/// `<Unknown>` of `ModelStructure`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Unknown {
    /// 1-based index into `ModelVariables`.
    #[serde(rename = "@index")]
    pub index: u32,
    /// `None`: attribute absent = depends on everything;
    /// `Some(vec![])`: `dependencies=""` = depends on nothing.
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_u32_list"
    )]
    pub dependencies: Option<Vec<u32>>,
    #[serde(
        rename = "@dependenciesKind",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_kind_list"
    )]
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}

/// Entries of `dependenciesKind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DependencyKind {
    Dependent,
    Constant,
    Fixed,
    Tunable,
    Discrete,
}

impl DependencyKind {
    pub fn as_str(self) -> &'static str {
        match self {
            DependencyKind::Dependent => "dependent",
            DependencyKind::Constant => "constant",
            DependencyKind::Fixed => "fixed",
            DependencyKind::Tunable => "tunable",
            DependencyKind::Discrete => "discrete",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "dependent" => DependencyKind::Dependent,
            "constant" => DependencyKind::Constant,
            "fixed" => DependencyKind::Fixed,
            "tunable" => DependencyKind::Tunable,
            "discrete" => DependencyKind::Discrete,
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests;
