//! Consistency rules of the FMI 2.0 standard (sections 2.2.7 and 2.2.8 and the
//! causality/variability/initial table), in the spirit of `fmpy validate`.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use crate::{
    Causality, FmiModelDescription, Initial, ScalarVariable, SimpleTypeKind, Unknown, Variability,
    VariableKind, VariableNamingConvention,
};

/// The standard's default `initial` for a causality/variability combination
/// (FMI 2.0, table on p. 49): `None` where `initial` must not be given
/// (inputs, the independent variable) or the combination is not allowed.
pub fn default_initial(c: Causality, v: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => Some(Initial::Exact),
        (C::CalculatedParameter, V::Fixed | V::Tunable) => Some(Initial::Calculated),
        (C::Output | C::Local, V::Constant) => Some(Initial::Exact),
        (C::Local, V::Fixed | V::Tunable) => Some(Initial::Calculated),
        (C::Output | C::Local, V::Discrete | V::Continuous) => Some(Initial::Calculated),
        _ => None,
    }
}

/// Allowed `initial` values for a combination (empty: must be absent).
fn allowed_initials(c: Causality, v: Variability) -> &'static [Initial] {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    match (c, v) {
        (C::Parameter, V::Fixed | V::Tunable) => &[I::Exact],
        (C::Output | C::Local, V::Constant) => &[I::Exact],
        (C::CalculatedParameter, V::Fixed | V::Tunable) => &[I::Approx, I::Calculated],
        (C::Local, V::Fixed | V::Tunable) => &[I::Approx, I::Calculated],
        (C::Output | C::Local, V::Discrete | V::Continuous) => {
            &[I::Exact, I::Approx, I::Calculated]
        }
        _ => &[],
    }
}

fn combination_allowed(c: Causality, v: Variability) -> bool {
    use Causality as C;
    use Variability as V;
    matches!(
        (c, v),
        (C::Parameter | C::CalculatedParameter, V::Fixed | V::Tunable)
            | (C::Input, V::Discrete | V::Continuous)
            | (C::Output, V::Constant | V::Discrete | V::Continuous)
            | (C::Local, _)
            | (C::Independent, V::Continuous)
    )
}

/// Whether `s` is a C identifier (`modelIdentifier` names the binary and prefixes its
/// functions); the same rule in FMI 2.0 and 3.0.
pub(crate) fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    match chars.next() {
        Some(c) if c.is_ascii_alphabetic() || c == '_' => {}
        _ => return false,
    }
    chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The `<DefaultExperiment>` rules, the same in FMI 2.0 and 3.0: stopTime not before startTime,
/// stepSize and tolerance > 0.
pub(crate) fn check_default_experiment(de: &crate::DefaultExperiment, p: &mut Vec<String>) {
    if let (Some(a), Some(b)) = (de.start_time, de.stop_time) {
        if b < a {
            p.push(format!(
                "DefaultExperiment: stopTime {b} is before startTime {a}."
            ));
        }
    }
    if let Some(h) = de.step_size {
        if h.is_nan() || h <= 0.0 {
            p.push(format!("DefaultExperiment: stepSize {h} must be > 0."));
        }
    }
    if let Some(t) = de.tolerance {
        if t.is_nan() || t <= 0.0 {
            p.push(format!("DefaultExperiment: tolerance {t} must be > 0."));
        }
    }
}

pub(crate) fn validate(md: &FmiModelDescription) -> Vec<String> {
    let mut p: Vec<String> = Vec::new();
    let vars = &md.model_variables.variables;
    let n = vars.len() as u32;

    // --- root attributes and interfaces -------------------------------------
    if md.fmi_version != "2.0" {
        p.push(format!(
            "fmiVersion is \"{}\" but must be \"2.0\".",
            md.fmi_version
        ));
    }
    if md.model_name.is_empty() {
        p.push("modelName must not be empty.".into());
    }
    if md.guid.is_empty() {
        p.push("guid must not be empty.".into());
    }
    if md.model_exchange.is_none() && md.co_simulation.is_none() {
        p.push("At least one of ModelExchange or CoSimulation must be present.".into());
    }
    let ids = md
        .co_simulation
        .iter()
        .map(|c| ("CoSimulation", c.model_identifier.as_str()))
        .chain(
            md.model_exchange
                .iter()
                .map(|m| ("ModelExchange", m.model_identifier.as_str())),
        );
    for (what, id) in ids {
        if !is_c_identifier(id) {
            p.push(format!(
                "{what}/@modelIdentifier \"{id}\" is not a valid C identifier (needed for the binary's file name)."
            ));
        }
    }

    // --- default experiment -------------------------------------------------
    if let Some(de) = &md.default_experiment {
        check_default_experiment(de, &mut p);
    }

    // --- units ---------------------------------------------------------------
    let mut units: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    if let Some(ud) = &md.unit_definitions {
        for u in &ud.units {
            let mut display = BTreeSet::new();
            for d in &u.display_units {
                if !display.insert(d.name.as_str()) {
                    p.push(format!(
                        "Display unit \"{}\" of unit \"{}\" is defined twice.",
                        d.name, u.name
                    ));
                }
            }
            if units.insert(u.name.as_str(), display).is_some() {
                p.push(format!("Unit \"{}\" is defined twice.", u.name));
            }
        }
    }
    let check_unit = |p: &mut Vec<String>, who: &str, unit: Option<&str>, du: Option<&str>| {
        if let Some(unit) = unit {
            match units.get(unit) {
                None => p.push(format!("The unit \"{unit}\" of {who} is not defined.")),
                Some(ds) => {
                    if let Some(du) = du {
                        if !ds.contains(du) {
                            p.push(format!(
                                "The display unit \"{du}\" of {who} is not defined for unit \"{unit}\"."
                            ));
                        }
                    }
                }
            }
        } else if let Some(du) = du {
            p.push(format!("{who} has displayUnit \"{du}\" but no unit."));
        }
    };

    // --- type definitions ----------------------------------------------------
    let mut types: HashMap<&str, &SimpleTypeKind> = HashMap::new();
    if let Some(td) = &md.type_definitions {
        for t in &td.simple_types {
            if types.insert(t.name.as_str(), &t.kind).is_some() {
                p.push(format!("SimpleType \"{}\" is defined twice.", t.name));
            }
            match &t.kind {
                SimpleTypeKind::Real(r) => {
                    check_unit(
                        &mut p,
                        &format!("SimpleType \"{}\"", t.name),
                        r.unit.as_deref(),
                        r.display_unit.as_deref(),
                    );
                    if let (Some(a), Some(b)) = (r.min, r.max) {
                        if a > b {
                            p.push(format!("SimpleType \"{}\": min {a} > max {b}.", t.name));
                        }
                    }
                }
                SimpleTypeKind::Integer(i) => {
                    if let (Some(a), Some(b)) = (i.min, i.max) {
                        if a > b {
                            p.push(format!("SimpleType \"{}\": min {a} > max {b}.", t.name));
                        }
                    }
                }
                SimpleTypeKind::Enumeration(e) => {
                    if e.items.is_empty() {
                        p.push(format!(
                            "Enumeration type \"{}\" must have at least one Item.",
                            t.name
                        ));
                    }
                    let mut names = BTreeSet::new();
                    let mut values = BTreeSet::new();
                    for it in &e.items {
                        if !names.insert(it.name.as_str()) {
                            p.push(format!(
                                "Enumeration type \"{}\": item name \"{}\" is not unique.",
                                t.name, it.name
                            ));
                        }
                        if !values.insert(it.value) {
                            p.push(format!(
                                "Enumeration type \"{}\": item value {} is not unique.",
                                t.name, it.value
                            ));
                        }
                    }
                }
                SimpleTypeKind::Boolean(_) | SimpleTypeKind::String(_) => {}
            }
        }
    }

    if let Some(lc) = &md.log_categories {
        let mut seen = BTreeSet::new();
        for c in &lc.categories {
            if !seen.insert(c.name.as_str()) {
                p.push(format!("Log category \"{}\" is defined twice.", c.name));
            }
        }
    }

    // --- variables -------------------------------------------------------------
    let mut names = BTreeSet::new();
    let mut vrs: BTreeMap<(&str, u32), &str> = BTreeMap::new();
    let mut independents = 0;
    for v in vars {
        let who = format!("variable \"{}\"", v.name);
        if v.name.is_empty() {
            p.push("A variable has an empty name.".into());
        }
        if !names.insert(v.name.as_str()) {
            p.push(format!("The variable name \"{}\" is not unique.", v.name));
        }
        if md.variable_naming_convention != Some(VariableNamingConvention::Structured)
            && v.name.contains(['\r', '\n', '\t'])
        {
            p.push(format!(
                "Variable \"{}\" contains an illegal control character (CR, LF or TAB).",
                v.name.escape_debug()
            ));
        }
        let ns = v.kind.vr_namespace();
        if let Some(other) = vrs.insert((ns, v.value_reference), v.name.as_str()) {
            p.push(format!(
                "Variable \"{}\" has the same {ns} value reference {} as variable \"{other}\".",
                v.name, v.value_reference
            ));
        }

        check_causality(&mut p, v);

        if v.causality == Causality::Independent {
            independents += 1;
            if !matches!(v.kind, VariableKind::Real(_)) {
                p.push(format!(
                    "The independent variable \"{}\" must be of type Real.",
                    v.name
                ));
            }
        }

        // declared types and type-specific checks
        let declared = v.kind.declared_type();
        let declared_kind = match declared {
            Some(dt) => match types.get(dt) {
                Some(k) => Some(*k),
                None => {
                    p.push(format!(
                        "The declaredType \"{dt}\" of {who} is not defined in TypeDefinitions."
                    ));
                    None
                }
            },
            None => None,
        };
        if let Some(k) = declared_kind {
            let ok = matches!(
                (&v.kind, k),
                (VariableKind::Real(_), SimpleTypeKind::Real(_))
                    | (VariableKind::Integer(_), SimpleTypeKind::Integer(_))
                    | (VariableKind::Boolean(_), SimpleTypeKind::Boolean(_))
                    | (VariableKind::String(_), SimpleTypeKind::String(_))
                    | (VariableKind::Enumeration(_), SimpleTypeKind::Enumeration(_))
            );
            if !ok {
                p.push(format!(
                    "The declaredType \"{}\" of {who} is not a {} type.",
                    declared.unwrap_or_default(),
                    v.kind.type_name()
                ));
            }
        }
        match &v.kind {
            VariableKind::Real(r) => {
                let (tunit, tdu, tmin, tmax) = match declared_kind {
                    Some(SimpleTypeKind::Real(t)) => {
                        (t.unit.as_deref(), t.display_unit.as_deref(), t.min, t.max)
                    }
                    _ => (None, None, None, None),
                };
                let unit = r.unit.as_deref().or(tunit);
                let du = r.display_unit.as_deref().or(tdu);
                check_unit(&mut p, &who, unit, du);
                let (min, max) = (r.min.or(tmin), r.max.or(tmax));
                if let (Some(a), Some(b)) = (min, max) {
                    if a > b {
                        p.push(format!("{who}: min {a} > max {b}."));
                    }
                }
                if let Some(s) = r.start {
                    if min.is_some_and(|m| s < m) || max.is_some_and(|m| s > m) {
                        p.push(format!("{who}: start {s} is outside [min, max]."));
                    }
                }
                if let Some(d) = r.derivative {
                    match md.variable_by_index(d) {
                        None => p.push(format!(
                            "{who}: derivative=\"{d}\" is not a valid variable index (1..={n})."
                        )),
                        Some(state) => {
                            if !matches!(state.kind, VariableKind::Real(_)) {
                                p.push(format!(
                                    "{who}: derivative=\"{d}\" refers to \"{}\" which is not Real.",
                                    state.name
                                ));
                            }
                        }
                    }
                }
            }
            VariableKind::Integer(i) => {
                let (tmin, tmax) = match declared_kind {
                    Some(SimpleTypeKind::Integer(t)) => (t.min, t.max),
                    _ => (None, None),
                };
                let (min, max) = (i.min.or(tmin), i.max.or(tmax));
                if let (Some(a), Some(b)) = (min, max) {
                    if a > b {
                        p.push(format!("{who}: min {a} > max {b}."));
                    }
                }
                if let Some(s) = i.start {
                    if min.is_some_and(|m| s < m) || max.is_some_and(|m| s > m) {
                        p.push(format!("{who}: start {s} is outside [min, max]."));
                    }
                }
            }
            VariableKind::Enumeration(e) => {
                if let Some(SimpleTypeKind::Enumeration(t)) = declared_kind {
                    if let Some(s) = e.start {
                        if !t.items.iter().any(|it| it.value == s) {
                            p.push(format!(
                                "{who}: start {s} is not a value of enumeration \"{}\".",
                                e.declared_type
                            ));
                        }
                    }
                }
                if let (Some(a), Some(b)) = (e.min, e.max) {
                    if a > b {
                        p.push(format!("{who}: min {a} > max {b}."));
                    }
                }
                if let Some(s) = e.start {
                    if e.min.is_some_and(|m| s < m) || e.max.is_some_and(|m| s > m) {
                        p.push(format!("{who}: start {s} is outside [min, max]."));
                    }
                }
            }
            VariableKind::Boolean(_) | VariableKind::String(_) => {}
        }
    }
    if independents > 1 {
        p.push(format!(
            "At most one variable may have causality=\"independent\" ({independents} found)."
        ));
    }

    validate_model_structure(md, &mut p);
    p
}

fn check_causality(p: &mut Vec<String>, v: &ScalarVariable) {
    let who = format!("variable \"{}\"", v.name);
    let (c, var) = (v.causality, v.variability);
    if !combination_allowed(c, var) {
        p.push(format!(
            "The combination causality=\"{}\" and variability=\"{}\" in {who} is not allowed.",
            c.as_str(),
            var.as_str()
        ));
        return;
    }
    if !matches!(v.kind, VariableKind::Real(_)) && var == Variability::Continuous {
        p.push(format!(
            "The {who} is of type {} and must not have variability=\"continuous\".",
            v.kind.type_name()
        ));
    }
    let allowed = allowed_initials(c, var);
    if let Some(i) = v.initial {
        if allowed.is_empty() {
            p.push(format!(
                "The {who} has causality=\"{}\" and must not define initial (has \"{}\").",
                c.as_str(),
                i.as_str()
            ));
        } else if !allowed.contains(&i) {
            let list: Vec<&str> = allowed.iter().map(|i| i.as_str()).collect();
            p.push(format!(
                "The {who} has initial=\"{}\", but for causality=\"{}\" and variability=\"{}\" only {} is allowed.",
                i.as_str(),
                c.as_str(),
                var.as_str(),
                list.join("|")
            ));
        }
    }
    let has_start = v.kind.has_start();
    let eff = v.effective_initial();
    if (matches!(eff, Some(Initial::Exact | Initial::Approx)) || c == Causality::Input)
        && !has_start
    {
        p.push(format!(
            "The {who} has no start value (required for causality=\"{}\", initial=\"{}\").",
            c.as_str(),
            eff.map(|i| i.as_str()).unwrap_or("-")
        ));
    }
    if eff == Some(Initial::Calculated) && has_start {
        p.push(format!(
            "The {who} has initial=\"calculated\"{} but provides a start value.",
            if v.initial.is_none() {
                " (the default for its causality/variability)"
            } else {
                ""
            }
        ));
    }
    if c == Causality::Independent && has_start {
        p.push(format!(
            "The {who} has causality=\"independent\" but provides a start value."
        ));
    }
}

fn check_unknown_list(
    md: &FmiModelDescription,
    p: &mut Vec<String>,
    list_name: &str,
    list: &[Unknown],
) {
    let n = md.model_variables.variables.len() as u32;
    let mut prev = 0u32;
    for u in list {
        if u.index == 0 || u.index > n {
            p.push(format!(
                "ModelStructure/{list_name}: index {} is out of range (1..={n}).",
                u.index
            ));
        } else if u.index <= prev {
            p.push(format!(
                "ModelStructure/{list_name}: index {} is not in strictly ascending order.",
                u.index
            ));
        }
        prev = prev.max(u.index);
        if let Some(deps) = &u.dependencies {
            let mut dprev = 0u32;
            for &d in deps {
                if d == 0 || d > n {
                    p.push(format!(
                        "ModelStructure/{list_name}: Unknown {} has dependency {d} out of range (1..={n}).",
                        u.index
                    ));
                } else if d <= dprev {
                    p.push(format!(
                        "ModelStructure/{list_name}: dependencies of Unknown {} are not in strictly ascending order.",
                        u.index
                    ));
                }
                dprev = dprev.max(d);
            }
            if let Some(kinds) = &u.dependencies_kind {
                if kinds.len() != deps.len() {
                    p.push(format!(
                        "ModelStructure/{list_name}: Unknown {} has {} dependencies but {} dependenciesKind.",
                        u.index,
                        deps.len(),
                        kinds.len()
                    ));
                }
            }
        } else if u.dependencies_kind.is_some() {
            p.push(format!(
                "ModelStructure/{list_name}: Unknown {} has dependenciesKind without dependencies.",
                u.index
            ));
        }
    }
}

fn validate_model_structure(md: &FmiModelDescription, p: &mut Vec<String>) {
    let ms = &md.model_structure;
    let vars = &md.model_variables.variables;
    check_unknown_list(md, p, "Outputs", &ms.outputs);
    check_unknown_list(md, p, "Derivatives", &ms.derivatives);
    check_unknown_list(md, p, "InitialUnknowns", &ms.initial_unknowns);

    // Outputs: exactly the variables with causality="output".
    let expected: BTreeSet<u32> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i as u32 + 1)
        .collect();
    let actual: BTreeSet<u32> = ms.outputs.iter().map(|u| u.index).collect();
    if expected != actual {
        p.push(format!(
            "ModelStructure/Outputs must have exactly one entry for each variable with causality=\"output\": expected {}, found {}.",
            index_list(md, &expected),
            index_list(md, &actual)
        ));
    }

    // Derivatives: variables with a derivative attribute.
    let mut expected_initial: BTreeSet<u32> = BTreeSet::new();
    for u in &ms.derivatives {
        let Some(der) = md.variable_by_index(u.index) else {
            continue;
        };
        match &der.kind {
            VariableKind::Real(r) if r.derivative.is_some() => {
                if der.effective_initial().is_some_and(|i| i != Initial::Exact) {
                    expected_initial.insert(u.index);
                }
                if let Some(s) = r.derivative {
                    if let Some(state) = md.variable_by_index(s) {
                        if state.effective_initial().is_some_and(|i| i != Initial::Exact) {
                            expected_initial.insert(s);
                        }
                    }
                }
            }
            _ => p.push(format!(
                "ModelStructure/Derivatives: variable \"{}\" (index {}) must have the attribute \"derivative\".",
                der.name, u.index
            )),
        }
    }

    // InitialUnknowns: outputs with initial approx|calculated, calculated
    // parameters, and states/derivatives with initial approx|calculated.
    for (i, v) in vars.iter().enumerate() {
        let idx = i as u32 + 1;
        let approx_or_calc = matches!(
            v.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        );
        if (v.causality == Causality::Output && approx_or_calc)
            || v.causality == Causality::CalculatedParameter
        {
            expected_initial.insert(idx);
        }
    }
    let actual: BTreeSet<u32> = ms.initial_unknowns.iter().map(|u| u.index).collect();
    if expected_initial != actual {
        p.push(format!(
            "ModelStructure/InitialUnknowns does not contain the expected set of variables: expected {}, found {}.",
            index_list(md, &expected_initial),
            index_list(md, &actual)
        ));
    }
}

fn index_list(md: &FmiModelDescription, set: &BTreeSet<u32>) -> String {
    let items: Vec<String> = set
        .iter()
        .map(|&i| match md.variable_by_index(i) {
            Some(v) => format!("{i} ({})", v.name),
            None => i.to_string(),
        })
        .collect();
    format!("{{{}}}", items.join(", "))
}
