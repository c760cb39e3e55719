//! Generation of the modelDescription.xml from a [`ModelSpec`] (FMI 2.0 section 2.2).
//!
//! The XML is built as a [`modeldescription::FmiModelDescription`] value from the variable
//! table, validated, given a GUID derived from its content, and serialized. Value reference
//! `vr` is the `vr`-th variable, so its ModelStructure index is `vr + 1`.
//!
//! A model's [`Described`] pairs its [`ModelSpec`] with the XML generated from it (once, on
//! first use); [`crate::FmuModel::spec`] returns it. The dependency goes one way: this module
//! reads the variable table, the table knows nothing of the XML.

use crate::spec::{self, Kind, ModelSpec, LOG_CATEGORIES};
use modeldescription as md;
use std::ffi::{CStr, CString};
use std::sync::OnceLock;

/// A variable table with its generated modelDescription.xml and GUID (computed on first use,
/// then cached). Dereferences to the [`ModelSpec`].
#[derive(Debug)]
pub struct Described<B> {
    spec: ModelSpec<B>,
    generated: OnceLock<Result<Generated, String>>,
    /// The FMI 3.0 description (from the FMI 2.0 one's GUID, see [`crate::describe3`]).
    generated3: OnceLock<Result<CString, String>>,
}

/// The generated description.
#[derive(Debug)]
struct Generated {
    xml: String,
    guid: String,
    xml_c: CString,
}

impl<B> Described<B> {
    /// Wraps `spec`; the XML is generated on the first call that needs it.
    pub fn new(spec: ModelSpec<B>) -> Self {
        Described {
            spec,
            generated: OnceLock::new(),
            generated3: OnceLock::new(),
        }
    }

    /// The variable table.
    pub fn spec(&self) -> &ModelSpec<B> {
        &self.spec
    }

    fn generated(&self) -> &Result<Generated, String> {
        self.generated.get_or_init(|| {
            let (xml, guid) = generate_xml(&self.spec)?;
            let xml_c =
                CString::new(xml.clone()).map_err(|_| "the XML contains a NUL byte".to_string())?;
            Ok(Generated { xml, guid, xml_c })
        })
    }

    /// The generated modelDescription.xml and its GUID.
    pub fn xml_and_guid(&self) -> Result<(&str, &str), String> {
        match self.generated() {
            Ok(g) => Ok((&g.xml, &g.guid)),
            Err(e) => Err(e.clone()),
        }
    }

    /// The FMI 3.0 modelDescription.xml as a NUL-terminated C string (for the
    /// `fmi3csModelDescription` export); its `instantiationToken` is the FMI 2.0 GUID.
    pub fn xml3_c(&self) -> Result<&CStr, String> {
        let r = self.generated3.get_or_init(|| {
            let (_, guid) = self.xml_and_guid()?;
            let xml = crate::describe3::generate_xml3(&self.spec, guid)?;
            CString::new(xml).map_err(|_| "the XML contains a NUL byte".to_string())
        });
        match r {
            Ok(c) => Ok(c.as_c_str()),
            Err(e) => Err(e.clone()),
        }
    }

    /// The XML as a NUL-terminated C string (for the `fmi2csModelDescription` export).
    pub fn xml_c(&self) -> Option<&CStr> {
        self.generated().as_ref().ok().map(|g| g.xml_c.as_c_str())
    }
}

impl<B> std::ops::Deref for Described<B> {
    type Target = ModelSpec<B>;
    fn deref(&self) -> &ModelSpec<B> {
        &self.spec
    }
}

/// The XML type element of a variable; `derivative_of` is the value reference of the state a
/// derivative belongs to (its `derivative` attribute is that state's 1-based index).
fn kind(k: &Kind, derivative_of: Option<u32>) -> md::VariableKind {
    match k {
        Kind::Real {
            unit,
            start,
            min,
            max,
            nominal,
        } => md::VariableKind::Real(md::RealVariable {
            unit: unit.clone(),
            start: *start,
            min: *min,
            max: *max,
            nominal: *nominal,
            derivative: derivative_of.map(|vr| vr + 1),
            ..Default::default()
        }),
        Kind::Integer { start, min, max } => md::VariableKind::Integer(md::IntegerVariable {
            start: *start,
            min: *min,
            max: *max,
            ..Default::default()
        }),
        Kind::Boolean { start } => md::VariableKind::Boolean(md::BooleanVariable {
            start: *start,
            ..Default::default()
        }),
        Kind::String { start } => md::VariableKind::String(md::StringVariable {
            start: start.clone(),
            ..Default::default()
        }),
        Kind::Enumeration { type_name, start } => {
            md::VariableKind::Enumeration(md::EnumerationVariable {
                declared_type: type_name.clone(),
                start: *start,
                ..Default::default()
            })
        }
    }
}

/// Builds the model description of `spec` (with its content-derived GUID).
pub fn model_description<B>(spec: &ModelSpec<B>) -> md::FmiModelDescription {
    let variables: Vec<md::ScalarVariable> = spec
        .variables
        .iter()
        .enumerate()
        .map(|(i, v)| md::ScalarVariable {
            name: v.name.clone(),
            value_reference: i as u32,
            description: (!v.description.is_empty()).then(|| v.description.clone()),
            causality: v.causality,
            variability: v.variability,
            initial: v.initial,
            can_handle_multiple_set_per_time_instant: None,
            kind: kind(&v.kind, v.derivative_of),
        })
        .collect();
    let unknown = |i: usize, v: &spec::Variable<B>| md::Unknown {
        index: i as u32 + 1,
        dependencies: v
            .dependencies
            .as_ref()
            .map(|d| d.iter().map(|vr| vr + 1).collect()),
        dependencies_kind: None,
    };
    let outputs: Vec<md::Unknown> = spec
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == spec::Causality::Output)
        .map(|(i, v)| unknown(i, v))
        .collect();
    let derivatives: Vec<md::Unknown> = spec
        .derivatives()
        .iter()
        .filter_map(|&vr| spec.variable(vr).map(|v| unknown(vr as usize, v)))
        .collect();
    // InitialUnknowns (FMI 2.0 section 2.2.8): outputs with initial approx|calculated,
    // calculated parameters and the state derivatives (calculated); dependencies omitted =
    // may depend on every known.
    let initial_unknowns: Vec<md::Unknown> = spec
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == spec::Causality::Output
                && matches!(
                    v.initial,
                    Some(spec::Initial::Approx) | Some(spec::Initial::Calculated)
                ))
                || v.causality == spec::Causality::CalculatedParameter
                || v.derivative_of.is_some()
        })
        .map(|(i, _)| md::Unknown {
            index: i as u32 + 1,
            dependencies: None,
            dependencies_kind: None,
        })
        .collect();
    let units = spec
        .units
        .iter()
        .map(|u| {
            let e = u.exponents;
            let nz = |x: i32| (x != 0).then_some(x);
            md::Unit {
                name: u.name.clone(),
                base_unit: Some(md::BaseUnit {
                    kg: nz(e[0]),
                    m: nz(e[1]),
                    s: nz(e[2]),
                    A: nz(e[3]),
                    K: nz(e[4]),
                    mol: nz(e[5]),
                    cd: nz(e[6]),
                    rad: nz(e[7]),
                    ..Default::default()
                }),
                display_units: Vec::new(),
            }
        })
        .collect();
    let simple_types: Vec<md::SimpleType> = spec
        .enum_types
        .iter()
        .map(|t| md::SimpleType {
            name: t.name.clone(),
            description: None,
            kind: md::SimpleTypeKind::Enumeration(md::EnumerationType {
                quantity: None,
                items: t
                    .items
                    .iter()
                    .enumerate()
                    .map(|(i, (n, d))| md::Item {
                        name: n.clone(),
                        value: i as i32 + 1,
                        description: Some(d.clone()),
                    })
                    .collect(),
            }),
        })
        .collect();
    let caps = spec.capabilities;
    let mut d = md::FmiModelDescription {
        fmi_version: "2.0".into(),
        model_name: spec.model_name.clone(),
        guid: String::new(),
        description: Some(spec.description.clone()),
        author: Some(spec.author.clone()),
        version: Some(spec.version.clone()),
        copyright: None,
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some(format!("fmi-cs {}", env!("CARGO_PKG_VERSION"))),
        generation_date_and_time: None,
        variable_naming_convention: Some(md::VariableNamingConvention::Structured),
        number_of_event_indicators: Some(0),
        model_exchange: caps.model_exchange.then(|| md::ModelExchange {
            model_identifier: spec.model_identifier.clone(),
            needs_execution_tool: Some(false),
            completed_integrator_step_not_needed: Some(true),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(caps.can_get_and_set_fmu_state),
            can_serialize_fmu_state: Some(caps.can_serialize_fmu_state),
            provides_directional_derivative: Some(caps.provides_directional_derivative),
        }),
        co_simulation: Some(md::CoSimulation {
            model_identifier: spec.model_identifier.clone(),
            needs_execution_tool: Some(false),
            can_handle_variable_communication_step_size: Some(
                caps.can_handle_variable_communication_step_size,
            ),
            can_interpolate_inputs: Some(false),
            max_output_derivative_order: Some(0),
            can_run_asynchronuously: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(caps.can_get_and_set_fmu_state),
            can_serialize_fmu_state: Some(caps.can_serialize_fmu_state),
            provides_directional_derivative: Some(caps.provides_directional_derivative),
        }),
        unit_definitions: (!spec.units.is_empty()).then_some(md::UnitDefinitions { units }),
        type_definitions: (!simple_types.is_empty())
            .then_some(md::TypeDefinitions { simple_types }),
        log_categories: Some(md::LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(n, d)| md::Category {
                    name: n.to_string(),
                    description: Some(d.to_string()),
                })
                .collect(),
        }),
        default_experiment: spec.default_experiment.map(|e| md::DefaultExperiment {
            start_time: Some(e.start_time),
            stop_time: Some(e.stop_time),
            tolerance: e.tolerance,
            step_size: Some(e.step_size),
        }),
        model_variables: md::ModelVariables { variables },
        model_structure: md::ModelStructure {
            outputs,
            derivatives,
            initial_unknowns,
        },
    };
    d.set_guid_from_content();
    d
}

/// The validated XML text and the GUID of `spec`.
pub fn generate_xml<B>(spec: &ModelSpec<B>) -> Result<(String, String), String> {
    let d = model_description(spec);
    let problems = d.validate();
    if !problems.is_empty() {
        return Err(format!(
            "the generated model description is invalid: {}",
            problems.join("; ")
        ));
    }
    let xml = d
        .to_xml()
        .map_err(|e| format!("cannot serialize the model description: {e}"))?;
    Ok((xml, d.guid))
}
