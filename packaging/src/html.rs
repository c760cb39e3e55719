//! `documentation/index.html` generated from the model description.

use std::fmt::Write;

use modeldescription::{
    fmt::format_f64, FmiModelDescription, ScalarVariable, SimpleTypeKind, Unknown, VariableKind,
};

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

fn opt_bool(b: Option<bool>) -> &'static str {
    match b {
        Some(true) => "yes",
        Some(false) => "no",
        None => "no (default)",
    }
}

/// The unit of a variable, from the variable or its declared type.
pub fn variable_unit<'a>(md: &'a FmiModelDescription, v: &'a ScalarVariable) -> Option<&'a str> {
    let VariableKind::Real(r) = &v.kind else {
        return None;
    };
    if let Some(u) = r.unit.as_deref() {
        return Some(u);
    }
    let dt = r.declared_type.as_deref()?;
    md.type_definitions
        .as_ref()?
        .simple_types
        .iter()
        .find(|t| t.name == dt)
        .and_then(|t| match &t.kind {
            SimpleTypeKind::Real(rt) => rt.unit.as_deref(),
            _ => None,
        })
}

fn type_label(v: &ScalarVariable) -> String {
    match v.kind.declared_type() {
        Some(dt) => format!("{} ({})", v.kind.type_name(), dt),
        None => v.kind.type_name().to_string(),
    }
}

fn name_of(md: &FmiModelDescription, index: u32) -> String {
    match md.variable_by_index(index) {
        Some(v) => v.name.clone(),
        None => format!("#{index}"),
    }
}

fn dependencies_text(md: &FmiModelDescription, u: &Unknown) -> String {
    match &u.dependencies {
        None => "all inputs and states (not specified)".to_string(),
        Some(d) if d.is_empty() => "none".to_string(),
        Some(d) => d
            .iter()
            .enumerate()
            .map(|(i, &idx)| {
                let kind = u
                    .dependencies_kind
                    .as_ref()
                    .and_then(|k| k.get(i))
                    .map(|k| format!(" ({})", k.as_str()))
                    .unwrap_or_default();
                format!("{}{kind}", name_of(md, idx))
            })
            .collect::<Vec<_>>()
            .join(", "),
    }
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2em auto;max-width:72em;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:0.5em 0 1.5em}\
th,td{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left;vertical-align:top}\
th{background:#f0f0f0}\
td.num{text-align:right;font-variant-numeric:tabular-nums}\
code{font-family:ui-monospace,monospace}";

/// Renders the documentation page. Deterministic (no time stamps).
pub fn render_documentation(md: &FmiModelDescription) -> String {
    let mut h = String::new();
    let title = escape(&md.model_name);
    // `write!` into a String cannot fail.
    let _ = writeln!(h, "<!DOCTYPE html>");
    let _ = writeln!(h, "<html lang=\"en\">");
    let _ = writeln!(h, "<head>");
    let _ = writeln!(h, "<meta charset=\"utf-8\">");
    let _ = writeln!(h, "<title>{title} – FMU documentation</title>");
    let _ = writeln!(h, "<style>{STYLE}</style>");
    let _ = writeln!(h, "</head>");
    let _ = writeln!(h, "<body>");
    let _ = writeln!(h, "<h1>{title}</h1>");
    if let Some(d) = &md.description {
        let _ = writeln!(h, "<p>{}</p>", escape(d));
    }

    // General information
    let _ = writeln!(h, "<h2>General</h2>");
    let _ = writeln!(h, "<table>");
    let mut row = |k: &str, v: &str| {
        let _ = writeln!(h, "<tr><th>{k}</th><td>{}</td></tr>", escape(v));
    };
    row("FMI version", &md.fmi_version);
    row("GUID", &md.guid);
    if let Some(id) = md.model_identifier() {
        row("Model identifier", id);
    }
    for (k, v) in [
        ("Version", &md.version),
        ("Author", &md.author),
        ("Copyright", &md.copyright),
        ("License", &md.license),
        ("Generation tool", &md.generation_tool),
        ("Generation date and time", &md.generation_date_and_time),
    ] {
        if let Some(v) = v {
            row(k, v);
        }
    }
    let _ = writeln!(h, "</table>");

    // Capabilities
    if let Some(me) = &md.model_exchange {
        let _ = writeln!(h, "<h2>Model Exchange capabilities</h2>");
        let _ = writeln!(h, "<table>");
        let _ = writeln!(
            h,
            "<tr><th>continuous states</th><td class=\"num\">{}</td></tr>",
            md.model_structure.derivatives.len()
        );
        let _ = writeln!(
            h,
            "<tr><th>event indicators</th><td class=\"num\">{}</td></tr>",
            md.number_of_event_indicators.unwrap_or(0)
        );
        for (k, v) in [
            ("needsExecutionTool", me.needs_execution_tool),
            (
                "completedIntegratorStepNotNeeded",
                me.completed_integrator_step_not_needed,
            ),
            ("canGetAndSetFMUstate", me.can_get_and_set_fmu_state),
            ("canSerializeFMUstate", me.can_serialize_fmu_state),
            (
                "providesDirectionalDerivative",
                me.provides_directional_derivative,
            ),
        ] {
            let _ = writeln!(
                h,
                "<tr><th><code>{k}</code></th><td>{}</td></tr>",
                opt_bool(v)
            );
        }
        let _ = writeln!(h, "</table>");
    }
    if let Some(cs) = &md.co_simulation {
        let _ = writeln!(h, "<h2>Co-simulation capabilities</h2>");
        let _ = writeln!(h, "<table>");
        for (k, v) in [
            ("needsExecutionTool", cs.needs_execution_tool),
            (
                "canHandleVariableCommunicationStepSize",
                cs.can_handle_variable_communication_step_size,
            ),
            ("canInterpolateInputs", cs.can_interpolate_inputs),
            ("canRunAsynchronuously", cs.can_run_asynchronuously),
            (
                "canBeInstantiatedOnlyOncePerProcess",
                cs.can_be_instantiated_only_once_per_process,
            ),
            (
                "canNotUseMemoryManagementFunctions",
                cs.can_not_use_memory_management_functions,
            ),
            ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
            ("canSerializeFMUstate", cs.can_serialize_fmu_state),
            (
                "providesDirectionalDerivative",
                cs.provides_directional_derivative,
            ),
        ] {
            let _ = writeln!(
                h,
                "<tr><th><code>{k}</code></th><td>{}</td></tr>",
                opt_bool(v)
            );
        }
        let _ = writeln!(
            h,
            "<tr><th><code>maxOutputDerivativeOrder</code></th><td class=\"num\">{}</td></tr>",
            cs.max_output_derivative_order.unwrap_or(0)
        );
        let _ = writeln!(h, "</table>");
    }

    // Default experiment
    if let Some(de) = &md.default_experiment {
        let _ = writeln!(h, "<h2>Default experiment</h2>");
        let _ = writeln!(h, "<table>");
        for (k, v) in [
            ("Start time", de.start_time),
            ("Stop time", de.stop_time),
            ("Tolerance", de.tolerance),
            ("Step size", de.step_size),
        ] {
            if let Some(v) = v {
                let _ = writeln!(
                    h,
                    "<tr><th>{k}</th><td class=\"num\">{}</td></tr>",
                    format_f64(v)
                );
            }
        }
        let _ = writeln!(h, "</table>");
    }

    // Variables
    let vars = &md.model_variables.variables;
    let _ = writeln!(h, "<h2>Variables ({})</h2>", vars.len());
    let _ = writeln!(h, "<table>");
    let _ = writeln!(
        h,
        "<tr><th>#</th><th>Name</th><th>Value reference</th><th>Causality</th><th>Variability</th><th>Initial</th><th>Type</th><th>Unit</th><th>Start</th><th>Description</th></tr>"
    );
    for (i, v) in vars.iter().enumerate() {
        let _ = writeln!(
            h,
            "<tr><td class=\"num\">{}</td><td><code>{}</code></td><td class=\"num\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
            i + 1,
            escape(&v.name),
            v.value_reference,
            v.causality.as_str(),
            v.variability.as_str(),
            v.effective_initial().map(|i| i.as_str()).unwrap_or(""),
            escape(&type_label(v)),
            escape(variable_unit(md, v).unwrap_or("")),
            escape(&v.start_text().unwrap_or_default()),
            escape(v.description.as_deref().unwrap_or("")),
        );
    }
    let _ = writeln!(h, "</table>");

    // Model structure
    let ms = &md.model_structure;
    for (title, list) in [
        ("Outputs", &ms.outputs),
        ("Derivatives", &ms.derivatives),
        ("Initial unknowns", &ms.initial_unknowns),
    ] {
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(h, "<h2>{title} and their dependencies</h2>");
        let _ = writeln!(h, "<table>");
        let _ = writeln!(h, "<tr><th>Unknown</th><th>Depends on</th></tr>");
        for u in list {
            let _ = writeln!(
                h,
                "<tr><td><code>{}</code></td><td>{}</td></tr>",
                escape(&name_of(md, u.index)),
                escape(&dependencies_text(md, u))
            );
        }
        let _ = writeln!(h, "</table>");
    }

    let _ = writeln!(
        h,
        "<p><small>Generated from modelDescription.xml by packaging.</small></p>"
    );
    let _ = writeln!(h, "</body>");
    let _ = writeln!(h, "</html>");
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::tests::fixture_md;

    #[test]
    fn page_contains_everything() {
        let md = fixture_md();
        let html = render_documentation(&md);
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("<h1>Fixture &amp; &lt;test&gt;</h1>"));
        assert!(
            html.contains("<code>canHandleVariableCommunicationStepSize</code></th><td>yes</td>")
        );
        assert!(html.contains("<tr><th>Stop time</th><td class=\"num\">2</td></tr>"));
        // variables table: name, vr, causality, variability, type, unit, start, description
        assert!(html.contains("<td><code>u</code></td><td class=\"num\">1</td><td>input</td><td>continuous</td><td></td><td>Real</td><td>N</td><td class=\"num\">0.5</td><td>force</td>"));
        assert!(html.contains("<td><code>x</code></td>"));
        // dependencies of each output
        assert!(html.contains("<h2>Outputs and their dependencies</h2>"));
        assert!(html.contains("<tr><td><code>x</code></td><td>u</td></tr>"));
        assert!(html.contains("<tr><td><code>n</code></td><td>none</td></tr>"));
        assert!(html.trim_end().ends_with("</html>"));
        // deterministic
        assert_eq!(html, render_documentation(&md));
    }

    #[test]
    fn escaping() {
        assert_eq!(escape("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&#39;");
    }
}
