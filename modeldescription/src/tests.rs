use super::*;

/// A valid co-simulation description exercising most of the model.
pub(crate) fn sample() -> FmiModelDescription {
    let mut md = FmiModelDescription {
        model_name: "Plant".into(),
        description: Some("A small \"plant\" & <friends>".into()),
        author: Some("FMI team".into()),
        version: Some("0.1.0".into()),
        generation_tool: Some("fmi-cs".into()),
        variable_naming_convention: Some(VariableNamingConvention::Structured),
        number_of_event_indicators: Some(0),
        co_simulation: Some(CoSimulation {
            model_identifier: "fmu_plant".into(),
            can_handle_variable_communication_step_size: Some(true),
            can_get_and_set_fmu_state: Some(false),
            can_run_asynchronuously: Some(false),
            max_output_derivative_order: Some(0),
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
                        offset: None,
                    }],
                },
                Unit {
                    name: "K".into(),
                    base_unit: Some(BaseUnit {
                        K: Some(1),
                        ..Default::default()
                    }),
                    display_units: vec![DisplayUnit {
                        name: "degC".into(),
                        factor: Some(1.0),
                        offset: Some(-273.15),
                    }],
                },
            ],
        }),
        type_definitions: Some(TypeDefinitions {
            simple_types: vec![
                SimpleType {
                    name: "Position".into(),
                    description: None,
                    kind: SimpleTypeKind::Real(RealType {
                        quantity: Some("Length".into()),
                        unit: Some("m".into()),
                        ..Default::default()
                    }),
                },
                SimpleType {
                    name: "Mode".into(),
                    description: Some("operating mode".into()),
                    kind: SimpleTypeKind::Enumeration(EnumerationType {
                        quantity: None,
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
                    }),
                },
                SimpleType {
                    name: "Flag".into(),
                    description: None,
                    kind: SimpleTypeKind::Boolean(BooleanType {}),
                },
            ],
        }),
        log_categories: Some(LogCategories {
            categories: vec![Category {
                name: "logAll".into(),
                description: Some("everything".into()),
            }],
        }),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(10.0),
            tolerance: Some(1e-6),
            step_size: Some(0.1),
        }),
        model_variables: ModelVariables {
            variables: vec![
                // 1
                ScalarVariable {
                    name: "time".into(),
                    value_reference: 0,
                    causality: Causality::Independent,
                    variability: Variability::Continuous,
                    kind: VariableKind::Real(RealVariable::default()),
                    ..Default::default()
                },
                // 2
                ScalarVariable {
                    name: "u".into(),
                    value_reference: 1,
                    description: Some("input force".into()),
                    causality: Causality::Input,
                    variability: Variability::Continuous,
                    kind: VariableKind::Real(RealVariable {
                        start: Some(0.1 + 0.2),
                        min: Some(-1e300),
                        max: Some(f64::INFINITY),
                        ..Default::default()
                    }),
                    ..Default::default()
                },
                // 3
                ScalarVariable {
                    name: "x".into(),
                    value_reference: 2,
                    causality: Causality::Output,
                    variability: Variability::Continuous,
                    initial: Some(Initial::Exact),
                    kind: VariableKind::Real(RealVariable {
                        declared_type: Some("Position".into()),
                        display_unit: Some("mm".into()),
                        start: Some(1.0 / 3.0),
                        ..Default::default()
                    }),
                    ..Default::default()
                },
                // 4
                ScalarVariable {
                    name: "der(x)".into(),
                    value_reference: 3,
                    causality: Causality::Local,
                    variability: Variability::Continuous,
                    kind: VariableKind::Real(RealVariable {
                        derivative: Some(3),
                        ..Default::default()
                    }),
                    ..Default::default()
                },
                // 5
                ScalarVariable {
                    name: "k".into(),
                    value_reference: 4,
                    causality: Causality::Parameter,
                    variability: Variability::Tunable,
                    initial: Some(Initial::Exact),
                    kind: VariableKind::Real(RealVariable {
                        unit: Some("K".into()),
                        display_unit: Some("degC".into()),
                        start: Some(293.15),
                        ..Default::default()
                    }),
                    ..Default::default()
                },
                // 6
                ScalarVariable {
                    name: "mode".into(),
                    value_reference: 0,
                    causality: Causality::Parameter,
                    variability: Variability::Fixed,
                    initial: Some(Initial::Exact),
                    kind: VariableKind::Enumeration(EnumerationVariable {
                        declared_type: "Mode".into(),
                        start: Some(2),
                        ..Default::default()
                    }),
                    ..Default::default()
                },
                // 7
                ScalarVariable {
                    name: "count".into(),
                    value_reference: 1,
                    causality: Causality::Output,
                    variability: Variability::Discrete,
                    kind: VariableKind::Integer(IntegerVariable {
                        min: Some(0),
                        ..Default::default()
                    }),
                    ..Default::default()
                },
                // 8
                ScalarVariable {
                    name: "enabled".into(),
                    value_reference: 0,
                    causality: Causality::Parameter,
                    variability: Variability::Fixed,
                    kind: VariableKind::Boolean(BooleanVariable {
                        declared_type: Some("Flag".into()),
                        start: Some(true),
                    }),
                    ..Default::default()
                },
                // 9
                ScalarVariable {
                    name: "label".into(),
                    value_reference: 0,
                    causality: Causality::Parameter,
                    variability: Variability::Fixed,
                    kind: VariableKind::String(StringVariable {
                        declared_type: None,
                        start: Some("a 'b' <c>".into()),
                    }),
                    ..Default::default()
                },
                // 10
                ScalarVariable {
                    name: "y".into(),
                    value_reference: 5,
                    causality: Causality::Output,
                    variability: Variability::Continuous,
                    initial: Some(Initial::Calculated),
                    kind: VariableKind::Real(RealVariable::default()),
                    ..Default::default()
                },
            ],
        },
        model_structure: ModelStructure {
            outputs: vec![
                Unknown {
                    index: 3,
                    dependencies: Some(vec![]),
                    dependencies_kind: None,
                },
                Unknown {
                    index: 7,
                    dependencies: None,
                    dependencies_kind: None,
                },
                Unknown {
                    index: 10,
                    dependencies: Some(vec![2, 3]),
                    dependencies_kind: Some(vec![
                        DependencyKind::Constant,
                        DependencyKind::Dependent,
                    ]),
                },
            ],
            derivatives: vec![Unknown {
                index: 4,
                dependencies: Some(vec![2, 3]),
                dependencies_kind: None,
            }],
            initial_unknowns: vec![
                Unknown {
                    index: 4,
                    dependencies: None,
                    dependencies_kind: None,
                },
                Unknown {
                    index: 7,
                    dependencies: Some(vec![]),
                    dependencies_kind: None,
                },
                Unknown {
                    index: 10,
                    dependencies: Some(vec![2, 3, 5]),
                    dependencies_kind: None,
                },
            ],
        },
        ..Default::default()
    };
    md.set_guid_from_content();
    md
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
    // and XML -> value -> XML is byte-identical
    assert_eq!(back.to_xml().unwrap(), xml);
}

#[test]
fn xml_shape() {
    let xml = sample().to_xml().unwrap();
    println!("{xml}");
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"Plant\""));
    // element order required by the XSD
    let order = [
        "<CoSimulation",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "<LogCategories>",
        "<DefaultExperiment",
        "<ModelVariables>",
        "<ModelStructure>",
        "<Outputs>",
        "<Derivatives>",
        "<InitialUnknowns>",
    ];
    let pos: Vec<usize> = order.iter().map(|s| xml.find(s).expect(s)).collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{pos:?}");
    assert!(!xml.contains("<ModelExchange"));
    assert!(xml.contains("\n  <CoSimulation modelIdentifier=\"fmu_plant\""));
    assert!(xml.contains("canRunAsynchronuously=\"false\""));
    assert!(xml.contains("canHandleVariableCommunicationStepSize=\"true\""));
    assert!(xml.contains("<Unknown index=\"3\" dependencies=\"\"/>"));
    assert!(xml.contains("<Unknown index=\"7\"/>"));
    assert!(xml.contains("dependencies=\"2 3\" dependenciesKind=\"constant dependent\""));
    assert!(xml.contains("<Real min=\"-1e300\" max=\"INF\" start=\"0.30000000000000004\"/>"));
    assert!(xml.contains("tolerance=\"1e-6\""));
    assert!(xml.contains("stopTime=\"10\""));
    assert!(xml.contains("<Boolean/>"));
    assert!(xml.contains("<Boolean declaredType=\"Flag\" start=\"true\"/>"));
    assert!(xml.contains("<BaseUnit K=\"1\"/>"));
    assert!(xml.ends_with("</fmiModelDescription>\n"));
}

#[test]
fn deterministic_output_and_guid() {
    let a = sample();
    let b = sample();
    assert_eq!(a.to_xml().unwrap(), b.to_xml().unwrap());
    assert_eq!(guid_from_content(&a), a.guid);
    let g = &a.guid;
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
    let parts: Vec<usize> = g[1..37].split('-').map(|s| s.len()).collect();
    assert_eq!(parts, vec![8, 4, 4, 4, 12]);
    // independent of the guid field itself
    let mut c = a.clone();
    c.guid = "{other}".into();
    assert_eq!(guid_from_content(&c), a.guid);
    // but dependent on content
    c.model_variables.variables[1].kind = VariableKind::Real(RealVariable {
        start: Some(0.3),
        ..Default::default()
    });
    assert_ne!(guid_from_content(&c), a.guid);
}

#[test]
fn floats_round_trip_exactly() {
    for v in [
        0.1,
        1.0 / 3.0,
        -273.15,
        1e-300,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        123_456_789.123_456_78,
        -0.0,
        0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        let s = fmt::format_f64(v);
        let back = fmt::parse_f64(&s).unwrap();
        assert_eq!(back.to_bits(), v.to_bits(), "{v} -> {s}");
    }
    assert!(fmt::parse_f64(&fmt::format_f64(f64::NAN)).unwrap().is_nan());
    assert_eq!(fmt::format_f64(1.0), "1");
    assert_eq!(fmt::format_f64(2.5), "2.5");
}

/// A hand-written FMI 2.0 description in the style of the Reference-FMUs'
/// BouncingBall (with ModelExchange, SourceFiles and VendorAnnotations that we
/// do not generate ourselves).
const BOUNCING_BALL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="BouncingBall"
  description="Trajectory of a ball dropped from a height of 1 m."
  guid="{1c4e810f-3df3-4a00-8276-176fa3c9f003}"
  numberOfEventIndicators="1">

  <ModelExchange modelIdentifier="BouncingBall" canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="all.c"/>
    </SourceFiles>
  </ModelExchange>

  <CoSimulation modelIdentifier="BouncingBall" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true">
    <SourceFiles>
      <File name="all.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Position">
      <Real quantity="Position" unit="m"/>
    </SimpleType>
    <SimpleType name="Velocity">
      <Real quantity="Velocity" unit="m/s"/>
    </SimpleType>
    <SimpleType name="Acceleration">
      <Real quantity="Acceleration" unit="m/s2"/>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Log events"/>
    <Category name="logStatusError" description="Log error messages"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="3" stepSize="1e-3"/>

  <VendorAnnotations>
    <Tool name="someTool"><anything x="1"/></Tool>
  </VendorAnnotations>

  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous" description="Simulation time">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="1" causality="output" variability="continuous" initial="exact" description="Position of the ball">
      <Real start="1" declaredType="Position"/>
    </ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="2" causality="local" variability="continuous" initial="calculated" description="Derivative of h">
      <Real derivative="2" declaredType="Velocity"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="3" causality="output" variability="continuous" initial="exact" description="Velocity of the ball">
      <Real start="0" reinit="true" declaredType="Velocity"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="4" causality="local" variability="continuous" initial="calculated" description="Gravity acting on the ball">
      <Real derivative="4" declaredType="Acceleration"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Gravity acting on the ball">
      <Real start="-9.81" declaredType="Acceleration"/>
    </ScalarVariable>
    <ScalarVariable name="e" valueReference="6" causality="parameter" variability="tunable" initial="exact" description="Coefficient of restitution">
      <Real start="0.7" min="0.5" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="v_min" valueReference="7" variability="constant" description="Velocity below which the ball stops bouncing">
      <Real start="0.1" declaredType="Velocity"/>
      <Annotations>
        <Tool name="someTool"><x y="1"/></Tool>
      </Annotations>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="3" dependencies="4"/>
      <Unknown index="5" dependencies="6" dependenciesKind="fixed"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies=""/>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>

</fmiModelDescription>
"#;

#[test]
fn parse_real_world_bouncing_ball() {
    let md = FmiModelDescription::from_xml(BOUNCING_BALL).unwrap();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "BouncingBall");
    assert_eq!(md.number_of_event_indicators, Some(1));
    assert_eq!(
        md.model_exchange
            .as_ref()
            .unwrap()
            .can_not_use_memory_management_functions,
        Some(true)
    );
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "BouncingBall");
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
    assert_eq!(
        md.unit_definitions.as_ref().unwrap().units[1]
            .base_unit
            .as_ref()
            .unwrap()
            .s,
        Some(-1)
    );
    assert_eq!(md.type_definitions.as_ref().unwrap().simple_types.len(), 3);
    assert_eq!(md.log_categories.as_ref().unwrap().categories.len(), 2);
    assert_eq!(
        md.default_experiment.as_ref().unwrap().step_size,
        Some(1e-3)
    );
    let vars = &md.model_variables.variables;
    assert_eq!(vars.len(), 8);
    assert_eq!(vars[7].causality, Causality::Local); // default
    assert_eq!(vars[7].variability, Variability::Constant);
    match &vars[5].kind {
        VariableKind::Real(r) => {
            assert_eq!(r.start, Some(-9.81));
            assert_eq!(r.declared_type.as_deref(), Some("Acceleration"));
        }
        k => panic!("{k:?}"),
    }
    let ms = &md.model_structure;
    assert_eq!(ms.outputs.len(), 2);
    assert_eq!(ms.outputs[0].dependencies, None);
    assert_eq!(ms.derivatives[1].dependencies, Some(vec![6]));
    assert_eq!(
        ms.derivatives[1].dependencies_kind,
        Some(vec![DependencyKind::Fixed])
    );
    assert_eq!(ms.initial_unknowns[0].dependencies, Some(vec![]));
    let p = md.validate();
    assert!(p.is_empty(), "{p:#?}");

    // Our XML of it parses back to the same value.
    let xml = md.to_xml().unwrap();
    assert_eq!(FmiModelDescription::from_xml(&xml).unwrap(), md);
}

#[test]
fn parse_errors_are_reported() {
    assert!(FmiModelDescription::from_xml("<fmiModelDescription").is_err());
    assert!(FmiModelDescription::from_xml("<foo/>").is_err());
    let bad = BOUNCING_BALL.replace("valueReference=\"5\"", "valueReference=\"x\"");
    assert!(FmiModelDescription::from_xml(&bad).is_err());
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

fn var<'a>(md: &'a mut FmiModelDescription, name: &str) -> &'a mut ScalarVariable {
    md.model_variables
        .variables
        .iter_mut()
        .find(|v| v.name == name)
        .unwrap()
}

#[test]
fn rule_fmi_version_and_interfaces() {
    assert_problem(|m| m.fmi_version = "3.0".into(), "fmiVersion");
    assert_problem(
        |m| m.co_simulation = None,
        "At least one of ModelExchange or CoSimulation",
    );
    assert_problem(
        |m| m.co_simulation.as_mut().unwrap().model_identifier = "fmu-plant".into(),
        "not a valid C identifier",
    );
    assert_problem(|m| m.guid.clear(), "guid must not be empty");
}

#[test]
fn rule_unique_names() {
    assert_problem(
        |m| var(m, "y").name = "x".into(),
        "The variable name \"x\" is not unique",
    );
}

#[test]
fn rule_unique_value_references_per_type() {
    assert_problem(
        |m| var(m, "y").value_reference = 2,
        "same Real value reference 2",
    );
    // Enumeration and Integer share a namespace
    assert_problem(
        |m| var(m, "count").value_reference = 0,
        "same Integer value reference 0",
    );
    // different types may reuse a value reference (the sample does: 0 for Real, Integer, Boolean, String)
    assert!(sample().validate().is_empty());
}

#[test]
fn rule_causality_variability_combinations() {
    assert_problem(
        |m| var(m, "k").variability = Variability::Continuous,
        "causality=\"parameter\" and variability=\"continuous\"",
    );
    assert_problem(
        |m| var(m, "u").variability = Variability::Fixed,
        "causality=\"input\" and variability=\"fixed\"",
    );
    assert_problem(
        |m| var(m, "time").variability = Variability::Discrete,
        "causality=\"independent\" and variability=\"discrete\"",
    );
    assert_problem(
        |m| var(m, "count").variability = Variability::Continuous,
        "must not have variability=\"continuous\"",
    );
}

#[test]
fn rule_initial_allowed() {
    assert_problem(
        |m| var(m, "k").initial = Some(Initial::Approx),
        "only exact is allowed",
    );
    assert_problem(
        |m| var(m, "u").initial = Some(Initial::Exact),
        "must not define initial",
    );
    assert_problem(
        |m| var(m, "time").initial = Some(Initial::Calculated),
        "must not define initial",
    );
}

#[test]
fn rule_start_values() {
    // input needs a start
    assert_problem(
        |m| var(m, "u").kind = VariableKind::Real(RealVariable::default()),
        "\"u\" has no start value",
    );
    // parameter (initial exact) needs a start
    assert_problem(
        |m| var(m, "k").kind = VariableKind::Real(RealVariable::default()),
        "\"k\" has no start value",
    );
    // output calculated must not have a start
    assert_problem(
        |m| {
            var(m, "y").kind = VariableKind::Real(RealVariable {
                start: Some(1.0),
                ..Default::default()
            })
        },
        "\"y\" has initial=\"calculated\" but provides a start value",
    );
    // ... also when calculated is the default
    assert_problem(
        |m| {
            var(m, "count").kind = VariableKind::Integer(IntegerVariable {
                start: Some(1),
                ..Default::default()
            })
        },
        "(the default for its causality/variability) but provides a start value",
    );
    // independent must not have a start
    assert_problem(
        |m| {
            var(m, "time").kind = VariableKind::Real(RealVariable {
                start: Some(0.0),
                ..Default::default()
            })
        },
        "causality=\"independent\" but provides a start value",
    );
}

#[test]
fn rule_enumeration_start_in_items() {
    assert_problem(
        |m| {
            if let VariableKind::Enumeration(e) = &mut var(m, "mode").kind {
                e.start = Some(7);
            }
        },
        "start 7 is not a value of enumeration \"Mode\"",
    );
}

#[test]
fn rule_declared_types_exist_and_match() {
    assert_problem(
        |m| {
            if let VariableKind::Enumeration(e) = &mut var(m, "mode").kind {
                e.declared_type = "Nope".into();
            }
        },
        "declaredType \"Nope\"",
    );
    assert_problem(
        |m| {
            if let VariableKind::Real(r) = &mut var(m, "x").kind {
                r.declared_type = Some("Mode".into());
            }
        },
        "is not a Real type",
    );
}

#[test]
fn rule_units_exist() {
    assert_problem(
        |m| {
            if let VariableKind::Real(r) = &mut var(m, "k").kind {
                r.unit = Some("furlong".into());
            }
        },
        "The unit \"furlong\"",
    );
    assert_problem(
        |m| {
            if let VariableKind::Real(r) = &mut var(m, "k").kind {
                r.display_unit = Some("degF".into());
            }
        },
        "display unit \"degF\"",
    );
    // unit inherited from the declared type is checked too
    assert_problem(
        |m| {
            m.unit_definitions.as_mut().unwrap().units.remove(0);
        },
        "The unit \"m\" of SimpleType \"Position\"",
    );
}

#[test]
fn rule_min_max_start() {
    assert_problem(
        |m| {
            if let VariableKind::Real(r) = &mut var(m, "u").kind {
                r.min = Some(1.0);
            }
        },
        "outside [min, max]",
    );
}

#[test]
fn rule_model_structure_indices_in_range() {
    assert_problem(
        |m| m.model_structure.outputs[0].index = 99,
        "index 99 is out of range",
    );
    assert_problem(
        |m| m.model_structure.outputs[2].dependencies = Some(vec![0]),
        "dependency 0 out of range",
    );
    assert_problem(
        |m| m.model_structure.outputs[2].dependencies_kind = Some(vec![DependencyKind::Fixed]),
        "2 dependencies but 1 dependenciesKind",
    );
}

#[test]
fn rule_outputs_complete() {
    assert_problem(
        |m| {
            m.model_structure.outputs.remove(1);
        },
        "ModelStructure/Outputs must have exactly one entry",
    );
    assert_problem(
        |m| m.model_structure.outputs[0].index = 2,
        "ModelStructure/Outputs must have exactly one entry",
    );
}

#[test]
fn rule_derivatives_have_derivative_attribute() {
    assert_problem(
        |m| m.model_structure.derivatives[0].index = 10,
        "must have the attribute \"derivative\"",
    );
    assert_problem(
        |m| {
            if let VariableKind::Real(r) = &mut var(m, "der(x)").kind {
                r.derivative = Some(42);
            }
        },
        "derivative=\"42\" is not a valid variable index",
    );
}

#[test]
fn rule_initial_unknowns_expected_set() {
    assert_problem(
        |m| {
            m.model_structure.initial_unknowns.remove(0);
        },
        "InitialUnknowns does not contain the expected set",
    );
    // an exact output must not be listed
    assert_problem(
        |m| {
            m.model_structure.initial_unknowns.insert(
                0,
                Unknown {
                    index: 3,
                    ..Default::default()
                },
            )
        },
        "InitialUnknowns does not contain the expected set",
    );
    // a calculated parameter must be listed
    assert_problem(
        |m| {
            let k = var(m, "k");
            k.causality = Causality::CalculatedParameter;
            k.initial = None;
            k.kind = VariableKind::Real(RealVariable::default());
        },
        "expected {4 (der(x)), 5 (k), 7 (count), 10 (y)}",
    );
}

#[test]
fn rule_default_experiment() {
    assert_problem(
        |m| m.default_experiment.as_mut().unwrap().step_size = Some(0.0),
        "stepSize 0 must be > 0",
    );
    assert_problem(
        |m| m.default_experiment.as_mut().unwrap().stop_time = Some(-1.0),
        "is before startTime",
    );
}

#[test]
fn rule_duplicate_definitions() {
    assert_problem(
        |m| {
            let t = m.type_definitions.as_ref().unwrap().simple_types[0].clone();
            m.type_definitions.as_mut().unwrap().simple_types.push(t);
        },
        "SimpleType \"Position\" is defined twice",
    );
    assert_problem(
        |m| {
            let u = m.unit_definitions.as_ref().unwrap().units[0].clone();
            m.unit_definitions.as_mut().unwrap().units.push(u);
        },
        "Unit \"m\" is defined twice",
    );
}

#[test]
fn default_initial_table() {
    use Causality as C;
    use Variability as V;
    assert_eq!(
        default_initial(C::Parameter, V::Fixed),
        Some(Initial::Exact)
    );
    assert_eq!(
        default_initial(C::CalculatedParameter, V::Tunable),
        Some(Initial::Calculated)
    );
    assert_eq!(default_initial(C::Input, V::Continuous), None);
    assert_eq!(
        default_initial(C::Output, V::Constant),
        Some(Initial::Exact)
    );
    assert_eq!(
        default_initial(C::Output, V::Continuous),
        Some(Initial::Calculated)
    );
    assert_eq!(
        default_initial(C::Local, V::Fixed),
        Some(Initial::Calculated)
    );
    assert_eq!(default_initial(C::Independent, V::Continuous), None);
}
