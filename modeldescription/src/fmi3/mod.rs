//! Rust model of the FMI 3.0 `modelDescription.xml`.
//!
//! The types mirror the FMI 3.0 XML schema (`fmi3ModelDescription.xsd`, `fmi3InterfaceType.xsd`,
//! `fmi3Unit.xsd`, `fmi3Type.xsd`, `fmi3Variable.xsd`, `fmi3AttributeGroups.xsd`,
//! `fmi3VariableDependency.xsd`); attribute names are the XSD names (serde renames). The XML is
//! generated with [`FmiModelDescription::to_xml`] and parsed with
//! [`FmiModelDescription::from_xml`]; [`FmiModelDescription::validate`] checks the rules of the
//! standard that the schema alone cannot express (FMI 3.0.1 section 2.4).
//!
//! What differs from FMI 2.0 ([`crate::FmiModelDescription`]): variables are elements named
//! after their type (`<Float64>`, `<Int32>`, `<Enumeration>`, ...) instead of `<ScalarVariable>`
//! with a type child; value references are unique over all variables; the ModelStructure and
//! the `derivative` attribute refer to variables by value reference (not by 1-based index);
//! exactly one variable is `independent`; the root carries `instantiationToken` instead of
//! `guid`.
//!
//! Not modelled (parsing ignores them, serialising never writes them): arrays (`<Dimension>`;
//! `start` holds one value), `<Alias>`, `<Annotations>`, the `Binary` and `Clock` variable and
//! type elements (parsing a description with one fails with an "unknown variant" error), and
//! the `canBeDeactivated`/interval attributes of clocks.
//!
//! ```
//! use modeldescription::fmi3::*;
//! let md = FmiModelDescription {
//!     model_name: "Demo".into(),
//!     instantiation_token: "{0}".into(),
//!     co_simulation: Some(CoSimulation { model_identifier: "demo".into(), ..Default::default() }),
//!     model_variables: ModelVariables { variables: vec![
//!         Variable::Float64(Float64Variable {
//!             name: "time".into(), value_reference: 0,
//!             causality: Causality::Independent, variability: Some(Variability::Continuous),
//!             ..Default::default()
//!         }),
//!         Variable::Int32(Int32Variable {
//!             name: "y".into(), value_reference: 1,
//!             causality: Causality::Output, variability: Some(Variability::Discrete),
//!             ..Default::default()
//!         }),
//!     ]},
//!     model_structure: ModelStructure {
//!         outputs: vec![Unknown { value_reference: 1, dependencies: Some(vec![]), dependencies_kind: None }],
//!         initial_unknowns: vec![Unknown { value_reference: 1, ..Default::default() }],
//!         ..Default::default()
//!     },
//!     ..Default::default()
//! };
//! assert!(md.validate().is_empty(), "{:?}", md.validate());
//! let xml = md.to_xml().unwrap();
//! assert_eq!(FmiModelDescription::from_xml(&xml).unwrap(), md);
//! ```

use serde::{Deserialize, Serialize};

use crate::fmt;
pub use crate::{
    BaseUnit, Category, DefaultExperiment, DependencyKind, Error, Initial, LogCategories,
    Variability, VariableNamingConvention, XML_HEADER,
};

mod causality;
mod validate;

pub use causality::{
    allowed_initials, combination_allowed, default_initial, default_variability, Causality,
};

fn fmi_version_default() -> String {
    "3.0".to_string()
}

/// Root element `<fmiModelDescription>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct FmiModelDescription {
    /// `"3.0"` for the descriptions this crate writes.
    #[serde(rename = "@fmiVersion", default = "fmi_version_default")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// Identifies the model version; `fmi3Instantiate*` receives it back.
    #[serde(rename = "@instantiationToken")]
    pub instantiation_token: String,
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
    /// `None` = attribute absent (the XSD default `flat` applies).
    #[serde(
        rename = "@variableNamingConvention",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variable_naming_convention: Option<VariableNamingConvention>,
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
        rename = "ScheduledExecution",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub scheduled_execution: Option<ScheduledExecution>,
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
            instantiation_token: String::new(),
            description: None,
            author: None,
            version: None,
            copyright: None,
            license: None,
            generation_tool: None,
            generation_date_and_time: None,
            variable_naming_convention: None,
            model_exchange: None,
            co_simulation: None,
            scheduled_execution: None,
            unit_definitions: None,
            type_definitions: None,
            log_categories: None,
            default_experiment: None,
            model_variables: ModelVariables::default(),
            model_structure: ModelStructure::default(),
        }
    }
}

impl FmiModelDescription {
    /// Serialises to the `modelDescription.xml` text: XML declaration, two-space indentation,
    /// elements in XSD order, attributes in the order of the struct fields, trailing newline.
    /// Deterministic.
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

    /// Parses a `modelDescription.xml` text. Elements that are not modelled (`Annotations`,
    /// `Alias`, `Dimension`, ...) are ignored.
    pub fn from_xml(xml: &str) -> Result<Self, Error> {
        Ok(quick_xml::de::from_str(xml)?)
    }

    /// The variable with value reference `vr` (the first one, should there be several).
    pub fn variable(&self, vr: u32) -> Option<&Variable> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.value_reference() == vr)
    }

    /// The variable named `name`.
    pub fn variable_by_name(&self, name: &str) -> Option<&Variable> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.name() == name)
    }

    /// The `modelIdentifier` of the co-simulation interface, if any.
    pub fn model_identifier(&self) -> Option<&str> {
        self.co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.as_str())
    }
}

/// `<ModelExchange>` (FMI 3.0 section 3.4, type `fmi3ModelExchange`).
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
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(
        rename = "@canGetAndSetFMUState",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    #[serde(
        rename = "@canSerializeFMUState",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_serialize_fmu_state: Option<bool>,
    #[serde(
        rename = "@providesDirectionalDerivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_directional_derivatives: Option<bool>,
    #[serde(
        rename = "@providesAdjointDerivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_adjoint_derivatives: Option<bool>,
    #[serde(
        rename = "@providesPerElementDependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_per_element_dependencies: Option<bool>,
    #[serde(
        rename = "@needsCompletedIntegratorStep",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub needs_completed_integrator_step: Option<bool>,
    #[serde(
        rename = "@providesEvaluateDiscreteStates",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_evaluate_discrete_states: Option<bool>,
}

/// `<CoSimulation>` (FMI 3.0 section 4.4, type `fmi3CoSimulation`).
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
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(
        rename = "@canGetAndSetFMUState",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    #[serde(
        rename = "@canSerializeFMUState",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_serialize_fmu_state: Option<bool>,
    #[serde(
        rename = "@providesDirectionalDerivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_directional_derivatives: Option<bool>,
    #[serde(
        rename = "@providesAdjointDerivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_adjoint_derivatives: Option<bool>,
    #[serde(
        rename = "@providesPerElementDependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_per_element_dependencies: Option<bool>,
    #[serde(
        rename = "@canHandleVariableCommunicationStepSize",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_handle_variable_communication_step_size: Option<bool>,
    #[serde(
        rename = "@fixedInternalStepSize",
        default,
        skip_serializing_if = "Option::is_none",
        with = "fmt::opt_f64"
    )]
    pub fixed_internal_step_size: Option<f64>,
    #[serde(
        rename = "@maxOutputDerivativeOrder",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub max_output_derivative_order: Option<u32>,
    #[serde(
        rename = "@recommendedIntermediateInputSmoothness",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub recommended_intermediate_input_smoothness: Option<i32>,
    #[serde(
        rename = "@providesIntermediateUpdate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_intermediate_update: Option<bool>,
    #[serde(
        rename = "@mightReturnEarlyFromDoStep",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub might_return_early_from_do_step: Option<bool>,
    #[serde(
        rename = "@canReturnEarlyAfterIntermediateUpdate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_return_early_after_intermediate_update: Option<bool>,
    #[serde(
        rename = "@hasEventMode",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub has_event_mode: Option<bool>,
    #[serde(
        rename = "@providesEvaluateDiscreteStates",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_evaluate_discrete_states: Option<bool>,
}

/// `<ScheduledExecution>` (FMI 3.0 section 5.4): the common interface attributes only.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ScheduledExecution {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(
        rename = "@needsExecutionTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub needs_execution_tool: Option<bool>,
    #[serde(
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(
        rename = "@canGetAndSetFMUState",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    #[serde(
        rename = "@canSerializeFMUState",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_serialize_fmu_state: Option<bool>,
    #[serde(
        rename = "@providesDirectionalDerivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_directional_derivatives: Option<bool>,
    #[serde(
        rename = "@providesAdjointDerivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_adjoint_derivatives: Option<bool>,
    #[serde(
        rename = "@providesPerElementDependencies",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_per_element_dependencies: Option<bool>,
}

/// `<UnitDefinitions>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// `<Unit>` (type `fmi3Unit`); its `<BaseUnit>` is the FMI 2.0 one (same attributes).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnit>,
}

/// `<DisplayUnit>`: `factor`/`offset` as in FMI 2.0, plus `inverse`.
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
    #[serde(rename = "@inverse", default, skip_serializing_if = "Option::is_none")]
    pub inverse: Option<bool>,
}

/// `<TypeDefinitions>`: a sequence of `<Float64Type>`, `<Int32Type>`, `<EnumerationType>`, ...
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TypeDefinitions {
    #[serde(rename = "$value", default)]
    pub types: Vec<TypeDefinition>,
}

/// One element of `<TypeDefinitions>` (group `fmi3TypeDefinition`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TypeDefinition {
    Float32Type(Float32Type),
    Float64Type(Float64Type),
    Int8Type(Int8Type),
    UInt8Type(UInt8Type),
    Int16Type(Int16Type),
    UInt16Type(UInt16Type),
    Int32Type(Int32Type),
    UInt32Type(UInt32Type),
    Int64Type(Int64Type),
    UInt64Type(UInt64Type),
    BooleanType(BooleanType),
    StringType(StringType),
    EnumerationType(EnumerationType),
}

/// Expands `$body` once per variant of [`TypeDefinition`] with `$t` bound to its content.
macro_rules! each_type {
    ($self:expr, $t:ident => $body:expr) => {
        match $self {
            TypeDefinition::Float32Type($t) => $body,
            TypeDefinition::Float64Type($t) => $body,
            TypeDefinition::Int8Type($t) => $body,
            TypeDefinition::UInt8Type($t) => $body,
            TypeDefinition::Int16Type($t) => $body,
            TypeDefinition::UInt16Type($t) => $body,
            TypeDefinition::Int32Type($t) => $body,
            TypeDefinition::UInt32Type($t) => $body,
            TypeDefinition::Int64Type($t) => $body,
            TypeDefinition::UInt64Type($t) => $body,
            TypeDefinition::BooleanType($t) => $body,
            TypeDefinition::StringType($t) => $body,
            TypeDefinition::EnumerationType($t) => $body,
        }
    };
}

impl TypeDefinition {
    /// The `name` attribute.
    pub fn name(&self) -> &str {
        each_type!(self, t => &t.name)
    }

    /// The element name without the `Type` suffix (`"Float64"`, `"Enumeration"`, ...): the
    /// variable element a type may be declared for.
    pub fn variable_type_name(&self) -> &'static str {
        match self {
            TypeDefinition::Float32Type(_) => "Float32",
            TypeDefinition::Float64Type(_) => "Float64",
            TypeDefinition::Int8Type(_) => "Int8",
            TypeDefinition::UInt8Type(_) => "UInt8",
            TypeDefinition::Int16Type(_) => "Int16",
            TypeDefinition::UInt16Type(_) => "UInt16",
            TypeDefinition::Int32Type(_) => "Int32",
            TypeDefinition::UInt32Type(_) => "UInt32",
            TypeDefinition::Int64Type(_) => "Int64",
            TypeDefinition::UInt64Type(_) => "UInt64",
            TypeDefinition::BooleanType(_) => "Boolean",
            TypeDefinition::StringType(_) => "String",
            TypeDefinition::EnumerationType(_) => "Enumeration",
        }
    }
}

/// Defines a float type definition (`<Float64Type>`, `<Float32Type>`).
macro_rules! float_type {
    ($(#[$m:meta])* $name:ident, $t:ty, $with:tt) => {
        $(#[$m])*
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        pub struct $name {
            #[serde(rename = "@name")]
            pub name: String,
            #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
            pub description: Option<String>,
            #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
            pub quantity: Option<String>,
            #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
            pub unit: Option<String>,
            #[serde(rename = "@displayUnit", default, skip_serializing_if = "Option::is_none")]
            pub display_unit: Option<String>,
            #[serde(rename = "@relativeQuantity", default, skip_serializing_if = "Option::is_none")]
            pub relative_quantity: Option<bool>,
            #[serde(rename = "@unbounded", default, skip_serializing_if = "Option::is_none")]
            pub unbounded: Option<bool>,
            #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none", with = $with)]
            pub min: Option<$t>,
            #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none", with = $with)]
            pub max: Option<$t>,
            #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none", with = $with)]
            pub nominal: Option<$t>,
        }
    };
}

float_type!(
    /// `<Float64Type>`.
    Float64Type, f64, "fmt::opt_f64"
);
float_type!(
    /// `<Float32Type>`.
    Float32Type, f32, "fmt::opt_f32"
);

/// Defines an integer type definition (`<Int32Type>`, ...).
macro_rules! int_type {
    ($(#[$m:meta])* $name:ident, $t:ty) => {
        $(#[$m])*
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        pub struct $name {
            #[serde(rename = "@name")]
            pub name: String,
            #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
            pub description: Option<String>,
            #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
            pub quantity: Option<String>,
            #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
            pub min: Option<$t>,
            #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
            pub max: Option<$t>,
        }
    };
}

int_type!(
    /// `<Int8Type>`.
    Int8Type, i8
);
int_type!(
    /// `<UInt8Type>`.
    UInt8Type, u8
);
int_type!(
    /// `<Int16Type>`.
    Int16Type, i16
);
int_type!(
    /// `<UInt16Type>`.
    UInt16Type, u16
);
int_type!(
    /// `<Int32Type>`.
    Int32Type, i32
);
int_type!(
    /// `<UInt32Type>`.
    UInt32Type, u32
);
int_type!(
    /// `<Int64Type>`.
    Int64Type, i64
);
int_type!(
    /// `<UInt64Type>`.
    UInt64Type, u64
);

/// `<BooleanType>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BooleanType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `<StringType>`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StringType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `<EnumerationType>` with its `<Item>`s.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i64>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i64>,
    #[serde(rename = "Item", default)]
    pub items: Vec<Item>,
}

/// `<Item>` of an enumeration type (`value` is an `xs:long`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Item {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i64,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `<ModelVariables>`: the variable elements in document order.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "$value", default)]
    pub variables: Vec<Variable>,
}

/// Defines a variable element: the attributes every variable has (`fmi3AbstractVariable`,
/// `fmi3ArrayableVariable`, `fmi3InitializableVariable`), then the type-specific fields.
macro_rules! variable {
    ($(#[$m:meta])* $name:ident { $($body:tt)* }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        pub struct $name {
            #[serde(rename = "@name")]
            pub name: String,
            #[serde(rename = "@valueReference")]
            pub value_reference: u32,
            #[serde(rename = "@description", default, skip_serializing_if = "Option::is_none")]
            pub description: Option<String>,
            /// Always written (the XSD default is `local`).
            #[serde(rename = "@causality", default)]
            pub causality: Causality,
            /// `None` = attribute absent: the standard's default for the type and causality
            /// applies ([`default_variability`], [`Variable::effective_variability`]).
            #[serde(rename = "@variability", default, skip_serializing_if = "Option::is_none")]
            pub variability: Option<Variability>,
            #[serde(
                rename = "@canHandleMultipleSetPerTimeInstant",
                default,
                skip_serializing_if = "Option::is_none"
            )]
            pub can_handle_multiple_set_per_time_instant: Option<bool>,
            /// Value references of the clocks this variable belongs to.
            #[serde(
                rename = "@clocks",
                default,
                skip_serializing_if = "Option::is_none",
                with = "fmt::opt_u32_list"
            )]
            pub clocks: Option<Vec<u32>>,
            #[serde(rename = "@intermediateUpdate", default, skip_serializing_if = "Option::is_none")]
            pub intermediate_update: Option<bool>,
            /// Value reference of the variable holding this clocked state's previous value.
            #[serde(rename = "@previous", default, skip_serializing_if = "Option::is_none")]
            pub previous: Option<u32>,
            /// `None` = attribute absent (the standard's default applies, see
            /// [`default_initial`] and [`Variable::effective_initial`]).
            #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
            pub initial: Option<Initial>,
            $($body)*
        }
    };
}

/// Defines a float variable element (`<Float64>`, `<Float32>`).
macro_rules! float_variable {
    ($(#[$m:meta])* $name:ident, $t:ty, $with:tt) => {
        variable! {
            $(#[$m])*
            $name {
                #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
                pub declared_type: Option<String>,
                #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
                pub quantity: Option<String>,
                #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
                pub unit: Option<String>,
                #[serde(rename = "@displayUnit", default, skip_serializing_if = "Option::is_none")]
                pub display_unit: Option<String>,
                #[serde(rename = "@relativeQuantity", default, skip_serializing_if = "Option::is_none")]
                pub relative_quantity: Option<bool>,
                #[serde(rename = "@unbounded", default, skip_serializing_if = "Option::is_none")]
                pub unbounded: Option<bool>,
                #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none", with = $with)]
                pub min: Option<$t>,
                #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none", with = $with)]
                pub max: Option<$t>,
                #[serde(rename = "@nominal", default, skip_serializing_if = "Option::is_none", with = $with)]
                pub nominal: Option<$t>,
                #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none", with = $with)]
                pub start: Option<$t>,
                /// Value reference of the variable this one is the time derivative of.
                #[serde(rename = "@derivative", default, skip_serializing_if = "Option::is_none")]
                pub derivative: Option<u32>,
                #[serde(rename = "@reinit", default, skip_serializing_if = "Option::is_none")]
                pub reinit: Option<bool>,
            }
        }
    };
}

float_variable!(
    /// `<Float64>`.
    Float64Variable, f64, "fmt::opt_f64"
);
float_variable!(
    /// `<Float32>`.
    Float32Variable, f32, "fmt::opt_f32"
);

/// Defines an integer variable element (`<Int32>`, ...).
macro_rules! int_variable {
    ($(#[$m:meta])* $name:ident, $t:ty) => {
        variable! {
            $(#[$m])*
            $name {
                #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
                pub declared_type: Option<String>,
                #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
                pub quantity: Option<String>,
                #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
                pub min: Option<$t>,
                #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
                pub max: Option<$t>,
                #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
                pub start: Option<$t>,
            }
        }
    };
}

int_variable!(
    /// `<Int8>`.
    Int8Variable, i8
);
int_variable!(
    /// `<UInt8>`.
    UInt8Variable, u8
);
int_variable!(
    /// `<Int16>`.
    Int16Variable, i16
);
int_variable!(
    /// `<UInt16>`.
    UInt16Variable, u16
);
int_variable!(
    /// `<Int32>`.
    Int32Variable, i32
);
int_variable!(
    /// `<UInt32>`.
    UInt32Variable, u32
);
int_variable!(
    /// `<Int64>`.
    Int64Variable, i64
);
int_variable!(
    /// `<UInt64>`.
    UInt64Variable, u64
);

variable! {
    /// `<Boolean>`.
    BooleanVariable {
        #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
        pub declared_type: Option<String>,
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<bool>,
    }
}

variable! {
    /// `<String>`: its start values are `<Start value="..."/>` child elements.
    StringVariable {
        #[serde(rename = "@declaredType", default, skip_serializing_if = "Option::is_none")]
        pub declared_type: Option<String>,
        #[serde(rename = "Start", default, skip_serializing_if = "Vec::is_empty")]
        pub start: Vec<StringStart>,
    }
}

/// `<Start value="..."/>` of a `<String>` variable.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StringStart {
    #[serde(rename = "@value")]
    pub value: String,
}

variable! {
    /// `<Enumeration>`: accessed with `fmi3GetInt64`/`fmi3SetInt64`.
    EnumerationVariable {
        /// Required: the name of an `<EnumerationType>`.
        #[serde(rename = "@declaredType")]
        pub declared_type: String,
        #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
        pub quantity: Option<String>,
        #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
        pub min: Option<i64>,
        #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
        pub max: Option<i64>,
        #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
        pub start: Option<i64>,
    }
}

/// One element of `<ModelVariables>` (group `fmi3Variable`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Variable {
    Float32(Float32Variable),
    Float64(Float64Variable),
    Int8(Int8Variable),
    UInt8(UInt8Variable),
    Int16(Int16Variable),
    UInt16(UInt16Variable),
    Int32(Int32Variable),
    UInt32(UInt32Variable),
    Int64(Int64Variable),
    UInt64(UInt64Variable),
    Boolean(BooleanVariable),
    String(StringVariable),
    Enumeration(EnumerationVariable),
}

/// Expands `$body` once per variant of [`Variable`] with `$v` bound to its content.
macro_rules! each_variable {
    ($self:expr, $v:ident => $body:expr) => {
        match $self {
            Variable::Float32($v) => $body,
            Variable::Float64($v) => $body,
            Variable::Int8($v) => $body,
            Variable::UInt8($v) => $body,
            Variable::Int16($v) => $body,
            Variable::UInt16($v) => $body,
            Variable::Int32($v) => $body,
            Variable::UInt32($v) => $body,
            Variable::Int64($v) => $body,
            Variable::UInt64($v) => $body,
            Variable::Boolean($v) => $body,
            Variable::String($v) => $body,
            Variable::Enumeration($v) => $body,
        }
    };
}

impl Variable {
    /// The element name (`"Float64"`, `"Int32"`, `"Enumeration"`, ...).
    pub fn type_name(&self) -> &'static str {
        match self {
            Variable::Float32(_) => "Float32",
            Variable::Float64(_) => "Float64",
            Variable::Int8(_) => "Int8",
            Variable::UInt8(_) => "UInt8",
            Variable::Int16(_) => "Int16",
            Variable::UInt16(_) => "UInt16",
            Variable::Int32(_) => "Int32",
            Variable::UInt32(_) => "UInt32",
            Variable::Int64(_) => "Int64",
            Variable::UInt64(_) => "UInt64",
            Variable::Boolean(_) => "Boolean",
            Variable::String(_) => "String",
            Variable::Enumeration(_) => "Enumeration",
        }
    }

    /// `Float32` or `Float64`: the only types that may be `continuous`.
    pub fn is_float(&self) -> bool {
        matches!(self, Variable::Float32(_) | Variable::Float64(_))
    }

    pub fn name(&self) -> &str {
        each_variable!(self, v => &v.name)
    }

    pub fn value_reference(&self) -> u32 {
        each_variable!(self, v => v.value_reference)
    }

    pub fn description(&self) -> Option<&str> {
        each_variable!(self, v => v.description.as_deref())
    }

    pub fn causality(&self) -> Causality {
        each_variable!(self, v => v.causality)
    }

    /// The `variability` attribute as written (`None`: absent).
    pub fn variability(&self) -> Option<Variability> {
        each_variable!(self, v => v.variability)
    }

    /// `variability` if given, otherwise the standard's default ([`default_variability`]).
    pub fn effective_variability(&self) -> Variability {
        self.variability()
            .unwrap_or_else(|| default_variability(self.is_float(), self.causality()))
    }

    /// The `initial` attribute as written (`None`: absent).
    pub fn initial(&self) -> Option<Initial> {
        each_variable!(self, v => v.initial)
    }

    /// `initial` if given, otherwise the standard's default for the causality/variability
    /// combination (`None` for the independent variable and combinations that have none).
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial()
            .or_else(|| default_initial(self.causality(), self.effective_variability()))
    }

    /// The `clocks` attribute.
    pub fn clocks(&self) -> Option<&[u32]> {
        each_variable!(self, v => v.clocks.as_deref())
    }

    /// The `previous` attribute.
    pub fn previous(&self) -> Option<u32> {
        each_variable!(self, v => v.previous)
    }

    /// The `declaredType` attribute, if any.
    pub fn declared_type(&self) -> Option<&str> {
        match self {
            Variable::Enumeration(e) => Some(e.declared_type.as_str()),
            Variable::Float32(v) => v.declared_type.as_deref(),
            Variable::Float64(v) => v.declared_type.as_deref(),
            Variable::Int8(v) => v.declared_type.as_deref(),
            Variable::UInt8(v) => v.declared_type.as_deref(),
            Variable::Int16(v) => v.declared_type.as_deref(),
            Variable::UInt16(v) => v.declared_type.as_deref(),
            Variable::Int32(v) => v.declared_type.as_deref(),
            Variable::UInt32(v) => v.declared_type.as_deref(),
            Variable::Int64(v) => v.declared_type.as_deref(),
            Variable::UInt64(v) => v.declared_type.as_deref(),
            Variable::Boolean(v) => v.declared_type.as_deref(),
            Variable::String(v) => v.declared_type.as_deref(),
        }
    }

    /// The `derivative` attribute (float variables only).
    pub fn derivative(&self) -> Option<u32> {
        match self {
            Variable::Float32(v) => v.derivative,
            Variable::Float64(v) => v.derivative,
            _ => None,
        }
    }

    /// The `unit` attribute (float variables only).
    pub fn unit(&self) -> Option<&str> {
        match self {
            Variable::Float32(v) => v.unit.as_deref(),
            Variable::Float64(v) => v.unit.as_deref(),
            _ => None,
        }
    }

    /// The `displayUnit` attribute (float variables only).
    pub fn display_unit(&self) -> Option<&str> {
        match self {
            Variable::Float32(v) => v.display_unit.as_deref(),
            Variable::Float64(v) => v.display_unit.as_deref(),
            _ => None,
        }
    }

    /// The start value as the text written to the XML (the first one of a `<String>`), if any.
    pub fn start_text(&self) -> Option<String> {
        match self {
            Variable::Float32(v) => v.start.map(fmt::format_f32),
            Variable::Float64(v) => v.start.map(fmt::format_f64),
            Variable::Int8(v) => v.start.map(|x| x.to_string()),
            Variable::UInt8(v) => v.start.map(|x| x.to_string()),
            Variable::Int16(v) => v.start.map(|x| x.to_string()),
            Variable::UInt16(v) => v.start.map(|x| x.to_string()),
            Variable::Int32(v) => v.start.map(|x| x.to_string()),
            Variable::UInt32(v) => v.start.map(|x| x.to_string()),
            Variable::Int64(v) => v.start.map(|x| x.to_string()),
            Variable::UInt64(v) => v.start.map(|x| x.to_string()),
            Variable::Boolean(v) => v.start.map(|x| x.to_string()),
            Variable::String(v) => v.start.first().map(|s| s.value.clone()),
            Variable::Enumeration(v) => v.start.map(|x| x.to_string()),
        }
    }

    pub fn has_start(&self) -> bool {
        match self {
            Variable::String(v) => !v.start.is_empty(),
            _ => self.start_text().is_some(),
        }
    }
}

/// `<ModelStructure>`: the unknowns, each list in the XSD's order. Empty lists write nothing.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Output", default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<Unknown>,
    /// The order defines the continuous state vector of Model Exchange.
    #[serde(
        rename = "ContinuousStateDerivative",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub continuous_state_derivatives: Vec<Unknown>,
    #[serde(
        rename = "ClockedState",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub clocked_states: Vec<Unknown>,
    #[serde(
        rename = "InitialUnknown",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub initial_unknowns: Vec<Unknown>,
    #[serde(
        rename = "EventIndicator",
        default,
        skip_serializing_if = "Vec::is_empty"
    )]
    pub event_indicators: Vec<Unknown>,
}

/// `<Output>`, `<ContinuousStateDerivative>`, ... (type `fmi3Unknown`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Unknown {
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// Value references of the knowns this unknown depends on. `None`: attribute absent =
    /// depends on every known; `Some(vec![])`: `dependencies=""` = depends on none.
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

#[cfg(test)]
mod tests;
