//! Generation of the FMI 3.0 modelDescription.xml from the same [`ModelSpec`] as the FMI 2.0
//! one (FMI 3.0.1 chapter 2.4, schema `fmi3ModelDescription.xsd`).
//!
//! The mapping from the table:
//! - value references are the table's (the `vr`-th variable), and FMI 3.0 addresses
//!   variables, dependencies and the `derivative` attribute by value reference;
//! - Real → `Float64`, Integer → `Int32`, Enumeration → `Enumeration` (accessed with
//!   `fmi3GetInt64`/`fmi3SetInt64`), Boolean → `Boolean`, String → `String`;
//! - the independent variable FMI 3.0 requires is `time`, with the value reference after the
//!   last variable of the table ([`time_vr`]);
//! - `instantiationToken` is the FMI 2.0 GUID, so one model version has one identity in both
//!   standards;
//! - the ModelStructure lists the table's outputs (`Output`), state derivatives
//!   (`ContinuousStateDerivative`) and initial unknowns (`InitialUnknown`) as FMI 2.0 does.

use crate::spec::{Causality, Initial, Kind, ModelSpec, Variable, LOG_CATEGORIES};
use modeldescription::fmt::format_f64;
use std::fmt::Write;

/// The value reference of the independent variable `time`.
pub fn time_vr<B>(spec: &ModelSpec<B>) -> u32 {
    spec.variables.len() as u32
}

/// XML attribute text with `&`, `<`, `>`, `"` and control characters escaped.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\n' => o.push_str("&#10;"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "&#{};", c as u32);
            }
            c => o.push(c),
        }
    }
    o
}

fn bool_text(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// One `<Float64 .../>`, `<Int32 .../>`, … element.
fn variable<B>(out: &mut String, vr: u32, v: &Variable<B>) {
    let element = match v.kind {
        Kind::Real { .. } => "Float64",
        Kind::Integer { .. } => "Int32",
        Kind::Boolean { .. } => "Boolean",
        Kind::Enumeration { .. } => "Enumeration",
        Kind::String { .. } => "String",
    };
    let _ = write!(
        out,
        "    <{element} name=\"{}\" valueReference=\"{vr}\"",
        esc(&v.name)
    );
    if !v.description.is_empty() {
        let _ = write!(out, " description=\"{}\"", esc(&v.description));
    }
    let _ = write!(
        out,
        " causality=\"{}\" variability=\"{}\"",
        v.causality.as_str(),
        v.variability.as_str()
    );
    if let Some(i) = v.initial {
        let _ = write!(out, " initial=\"{}\"", i.as_str());
    }
    let mut string_start = None;
    match &v.kind {
        Kind::Real {
            unit,
            start,
            min,
            max,
            nominal,
        } => {
            if let Some(u) = unit {
                let _ = write!(out, " unit=\"{}\"", esc(u));
            }
            for (name, x) in [
                ("min", min),
                ("max", max),
                ("nominal", nominal),
                ("start", start),
            ] {
                if let Some(x) = x {
                    let _ = write!(out, " {name}=\"{}\"", format_f64(*x));
                }
            }
            if let Some(s) = v.derivative_of {
                let _ = write!(out, " derivative=\"{s}\"");
            }
        }
        Kind::Integer { start, min, max } => {
            for (name, x) in [("min", min), ("max", max), ("start", start)] {
                if let Some(x) = x {
                    let _ = write!(out, " {name}=\"{x}\"");
                }
            }
        }
        Kind::Boolean { start } => {
            if let Some(b) = start {
                let _ = write!(out, " start=\"{}\"", bool_text(*b));
            }
        }
        Kind::Enumeration { type_name, start } => {
            let _ = write!(out, " declaredType=\"{}\"", esc(type_name));
            if let Some(x) = start {
                let _ = write!(out, " start=\"{x}\"");
            }
        }
        Kind::String { start } => string_start = start.as_ref(),
    }
    match string_start {
        Some(s) => {
            let _ = writeln!(out, ">\n      <Start value=\"{}\"/>\n    </String>", esc(s));
        }
        None => {
            let _ = writeln!(out, "/>");
        }
    }
}

/// The `dependencies` attribute (value references; omitted = depends on every known).
fn dependencies(deps: &Option<Vec<u32>>) -> String {
    match deps {
        None => String::new(),
        Some(d) => {
            let list: Vec<String> = d.iter().map(|vr| vr.to_string()).collect();
            format!(" dependencies=\"{}\"", list.join(" "))
        }
    }
}

/// The FMI 3.0 modelDescription.xml of `spec`, with `token` as its `instantiationToken`.
pub fn generate_xml3<B>(spec: &ModelSpec<B>, token: &str) -> String {
    let caps = spec.capabilities;
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" description=\"{}\" author=\"{}\" version=\"{}\" license=\"MIT OR Apache-2.0\" generationTool=\"fmi-cs {}\" variableNamingConvention=\"structured\">",
        esc(&spec.model_name),
        esc(token),
        esc(&spec.description),
        esc(&spec.author),
        esc(&spec.version),
        env!("CARGO_PKG_VERSION")
    );
    let common = format!(
        "modelIdentifier=\"{}\" needsExecutionTool=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"{}\" canSerializeFMUState=\"{}\" providesDirectionalDerivatives=\"{}\" providesAdjointDerivatives=\"{}\"",
        esc(&spec.model_identifier),
        bool_text(caps.can_get_and_set_fmu_state),
        bool_text(caps.can_serialize_fmu_state),
        bool_text(caps.provides_directional_derivative),
        bool_text(caps.provides_directional_derivative),
    );
    if caps.model_exchange {
        let _ = writeln!(
            x,
            "  <ModelExchange {common} needsCompletedIntegratorStep=\"false\"/>"
        );
    }
    let _ = writeln!(
        x,
        "  <CoSimulation {common} canHandleVariableCommunicationStepSize=\"{}\" maxOutputDerivativeOrder=\"0\" hasEventMode=\"false\"/>",
        bool_text(caps.can_handle_variable_communication_step_size)
    );
    if !spec.units.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        const BASE: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
        for u in &spec.units {
            let mut base = String::new();
            for (name, e) in BASE.iter().zip(u.exponents) {
                if e != 0 {
                    let _ = write!(base, " {name}=\"{e}\"");
                }
            }
            let _ = writeln!(
                x,
                "    <Unit name=\"{}\">\n      <BaseUnit{base}/>\n    </Unit>",
                esc(&u.name)
            );
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    if !spec.enum_types.is_empty() {
        let _ = writeln!(x, "  <TypeDefinitions>");
        for t in &spec.enum_types {
            let _ = writeln!(x, "    <EnumerationType name=\"{}\">", esc(&t.name));
            for (i, (n, d)) in t.items.iter().enumerate() {
                let _ = writeln!(
                    x,
                    "      <Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
                    esc(n),
                    i + 1,
                    esc(d)
                );
            }
            let _ = writeln!(x, "    </EnumerationType>");
        }
        let _ = writeln!(x, "  </TypeDefinitions>");
    }
    let _ = writeln!(x, "  <LogCategories>");
    for (n, d) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            "    <Category name=\"{}\" description=\"{}\"/>",
            esc(n),
            // the status names of the FMI 3.0 API (fmi3Error, ...)
            esc(&d.replace("fmi2", "fmi3"))
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    if let Some(e) = spec.default_experiment {
        let _ = write!(
            x,
            "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\"",
            format_f64(e.start_time),
            format_f64(e.stop_time)
        );
        if let Some(t) = e.tolerance {
            let _ = write!(x, " tolerance=\"{}\"", format_f64(t));
        }
        let _ = writeln!(x, " stepSize=\"{}\"/>", format_f64(e.step_size));
    }
    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in spec.variables.iter().enumerate() {
        variable(&mut x, i as u32, v);
    }
    let _ = writeln!(
        x,
        "    <Float64 name=\"time\" valueReference=\"{}\" description=\"Simulation time\" causality=\"independent\" variability=\"continuous\" unit=\"s\"/>",
        time_vr(spec)
    );
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    for (i, v) in spec.variables.iter().enumerate() {
        if v.causality == Causality::Output {
            let _ = writeln!(
                x,
                "    <Output valueReference=\"{i}\"{}/>",
                dependencies(&v.dependencies)
            );
        }
    }
    for vr in spec.derivatives() {
        if let Some(v) = spec.variable(*vr) {
            let _ = writeln!(
                x,
                "    <ContinuousStateDerivative valueReference=\"{vr}\"{}/>",
                dependencies(&v.dependencies)
            );
        }
    }
    for (i, v) in spec.variables.iter().enumerate() {
        let calculated = matches!(v.initial, Some(Initial::Approx) | Some(Initial::Calculated));
        if (v.causality == Causality::Output && calculated)
            || v.causality == Causality::CalculatedParameter
            || v.derivative_of.is_some()
        {
            let _ = writeln!(x, "    <InitialUnknown valueReference=\"{i}\"/>");
        }
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
