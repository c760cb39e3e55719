//! The variable table of `VehiclePassenger`: the one source of truth for its
//! modelDescription.xml, its value-reference dispatch, units and ModelStructure.

use fmi_cs::spec::{Causality, Initial, Kind, Variability};
use fmi_cs::{Capabilities, DefaultExperiment, Described, EnumType, ModelSpec, UnitDef, Variable};
use std::sync::OnceLock;
use vehicle_model::{LinearPlant, PlantParams, N_INPUTS, N_PASSENGER_STATES, N_VEHICLE_STATES};
// the parameter names, units and descriptions, shared with the analytic loop statistics
pub use vehicle_model::names::{
    param_mut, Param, PassengerField, VehicleField, PASSENGER_FIELDS, VEHICLE_PARAMS,
};

/// What a value reference means to the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    /// Input `i` of u = [zr1..zr4, F1..F4].
    Input(usize),
    /// Output `j` of the linear plant's y (see vehicle-model's output table).
    Output(usize),
    /// `sensor.a{i+1}`: body acceleration at wheel i sampled at the end of the last step.
    Sensor(usize),
    Real(Param),
    Occupied(usize),
    /// Integration method (enumeration `IntegrationMethod`).
    Method,
    /// Internal step of the rk4 method [s].
    Rk4Step,
    /// Suspension stroke limit: 0 compression (bump stop), 1 extension (rebound stop) [m].
    StrokeLimit(usize),
    /// Static tyre deflection of wheel i [m] (calculated parameter).
    StaticTyreDeflection(usize),
    /// Stroke state of wheel i at the end of the last step: -1, 0, +1 (Integer output).
    StrokeStop(usize),
    /// Tyre lift-off of wheel i at the end of the last step (Boolean output).
    Liftoff(usize),
    /// Continuous state `k` of the full-occupancy state vector ([`STATE_NAMES`]).
    State(usize),
    /// The derivative of state `k`.
    Derivative(usize),
    /// Model Exchange: period of the time events at which `sensor.a*` are sampled [s].
    SensorSamplePeriod,
}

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
            for (_, _, _, f) in PASSENGER_FIELDS.iter() {
                if let Some(x) = param_mut(&mut p, Param::Passenger(k, *f)) {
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

fn build_spec() -> ModelSpec<Binding> {
    let defaults = PlantParams::default();
    // The structural direct feedthrough comes from the model itself; with the default
    // parameters the plant is always buildable.
    let lin = defaults.build().ok();
    let mut vars: Vec<Variable<Binding>> = Vec::new();
    let wheel = ["front-left", "front-right", "rear-left", "rear-right"];
    for (i, w) in wheel.iter().enumerate() {
        vars.push(Variable::real_input(
            &format!("zr{}", i + 1),
            "m",
            0.0,
            &format!("Road displacement under wheel {} ({w})", i + 1),
            Binding::Input(i),
        ));
    }
    for (i, w) in wheel.iter().enumerate() {
        vars.push(Variable::real_input(
            &format!("F{}", i + 1),
            "N",
            0.0,
            &format!("Actuator force at wheel {} ({w}), between body and wheel, positive pushing them apart", i + 1),
            Binding::Input(N_INPUTS / 2 + i),
        ));
    }
    // Inputs occupy value references 0..8 in the order of u. An output depends on the
    // inputs of its direct feedthrough here, and on the states of its row of C once the
    // states have their value references (below).
    if let Some(lin) = &lin {
        for (j, name) in lin.output_names.iter().enumerate() {
            let deps: Vec<u32> = lin.direct_feedthrough[j]
                .iter()
                .map(|&i| i as u32)
                .collect();
            vars.push(Variable::real_output(
                name,
                output_unit(name),
                &output_description(name),
                deps,
                Binding::Output(j),
            ));
        }
    }
    for i in 0..4 {
        let mut v = Variable::real_output(
            &format!("sensor.a{}", i + 1),
            "m/s2",
            &format!(
                "Sampled measurement for a digital controller: a{} at the end of the last step (co-simulation) or at the last sampling event (Model Exchange, every sensor_sample_period), with the force held over it (no direct feedthrough)",
                i + 1
            ),
            vec![],
            Binding::Sensor(i),
        );
        // it changes only at communication points and sampling events
        v.variability = Variability::Discrete;
        vars.push(v);
    }
    let mut p = defaults;
    for (i, (name, unit, desc, _)) in VEHICLE_PARAMS.iter().enumerate() {
        // every binding of the table is in range (checked by the test below)
        let Some(start) = param_mut(&mut p, Param::Vehicle(i)).map(|x| *x) else {
            continue;
        };
        vars.push(Variable::real_parameter(
            name,
            unit,
            start,
            desc,
            Binding::Real(Param::Vehicle(i)),
        ));
    }
    let seat_names = ["front-left", "front-right", "rear-left", "rear-right"];
    for (k, seat_name) in seat_names.iter().enumerate() {
        let n = k + 1;
        for (a, axis) in ["px", "py", "pz"].iter().enumerate() {
            // every binding of the table is in range (checked by the test below)
            let Some(start) = param_mut(&mut p, Param::SeatPos(k, a)).map(|x| *x) else {
                continue;
            };
            let what = [
                "longitudinal (forward)",
                "lateral (to the left)",
                "vertical (up)",
            ][a];
            vars.push(Variable::real_parameter(
                &format!("seat{n}.{axis}"),
                "m",
                start,
                &format!(
                    "Seat {n} ({}) {what} position relative to the CoG",
                    seat_names[k]
                ),
                Binding::Real(Param::SeatPos(k, a)),
            ));
        }
        vars.push(Variable {
            name: format!("seat{n}.occupied"),
            description: format!("A passenger sits in seat {n} ({seat_name})"),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Boolean {
                start: Some(p.seats[k].occupied),
            },
            dependencies: None,
            derivative_of: None,
            binding: Binding::Occupied(k),
        });
    }
    for k in 0..4 {
        let n = k + 1;
        for (suffix, unit, desc, f) in PASSENGER_FIELDS.iter() {
            // every binding of the table is in range (checked by the test below)
            let Some(start) = param_mut(&mut p, Param::Passenger(k, *f)).map(|x| *x) else {
                continue;
            };
            vars.push(Variable::real_parameter(
                &format!("passenger{n}.{suffix}"),
                unit,
                start,
                &format!("{desc} of passenger {n} (Table 2)"),
                Binding::Real(Param::Passenger(k, *f)),
            ));
        }
    }
    vars.push(Variable {
        name: "method".into(),
        description: "Integration over a communication step: exact (zero-order-hold discretization, default) or rk4".into(),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Enumeration { type_name: "IntegrationMethod".into(), start: Some(METHOD_EXACT) },
        dependencies: None,
        derivative_of: None,
        binding: Binding::Method,
    });
    vars.push(Variable::real_parameter(
        "rk4_step",
        "s",
        1e-3,
        "Internal step of the rk4 method (sub-steps any communication step)",
        Binding::Rk4Step,
    ));
    // The range of validity of the linear model (MODEL.md, *Limits of the linear model*):
    // appended after every other variable so that the value references above stay as they are.
    let stroke_desc = [
        "Suspension compression (bump) travel from the static position: the stroke zs_i below -stroke_limit_compression puts wheel i on its bump stop (wheeli.stroke_stop = -1, a logged warning). 0 disables the check. Default 0.08 m: a typical passenger-car value, not from the paper",
        "Suspension extension (rebound) travel from the static position: the stroke zs_i above stroke_limit_extension puts wheel i on its rebound stop (wheeli.stroke_stop = +1, a logged warning). 0 disables the check. Default 0.08 m: a typical passenger-car value, not from the paper",
    ];
    for (k, name) in STROKE_LIMIT_NAMES.iter().enumerate() {
        let mut v = Variable::real_parameter(
            name,
            "m",
            DEFAULT_STROKE_LIMITS[k],
            stroke_desc[k],
            Binding::StrokeLimit(k),
        );
        v.variability = Variability::Tunable;
        if let Kind::Real { min, .. } = &mut v.kind {
            *min = Some(0.0);
        }
        vars.push(v);
    }
    for (i, w) in wheel.iter().enumerate() {
        let n = i + 1;
        vars.push(Variable {
            name: format!("wheel{n}.static_tyre_deflection"),
            description: format!(
                "Static tyre deflection of wheel {n} ({w}): static wheel load (Mb g split by Lf, Lr, plus Mt g) / Kt. The tyre lifts off where zt{n} < -wheel{n}.static_tyre_deflection"
            ),
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Calculated),
            kind: Kind::Real {
                unit: Some("m".into()),
                start: None,
                min: None,
                max: None,
                nominal: None,
            },
            dependencies: None,
            derivative_of: None,
            binding: Binding::StaticTyreDeflection(i),
        });
    }
    for (i, w) in wheel.iter().enumerate() {
        let n = i + 1;
        vars.push(Variable {
            name: format!("wheel{n}.stroke_stop"),
            description: format!(
                "Wheel {n} ({w}) at the end of the last step: -1 beyond the compression limit, +1 beyond the extension limit, 0 within (the linear model does not model the stops)"
            ),
            causality: Causality::Output,
            variability: Variability::Discrete,
            initial: Some(Initial::Calculated),
            kind: Kind::Integer {
                start: None,
                min: Some(-1),
                max: Some(1),
            },
            dependencies: Some(vec![]),
            derivative_of: None,
            binding: Binding::StrokeStop(i),
        });
    }
    for (i, w) in wheel.iter().enumerate() {
        let n = i + 1;
        vars.push(Variable {
            name: format!("wheel{n}.liftoff"),
            description: format!(
                "Tyre of wheel {n} ({w}) lifted off at the end of the last step: zt{n} < -wheel{n}.static_tyre_deflection (the linear tyre would pull the wheel down)"
            ),
            causality: Causality::Output,
            variability: Variability::Discrete,
            initial: Some(Initial::Calculated),
            kind: Kind::Boolean { start: None },
            dependencies: Some(vec![]),
            derivative_of: None,
            binding: Binding::Liftoff(i),
        });
    }
    {
        let mut v = Variable::real_parameter(
            "sensor_sample_period",
            "s",
            DEFAULT_SENSOR_SAMPLE_PERIOD,
            "Model Exchange only: period of the time events at which sensor.a* take the value a* had at fmi2EnterEventMode (the left limit, force held); 0: no events, sensor.a* keep their value at initialization. Co-simulation samples at every communication point and ignores it",
            Binding::SensorSamplePeriod,
        );
        if let Kind::Real { min, .. } = &mut v.kind {
            *min = Some(0.0);
        }
        vars.push(v);
    }
    // The continuous states and their derivatives (Model Exchange's state vector; readable,
    // and their start values settable, in co-simulation too), after every other variable.
    let pat = pattern();
    let first_state = vars.len() as u32;
    for v in vars.iter_mut() {
        if let (Binding::Output(j), Some(deps)) = (v.binding, v.dependencies.as_mut()) {
            if let Some(row) = pat.c.get(j) {
                deps.extend(row.iter().map(|&k| first_state + k as u32));
            }
        }
    }
    let names = state_names();
    for (k, name) in names.iter().enumerate() {
        let (unit, _, nominal) = state_units(name);
        let seat = if k < N_VEHICLE_STATES {
            String::new()
        } else {
            format!(
                "; 0 while seat {} is unoccupied",
                (k - N_VEHICLE_STATES) / N_PASSENGER_STATES + 1
            )
        };
        vars.push(Variable::real_state(
            &format!("state.{name}"),
            unit,
            nominal,
            &format!("Continuous state {name} (deviation from the static equilibrium){seat}"),
            Binding::State(k),
        ));
    }
    for (k, name) in names.iter().enumerate() {
        let (_, unit, _) = state_units(name);
        let mut deps: Vec<u32> = pat
            .b
            .get(k)
            .map(|r| r.iter().map(|&i| i as u32).collect())
            .unwrap_or_default();
        if let Some(row) = pat.a.get(k) {
            deps.extend(row.iter().map(|&j| first_state + j as u32));
        }
        vars.push(Variable::real_derivative(
            &format!("der(state.{name})"),
            unit,
            &format!("Time derivative of state.{name}"),
            first_state + k as u32,
            deps,
            Binding::Derivative(k),
        ));
    }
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
        vars,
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
            if let Binding::Real(p) = v.binding {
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
