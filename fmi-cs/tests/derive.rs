//! `#[derive(FmiVariables)]` and `#[derive(Parameters)]`: the rows, attributes, start values
//! and accessors they generate.

use fmi_cs::declare::{Rows, Variables};
use fmi_cs::spec::BaseType;
use fmi_cs::{Causality, FmiVariables, Initial, Kind, ModelError, Variability, Variable};

const SIDES: [&str; 2] = ["left", "right"];
const LIMITS: [f64; 2] = [0.1, 0.2];

fn positive(v: f64) -> Result<(), String> {
    if v > 0.0 {
        Ok(())
    } else {
        Err("must be > 0".into())
    }
}

fn even(v: i32) -> Result<(), String> {
    if v % 2 == 0 {
        Ok(())
    } else {
        Err("must be even".into())
    }
}

/// Rows the model makes: they know their first value reference.
fn modes(first_vr: u32) -> Vec<Variable<usize>> {
    (0..3)
        .map(|k| {
            Variable::real_output(
                &format!("mode{k}"),
                "m",
                &format!("Mode {k} (first vr {first_vr})"),
                vec![],
                k,
            )
        })
        .collect()
}

/// Marks every mode as depending on the value reference of `gain`.
fn finish(vars: &mut [Variable<Binding>]) {
    let gain = vars
        .iter()
        .position(|v| v.binding == Binding::Gain)
        .map(|i| i as u32);
    for v in vars.iter_mut() {
        if let (Binding::Mode(_), Some(g)) = (v.binding, gain) {
            v.dependencies = Some(vec![g]);
        }
    }
}

#[derive(Debug, Clone, FmiVariables)]
#[fmi(binding = Binding, finish = finish)]
struct Vars {
    /// Wheel {n} input on the {label}
    /// side (one line)
    ///
    /// Not part of the description.
    #[variable(name = "u{n}", causality = input, unit = "N", start = 1.5, labels = SIDES)]
    u: [f64; 2],
    /// Output {i}
    #[variable(name = "y{i}", causality = output, unit = ["m", "rad"], depends_on = [u])]
    y: [f64; 2],
    #[variables(rows = modes)]
    mode: Rows<usize>,
    /// A gain
    #[variable(causality = parameter, start = 2.0, min = 1.0, max = 10.0, nominal = 5.0, check = positive)]
    gain: f64,
    /// Limits
    #[variable(
        name = ["lim_lo", "lim_hi"],
        description = ["lower", "upper"],
        causality = parameter,
        variability = tunable,
        unit = "m",
        start = LIMITS,
        min = 0.0
    )]
    limit: [f64; 2],
    /// A count
    #[variable(causality = parameter, start = 2, min = 0, max = 8, check = even)]
    count: i32,
    /// A choice
    #[variable(causality = parameter, enumeration = "Choice", start = 2)]
    choice: i32,
    /// A switch
    #[variable(causality = parameter, start = true)]
    switch: bool,
    /// A flag
    #[variable(causality = output, depends_on = [])]
    flag: bool,
    /// Calculated
    #[variable(causality = calculated_parameter, unit = "s")]
    derived: f64,
}

fn row<'a>(rows: &'a [Variable<Binding>], name: &str) -> &'a Variable<Binding> {
    rows.iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no row {name}"))
}

#[test]
fn rows_follow_the_fields_in_order() {
    let rows = Vars::declare();
    let names: Vec<&str> = rows.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "u1", "u2", "y0", "y1", "mode0", "mode1", "mode2", "gain", "lim_lo", "lim_hi", "count",
            "choice", "switch", "flag", "derived"
        ]
    );
    let bindings: Vec<Binding> = rows.iter().map(|v| v.binding).collect();
    assert_eq!(bindings[1], Binding::U(1));
    assert_eq!(bindings[6], Binding::Mode(2));
    assert_eq!(bindings[9], Binding::Limit(1));
    assert_eq!(bindings[14], Binding::Derived);
    // the rows function saw its first value reference
    assert_eq!(rows[4].description, "Mode 0 (first vr 4)");
}

#[test]
fn attributes_and_their_defaults() {
    let rows = Vars::declare();
    let u2 = row(&rows, "u2");
    assert_eq!(u2.description, "Wheel 2 input on the right side (one line)");
    assert_eq!(
        (u2.causality, u2.variability, u2.initial),
        (Causality::Input, Variability::Continuous, None)
    );
    assert_eq!(
        u2.kind,
        Kind::Real {
            unit: Some("N".into()),
            start: Some(1.5),
            min: None,
            max: None,
            nominal: None
        }
    );
    let y1 = row(&rows, "y1");
    assert_eq!(y1.description, "Output 1");
    assert_eq!(y1.initial, Some(Initial::Calculated));
    assert!(matches!(&y1.kind, Kind::Real { unit: Some(u), start: None, .. } if u == "rad"));
    // depends_on = [u]: the value references of both elements of u
    assert_eq!(y1.dependencies, Some(vec![0, 1]));
    // finish: the modes depend on gain (vr 7)
    assert_eq!(row(&rows, "mode1").dependencies, Some(vec![7]));
    let gain = row(&rows, "gain");
    assert_eq!(
        (gain.causality, gain.variability, gain.initial),
        (
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact)
        )
    );
    assert_eq!(
        gain.kind,
        Kind::Real {
            unit: None,
            start: Some(2.0),
            min: Some(1.0),
            max: Some(10.0),
            nominal: Some(5.0)
        }
    );
    let hi = row(&rows, "lim_hi");
    assert_eq!(hi.description, "upper");
    assert_eq!(hi.variability, Variability::Tunable);
    assert!(
        matches!(hi.kind, Kind::Real { start: Some(s), min: Some(m), .. } if s == 0.2 && m == 0.0)
    );
    assert_eq!(
        row(&rows, "count").kind,
        Kind::Integer {
            start: Some(2),
            min: Some(0),
            max: Some(8)
        }
    );
    assert_eq!(
        row(&rows, "choice").kind,
        Kind::Enumeration {
            type_name: "Choice".into(),
            start: Some(2)
        }
    );
    assert_eq!(
        row(&rows, "switch").kind,
        Kind::Boolean { start: Some(true) }
    );
    let flag = row(&rows, "flag");
    assert_eq!(
        (flag.variability, flag.initial, &flag.dependencies),
        (
            Variability::Discrete,
            Some(Initial::Calculated),
            &Some(vec![])
        )
    );
    let derived = row(&rows, "derived");
    assert_eq!(
        (derived.causality, derived.variability, derived.initial),
        (
            Causality::CalculatedParameter,
            Variability::Fixed,
            Some(Initial::Calculated)
        )
    );
    // no depends_on: the dependencies are left to the model (None = all knowns)
    assert_eq!(gain.dependencies, None);
}

#[test]
fn start_values() {
    let v = Vars::start();
    assert_eq!(v.u, [1.5, 1.5]);
    assert_eq!(v.limit, LIMITS);
    assert_eq!((v.gain, v.count, v.choice, v.switch), (2.0, 2, 2, true));
    // calculated variables start at their Default
    assert_eq!((v.y, v.flag, v.derived), ([0.0; 2], false, 0.0));
}

#[test]
fn accessors_check_what_is_set() {
    let mut v = Vars::start();
    v.set_real(Binding::U(1), -3.0).unwrap();
    assert_eq!(v.get_real(Binding::U(1)), Ok(-3.0));
    assert_eq!(v.u, [1.5, -3.0]);
    v.y[1] = 4.0;
    assert_eq!(v.get_real(Binding::Y(1)), Ok(4.0));
    // outputs and calculated parameters cannot be set
    assert_eq!(v.set_real(Binding::Y(0), 1.0), Err(ModelError::NotSettable));
    assert_eq!(
        v.set_real(Binding::Derived, 1.0),
        Err(ModelError::NotSettable)
    );
    assert_eq!(
        v.set_boolean(Binding::Flag, true),
        Err(ModelError::NotSettable)
    );
    // the check function first, then min and max; the value is unchanged on an error
    let e = v.set_real(Binding::Gain, -1.0).unwrap_err();
    assert_eq!(e.to_string(), "gain must be > 0, got -1");
    let e = v.set_real(Binding::Gain, 0.5).unwrap_err();
    assert_eq!(e.to_string(), "gain must lie in [1, 10], got 0.5");
    let e = v.set_real(Binding::Gain, 11.0).unwrap_err();
    assert_eq!(e.to_string(), "gain must lie in [1, 10], got 11");
    assert_eq!(v.gain, 2.0);
    v.set_real(Binding::Gain, 10.0).unwrap();
    assert_eq!(v.gain, 10.0);
    let e = v.set_real(Binding::Limit(1), -0.1).unwrap_err();
    assert_eq!(e.to_string(), "lim_hi must be >= 0, got -0.1");
    assert_eq!(
        v.set_integer(Binding::Count, 3).unwrap_err().to_string(),
        "count must be even, got 3"
    );
    assert_eq!(
        v.set_integer(Binding::Count, 10).unwrap_err().to_string(),
        "count must lie in [0, 8], got 10"
    );
    v.set_integer(Binding::Count, 8).unwrap();
    v.set_integer(Binding::Choice, 1).unwrap();
    v.set_boolean(Binding::Switch, false).unwrap();
    assert_eq!(
        (
            v.get_integer(Binding::Count),
            v.get_integer(Binding::Choice)
        ),
        (Ok(8), Ok(1))
    );
    assert_eq!(v.get_boolean(Binding::Switch), Ok(false));
    // an access of another type
    assert_eq!(
        v.get_real(Binding::Count),
        Err(ModelError::WrongType {
            expected: BaseType::Real
        })
    );
    assert_eq!(
        v.set_integer(Binding::Gain, 1),
        Err(ModelError::WrongType {
            expected: BaseType::Integer
        })
    );
    // an index beyond the array and the rows the model serves are errors, not panics
    assert!(matches!(
        v.get_real(Binding::U(2)),
        Err(ModelError::Internal(_))
    ));
    assert!(matches!(
        v.set_real(Binding::U(7), 0.0),
        Err(ModelError::Internal(_))
    ));
    assert!(matches!(
        v.get_real(Binding::Mode(0)),
        Err(ModelError::Internal(_))
    ));
}

#[derive(fmi_cs::declare::Parameters)]
#[allow(dead_code)]
struct Springs {
    /// The mass
    #[param(name = "M", unit = "kg")]
    m: f64,
    #[param(name = "k{n}", units = ["N/m", "N.m/rad"], descriptions = ["linear", "torsional"])]
    k: [f64; 2],
    #[param(unit = "m", description = "lever")]
    r: f64,
    /// not a parameter
    note: u8,
}

#[test]
fn parameters_table() {
    let t = Springs::PARAMETERS;
    let rows: Vec<(&str, &str, &str)> = t.iter().map(|f| (f.0, f.1, f.2)).collect();
    assert_eq!(
        rows,
        [
            ("M", "kg", "The mass"),
            ("k1", "N/m", "linear"),
            ("k2", "N.m/rad", "torsional"),
            ("r", "m", "lever")
        ]
    );
    let mut s = Springs {
        m: 1.0,
        k: [2.0, 3.0],
        r: 4.0,
        note: 0,
    };
    *(t[2].3)(&mut s) = 30.0;
    *(t[0].3)(&mut s) = 10.0;
    assert_eq!((s.m, s.k, s.r), (10.0, [2.0, 30.0], 4.0));
}
