//! The FMU-state code of `#[derive(FmiVariables)]`: `save` writes every variable of the table
//! in value-reference order, `load` reads it back through the checks of the set functions, so
//! a value an `fmi2Set*` would refuse is refused with the same message.

use fmi_cs::declare::{Rows, ServedRows, Variables};
use fmi_cs::{ByteReader, Capabilities, EnumType, FmiVariables, ModelError, ModelSpec, Variable};

fn positive(v: f64) -> Result<(), String> {
    if v > 0.0 {
        Ok(())
    } else {
        Err("must be > 0".into())
    }
}

/// Two real parameters and a boolean the model keeps itself.
fn knobs(_first_vr: u32) -> Vec<Variable<usize>> {
    let mut rows: Vec<Variable<usize>> = (0..2)
        .map(|k| Variable::real_parameter(&format!("knob{k}"), "", 1.0, "a knob", k))
        .collect();
    let mut on = Variable::real_parameter("knob_on", "", 0.0, "a switch", 2);
    on.kind = fmi_cs::Kind::Boolean { start: Some(false) };
    rows.push(on);
    rows
}

/// Outputs the model computes (not saved).
fn modes(_first_vr: u32) -> Vec<Variable<usize>> {
    vec![Variable::real_output("mode", "", "computed", vec![], 0)]
}

#[derive(Debug, Clone, FmiVariables)]
#[fmi(binding = B)]
struct Vars {
    /// Input {n}
    #[variable(name = "u{n}", causality = input, start = 0.0)]
    u: [f64; 2],
    /// Stop flag {n}
    #[variable(name = "stop{n}", causality = output, min = -1, max = 1, depends_on = [])]
    stop: [i32; 2],
    #[variables(rows = modes)]
    mode: Rows<usize>,
    #[variables(rows = knobs, saved)]
    knob: Rows<usize>,
    /// A gain
    #[variable(causality = parameter, start = 2.0, max = 10.0, check = positive)]
    gain: f64,
    /// A choice
    #[variable(causality = parameter, enumeration = "Choice", start = 1)]
    choice: i32,
    /// A switch
    #[variable(causality = parameter, start = true)]
    switch: bool,
    /// Any output
    #[variable(causality = output, depends_on = [])]
    y: f64,
    /// Calculated
    #[variable(causality = calculated_parameter)]
    derived: f64,
}

/// What the model keeps of the saved rows.
#[derive(Debug, Clone, Default, PartialEq)]
struct Knobs {
    k: [f64; 2],
    on: bool,
}

impl ServedRows<B> for Knobs {
    fn get_real(&self, b: B) -> Result<f64, ModelError> {
        match b {
            B::Knob(k) if k < 2 => Ok(self.k[k]),
            _ => Err(ModelError::Internal("not a real knob")),
        }
    }
    fn set_real(&mut self, b: B, v: f64) -> Result<(), ModelError> {
        match b {
            B::Knob(k) if k < 2 && v >= 0.0 => {
                self.k[k] = v;
                Ok(())
            }
            B::Knob(_) => Err(ModelError::InvalidValue {
                name: "knob".into(),
                value: v,
                requirement: "must be >= 0".into(),
            }),
            _ => Err(ModelError::Internal("not a real knob")),
        }
    }
    fn get_boolean(&self, _b: B) -> Result<bool, ModelError> {
        Ok(self.on)
    }
    fn set_boolean(&mut self, _b: B, v: bool) -> Result<(), ModelError> {
        self.on = v;
        Ok(())
    }
}

fn spec() -> ModelSpec<B> {
    ModelSpec::new(
        "V",
        "V",
        "",
        "1",
        Capabilities {
            model_exchange: false,
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
        },
        None,
        vec![],
        vec![EnumType {
            name: "Choice".into(),
            items: vec![("a".into(), String::new()), ("b".into(), String::new())],
        }],
        Vars::declare(),
    )
}

fn some_state() -> (Vars, Knobs) {
    let mut v = Vars::start();
    v.u = [0.25, -3.0];
    v.stop = [-1, 1];
    v.gain = 7.5;
    v.choice = 2;
    v.switch = false;
    v.y = f64::NAN; // an output may be anything the model computed
    v.derived = 4.0;
    (
        v,
        Knobs {
            k: [0.5, 2.0],
            on: true,
        },
    )
}

fn save(v: &Vars, k: &Knobs, spec: &ModelSpec<B>) -> Vec<u8> {
    let mut out = Vec::new();
    v.save(k, spec, &mut out).unwrap();
    out
}

fn load(bytes: &[u8], spec: &ModelSpec<B>) -> Result<(Vars, Knobs, usize), ModelError> {
    let (mut v, mut k) = (Vars::start(), Knobs::default());
    let mut r = ByteReader::new(bytes);
    v.load(&mut k, spec, &mut r)?;
    Ok((v, k, r.remaining()))
}

/// The bytes of the f64, i32 or boolean of the variable called `name` (value-reference order,
/// 8, 4 and 1 bytes; the computed rows take none).
fn offset(spec: &ModelSpec<B>, name: &str) -> usize {
    let size = |v: &Variable<B>| match (v.binding, v.kind.base_type()) {
        (B::Mode(_), _) => 0,
        (_, fmi_cs::spec::BaseType::Real) => 8,
        (_, fmi_cs::spec::BaseType::Integer) => 4,
        _ => 1,
    };
    spec.variables
        .iter()
        .take_while(|v| v.name != name)
        .map(size)
        .sum()
}

#[test]
fn save_then_load_gives_the_same_values_and_bytes() {
    let spec = spec();
    let (v, k) = some_state();
    let bytes = save(&v, &k, &spec);
    // 2 + 2 knobs + gain + y + derived reals, 2 stops + choice integers, switch + knob_on
    assert_eq!(bytes.len(), 7 * 8 + 3 * 4 + 2);
    let (v2, k2, left) = load(&bytes, &spec).unwrap();
    assert_eq!(left, 0);
    assert_eq!(k2, k);
    assert!(v2.y.is_nan());
    assert_eq!(
        (v2.u, v2.stop, v2.gain, v2.choice, v2.switch, v2.derived),
        (v.u, v.stop, v.gain, v.choice, v.switch, v.derived)
    );
    assert_eq!(save(&v2, &k2, &spec), bytes);
    // value-reference order: u1, u2, stop1, stop2, knob0, ...
    assert_eq!(&bytes[..8], &0.25f64.to_le_bytes());
    assert_eq!(&bytes[16..20], &(-1i32).to_le_bytes());
    assert_eq!(offset(&spec, "knob0"), 24);
    assert_eq!(&bytes[24..32], &0.5f64.to_le_bytes());
}

#[test]
fn values_a_set_function_refuses_are_refused_with_its_message() {
    let spec = spec();
    let (v, k) = some_state();
    let bytes = save(&v, &k, &spec);
    let patched = |name: &str, value: &[u8]| {
        let mut b = bytes.clone();
        let at = offset(&spec, name);
        b[at..at + value.len()].copy_from_slice(value);
        match load(&b, &spec) {
            Err(ModelError::InvalidState { reason }) => reason,
            other => panic!("{name}: {other:?}"),
        }
    };
    // the derived setter's check and max
    assert_eq!(
        patched("gain", &(-1.0f64).to_le_bytes()),
        "FMU state: 'gain': gain must be > 0, got -1"
    );
    assert_eq!(
        patched("gain", &11.0f64.to_le_bytes()),
        "FMU state: 'gain': gain must be <= 10, got 11"
    );
    // the layer's checks: finite reals (inputs, parameters, saved rows), enumeration items
    assert_eq!(
        patched("u2", &f64::NAN.to_le_bytes()),
        "FMU state: value NaN for 'u2' is not finite"
    );
    assert_eq!(
        patched("knob1", &f64::INFINITY.to_le_bytes()),
        "FMU state: value inf for 'knob1' is not finite"
    );
    assert_eq!(
        patched("choice", &3i32.to_le_bytes()),
        "FMU state: value 3 for enumeration 'choice' is not in 1..=2"
    );
    // the model's own check of a saved row
    assert_eq!(
        patched("knob0", &(-2.0f64).to_le_bytes()),
        "FMU state: 'knob0': knob must be >= 0, got -2"
    );
    // an output's declared min and max, a boolean byte
    assert_eq!(
        patched("stop2", &2i32.to_le_bytes()),
        "FMU state: 'stop2': stop2 must lie in [-1, 1], got 2"
    );
    assert_eq!(
        patched("switch", &[7]),
        "FMU state: value 7 for 'switch' is not a boolean (0 or 1)"
    );
}

#[test]
fn truncated_and_extended_blocks() {
    let spec = spec();
    let (v, k) = some_state();
    let bytes = save(&v, &k, &spec);
    for n in [0, 1, 8, bytes.len() / 2, bytes.len() - 1] {
        match load(&bytes[..n], &spec) {
            Err(ModelError::InvalidState { reason }) => {
                assert!(reason.contains("truncated"), "{n}: {reason}")
            }
            other => panic!("{n}: {other:?}"),
        }
    }
    // the block reads exactly what it wrote: the rest is the model's (the layer refuses
    // trailing bytes of the payload)
    let mut longer = bytes.clone();
    longer.extend_from_slice(&[1, 2, 3]);
    assert_eq!(load(&longer, &spec).unwrap().2, 3);
}

#[test]
fn a_model_without_saved_rows_serves_none() {
    let spec = spec();
    let (v, _) = some_state();
    let mut out = Vec::new();
    // the saved rows exist, and () serves none: an error, not a panic
    assert!(matches!(
        v.save(&(), &spec, &mut out),
        Err(ModelError::Internal(_))
    ));
}
