//! The variable table of `VehiclePassenger`: the one source of truth for its
//! modelDescription.xml, its value-reference dispatch, units and ModelStructure.

use fmi_cs::declare::{Rows, Variables as _};
use fmi_cs::spec::{Causality, Initial, Kind, Variability};
use fmi_cs::{
    Capabilities, DefaultExperiment, Described, EnumType, FmiVariables, ModelSpec, UnitDef,
    Variable,
};
use std::sync::OnceLock;
use vehicle_model::{LinearPlant, PlantParams, N_PASSENGER_STATES, N_VEHICLE_STATES};
// the parameter names, units and descriptions, shared with the analytic loop statistics
pub use vehicle_model::names::{param_mut, Param, PASSENGER_PARAMS, SEAT_PARAMS, VEHICLE_PARAMS};

/// A parameter row of the plant: a real parameter of [`PlantParams`] or a seat's occupancy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamRow {
    Real(Param),
    Occupied(usize),
}

/// The variables of `VehiclePassenger`, in value-reference order: the one declaration from
/// which its FMI 2.0 and 3.0 model descriptions and its value-reference dispatch come. The
/// rows whose number and names come from the vehicle model (its outputs, its parameters, its
/// states) are made by the functions named in `#[variables(rows = ...)]`, from the model's
/// own tables; the plant serves their values. Appended, never reordered: value references
/// stay those of earlier versions.
#[derive(Debug, Clone, FmiVariables)]
#[fmi(binding = Binding, finish = structure)]
pub struct Variables {
    /// Road displacement under wheel {n} ({label})
    #[variable(name = "zr{n}", causality = input, unit = "m", start = 0.0, labels = WHEEL_NAMES)]
    pub zr: [f64; 4],
    /// Actuator force at wheel {n} ({label}), between body and wheel, positive pushing them
    /// apart
    #[variable(name = "F{n}", causality = input, unit = "N", start = 0.0, labels = WHEEL_NAMES)]
    pub force: [f64; 4],
    /// Output `j` of the linear plant's y (see vehicle-model's output table).
    #[variables(rows = output_rows)]
    pub output: Rows<usize>,
    /// Sampled measurement for a digital controller: a{n} at the end of the last step
    /// (co-simulation) or at the last sampling event (Model Exchange, every
    /// sensor_sample_period), with the force held over it (no direct feedthrough)
    #[variable(
        name = "sensor.a{n}",
        causality = output,
        variability = discrete,
        unit = "m/s2",
        depends_on = []
    )]
    pub sensor: [f64; 4],
    /// The vehicle's, the seats' and the passengers' parameters (kept by the plant in its
    /// `PlantParams`, which serves them to the FMU state).
    #[variables(rows = parameter_rows, saved)]
    pub param: Rows<ParamRow>,
    /// Integration over a communication step: exact (zero-order-hold discretization,
    /// default) or rk4
    #[variable(causality = parameter, enumeration = "IntegrationMethod", start = METHOD_EXACT)]
    pub method: i32,
    /// Internal step of the rk4 method (sub-steps any communication step)
    #[variable(causality = parameter, unit = "s", start = 1e-3, check = rk4_step_ok)]
    pub rk4_step: f64,
    /// Suspension stroke limits: compression (bump), extension (rebound). The range of
    /// validity of the linear model (MODEL.md, *Limits of the linear model*).
    #[variable(
        name = STROKE_LIMIT_NAMES,
        description = STROKE_LIMIT_DESCRIPTIONS,
        causality = parameter,
        variability = tunable,
        unit = "m",
        start = DEFAULT_STROKE_LIMITS,
        min = 0.0,
        check = stroke_limit_ok
    )]
    pub stroke_limit: [f64; 2],
    /// Static tyre deflection of wheel {n} ({label}): static wheel load (Mb g split by Lf,
    /// Lr, plus Mt g) / Kt. The tyre lifts off where zt{n} < -wheel{n}.static_tyre_deflection
    #[variable(
        name = "wheel{n}.static_tyre_deflection",
        causality = calculated_parameter,
        unit = "m",
        labels = WHEEL_NAMES
    )]
    pub static_tyre_deflection: [f64; 4],
    /// Wheel {n} ({label}) at the end of the last step: -1 beyond the compression limit, +1
    /// beyond the extension limit, 0 within (the linear model does not model the stops)
    #[variable(
        name = "wheel{n}.stroke_stop",
        causality = output,
        min = -1,
        max = 1,
        depends_on = [],
        labels = WHEEL_NAMES
    )]
    pub stroke_stop: [i32; 4],
    /// Tyre of wheel {n} ({label}) lifted off at the end of the last step: zt{n} <
    /// -wheel{n}.static_tyre_deflection (the linear tyre would pull the wheel down)
    #[variable(
        name = "wheel{n}.liftoff",
        causality = output,
        depends_on = [],
        labels = WHEEL_NAMES
    )]
    pub liftoff: [bool; 4],
    /// Model Exchange only: period of the time events at which sensor.a* take the value a*
    /// had at fmi2EnterEventMode (the left limit, force held); 0: no events, sensor.a* keep
    /// their value at initialization. Co-simulation samples at every communication point and
    /// ignores it
    #[variable(
        causality = parameter,
        unit = "s",
        start = DEFAULT_SENSOR_SAMPLE_PERIOD,
        min = 0.0,
        check = sample_period_ok
    )]
    pub sensor_sample_period: f64,
    /// Continuous state `k` of the full-occupancy state vector ([`state_names`]): Model
    /// Exchange's state vector; readable, and their start values settable, in co-simulation
    /// too.
    #[variables(rows = state_rows)]
    pub state: Rows<usize>,
    /// The derivative of state `k`.
    #[variables(rows = derivative_rows)]
    pub derivative: Rows<usize>,
}

/// Checks `rk4_step`: within [1e-9, 1] s.
pub fn rk4_step_ok(v: f64) -> Result<(), String> {
    if (MIN_RK4_STEP..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(format!("must lie in [{MIN_RK4_STEP:e}, 1] s"))
    }
}

/// Checks a stroke limit: finite and >= 0 (0 disables the check).
pub fn stroke_limit_ok(v: f64) -> Result<(), String> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err("must be finite and >= 0 m (0 disables the check)".into())
    }
}

/// Checks `sensor_sample_period`: finite and >= 0 (0 disables the sampling events).
pub fn sample_period_ok(v: f64) -> Result<(), String> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err("must be finite and >= 0 s (0: no sampling events)".into())
    }
}

/// Smallest `rk4_step` [s].
pub const MIN_RK4_STEP: f64 = 1e-9;

/// Number of continuous states of the Model Exchange interface: the plant with every seat
/// occupied (14 vehicle states, 12 per passenger). The states of an unoccupied seat are 0
/// and stay 0.
pub const N_STATES: usize = N_VEHICLE_STATES + 4 * N_PASSENGER_STATES;

/// Default `sensor_sample_period` [s]: the controller's default sample period.
pub const DEFAULT_SENSOR_SAMPLE_PERIOD: f64 = 1e-3;

/// The plant with every seat occupied, at the default parameters (`perturb` = false) or at
/// parameters moved off every special value (`true`: each real parameter scaled by a factor
/// in (1, 1.2], so that no entry of A, B, C, D is zero by coincidence).
fn full_plant(perturb: bool) -> Option<LinearPlant> {
    let mut p = PlantParams::default();
    for s in p.seats.iter_mut() {
        s.occupied = true;
    }
    if perturb {
        let mut n = 0usize;
        let mut scale = |x: &mut f64| {
            n += 1;
            *x *= 1.0 + 0.2 * ((n * 37) % 101) as f64 / 101.0 + 1e-3;
            if *x == 0.0 {
                *x = 0.01 * n as f64;
            }
        };
        for (i, _) in VEHICLE_PARAMS.iter().enumerate() {
            if let Some(x) = param_mut(&mut p, Param::Vehicle(i)) {
                scale(x);
            }
        }
        for k in 0..4 {
            for a in 0..3 {
                if let Some(x) = param_mut(&mut p, Param::SeatPos(k, a)) {
                    scale(x);
                }
            }
            for i in 0..PASSENGER_PARAMS.len() {
                if let Some(x) = param_mut(&mut p, Param::Passenger(k, i)) {
                    scale(x);
                }
            }
        }
    }
    p.build().ok()
}

/// Names of the full-occupancy states, in the order of [`Binding::State`].
pub fn state_names() -> &'static [String] {
    static NAMES: OnceLock<Vec<String>> = OnceLock::new();
    NAMES.get_or_init(|| full_plant(false).map(|l| l.state_names).unwrap_or_default())
}

/// The index in `lin`'s state vector of full-occupancy state `k`, `None` if `k` belongs to
/// an unoccupied seat (or is out of range).
pub fn internal_state(lin: &LinearPlant, k: usize) -> Option<usize> {
    if k < N_VEHICLE_STATES {
        return Some(k);
    }
    let (p, r) = (
        (k - N_VEHICLE_STATES) / N_PASSENGER_STATES,
        (k - N_VEHICLE_STATES) % N_PASSENGER_STATES,
    );
    lin.passenger_offsets
        .get(p)
        .copied()
        .flatten()
        .map(|o| o + r)
}

/// Units of state `name` and of its derivative, and the state's nominal magnitude: the
/// deviations on a class C road at 60 km/h are about 1 mm and 1 mrad, their rates about
/// 1 cm/s and 1 crad/s (the integrator's absolute tolerance is its relative one times these).
pub fn state_units(name: &str) -> (&'static str, &'static str, f64) {
    let base = name.rsplit('.').next().unwrap_or(name);
    let angle = ["phi", "theta", "phih", "thetah"]
        .iter()
        .any(|a| base == *a || base.strip_suffix("_dot") == Some(a));
    match (angle, base.ends_with("_dot")) {
        (false, false) => ("m", "m/s", 1e-3),
        (false, true) => ("m/s", "m/s2", 1e-2),
        (true, false) => ("rad", "rad/s", 1e-3),
        (true, true) => ("rad/s", "rad/s2", 1e-2),
    }
}

/// The structural sparsity of [A B; C D] of the full-occupancy plant: the union of the
/// non-zero patterns at the default and at perturbed parameters.
struct Pattern {
    a: Vec<Vec<usize>>,
    b: Vec<Vec<usize>>,
    c: Vec<Vec<usize>>,
}

fn pattern() -> Pattern {
    let plants: Vec<LinearPlant> = [false, true]
        .iter()
        .filter_map(|p| full_plant(*p))
        .collect();
    let rows = |m: fn(&LinearPlant) -> &nalgebra::DMatrix<f64>| -> Vec<Vec<usize>> {
        let Some(first) = plants.first() else {
            return Vec::new();
        };
        let (nr, nc) = m(first).shape();
        (0..nr)
            .map(|i| {
                (0..nc)
                    .filter(|&j| plants.iter().any(|l| m(l)[(i, j)] != 0.0))
                    .collect()
            })
            .collect()
    };
    Pattern {
        a: rows(|l| &l.a),
        b: rows(|l| &l.b),
        c: rows(|l| &l.c),
    }
}

/// Names of the stroke-limit parameters, in the order of [`Binding::StrokeLimit`].
pub const STROKE_LIMIT_NAMES: [&str; 2] = ["stroke_limit_compression", "stroke_limit_extension"];

/// Descriptions of the stroke-limit parameters.
const STROKE_LIMIT_DESCRIPTIONS: [&str; 2] = [
    "Suspension compression (bump) travel from the static position: the stroke zs_i below -stroke_limit_compression puts wheel i on its bump stop (wheeli.stroke_stop = -1, a logged warning). 0 disables the check. Default 0.08 m: a typical passenger-car value, not from the paper",
    "Suspension extension (rebound) travel from the static position: the stroke zs_i above stroke_limit_extension puts wheel i on its rebound stop (wheeli.stroke_stop = +1, a logged warning). 0 disables the check. Default 0.08 m: a typical passenger-car value, not from the paper",
];

/// Default stroke limits [m] (compression, extension): a typical passenger-car value (about
/// 0.16 m total wheel travel split evenly between bump and rebound); the paper gives none.
pub const DEFAULT_STROKE_LIMITS: [f64; 2] = [0.08, 0.08];

/// Wheel names in wheel order.
pub const WHEEL_NAMES: [&str; 4] = ["front-left", "front-right", "rear-left", "rear-right"];

/// Integration methods of the `method` parameter (enumeration items 1, 2).
pub const METHOD_EXACT: i32 = 1;
pub const METHOD_RK4: i32 = 2;

const UNITS: [(&str, [i32; 8]); 14] = [
    ("m", [0, 1, 0, 0, 0, 0, 0, 0]),
    ("m/s", [0, 1, -1, 0, 0, 0, 0, 0]),
    ("m/s2", [0, 1, -2, 0, 0, 0, 0, 0]),
    ("rad/s2", [0, 0, -2, 0, 0, 0, 0, 1]),
    ("N", [1, 1, -2, 0, 0, 0, 0, 0]),
    ("kg", [1, 0, 0, 0, 0, 0, 0, 0]),
    ("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0]),
    ("N/m", [1, 0, -2, 0, 0, 0, 0, 0]),
    ("N.s/m", [1, 0, -1, 0, 0, 0, 0, 0]),
    ("N.m/rad", [1, 2, -2, 0, 0, 0, 0, -1]),
    ("N.m.s/rad", [1, 2, -1, 0, 0, 0, 0, -1]),
    ("s", [0, 0, 1, 0, 0, 0, 0, 0]),
    ("rad", [0, 0, 0, 0, 0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 0, 0, 0, 0, 1]),
];

fn output_unit(name: &str) -> &'static str {
    if name.ends_with("roll_acc") || name.ends_with("pitch_acc") {
        "rad/s2"
    } else if name.starts_with("zs") || name.starts_with("zt") {
        "m"
    } else if name == "vcg" {
        "m/s"
    } else {
        "m/s2"
    }
}

fn output_description(name: &str) -> String {
    let (head, tail) = name.split_once('.').unwrap_or((name, ""));
    let axis = match tail {
        "ax" => "longitudinal acceleration",
        "ay" => "lateral acceleration",
        "az" => "vertical acceleration",
        _ => "",
    };
    match head {
        h if h.starts_with("seat") => format!("Seat {} {axis} (eq 14)", &h[4..]),
        h if h.starts_with("body") => format!(
            "Passenger {} trunk {axis} (0 if the seat is unoccupied)",
            &h[4..]
        ),
        h if h.starts_with("head") => format!(
            "Passenger {} head {axis} (eq 13; 0 if the seat is unoccupied)",
            &h[4..]
        ),
        "cog" => match tail {
            "az" => "Vertical acceleration of the body's centre of gravity".into(),
            "roll_acc" => "Roll angular acceleration of the body".into(),
            _ => "Pitch angular acceleration of the body".into(),
        },
        "vcg" => "Vertical velocity of the sprung mass".into(),
        h if h.starts_with('a') => format!("Vertical body acceleration at wheel {}", &h[1..]),
        h if h.starts_with("zs") => {
            format!("Suspension stroke at wheel {} (body minus wheel)", &h[2..])
        }
        h if h.starts_with("zt") => {
            format!("Tire deformation at wheel {} (road minus wheel)", &h[2..])
        }
        _ => String::new(),
    }
}

/// The outputs of the linear plant (full occupancy: an empty seat's outputs are 0), each
/// depending directly on the inputs of its row of D (the inputs have value references 0..8
/// in the order of u); [`structure`] adds the states of its row of C.
fn output_rows(_first_vr: u32) -> Vec<Variable<usize>> {
    // with the default parameters the plant is always buildable
    let Ok(lin) = PlantParams::default().build() else {
        return Vec::new();
    };
    lin.output_names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let deps = lin.direct_feedthrough[j]
                .iter()
                .map(|&i| i as u32)
                .collect();
            Variable::real_output(name, output_unit(name), &output_description(name), deps, j)
        })
        .collect()
}

/// The parameters of [`PlantParams`] from the vehicle model's tables: the vehicle's, then per
/// seat its position and occupancy, then per seat its passenger's.
fn parameter_rows(_first_vr: u32) -> Vec<Variable<ParamRow>> {
    let mut p = PlantParams::default();
    // every binding of the tables is in range (vehicle-model's names tests)
    let mut real = |which: Param, name: &str, unit: &str, desc: &str| {
        param_mut(&mut p, which)
            .map(|x| Variable::real_parameter(name, unit, *x, desc, ParamRow::Real(which)))
    };
    let mut rows = Vec::new();
    for (i, (name, unit, desc, _)) in VEHICLE_PARAMS.iter().enumerate() {
        rows.extend(real(Param::Vehicle(i), name, unit, desc));
    }
    for (k, seat) in WHEEL_NAMES.iter().enumerate() {
        let n = k + 1;
        for (a, (axis, unit, desc, _)) in SEAT_PARAMS.iter().enumerate() {
            let (name, desc) = (
                format!("seat{n}.{axis}"),
                format!("Seat {n} ({seat}) {desc}"),
            );
            rows.extend(real(Param::SeatPos(k, a), &name, unit, &desc));
        }
        rows.push(Variable {
            name: format!("seat{n}.occupied"),
            description: format!("A passenger sits in seat {n} ({seat})"),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Boolean {
                start: Some(PlantParams::default().seats[k].occupied),
            },
            dependencies: None,
            derivative_of: None,
            binding: ParamRow::Occupied(k),
        });
    }
    for k in 0..4 {
        let n = k + 1;
        for (i, (suffix, unit, desc, _)) in PASSENGER_PARAMS.iter().enumerate() {
            let name = format!("passenger{n}.{suffix}");
            let desc = format!("{desc} of passenger {n} (Table 2)");
            rows.extend(real(Param::Passenger(k, i), &name, unit, &desc));
        }
    }
    rows
}

/// The continuous states (`state.*`, full occupancy), with units and nominal magnitudes.
fn state_rows(_first_vr: u32) -> Vec<Variable<usize>> {
    state_names()
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let (unit, _, nominal) = state_units(name);
            let seat = if k < N_VEHICLE_STATES {
                String::new()
            } else {
                format!(
                    "; 0 while seat {} is unoccupied",
                    (k - N_VEHICLE_STATES) / N_PASSENGER_STATES + 1
                )
            };
            Variable::real_state(
                &format!("state.{name}"),
                unit,
                nominal,
                &format!("Continuous state {name} (deviation from the static equilibrium){seat}"),
                k,
            )
        })
        .collect()
}

/// The state derivatives `der(state.*)`; [`structure`] names their states and dependencies.
fn derivative_rows(_first_vr: u32) -> Vec<Variable<usize>> {
    state_names()
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let (_, unit, _) = state_units(name);
            Variable::real_derivative(
                &format!("der(state.{name})"),
                unit,
                &format!("Time derivative of state.{name}"),
                0,
                Vec::new(),
                k,
            )
        })
        .collect()
}

/// The ModelStructure once every row has its value reference: each output also depends on
/// the states of its row of C, each derivative `der(state.k)` belongs to `state.k` and
/// depends on the inputs of its row of B and the states of its row of A (the structural
/// sparsity of the full-occupancy plant, [`pattern`]).
fn structure(vars: &mut [Variable<Binding>]) {
    let Some(first_state) = vars
        .iter()
        .position(|v| matches!(v.binding, Binding::State(_)))
    else {
        return;
    };
    let first_state = first_state as u32;
    let pat = pattern();
    for v in vars.iter_mut() {
        match v.binding {
            Binding::Output(j) => {
                if let (Some(deps), Some(row)) = (v.dependencies.as_mut(), pat.c.get(j)) {
                    deps.extend(row.iter().map(|&k| first_state + k as u32));
                }
            }
            Binding::Derivative(k) => {
                let mut deps: Vec<u32> = pat
                    .b
                    .get(k)
                    .map(|r| r.iter().map(|&i| i as u32).collect())
                    .unwrap_or_default();
                if let Some(row) = pat.a.get(k) {
                    deps.extend(row.iter().map(|&j| first_state + j as u32));
                }
                v.dependencies = Some(deps);
                v.derivative_of = Some(first_state + k as u32);
            }
            _ => {}
        }
    }
}

fn build_spec() -> ModelSpec<Binding> {
    ModelSpec::new(
        "VehiclePassenger",
        "VehiclePassenger",
        "Linear 7-DOF full vehicle with active suspension and 6-DOF seated passengers (Suzuki & Takahashi, Robust Active Suspension Control for Vibration Reduction of Passenger's Body)",
        env!("CARGO_PKG_VERSION"),
        Capabilities {
            model_exchange: true,
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: true,
        },
        Some(DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: 1e-3, tolerance: None }),
        UNITS.iter().map(|(n, e)| UnitDef::new(n, *e)).collect(),
        vec![EnumType {
            name: "IntegrationMethod".into(),
            items: vec![
                ("exact".into(), "Exact discretization for inputs held over the step (cached per step size)".into()),
                ("rk4".into(), "Classical Runge-Kutta with internal step rk4_step".into()),
            ],
        }],
        Variables::declare(),
    )
}

/// The variable table with its generated XML (built once per process).
pub fn spec() -> &'static Described<Binding> {
    static SPEC: OnceLock<Described<Binding>> = OnceLock::new();
    SPEC.get_or_init(|| Described::new(build_spec()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names `vehicle_model::names` parses (the analytic loop statistics of design studies
    /// set parameters by them) are the FMU's own: every Real parameter's name parses to its
    /// binding.
    #[test]
    fn every_real_parameter_name_parses_to_its_binding() {
        let mut n = 0;
        for v in &spec().spec().variables {
            if let Binding::Param(ParamRow::Real(p)) = v.binding {
                assert_eq!(Param::parse(&v.name), Some(p), "{}", v.name);
                let mut q = PlantParams::default();
                assert!(param_mut(&mut q, p).is_some(), "{} is in range", v.name);
                assert_eq!(p.name(), v.name);
                n += 1;
            }
        }
        assert_eq!(n, 16 + 4 * (3 + 22));
    }
}
