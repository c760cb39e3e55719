//! The FMI 3.0 descriptions of the shipped FMUs (copies of what `packaging build` writes to
//! `dist/fmi3/*.fmu`): they parse, serialise back byte for byte, validate, and each mutation
//! that breaks a rule of the standard is refused with a message naming it.

use modeldescription::fmi3::*;

const CONTROLLER: &str = include_str!("fixtures/fmi3_HinfController.xml");
const PLANT: &str = include_str!("fixtures/fmi3_VehiclePassenger.xml");

fn parse(xml: &str) -> FmiModelDescription {
    match FmiModelDescription::from_xml(xml) {
        Ok(md) => md,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn shipped_descriptions_round_trip_byte_for_byte() {
    for xml in [CONTROLLER, PLANT] {
        let md = parse(xml);
        let back = md.to_xml().unwrap();
        if back != xml {
            let at = back
                .bytes()
                .zip(xml.bytes())
                .position(|(a, b)| a != b)
                .unwrap_or(back.len().min(xml.len()));
            panic!(
                "differs at byte {at}:\n--- fixture\n{}\n--- serialised\n{}",
                &xml[at.saturating_sub(200)..(at + 200).min(xml.len())],
                &back[at.saturating_sub(200)..(at + 200).min(back.len())]
            );
        }
        assert_eq!(parse(&back), md);
    }
}

#[test]
fn shipped_descriptions_are_valid() {
    for xml in [CONTROLLER, PLANT] {
        let p = parse(xml).validate();
        assert!(p.is_empty(), "{p:#?}");
    }
}

/// The problems of `xml` after replacing `from` (which must occur) with `to`.
fn problems_after(xml: &str, from: &str, to: &str) -> Vec<String> {
    assert!(xml.contains(from), "{from:?} is not in the fixture");
    parse(&xml.replacen(from, to, 1)).validate()
}

fn assert_refused(xml: &str, from: &str, to: &str, needle: &str) {
    let p = problems_after(xml, from, to);
    assert!(
        p.iter().any(|m| m.contains(needle)),
        "expected a problem containing {needle:?}, got {p:#?}"
    );
}

#[test]
fn duplicate_value_reference_is_refused() {
    assert_refused(
        PLANT,
        r#"name="zr2" valueReference="1""#,
        r#"name="zr2" valueReference="0""#,
        r#"Variable "zr2" has the same value reference 0 as variable "zr1"."#,
    );
    // a Boolean and a Float64 share one namespace in FMI 3.0
    assert_refused(
        CONTROLLER,
        r#"name="anti_windup" valueReference="11""#,
        r#"name="anti_windup" valueReference="10""#,
        r#"Variable "anti_windup" has the same value reference 10 as variable "force_limit"."#,
    );
}

#[test]
fn dangling_dependency_is_refused() {
    assert_refused(
        PLANT,
        r#"<Output valueReference="55" dependencies="0 201"/>"#,
        r#"<Output valueReference="55" dependencies="0 999"/>"#,
        "ModelStructure/Output 55: dependency 999 is not the value reference of a variable.",
    );
    assert_refused(
        PLANT,
        r#"<ContinuousStateDerivative valueReference="263" dependencies="208"/>"#,
        r#"<ContinuousStateDerivative valueReference="263" dependencies="263"/>"#,
        "ContinuousStateDerivative 263: dependency 263 (\"der(state.zu1)\", causality=\"local\") is not a known",
    );
    assert_refused(
        CONTROLLER,
        r#"<InitialUnknown valueReference="4"/>"#,
        r#"<InitialUnknown valueReference="44"/>"#,
        "ModelStructure/InitialUnknown: valueReference 44 is not the value reference of a variable.",
    );
    assert_refused(
        PLANT,
        r#"derivative="201""#,
        r#"derivative="901""#,
        r#"variable "der(state.zu1)": derivative="901" is not the value reference of a variable."#,
    );
}

#[test]
fn missing_time_is_refused() {
    let time = r#"    <Float64 name="time" valueReference="13" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
"#;
    assert_refused(
        CONTROLLER,
        time,
        "",
        "Exactly one variable must have causality=\"independent\" (usually \"time\"); found none.",
    );
    assert_refused(
        CONTROLLER,
        r#"causality="independent" variability="continuous" unit="s"/>"#,
        r#"causality="independent" variability="continuous" unit="s" start="0"/>"#,
        "causality=\"independent\" but provides a start value",
    );
}

#[test]
fn bad_causality_or_variability_is_refused() {
    assert_refused(
        CONTROLLER,
        r#"name="sample_period" valueReference="9" description="Sample period of the discrete controller; communication steps must be whole multiples. Another value than the shipped 0.001 s makes the FMU synthesize its controller at initialization" causality="parameter" variability="fixed""#,
        r#"name="sample_period" valueReference="9" description="Sample period of the discrete controller; communication steps must be whole multiples. Another value than the shipped 0.001 s makes the FMU synthesize its controller at initialization" causality="parameter" variability="continuous""#,
        r#"The combination causality="parameter" and variability="continuous" in variable "sample_period" is not allowed."#,
    );
    assert_refused(
        PLANT,
        r#"name="zr1" valueReference="0" description="Road displacement under wheel 1 (front-left)" causality="input" variability="continuous""#,
        r#"name="zr1" valueReference="0" description="Road displacement under wheel 1 (front-left)" causality="input" variability="fixed""#,
        r#"The combination causality="input" and variability="fixed" in variable "zr1" is not allowed."#,
    );
    assert_refused(
        PLANT,
        r#"<Int32 name="wheel1.stroke_stop" valueReference="192" description="Wheel 1 (front-left) at the end of the last step: -1 beyond the compression limit, +1 beyond the extension limit, 0 within (the linear model does not model the stops)" causality="output" variability="discrete""#,
        r#"<Int32 name="wheel1.stroke_stop" valueReference="192" description="Wheel 1 (front-left) at the end of the last step: -1 beyond the compression limit, +1 beyond the extension limit, 0 within (the linear model does not model the stops)" causality="output" variability="continuous""#,
        r#"The variable "wheel1.stroke_stop" is of type Int32 and must not have variability="continuous""#,
    );
    // a variable listed in Output must be an output
    assert_refused(
        CONTROLLER,
        r#"name="F1" valueReference="4" description="Commanded actuator force at wheel 1 (held until the next sample; no direct feedthrough)" causality="output""#,
        r#"name="F1" valueReference="4" description="Commanded actuator force at wheel 1 (held until the next sample; no direct feedthrough)" causality="local""#,
        "ModelStructure/Output must list exactly the variables with causality=\"output\"",
    );
}

#[test]
fn undeclared_unit_and_enumeration_item_are_refused() {
    assert_refused(
        CONTROLLER,
        r#"unit="m/s2" start="0"/>"#,
        r#"unit="m/s3" start="0"/>"#,
        r#"The unit "m/s3" of variable "a1" is not defined in UnitDefinitions."#,
    );
    assert_refused(
        CONTROLLER,
        r#"declaredType="ControllerDesign" start="1"/>"#,
        r#"declaredType="ControllerDesign" start="5"/>"#,
        r#"variable "design": start 5 is not a value of enumeration "ControllerDesign"."#,
    );
}

#[test]
fn the_fmi_version_is_read_without_the_types() {
    assert_eq!(modeldescription::fmi_version_of(PLANT).unwrap(), "3.0");
    let fmi2 = PLANT.replacen("fmiVersion=\"3.0\"", "fmiVersion=\"2.0\"", 1);
    assert_eq!(modeldescription::fmi_version_of(&fmi2).unwrap(), "2.0");
    assert!(modeldescription::fmi_version_of("<fmiModelDescription/>").is_err());
}
