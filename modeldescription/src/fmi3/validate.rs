//! Consistency rules of the FMI 3.0 standard (FMI 3.0.1 section 2.4: the
//! causality/variability table, the definition of `initial`, the start values, the
//! ModelStructure), in the spirit of `fmpy validate`.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use super::causality::{allowed_initials, combination_allowed};
use super::{
    Causality, FmiModelDescription, Initial, TypeDefinition, Unknown, Variability, Variable,
    VariableNamingConvention,
};
use crate::validate::{check_default_experiment, is_c_identifier};

impl FmiModelDescription {
    /// Checks internal consistency against the rules of the FMI 3.0 standard; returns one
    /// human-readable message per problem (empty = valid).
    pub fn validate(&self) -> Vec<String> {
        validate(self)
    }
}

/// `min <= max` and `min <= start <= max` of one variable or type (`what` names it).
fn check_range<T: PartialOrd + std::fmt::Display + Copy>(
    p: &mut Vec<String>,
    what: &str,
    min: Option<T>,
    max: Option<T>,
    start: Option<T>,
) {
    if let (Some(a), Some(b)) = (min, max) {
        if a > b {
            p.push(format!("{what}: min {a} > max {b}."));
        }
    }
    if let Some(s) = start {
        if min.is_some_and(|m| s < m) || max.is_some_and(|m| s > m) {
            p.push(format!("{what}: start {s} is outside [min, max]."));
        }
    }
}

/// The declared type's `min` and `max` apply where the variable gives none.
fn range_of<T: Copy>(
    own: (Option<T>, Option<T>),
    ty: (Option<T>, Option<T>),
) -> (Option<T>, Option<T>) {
    (own.0.or(ty.0), own.1.or(ty.1))
}

fn validate(md: &FmiModelDescription) -> Vec<String> {
    let mut p: Vec<String> = Vec::new();
    let vars = &md.model_variables.variables;

    // --- root attributes and interfaces -------------------------------------
    if !is_fmi3_version(&md.fmi_version) {
        p.push(format!(
            "fmiVersion is \"{}\" but must be \"3.0\" (or another 3.x version).",
            md.fmi_version
        ));
    }
    if md.model_name.is_empty() {
        p.push("modelName must not be empty.".into());
    }
    if md.instantiation_token.is_empty() {
        p.push("instantiationToken must not be empty.".into());
    }
    if md.model_exchange.is_none() && md.co_simulation.is_none() && md.scheduled_execution.is_none()
    {
        p.push(
            "At least one of ModelExchange, CoSimulation or ScheduledExecution must be present."
                .into(),
        );
    }
    let ids = md
        .model_exchange
        .iter()
        .map(|m| ("ModelExchange", m.model_identifier.as_str()))
        .chain(
            md.co_simulation
                .iter()
                .map(|c| ("CoSimulation", c.model_identifier.as_str())),
        )
        .chain(
            md.scheduled_execution
                .iter()
                .map(|s| ("ScheduledExecution", s.model_identifier.as_str())),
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
                None => p.push(format!(
                    "The unit \"{unit}\" of {who} is not defined in UnitDefinitions."
                )),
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
    let mut types: HashMap<&str, &TypeDefinition> = HashMap::new();
    if let Some(td) = &md.type_definitions {
        for t in &td.types {
            let name = t.name();
            let who = format!("type \"{name}\"");
            if types.insert(name, t).is_some() {
                p.push(format!("The type \"{name}\" is defined twice."));
            }
            match t {
                TypeDefinition::Float64Type(f) => {
                    check_unit(&mut p, &who, f.unit.as_deref(), f.display_unit.as_deref());
                    check_range(&mut p, &who, f.min, f.max, None);
                }
                TypeDefinition::Float32Type(f) => {
                    check_unit(&mut p, &who, f.unit.as_deref(), f.display_unit.as_deref());
                    check_range(&mut p, &who, f.min, f.max, None);
                }
                TypeDefinition::Int8Type(i) => check_range(&mut p, &who, i.min, i.max, None),
                TypeDefinition::UInt8Type(i) => check_range(&mut p, &who, i.min, i.max, None),
                TypeDefinition::Int16Type(i) => check_range(&mut p, &who, i.min, i.max, None),
                TypeDefinition::UInt16Type(i) => check_range(&mut p, &who, i.min, i.max, None),
                TypeDefinition::Int32Type(i) => check_range(&mut p, &who, i.min, i.max, None),
                TypeDefinition::UInt32Type(i) => check_range(&mut p, &who, i.min, i.max, None),
                TypeDefinition::Int64Type(i) => check_range(&mut p, &who, i.min, i.max, None),
                TypeDefinition::UInt64Type(i) => check_range(&mut p, &who, i.min, i.max, None),
                TypeDefinition::EnumerationType(e) => {
                    if e.items.is_empty() {
                        p.push(format!(
                            "Enumeration type \"{}\" must have at least one Item.",
                            e.name
                        ));
                    }
                    let mut names = BTreeSet::new();
                    let mut values = BTreeSet::new();
                    for it in &e.items {
                        if !names.insert(it.name.as_str()) {
                            p.push(format!(
                                "Enumeration type \"{}\": item name \"{}\" is not unique.",
                                e.name, it.name
                            ));
                        }
                        if !values.insert(it.value) {
                            p.push(format!(
                                "Enumeration type \"{}\": item value {} is not unique.",
                                e.name, it.value
                            ));
                        }
                    }
                    check_range(&mut p, &who, e.min, e.max, None);
                }
                TypeDefinition::BooleanType(_) | TypeDefinition::StringType(_) => {}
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
    let mut by_vr: BTreeMap<u32, &Variable> = BTreeMap::new();
    let mut independents = Vec::new();
    for v in vars {
        let who = format!("variable \"{}\"", v.name());
        if v.name().is_empty() {
            p.push("A variable has an empty name.".into());
        }
        if !names.insert(v.name()) {
            p.push(format!("The variable name \"{}\" is not unique.", v.name()));
        }
        if md.variable_naming_convention != Some(VariableNamingConvention::Structured)
            && v.name().contains(['\r', '\n', '\t'])
        {
            p.push(format!(
                "Variable \"{}\" contains an illegal control character (CR, LF or TAB).",
                v.name().escape_debug()
            ));
        }
        let vr = v.value_reference();
        if let Some(other) = by_vr.insert(vr, v) {
            p.push(format!(
                "Variable \"{}\" has the same value reference {vr} as variable \"{}\".",
                v.name(),
                other.name()
            ));
            // keep the first one for the references below
            by_vr.insert(vr, other);
        }

        check_causality(&mut p, v);

        if v.causality() == Causality::Independent {
            independents.push(v.name());
            if !v.is_float() {
                p.push(format!(
                    "The independent variable \"{}\" must be of type Float32 or Float64 (is {}).",
                    v.name(),
                    v.type_name()
                ));
            }
        }

        // declared types and type-specific checks
        let declared = match v.declared_type() {
            Some(dt) => match types.get(dt) {
                Some(t) => {
                    if t.variable_type_name() != v.type_name() {
                        p.push(format!(
                            "The declaredType \"{dt}\" of {who} is a {}Type, not a {}Type.",
                            t.variable_type_name(),
                            v.type_name()
                        ));
                        None
                    } else {
                        Some(*t)
                    }
                }
                None => {
                    p.push(format!(
                        "The declaredType \"{dt}\" of {who} is not defined in TypeDefinitions."
                    ));
                    None
                }
            },
            None => None,
        };
        match (v, declared) {
            (Variable::Float64(f), t) => {
                let t = match t {
                    Some(TypeDefinition::Float64Type(t)) => Some(t),
                    _ => None,
                };
                let unit = f.unit.as_deref().or(t.and_then(|t| t.unit.as_deref()));
                let du = f
                    .display_unit
                    .as_deref()
                    .or(t.and_then(|t| t.display_unit.as_deref()));
                check_unit(&mut p, &who, unit, du);
                let (min, max) = range_of(
                    (f.min, f.max),
                    (t.and_then(|t| t.min), t.and_then(|t| t.max)),
                );
                check_range(&mut p, &who, min, max, f.start);
            }
            (Variable::Float32(f), t) => {
                let t = match t {
                    Some(TypeDefinition::Float32Type(t)) => Some(t),
                    _ => None,
                };
                let unit = f.unit.as_deref().or(t.and_then(|t| t.unit.as_deref()));
                let du = f
                    .display_unit
                    .as_deref()
                    .or(t.and_then(|t| t.display_unit.as_deref()));
                check_unit(&mut p, &who, unit, du);
                let (min, max) = range_of(
                    (f.min, f.max),
                    (t.and_then(|t| t.min), t.and_then(|t| t.max)),
                );
                check_range(&mut p, &who, min, max, f.start);
            }
            (Variable::Enumeration(e), t) => {
                let t = match t {
                    Some(TypeDefinition::EnumerationType(t)) => Some(t),
                    _ => None,
                };
                if let (Some(t), Some(s)) = (t, e.start) {
                    if !t.items.iter().any(|it| it.value == s) {
                        p.push(format!(
                            "{who}: start {s} is not a value of enumeration \"{}\".",
                            e.declared_type
                        ));
                    }
                }
                let (min, max) = range_of(
                    (e.min, e.max),
                    (t.and_then(|t| t.min), t.and_then(|t| t.max)),
                );
                check_range(&mut p, &who, min, max, e.start);
            }
            (Variable::Int8(i), _) => check_range(&mut p, &who, i.min, i.max, i.start),
            (Variable::UInt8(i), _) => check_range(&mut p, &who, i.min, i.max, i.start),
            (Variable::Int16(i), _) => check_range(&mut p, &who, i.min, i.max, i.start),
            (Variable::UInt16(i), _) => check_range(&mut p, &who, i.min, i.max, i.start),
            (Variable::Int32(i), t) => {
                let (tmin, tmax) = match t {
                    Some(TypeDefinition::Int32Type(t)) => (t.min, t.max),
                    _ => (None, None),
                };
                let (min, max) = range_of((i.min, i.max), (tmin, tmax));
                check_range(&mut p, &who, min, max, i.start);
            }
            (Variable::UInt32(i), _) => check_range(&mut p, &who, i.min, i.max, i.start),
            (Variable::Int64(i), t) => {
                let (tmin, tmax) = match t {
                    Some(TypeDefinition::Int64Type(t)) => (t.min, t.max),
                    _ => (None, None),
                };
                let (min, max) = range_of((i.min, i.max), (tmin, tmax));
                check_range(&mut p, &who, min, max, i.start);
            }
            (Variable::UInt64(i), _) => check_range(&mut p, &who, i.min, i.max, i.start),
            (Variable::Boolean(_) | Variable::String(_), _) => {}
        }
    }
    if independents.len() != 1 {
        p.push(format!(
            "Exactly one variable must have causality=\"independent\" (usually \"time\"); found {}.",
            if independents.is_empty() {
                "none".to_string()
            } else {
                format!("{} ({})", independents.len(), independents.join(", "))
            }
        ));
    }

    // references between variables
    for v in vars {
        let who = format!("variable \"{}\"", v.name());
        if let Some(d) = v.derivative() {
            match by_vr.get(&d) {
                None => p.push(format!(
                    "{who}: derivative=\"{d}\" is not the value reference of a variable."
                )),
                Some(state) if !state.is_float() => p.push(format!(
                    "{who}: derivative=\"{d}\" refers to \"{}\", which is a {}, not a Float32 or Float64.",
                    state.name(),
                    state.type_name()
                )),
                Some(_) => {}
            }
        }
        if let Some(prev) = v.previous() {
            if !by_vr.contains_key(&prev) {
                p.push(format!(
                    "{who}: previous=\"{prev}\" is not the value reference of a variable."
                ));
            }
        }
        for c in v.clocks().into_iter().flatten() {
            if !by_vr.contains_key(c) {
                p.push(format!(
                    "{who}: clock {c} is not the value reference of a variable."
                ));
            }
        }
    }

    validate_model_structure(md, &by_vr, &mut p);
    p
}

/// `3.0`, `3.1`, `3.0.2`, `3.0-beta.1`: the pattern of the XSD.
fn is_fmi3_version(s: &str) -> bool {
    let core = s
        .split_once('-')
        .map_or(s, |(a, b)| if b.is_empty() { "" } else { a });
    let parts: Vec<&str> = core.split('.').collect();
    let number = |t: &str| {
        !t.is_empty() && t.chars().all(|c| c.is_ascii_digit()) && (t == "0" || !t.starts_with('0'))
    };
    matches!(parts.len(), 2 | 3) && parts[0] == "3" && parts[1..].iter().all(|t| number(t))
}

fn check_causality(p: &mut Vec<String>, v: &Variable) {
    let who = format!("variable \"{}\"", v.name());
    let c = v.causality();
    let var = v.effective_variability();
    if !combination_allowed(c, var) {
        p.push(format!(
            "The combination causality=\"{}\" and variability=\"{}\"{} in {who} is not allowed.",
            c.as_str(),
            var.as_str(),
            if v.variability().is_none() {
                " (the default for its type and causality)"
            } else {
                ""
            }
        ));
        return;
    }
    if !v.is_float() && var == Variability::Continuous {
        p.push(format!(
            "The {who} is of type {} and must not have variability=\"continuous\" (only Float32 and Float64 may).",
            v.type_name()
        ));
    }
    let allowed = allowed_initials(c, var);
    if let Some(i) = v.initial() {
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
    let has_start = v.has_start();
    let eff = v.effective_initial();
    let needs_start = matches!(eff, Some(Initial::Exact | Initial::Approx))
        || matches!(
            c,
            Causality::Parameter | Causality::StructuralParameter | Causality::Input
        )
        || var == Variability::Constant;
    if needs_start && !has_start {
        p.push(format!(
            "The {who} has no start value (required for causality=\"{}\", variability=\"{}\", initial=\"{}\").",
            c.as_str(),
            var.as_str(),
            eff.map(|i| i.as_str()).unwrap_or("-")
        ));
    }
    if eff == Some(Initial::Calculated) && has_start {
        p.push(format!(
            "The {who} has initial=\"calculated\"{} but provides a start value.",
            if v.initial().is_none() {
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

/// Which value references are knowns of an unknown list's dependencies (FMI 3.0.1, the
/// `dependencies` attribute).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Knowns {
    /// Event Mode, Continuous-Time Mode, communication points (`Output`,
    /// `ContinuousStateDerivative`, `ClockedState`, `EventIndicator`): inputs, continuous and
    /// discrete-time states, parameters, the independent variable.
    Simulation,
    /// Initialization Mode (`InitialUnknown`): inputs, variables with `initial="exact"`, the
    /// independent variable.
    Initialization,
}

fn check_unknowns(
    p: &mut Vec<String>,
    by_vr: &BTreeMap<u32, &Variable>,
    states: &BTreeSet<u32>,
    list_name: &str,
    list: &[Unknown],
    knowns: Knowns,
) {
    let mut seen = BTreeSet::new();
    for u in list {
        let vr = u.value_reference;
        if !by_vr.contains_key(&vr) {
            p.push(format!(
                "ModelStructure/{list_name}: valueReference {vr} is not the value reference of a variable."
            ));
        }
        if !seen.insert(vr) {
            p.push(format!(
                "ModelStructure/{list_name}: valueReference {vr} is listed more than once."
            ));
        }
        if let Some(deps) = &u.dependencies {
            let mut dseen = BTreeSet::new();
            for &d in deps {
                if !dseen.insert(d) {
                    p.push(format!(
                        "ModelStructure/{list_name} {vr}: dependency {d} is listed more than once."
                    ));
                }
                let Some(k) = by_vr.get(&d) else {
                    p.push(format!(
                        "ModelStructure/{list_name} {vr}: dependency {d} is not the value reference of a variable."
                    ));
                    continue;
                };
                let c = k.causality();
                let ok = match knowns {
                    Knowns::Simulation => {
                        matches!(
                            c,
                            Causality::Input
                                | Causality::Parameter
                                | Causality::StructuralParameter
                                | Causality::Independent
                        ) || states.contains(&d)
                            || (matches!(c, Causality::Local | Causality::Output)
                                && k.effective_variability() == Variability::Discrete)
                    }
                    Knowns::Initialization => {
                        matches!(c, Causality::Input | Causality::Independent)
                            || k.effective_initial() == Some(Initial::Exact)
                    }
                };
                if !ok {
                    let expected = match knowns {
                        Knowns::Simulation => {
                            "an input, a parameter, a continuous or discrete-time state or the independent variable"
                        }
                        Knowns::Initialization => {
                            "an input, a variable with initial=\"exact\" or the independent variable"
                        }
                    };
                    p.push(format!(
                        "ModelStructure/{list_name} {vr}: dependency {d} (\"{}\", causality=\"{}\") is not a known: it must be {expected}.",
                        k.name(),
                        c.as_str()
                    ));
                }
            }
            if let Some(kinds) = &u.dependencies_kind {
                if kinds.len() != deps.len() {
                    p.push(format!(
                        "ModelStructure/{list_name} {vr}: {} dependencies but {} dependenciesKind.",
                        deps.len(),
                        kinds.len()
                    ));
                }
            }
        } else if u.dependencies_kind.is_some() {
            p.push(format!(
                "ModelStructure/{list_name} {vr}: dependenciesKind without dependencies."
            ));
        }
    }
}

fn validate_model_structure(
    md: &FmiModelDescription,
    by_vr: &BTreeMap<u32, &Variable>,
    p: &mut Vec<String>,
) {
    let ms = &md.model_structure;
    let vars = &md.model_variables.variables;

    // ContinuousStateDerivative: continuous float variables with a derivative attribute; the
    // variables they are the derivatives of are the continuous states.
    let mut states = BTreeSet::new();
    let mut expected_initial: BTreeSet<u32> = BTreeSet::new();
    for u in &ms.continuous_state_derivatives {
        let Some(der) = by_vr.get(&u.value_reference) else {
            continue;
        };
        let what = format!(
            "ModelStructure/ContinuousStateDerivative: variable \"{}\" ({})",
            der.name(),
            u.value_reference
        );
        let Some(s) = der.derivative() else {
            p.push(format!("{what} must have the attribute \"derivative\"."));
            continue;
        };
        if der.effective_variability() != Variability::Continuous {
            p.push(format!("{what} must have variability=\"continuous\"."));
        }
        if matches!(
            der.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        ) {
            expected_initial.insert(u.value_reference);
        }
        if let Some(state) = by_vr.get(&s) {
            states.insert(s);
            if !matches!(state.causality(), Causality::Local | Causality::Output) {
                p.push(format!(
                    "The continuous state \"{}\" (the derivative of which is \"{}\") must have causality=\"local\" or \"output\".",
                    state.name(),
                    der.name()
                ));
            }
            if state.effective_variability() != Variability::Continuous {
                p.push(format!(
                    "The continuous state \"{}\" must have variability=\"continuous\".",
                    state.name()
                ));
            }
            if matches!(
                state.effective_initial(),
                Some(Initial::Approx | Initial::Calculated)
            ) {
                expected_initial.insert(s);
            }
        }
    }

    check_unknowns(p, by_vr, &states, "Output", &ms.outputs, Knowns::Simulation);
    check_unknowns(
        p,
        by_vr,
        &states,
        "ContinuousStateDerivative",
        &ms.continuous_state_derivatives,
        Knowns::Simulation,
    );
    check_unknowns(
        p,
        by_vr,
        &states,
        "ClockedState",
        &ms.clocked_states,
        Knowns::Simulation,
    );
    check_unknowns(
        p,
        by_vr,
        &states,
        "InitialUnknown",
        &ms.initial_unknowns,
        Knowns::Initialization,
    );
    check_unknowns(
        p,
        by_vr,
        &states,
        "EventIndicator",
        &ms.event_indicators,
        Knowns::Simulation,
    );

    // Output: exactly the variables with causality="output".
    let expected: BTreeSet<u32> = vars
        .iter()
        .filter(|v| v.causality() == Causality::Output)
        .map(|v| v.value_reference())
        .collect();
    let actual: BTreeSet<u32> = ms.outputs.iter().map(|u| u.value_reference).collect();
    if expected != actual {
        p.push(format!(
            "ModelStructure/Output must list exactly the variables with causality=\"output\": expected {}, found {}.",
            vr_list(by_vr, &expected),
            vr_list(by_vr, &actual)
        ));
    }

    // ClockedState: discrete clocked variables with a previous attribute.
    for u in &ms.clocked_states {
        if let Some(v) = by_vr.get(&u.value_reference) {
            if v.previous().is_none()
                || v.clocks().is_none()
                || v.effective_variability() != Variability::Discrete
            {
                p.push(format!(
                    "ModelStructure/ClockedState: variable \"{}\" ({}) must be discrete, clocked and have the attribute \"previous\".",
                    v.name(),
                    u.value_reference
                ));
            }
        }
    }

    // EventIndicator: continuous float variables, local or output.
    for u in &ms.event_indicators {
        if let Some(v) = by_vr.get(&u.value_reference) {
            if !v.is_float()
                || v.effective_variability() != Variability::Continuous
                || !matches!(v.causality(), Causality::Local | Causality::Output)
            {
                p.push(format!(
                    "ModelStructure/EventIndicator: variable \"{}\" ({}) must be a continuous Float32 or Float64 with causality local or output.",
                    v.name(),
                    u.value_reference
                ));
            }
        }
    }

    // InitialUnknown: outputs (not clocked) with initial approx|calculated, calculated
    // parameters, and states/derivatives with initial approx|calculated.
    for v in vars {
        let approx_or_calc = matches!(
            v.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        );
        if (v.causality() == Causality::Output && approx_or_calc && v.clocks().is_none())
            || v.causality() == Causality::CalculatedParameter
        {
            expected_initial.insert(v.value_reference());
        }
    }
    let actual: BTreeSet<u32> = ms
        .initial_unknowns
        .iter()
        .map(|u| u.value_reference)
        .collect();
    // clocked variables may be listed at the FMU's choice
    let extra_ok = |vr: &u32| by_vr.get(vr).is_some_and(|v| v.clocks().is_some());
    let missing: BTreeSet<u32> = expected_initial.difference(&actual).copied().collect();
    let extra: BTreeSet<u32> = actual
        .difference(&expected_initial)
        .filter(|vr| !extra_ok(vr))
        .copied()
        .collect();
    if !missing.is_empty() || !extra.is_empty() {
        p.push(format!(
            "ModelStructure/InitialUnknown does not list the expected set of variables: missing {}, not expected {}.",
            vr_list(by_vr, &missing),
            vr_list(by_vr, &extra)
        ));
    }
}

fn vr_list(by_vr: &BTreeMap<u32, &Variable>, set: &BTreeSet<u32>) -> String {
    let items: Vec<String> = set
        .iter()
        .map(|&vr| match by_vr.get(&vr) {
            Some(v) => format!("{vr} ({})", v.name()),
            None => vr.to_string(),
        })
        .collect();
    format!("{{{}}}", items.join(", "))
}
