use super::*;

fn float(name: &str, vr: u32, c: Causality, v: Variability) -> Float64Variable {
    Float64Variable {
        name: name.into(),
        value_reference: vr,
        causality: c,
        variability: Some(v),
        ..Default::default()
    }
}

/// A valid description with both interfaces, every modelled list and most variable types.
fn sample() -> FmiModelDescription {
    FmiModelDescription {
        model_name: "Plant".into(),
        instantiation_token: "{3f2a9c1e-0b7d-4e55-9a01-c2d3e4f5a6b7}".into(),
        description: Some("A small \"plant\" & <friends>".into()),
        generation_tool: Some("hand".into()),
        variable_naming_convention: Some(VariableNamingConvention::Structured),
        model_exchange: Some(ModelExchange {
            model_identifier: "plant".into(),
            needs_completed_integrator_step: Some(false),
            ..Default::default()
        }),
        co_simulation: Some(CoSimulation {
            model_identifier: "plant".into(),
            can_handle_variable_communication_step_size: Some(true),
            fixed_internal_step_size: Some(1e-3),
            has_event_mode: Some(false),
            ..Default::default()
        }),
        unit_definitions: Some(UnitDefinitions {
            units: vec![
                Unit {
                    name: "m".into(),
                    base_unit: Some(BaseUnit {
                        m: Some(1),
                        ..Default::default()
                    }),
                    display_units: vec![DisplayUnit {
                        name: "mm".into(),
                        factor: Some(1000.0),
                        ..Default::default()
                    }],
                },
                Unit {
                    name: "m/s".into(),
                    base_unit: Some(BaseUnit {
                        m: Some(1),
                        s: Some(-1),
                        ..Default::default()
                    }),
                    display_units: vec![],
                },
                Unit {
                    name: "s".into(),
                    base_unit: Some(BaseUnit {
                        s: Some(1),
                        ..Default::default()
                    }),
                    display_units: vec![],
                },
            ],
        }),
        type_definitions: Some(TypeDefinitions {
            types: vec![
                TypeDefinition::Float64Type(Float64Type {
                    name: "Position".into(),
                    quantity: Some("Length".into()),
                    unit: Some("m".into()),
                    display_unit: Some("mm".into()),
                    ..Default::default()
                }),
                TypeDefinition::EnumerationType(EnumerationType {
                    name: "Mode".into(),
                    items: vec![
                        Item {
                            name: "off".into(),
                            value: 1,
                            description: None,
                        },
                        Item {
                            name: "on".into(),
                            value: 2,
                            description: Some("running".into()),
                        },
                    ],
                    ..Default::default()
                }),
            ],
        }),
        log_categories: Some(LogCategories {
            categories: vec![Category {
                name: "logEvents".into(),
                description: Some("events".into()),
            }],
        }),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(10.0),
            tolerance: Some(1e-6),
            step_size: Some(1e-3),
        }),
        model_variables: ModelVariables {
            variables: vec![
                // 0: input, 1: parameter, 2: state, 3: its derivative, 4: continuous output
                Variable::Float64(Float64Variable {
                    unit: Some("m".into()),
                    start: Some(0.0),
                    ..float("u", 0, Causality::Input, Variability::Continuous)
                }),
                Variable::Float64(Float64Variable {
                    start: Some(2.5),
                    min: Some(0.0),
                    initial: Some(Initial::Exact),
                    ..float("k", 1, Causality::Parameter, Variability::Fixed)
                }),
                Variable::Float64(Float64Variable {
                    declared_type: Some("Position".into()),
                    initial: Some(Initial::Exact),
                    start: Some(0.1),
                    nominal: Some(1e-3),
                    ..float("x", 2, Causality::Local, Variability::Continuous)
                }),
                Variable::Float64(Float64Variable {
                    unit: Some("m/s".into()),
                    derivative: Some(2),
                    ..float("der(x)", 3, Causality::Local, Variability::Continuous)
                }),
                Variable::Float64(Float64Variable {
                    initial: Some(Initial::Calculated),
                    ..float("y", 4, Causality::Output, Variability::Continuous)
                }),
                Variable::Int32(Int32Variable {
                    name: "count".into(),
                    value_reference: 5,
                    causality: Causality::Output,
                    variability: Some(Variability::Discrete),
                    initial: Some(Initial::Exact),
                    min: Some(0),
                    max: Some(9),
                    start: Some(3),
                    ..Default::default()
                }),
                Variable::Enumeration(EnumerationVariable {
                    name: "mode".into(),
                    value_reference: 6,
                    causality: Causality::Parameter,
                    variability: Some(Variability::Fixed),
                    declared_type: "Mode".into(),
                    start: Some(2),
                    ..Default::default()
                }),
                Variable::Boolean(BooleanVariable {
                    name: "on".into(),
                    value_reference: 7,
                    causality: Causality::Parameter,
                    variability: Some(Variability::Tunable),
                    start: Some(true),
                    ..Default::default()
                }),
                Variable::String(StringVariable {
                    name: "label".into(),
                    value_reference: 8,
                    description: Some("a \"quoted\" <label>".into()),
                    causality: Causality::Parameter,
                    variability: Some(Variability::Fixed),
                    start: vec![StringStart {
                        value: "a & b".into(),
                    }],
                    ..Default::default()
                }),
                Variable::Float32(Float32Variable {
                    name: "gain".into(),
                    value_reference: 9,
                    causality: Causality::Parameter,
                    variability: Some(Variability::Fixed),
                    start: Some(0.1),
                    ..Default::default()
                }),
                Variable::UInt64(UInt64Variable {
                    name: "n".into(),
                    value_reference: 10,
                    causality: Causality::StructuralParameter,
                    variability: Some(Variability::Fixed),
                    start: Some(u64::MAX),
                    ..Default::default()
                }),
                Variable::Float64(Float64Variable {
                    description: Some("Simulation time".into()),
                    unit: Some("s".into()),
                    ..float("time", 11, Causality::Independent, Variability::Continuous)
                }),
            ],
        },
        model_structure: ModelStructure {
            outputs: vec![
                Unknown {
                    value_reference: 4,
                    dependencies: Some(vec![0, 2]),
                    dependencies_kind: Some(vec![DependencyKind::Constant, DependencyKind::Fixed]),
                },
                Unknown {
                    value_reference: 5,
                    dependencies: Some(vec![]),
                    dependencies_kind: None,
                },
            ],
            continuous_state_derivatives: vec![Unknown {
                value_reference: 3,
                dependencies: Some(vec![0, 1, 2, 11]),
                dependencies_kind: None,
            }],
            initial_unknowns: vec![
                Unknown {
                    value_reference: 3,
                    dependencies: Some(vec![0, 2]),
                    dependencies_kind: None,
                },
                Unknown {
                    value_reference: 4,
                    ..Default::default()
                },
            ],
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn sample_is_valid() {
    let p = sample().validate();
    assert!(p.is_empty(), "{p:#?}");
}

#[test]
fn round_trip_value_xml_value() {
    let md = sample();
    let xml = md.to_xml().unwrap();
    let back = FmiModelDescription::from_xml(&xml).unwrap();
    assert_eq!(back, md);
    assert_eq!(back.to_xml().unwrap(), xml);
}

#[test]
fn xml_shape() {
    let xml = sample().to_xml().unwrap();
    assert!(xml.starts_with(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"3.0\" \
         modelName=\"Plant\" instantiationToken=\"{3f2a9c1e-0b7d-4e55-9a01-c2d3e4f5a6b7}\" \
         description=\"A small &quot;plant&quot; &amp; &lt;friends&gt;\""
    ));
    let order = [
        "<ModelExchange",
        "<CoSimulation",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "<LogCategories>",
        "<DefaultExperiment",
        "<ModelVariables>",
        "<ModelStructure>",
        "<Output ",
        "<ContinuousStateDerivative ",
        "<InitialUnknown ",
    ];
    let pos: Vec<usize> = order.iter().map(|s| xml.find(s).expect(s)).collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{pos:?}");
    for needle in [
        "\n  <CoSimulation modelIdentifier=\"plant\" canHandleVariableCommunicationStepSize=\"true\" fixedInternalStepSize=\"0.001\" hasEventMode=\"false\"/>",
        "\n      <DisplayUnit name=\"mm\" factor=\"1000\"/>",
        "\n    <Float64Type name=\"Position\" quantity=\"Length\" unit=\"m\" displayUnit=\"mm\"/>",
        "\n      <Item name=\"on\" value=\"2\" description=\"running\"/>",
        "\n    <Float64 name=\"der(x)\" valueReference=\"3\" causality=\"local\" variability=\"continuous\" unit=\"m/s\" derivative=\"2\"/>",
        "\n    <Enumeration name=\"mode\" valueReference=\"6\" causality=\"parameter\" variability=\"fixed\" declaredType=\"Mode\" start=\"2\"/>",
        "\n    <String name=\"label\" valueReference=\"8\" description=\"a &quot;quoted&quot; &lt;label&gt;\" causality=\"parameter\" variability=\"fixed\">\n      <Start value=\"a &amp; b\"/>\n    </String>",
        "\n    <Float32 name=\"gain\" valueReference=\"9\" causality=\"parameter\" variability=\"fixed\" start=\"0.1\"/>",
        "start=\"18446744073709551615\"",
        "\n    <Output valueReference=\"4\" dependencies=\"0 2\" dependenciesKind=\"constant fixed\"/>",
        "\n    <Output valueReference=\"5\" dependencies=\"\"/>",
        "\n    <InitialUnknown valueReference=\"4\"/>",
    ] {
        assert!(xml.contains(needle), "{needle}\nnot in\n{xml}");
    }
    assert!(xml.ends_with("  </ModelStructure>\n</fmiModelDescription>\n"));
}

#[test]
fn parsing_applies_defaults_and_ignores_what_is_not_modelled() {
    let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="t">
  <CoSimulation modelIdentifier="m"><Annotations><Annotation type="x"/></Annotations></CoSimulation>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent"/>
    <Int32 name="n" valueReference="1" causality="output"><Alias name="n2"/></Int32>
    <Boolean name="b" valueReference="2" causality="input" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"><Annotations/></Output>
    <InitialUnknown valueReference="1"/>
  </ModelStructure>
  <Annotations/>
</fmiModelDescription>"#;
    let md = FmiModelDescription::from_xml(xml).unwrap();
    let v = &md.model_variables.variables;
    assert_eq!(v.len(), 3);
    assert_eq!(v[0].effective_variability(), Variability::Continuous);
    // a non-float output is discrete by default, and its initial is calculated
    assert_eq!(v[1].variability(), None);
    assert_eq!(v[1].effective_variability(), Variability::Discrete);
    assert_eq!(v[1].effective_initial(), Some(Initial::Calculated));
    assert_eq!(v[2].start_text().as_deref(), Some("true"));
    assert_eq!(md.model_structure.outputs[0].dependencies, None);
    let p = md.validate();
    assert!(p.is_empty(), "{p:#?}");
}

#[test]
fn parse_errors_are_reported() {
    assert!(FmiModelDescription::from_xml("<fmiModelDescription").is_err());
    let xml = sample().to_xml().unwrap();
    let bad = xml.replace("valueReference=\"5\"", "valueReference=\"five\"");
    let e = FmiModelDescription::from_xml(&bad).unwrap_err().to_string();
    assert!(e.contains("cannot parse"), "{e}");
    let clock = xml.replace(
        "<Float64 name=\"time\"",
        "<Clock name=\"c\" valueReference=\"99\" intervalVariability=\"triggered\"/>\n    <Float64 name=\"time\"",
    );
    let e = FmiModelDescription::from_xml(&clock)
        .unwrap_err()
        .to_string();
    assert!(e.contains("Clock"), "{e}");
}

#[test]
fn default_tables() {
    use Causality as C;
    use Variability as V;
    assert_eq!(default_variability(true, C::Output), V::Continuous);
    assert_eq!(default_variability(false, C::Output), V::Discrete);
    assert_eq!(default_variability(true, C::Parameter), V::Fixed);
    assert_eq!(
        default_initial(C::Parameter, V::Fixed),
        Some(Initial::Exact)
    );
    assert_eq!(
        default_initial(C::Input, V::Continuous),
        Some(Initial::Exact)
    );
    assert_eq!(
        default_initial(C::CalculatedParameter, V::Tunable),
        Some(Initial::Calculated)
    );
    assert_eq!(default_initial(C::Local, V::Constant), Some(Initial::Exact));
    assert_eq!(
        default_initial(C::Output, V::Continuous),
        Some(Initial::Calculated)
    );
    assert_eq!(default_initial(C::Independent, V::Continuous), None);
    assert!(combination_allowed(C::StructuralParameter, V::Tunable));
    assert!(!combination_allowed(C::Input, V::Constant));
    assert!(!combination_allowed(C::Output, V::Fixed));
    assert!(!combination_allowed(C::Independent, V::Discrete));
}

// ---------------------------------------------------------------------------
// validation rules: each test breaks one rule of the valid sample.

fn problems_with(f: impl FnOnce(&mut FmiModelDescription)) -> Vec<String> {
    let mut md = sample();
    f(&mut md);
    md.validate()
}

fn assert_problem(f: impl FnOnce(&mut FmiModelDescription), needle: &str) {
    let p = problems_with(f);
    assert!(
        p.iter().any(|m| m.contains(needle)),
        "expected a problem containing {needle:?}, got {p:#?}"
    );
}

fn var<'a>(md: &'a mut FmiModelDescription, name: &str) -> &'a mut Variable {
    md.model_variables
        .variables
        .iter_mut()
        .find(|v| v.name() == name)
        .unwrap()
}

fn float_var<'a>(md: &'a mut FmiModelDescription, name: &str) -> &'a mut Float64Variable {
    match var(md, name) {
        Variable::Float64(f) => f,
        _ => panic!("{name} is not a Float64"),
    }
}

#[test]
fn rule_root_and_interfaces() {
    assert_problem(|m| m.fmi_version = "2.0".into(), "fmiVersion is \"2.0\"");
    assert!(problems_with(|m| m.fmi_version = "3.0.1".into()).is_empty());
    assert!(problems_with(|m| m.fmi_version = "3.1-beta.1".into()).is_empty());
    assert_problem(|m| m.fmi_version = "3.01".into(), "fmiVersion");
    assert_problem(
        |m| m.instantiation_token.clear(),
        "instantiationToken must not be empty",
    );
    assert_problem(
        |m| {
            m.co_simulation = None;
            m.model_exchange = None;
        },
        "At least one of ModelExchange, CoSimulation or ScheduledExecution",
    );
    assert_problem(
        |m| m.model_exchange.as_mut().unwrap().model_identifier = "a-b".into(),
        "ModelExchange/@modelIdentifier \"a-b\" is not a valid C identifier",
    );
}

#[test]
fn rule_unique_names_and_value_references() {
    assert_problem(
        |m| {
            *float_var(m, "y") = Float64Variable {
                name: "x".into(),
                ..float_var(m, "y").clone()
            }
        },
        "The variable name \"x\" is not unique",
    );
    // FMI 3.0: one namespace for all types
    assert_problem(
        |m| match var(m, "count") {
            Variable::Int32(i) => i.value_reference = 0,
            _ => unreachable!(),
        },
        "Variable \"count\" has the same value reference 0 as variable \"u\"",
    );
}

#[test]
fn rule_exactly_one_independent_variable() {
    assert_problem(
        |m| m.model_variables.variables.retain(|v| v.name() != "time"),
        "Exactly one variable must have causality=\"independent\" (usually \"time\"); found none",
    );
    assert_problem(
        |m| float_var(m, "y").causality = Causality::Independent,
        "found 2 (y, time)",
    );
    assert_problem(
        |m| float_var(m, "time").start = Some(0.0),
        "has causality=\"independent\" but provides a start value",
    );
    assert_problem(
        |m| float_var(m, "time").initial = Some(Initial::Exact),
        "must not define initial",
    );
}

#[test]
fn rule_causality_variability_combinations() {
    assert_problem(
        |m| float_var(m, "k").variability = Some(Variability::Continuous),
        "causality=\"parameter\" and variability=\"continuous\" in variable \"k\" is not allowed",
    );
    assert_problem(
        |m| float_var(m, "u").variability = Some(Variability::Tunable),
        "causality=\"input\" and variability=\"tunable\"",
    );
    assert_problem(
        |m| float_var(m, "u").variability = Some(Variability::Constant),
        "causality=\"input\" and variability=\"constant\"",
    );
    assert_problem(
        |m| float_var(m, "y").variability = Some(Variability::Fixed),
        "causality=\"output\" and variability=\"fixed\"",
    );
    assert_problem(
        |m| float_var(m, "time").variability = Some(Variability::Discrete),
        "causality=\"independent\" and variability=\"discrete\"",
    );
    assert_problem(
        |m| match var(m, "count") {
            Variable::Int32(i) => i.variability = Some(Variability::Continuous),
            _ => unreachable!(),
        },
        "is of type Int32 and must not have variability=\"continuous\"",
    );
}

#[test]
fn rule_initial_allowed() {
    assert_problem(
        |m| float_var(m, "k").initial = Some(Initial::Calculated),
        "initial=\"calculated\", but for causality=\"parameter\" and variability=\"fixed\" only exact is allowed",
    );
    assert_problem(
        |m| float_var(m, "u").initial = Some(Initial::Approx),
        "only exact is allowed",
    );
}

#[test]
fn rule_start_values() {
    assert_problem(
        |m| float_var(m, "k").start = None,
        "variable \"k\" has no start value",
    );
    assert_problem(
        |m| float_var(m, "u").start = None,
        "variable \"u\" has no start value",
    );
    assert_problem(
        |m| match var(m, "label") {
            Variable::String(s) => s.start.clear(),
            _ => unreachable!(),
        },
        "variable \"label\" has no start value",
    );
    assert_problem(
        |m| float_var(m, "y").start = Some(1.0),
        "has initial=\"calculated\" but provides a start value",
    );
    assert_problem(
        |m| float_var(m, "der(x)").start = Some(1.0),
        "(the default for its causality/variability) but provides a start value",
    );
    assert_problem(
        |m| float_var(m, "k").start = Some(-1.0),
        "variable \"k\": start -1 is outside [min, max]",
    );
}

fn items(m: &mut FmiModelDescription) -> &mut Vec<Item> {
    match &mut m.type_definitions.as_mut().unwrap().types[1] {
        TypeDefinition::EnumerationType(e) => &mut e.items,
        _ => unreachable!(),
    }
}

#[test]
fn rule_types_and_enumerations() {
    assert_problem(
        |m| match var(m, "mode") {
            Variable::Enumeration(e) => e.start = Some(3),
            _ => unreachable!(),
        },
        "start 3 is not a value of enumeration \"Mode\"",
    );
    assert_problem(
        |m| match var(m, "mode") {
            Variable::Enumeration(e) => e.declared_type = "Modes".into(),
            _ => unreachable!(),
        },
        "The declaredType \"Modes\" of variable \"mode\" is not defined in TypeDefinitions",
    );
    assert_problem(
        |m| float_var(m, "y").declared_type = Some("Mode".into()),
        "is a EnumerationType, not a Float64Type",
    );
    assert_problem(
        |m| items(m)[1].value = 1,
        "Enumeration type \"Mode\": item value 1 is not unique",
    );
    assert_problem(
        |m| items(m)[1].name = "off".into(),
        "item name \"off\" is not unique",
    );
    assert_problem(
        |m| {
            items(m).clear();
            match var(m, "mode") {
                Variable::Enumeration(e) => e.start = None,
                _ => unreachable!(),
            }
        },
        "must have at least one Item",
    );
}

#[test]
fn rule_units_declared() {
    assert_problem(
        |m| float_var(m, "u").unit = Some("N".into()),
        "The unit \"N\" of variable \"u\" is not defined in UnitDefinitions",
    );
    assert_problem(
        |m| float_var(m, "u").display_unit = Some("km".into()),
        "The display unit \"km\" of variable \"u\" is not defined for unit \"m\"",
    );
    // the unit of the declared type counts
    assert_problem(
        |m| {
            m.unit_definitions.as_mut().unwrap().units.remove(0);
        },
        "The unit \"m\" of type \"Position\" is not defined",
    );
    assert_problem(
        |m| {
            let units = &mut m.unit_definitions.as_mut().unwrap().units;
            units.push(units[1].clone());
        },
        "Unit \"m/s\" is defined twice",
    );
}

#[test]
fn rule_derivatives_and_states() {
    assert_problem(
        |m| float_var(m, "der(x)").derivative = Some(42),
        "variable \"der(x)\": derivative=\"42\" is not the value reference of a variable",
    );
    assert_problem(
        |m| float_var(m, "der(x)").derivative = Some(5),
        "refers to \"count\", which is a Int32",
    );
    assert_problem(
        |m| float_var(m, "der(x)").derivative = None,
        "ContinuousStateDerivative: variable \"der(x)\" (3) must have the attribute \"derivative\"",
    );
    assert_problem(
        |m| float_var(m, "der(x)").derivative = Some(1),
        "The continuous state \"k\" (the derivative of which is \"der(x)\") must have causality=\"local\" or \"output\"",
    );
}

#[test]
fn rule_model_structure_references() {
    assert_problem(
        |m| m.model_structure.outputs[0].dependencies = Some(vec![0, 77]),
        "ModelStructure/Output 4: dependency 77 is not the value reference of a variable",
    );
    assert_problem(
        |m| m.model_structure.outputs[0].dependencies_kind = Some(vec![DependencyKind::Dependent]),
        "Output 4: 2 dependencies but 1 dependenciesKind",
    );
    assert_problem(
        |m| {
            let o = &mut m.model_structure.outputs[1];
            o.dependencies = None;
            o.dependencies_kind = Some(vec![]);
        },
        "Output 5: dependenciesKind without dependencies",
    );
    // an output and a derivative are not knowns
    assert_problem(
        |m| m.model_structure.outputs[0].dependencies = Some(vec![3]),
        "dependency 3 (\"der(x)\", causality=\"local\") is not a known",
    );
    assert_problem(
        |m| m.model_structure.continuous_state_derivatives[0].dependencies = Some(vec![4]),
        "ContinuousStateDerivative 3: dependency 4 (\"y\", causality=\"output\") is not a known",
    );
    // in Initialization Mode a parameter with initial="exact" is a known, the output is not
    assert!(
        problems_with(|m| m.model_structure.initial_unknowns[0].dependencies = Some(vec![1]))
            .is_empty()
    );
    assert_problem(
        |m| m.model_structure.initial_unknowns[0].dependencies = Some(vec![4]),
        "InitialUnknown 3: dependency 4 (\"y\", causality=\"output\") is not a known",
    );
    assert_problem(
        |m| m.model_structure.outputs[0].value_reference = 99,
        "ModelStructure/Output: valueReference 99 is not the value reference of a variable",
    );
    assert_problem(
        |m| {
            let o = m.model_structure.outputs[0].clone();
            m.model_structure.outputs.push(o);
        },
        "ModelStructure/Output: valueReference 4 is listed more than once",
    );
}

#[test]
fn rule_outputs_and_initial_unknowns_complete() {
    assert_problem(
        |m| {
            m.model_structure.outputs.remove(1);
        },
        "ModelStructure/Output must list exactly the variables with causality=\"output\": expected {4 (y), 5 (count)}, found {4 (y)}",
    );
    assert_problem(
        |m| {
            m.model_structure.initial_unknowns.remove(0);
        },
        "ModelStructure/InitialUnknown does not list the expected set of variables: missing {3 (der(x))}",
    );
    assert_problem(
        |m| {
            m.model_structure.initial_unknowns.push(Unknown {
                value_reference: 0,
                ..Default::default()
            });
        },
        "not expected {0 (u)}",
    );
    assert_problem(
        |m| {
            m.model_structure.event_indicators.push(Unknown {
                value_reference: 5,
                ..Default::default()
            });
        },
        "ModelStructure/EventIndicator: variable \"count\" (5) must be a continuous Float32 or Float64",
    );
}

#[test]
fn rule_default_experiment_and_duplicates() {
    assert_problem(
        |m| m.default_experiment.as_mut().unwrap().step_size = Some(0.0),
        "stepSize 0 must be > 0",
    );
    assert_problem(
        |m| m.default_experiment.as_mut().unwrap().stop_time = Some(-1.0),
        "stopTime -1 is before startTime 0",
    );
    assert_problem(
        |m| {
            let t = m.type_definitions.as_mut().unwrap();
            t.types.push(t.types[0].clone());
        },
        "The type \"Position\" is defined twice",
    );
    assert_problem(
        |m| {
            let c = m.log_categories.as_mut().unwrap();
            c.categories.push(c.categories[0].clone());
        },
        "Log category \"logEvents\" is defined twice",
    );
}

#[test]
fn floats_round_trip_exactly() {
    for v in [0.1, 1.0 / 3.0, -273.15, 1e-300, 5e-324, f64::MAX, 1e21] {
        let mut md = sample();
        float_var(&mut md, "k").start = Some(v);
        float_var(&mut md, "k").min = None;
        let back = FmiModelDescription::from_xml(&md.to_xml().unwrap()).unwrap();
        assert_eq!(back, md, "{v}");
    }
    for v in [0.1f32, 1.0 / 3.0, f32::MAX, f32::MIN_POSITIVE, 1e-45] {
        let mut md = sample();
        match var(&mut md, "gain") {
            Variable::Float32(f) => f.start = Some(v),
            _ => unreachable!(),
        }
        let back = FmiModelDescription::from_xml(&md.to_xml().unwrap()).unwrap();
        assert_eq!(back, md, "{v}");
    }
}
