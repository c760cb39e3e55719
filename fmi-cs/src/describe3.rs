//! Generation of the FMI 3.0 modelDescription.xml from the same [`ModelSpec`] as the FMI 2.0
//! one (FMI 3.0.1 chapter 2.4, schema `fmi3ModelDescription.xsd`).
//!
//! The XML is built as a [`modeldescription::fmi3::FmiModelDescription`] value from the
//! variable table, validated against the FMI 3.0 rules and serialized. The mapping from the
//! table:
//! - value references are the table's (the `vr`-th variable), and FMI 3.0 addresses
//!   variables, dependencies and the `derivative` attribute by value reference;
//! - Real → `Float64`, Integer → `Int32`, Enumeration → `Enumeration` (accessed with
//!   `fmi3GetInt64`/`fmi3SetInt64`), Boolean → `Boolean`, String → `String`;
//! - the independent variable FMI 3.0 requires is `time`, with the value reference after the
//!   last variable of the table ([`time_vr`]) and unit `s` if the table declares that unit;
//! - `instantiationToken` is the FMI 2.0 GUID, so one model version has one identity in both
//!   standards;
//! - the ModelStructure lists the table's outputs (`Output`), state derivatives
//!   (`ContinuousStateDerivative`) and initial unknowns (`InitialUnknown`) as FMI 2.0 does.

use crate::spec::{Causality, Initial, Kind, ModelSpec, Variability, Variable, LOG_CATEGORIES};
use modeldescription::fmi3 as md3;

/// The value reference of the independent variable `time`.
pub fn time_vr<B>(spec: &ModelSpec<B>) -> u32 {
    spec.variables.len() as u32
}

/// The `<Float64>`, `<Int32>`, … element of the variable `v` with value reference `vr`.
fn variable<B>(vr: u32, v: &Variable<B>) -> md3::Variable {
    let name = v.name.clone();
    let description = (!v.description.is_empty()).then(|| v.description.clone());
    let causality = md3::Causality::from(v.causality);
    let variability = Some(v.variability);
    let initial = v.initial;
    match &v.kind {
        Kind::Real {
            unit,
            start,
            min,
            max,
            nominal,
        } => md3::Variable::Float64(md3::Float64Variable {
            name,
            value_reference: vr,
            description,
            causality,
            variability,
            initial,
            unit: unit.clone(),
            min: *min,
            max: *max,
            nominal: *nominal,
            start: *start,
            derivative: v.derivative_of,
            ..Default::default()
        }),
        Kind::Integer { start, min, max } => md3::Variable::Int32(md3::Int32Variable {
            name,
            value_reference: vr,
            description,
            causality,
            variability,
            initial,
            min: *min,
            max: *max,
            start: *start,
            ..Default::default()
        }),
        Kind::Boolean { start } => md3::Variable::Boolean(md3::BooleanVariable {
            name,
            value_reference: vr,
            description,
            causality,
            variability,
            initial,
            start: *start,
            ..Default::default()
        }),
        Kind::Enumeration { type_name, start } => {
            md3::Variable::Enumeration(md3::EnumerationVariable {
                name,
                value_reference: vr,
                description,
                causality,
                variability,
                initial,
                declared_type: type_name.clone(),
                start: start.map(i64::from),
                ..Default::default()
            })
        }
        Kind::String { start } => md3::Variable::String(md3::StringVariable {
            name,
            value_reference: vr,
            description,
            causality,
            variability,
            initial,
            start: start
                .iter()
                .map(|s| md3::StringStart { value: s.clone() })
                .collect(),
            ..Default::default()
        }),
    }
}

/// The FMI 3.0 model description of `spec`, with `token` as its `instantiationToken`.
pub fn model_description3<B>(spec: &ModelSpec<B>, token: &str) -> md3::FmiModelDescription {
    let caps = spec.capabilities;
    let mut variables: Vec<md3::Variable> = spec
        .variables
        .iter()
        .enumerate()
        .map(|(i, v)| variable(i as u32, v))
        .collect();
    variables.push(md3::Variable::Float64(md3::Float64Variable {
        name: "time".into(),
        value_reference: time_vr(spec),
        description: Some("Simulation time".into()),
        causality: md3::Causality::Independent,
        variability: Some(Variability::Continuous),
        unit: spec
            .units
            .iter()
            .any(|u| u.name == "s")
            .then(|| "s".to_string()),
        ..Default::default()
    }));
    let unknown = |vr: u32, v: &Variable<B>| md3::Unknown {
        value_reference: vr,
        dependencies: v.dependencies.clone(),
        dependencies_kind: None,
    };
    let outputs = spec
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| unknown(i as u32, v))
        .collect();
    let continuous_state_derivatives = spec
        .derivatives()
        .iter()
        .filter_map(|&vr| spec.variable(vr).map(|v| unknown(vr, v)))
        .collect();
    // outputs with initial approx|calculated, calculated parameters and the state derivatives
    // (calculated); dependencies omitted = may depend on every known
    let initial_unknowns = spec
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(v.initial, Some(Initial::Approx) | Some(Initial::Calculated)))
                || v.causality == Causality::CalculatedParameter
                || v.derivative_of.is_some()
        })
        .map(|(i, _)| md3::Unknown {
            value_reference: i as u32,
            ..Default::default()
        })
        .collect();
    let units: Vec<md3::Unit> = spec
        .units
        .iter()
        .map(|u| {
            let e = u.exponents;
            let nz = |x: i32| (x != 0).then_some(x);
            md3::Unit {
                name: u.name.clone(),
                base_unit: Some(md3::BaseUnit {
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
    let types: Vec<md3::TypeDefinition> = spec
        .enum_types
        .iter()
        .map(|t| {
            md3::TypeDefinition::EnumerationType(md3::EnumerationType {
                name: t.name.clone(),
                items: t
                    .items
                    .iter()
                    .enumerate()
                    .map(|(i, (n, d))| md3::Item {
                        name: n.clone(),
                        value: i as i64 + 1,
                        description: Some(d.clone()),
                    })
                    .collect(),
                ..Default::default()
            })
        })
        .collect();
    md3::FmiModelDescription {
        fmi_version: "3.0".into(),
        model_name: spec.model_name.clone(),
        instantiation_token: token.to_string(),
        description: Some(spec.description.clone()),
        author: Some(spec.author.clone()),
        version: Some(spec.version.clone()),
        copyright: None,
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some(format!("fmi-cs {}", env!("CARGO_PKG_VERSION"))),
        generation_date_and_time: None,
        variable_naming_convention: Some(md3::VariableNamingConvention::Structured),
        model_exchange: caps.model_exchange.then(|| md3::ModelExchange {
            model_identifier: spec.model_identifier.clone(),
            needs_execution_tool: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_get_and_set_fmu_state: Some(caps.can_get_and_set_fmu_state),
            can_serialize_fmu_state: Some(caps.can_serialize_fmu_state),
            provides_directional_derivatives: Some(caps.provides_directional_derivative),
            provides_adjoint_derivatives: Some(caps.provides_directional_derivative),
            needs_completed_integrator_step: Some(false),
            ..Default::default()
        }),
        co_simulation: Some(md3::CoSimulation {
            model_identifier: spec.model_identifier.clone(),
            needs_execution_tool: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_get_and_set_fmu_state: Some(caps.can_get_and_set_fmu_state),
            can_serialize_fmu_state: Some(caps.can_serialize_fmu_state),
            provides_directional_derivatives: Some(caps.provides_directional_derivative),
            provides_adjoint_derivatives: Some(caps.provides_directional_derivative),
            can_handle_variable_communication_step_size: Some(
                caps.can_handle_variable_communication_step_size,
            ),
            max_output_derivative_order: Some(0),
            has_event_mode: Some(false),
            ..Default::default()
        }),
        scheduled_execution: None,
        unit_definitions: (!units.is_empty()).then_some(md3::UnitDefinitions { units }),
        type_definitions: (!types.is_empty()).then_some(md3::TypeDefinitions { types }),
        log_categories: Some(md3::LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(n, d)| md3::Category {
                    name: n.to_string(),
                    // the status names of the FMI 3.0 API (fmi3Error, ...)
                    description: Some(d.replace("fmi2", "fmi3")),
                })
                .collect(),
        }),
        default_experiment: spec.default_experiment.map(|e| md3::DefaultExperiment {
            start_time: Some(e.start_time),
            stop_time: Some(e.stop_time),
            tolerance: e.tolerance,
            step_size: Some(e.step_size),
        }),
        model_variables: md3::ModelVariables { variables },
        model_structure: md3::ModelStructure {
            outputs,
            continuous_state_derivatives,
            initial_unknowns,
            ..Default::default()
        },
    }
}

/// The validated FMI 3.0 modelDescription.xml of `spec`, with `token` as its
/// `instantiationToken`.
pub fn generate_xml3<B>(spec: &ModelSpec<B>, token: &str) -> Result<String, String> {
    let d = model_description3(spec, token);
    let problems = d.validate();
    if !problems.is_empty() {
        return Err(format!(
            "the generated FMI 3.0 model description is invalid: {}",
            problems.join("; ")
        ));
    }
    d.to_xml()
        .map_err(|e| format!("cannot serialize the FMI 3.0 model description: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::{Capabilities, EnumType, UnitDef};

    /// A table with every kind of variable, a state and its derivative, and no unit `s`.
    fn spec() -> ModelSpec<()> {
        let mut flag = Variable::real_parameter("gain", "", 2.0, "gain", ());
        flag.kind = Kind::Boolean { start: Some(true) };
        let mut label = Variable::real_parameter("label", "", 0.0, "a <label>", ());
        label.kind = Kind::String {
            start: Some("a & b".into()),
        };
        let mut mode = Variable::real_parameter("mode", "", 0.0, "", ());
        mode.kind = Kind::Enumeration {
            type_name: "Mode".into(),
            start: Some(2),
        };
        ModelSpec::new(
            "demo",
            "Demo",
            "a demo",
            "1.0",
            Capabilities {
                model_exchange: true,
                can_handle_variable_communication_step_size: true,
                can_get_and_set_fmu_state: false,
                can_serialize_fmu_state: false,
                provides_directional_derivative: false,
            },
            None,
            vec![UnitDef::new("m", [0, 1, 0, 0, 0, 0, 0, 0])],
            vec![EnumType {
                name: "Mode".into(),
                items: vec![("off".into(), "".into()), ("on".into(), "running".into())],
            }],
            vec![
                Variable::real_input("u", "m", 0.0, "input", ()),
                Variable::real_state("x", "m", 1e-3, "state", ()),
                Variable::real_derivative("der(x)", "", "derivative", 1, vec![0, 1], ()),
                Variable::real_output("y", "m", "output", vec![1], ()),
                flag,
                label,
                mode,
            ],
        )
    }

    #[test]
    fn the_description_validates_and_parses_back() {
        let s = spec();
        let xml = match generate_xml3(&s, "{token}") {
            Ok(x) => x,
            Err(e) => panic!("{e}"),
        };
        let md = md3::FmiModelDescription::from_xml(&xml).unwrap();
        assert_eq!(md, model_description3(&s, "{token}"));
        assert_eq!(md.instantiation_token, "{token}");
        // value references are the table's, time comes last; without a unit s it has none
        let time = md.variable(time_vr(&s)).unwrap();
        assert_eq!(time.name(), "time");
        assert_eq!(time.unit(), None);
        assert_eq!(md.variable(2).unwrap().derivative(), Some(1));
        let ms = &md.model_structure;
        assert_eq!(ms.outputs.len(), 1);
        assert_eq!(ms.outputs[0].dependencies, Some(vec![1]));
        assert_eq!(ms.continuous_state_derivatives[0].value_reference, 2);
        let initial: Vec<u32> = ms
            .initial_unknowns
            .iter()
            .map(|u| u.value_reference)
            .collect();
        assert_eq!(initial, vec![2, 3]);
        assert!(xml.contains("\n    <String name=\"label\" valueReference=\"5\" description=\"a &lt;label&gt;\" causality=\"parameter\" variability=\"fixed\" initial=\"exact\">\n      <Start value=\"a &amp; b\"/>\n    </String>\n"), "{xml}");
        assert!(xml.contains("<Item name=\"on\" value=\"2\" description=\"running\"/>"));
    }

    #[test]
    fn an_invalid_table_is_refused_with_the_rules_it_breaks() {
        let mut s = spec();
        // an input without its start value
        if let Kind::Real { start, .. } = &mut s.variables[0].kind {
            *start = None;
        }
        let e = generate_xml3(&s, "{token}").unwrap_err();
        assert!(e.contains("variable \"u\" has no start value"), "{e}");
    }
}
