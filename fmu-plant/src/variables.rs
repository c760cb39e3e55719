//! The variable table of `VehiclePassenger`: the one source of truth for its
//! modelDescription.xml, its value-reference dispatch, units and ModelStructure.

use fmi_cs::spec::{Causality, Initial, Kind, Variability};
use fmi_cs::{Capabilities, DefaultExperiment, Described, EnumType, ModelSpec, UnitDef, Variable};
use std::sync::OnceLock;
use vehicle_model::{PlantParams, N_INPUTS};

/// A scalar parameter of [`PlantParams`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// Vehicle parameter by position in [`VEHICLE_PARAMS`].
    Vehicle(usize),
    /// Seat `k` (0-based) position: 0 px, 1 py, 2 pz.
    SeatPos(usize, usize),
    /// Passenger of seat `k`: a field of [`PASSENGER_FIELDS`].
    Passenger(usize, PassengerField),
}

/// The scalar fields of a passenger.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PassengerField {
    Mb,
    Mh,
    Kp(usize),
    Cp(usize),
    R(usize),
    Ihr,
    Ihp,
}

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
}

/// Names of the stroke-limit parameters, in the order of [`Binding::StrokeLimit`].
pub const STROKE_LIMIT_NAMES: [&str; 2] = ["stroke_limit_compression", "stroke_limit_extension"];

/// Default stroke limits [m] (compression, extension): a typical passenger-car value (about
/// 0.16 m total wheel travel split evenly between bump and rebound); the paper gives none.
pub const DEFAULT_STROKE_LIMITS: [f64; 2] = [0.08, 0.08];

/// Wheel names in wheel order.
pub const WHEEL_NAMES: [&str; 4] = ["front-left", "front-right", "rear-left", "rear-right"];

/// Vehicle parameters: (name, unit, description, accessor).
pub type VehicleField = (
    &'static str,
    &'static str,
    &'static str,
    fn(&mut PlantParams) -> &mut f64,
);

pub const VEHICLE_PARAMS: [VehicleField; 16] = [
    ("Mb", "kg", "Sprung (body) mass (Table 1)", |p| {
        &mut p.vehicle.mb
    }),
    ("Ir", "kg.m2", "Body roll inertia (Table 1)", |p| {
        &mut p.vehicle.ir
    }),
    ("Ip", "kg.m2", "Body pitch inertia (Table 1)", |p| {
        &mut p.vehicle.ip
    }),
    ("Mt", "kg", "Unsprung mass of each wheel (Table 1)", |p| {
        &mut p.vehicle.mt
    }),
    ("Kf", "N/m", "Front suspension spring (Table 1)", |p| {
        &mut p.vehicle.kf
    }),
    ("Kr", "N/m", "Rear suspension spring (Table 1)", |p| {
        &mut p.vehicle.kr
    }),
    ("Kt", "N/m", "Tire stiffness (Table 1)", |p| {
        &mut p.vehicle.kt
    }),
    (
        "Cf",
        "N.s/m",
        "Front passive damper (not in the paper; see MODEL.md)",
        |p| &mut p.vehicle.cf,
    ),
    (
        "Cr",
        "N.s/m",
        "Rear passive damper (not in the paper; see MODEL.md)",
        |p| &mut p.vehicle.cr,
    ),
    ("Lf", "m", "Distance CoG to front axle (Table 1)", |p| {
        &mut p.vehicle.lf
    }),
    ("Lr", "m", "Distance CoG to rear axle (Table 1)", |p| {
        &mut p.vehicle.lr
    }),
    ("Tf", "m", "Front track (Table 1)", |p| &mut p.vehicle.tf),
    ("Tr", "m", "Rear track (Table 1)", |p| &mut p.vehicle.tr),
    ("Hr", "m", "Roll centre to CoG distance (Table 1)", |p| {
        &mut p.vehicle.hr
    }),
    ("Hp", "m", "Pitch centre to CoG distance (Table 1)", |p| {
        &mut p.vehicle.hp
    }),
    ("g", "m/s2", "Gravitational acceleration (eqs 2, 3)", |p| {
        &mut p.vehicle.g
    }),
];

/// Passenger fields: (suffix, unit, description, field).
pub const PASSENGER_FIELDS: [(&str, &str, &str, PassengerField); 22] = [
    ("mb", "kg", "Trunk (body) mass", PassengerField::Mb),
    ("mh", "kg", "Head mass", PassengerField::Mh),
    (
        "kp1",
        "N/m",
        "Trunk-head vertical spring",
        PassengerField::Kp(0),
    ),
    ("kp2", "N.m/rad", "Head pitch spring", PassengerField::Kp(1)),
    (
        "kp3",
        "N/m",
        "Seat-trunk vertical spring",
        PassengerField::Kp(2),
    ),
    (
        "kp4",
        "N/m",
        "Seat-trunk longitudinal spring (each of two)",
        PassengerField::Kp(3),
    ),
    (
        "kp5",
        "N/m",
        "Seat-trunk lateral spring (each of two)",
        PassengerField::Kp(4),
    ),
    ("kp6", "N.m/rad", "Head roll spring", PassengerField::Kp(5)),
    (
        "cp1",
        "N.s/m",
        "Trunk-head vertical damper",
        PassengerField::Cp(0),
    ),
    (
        "cp2",
        "N.m.s/rad",
        "Head pitch damper",
        PassengerField::Cp(1),
    ),
    (
        "cp3",
        "N.s/m",
        "Seat-trunk vertical damper",
        PassengerField::Cp(2),
    ),
    (
        "cp4",
        "N.s/m",
        "Seat-trunk longitudinal damper (each of two)",
        PassengerField::Cp(3),
    ),
    (
        "cp5",
        "N.s/m",
        "Seat-trunk lateral damper (each of two)",
        PassengerField::Cp(4),
    ),
    (
        "cp6",
        "N.m.s/rad",
        "Head roll damper",
        PassengerField::Cp(5),
    ),
    ("r1", "m", "Lever arm r1 (head roll)", PassengerField::R(0)),
    ("r2", "m", "Lever arm r2 (head pitch)", PassengerField::R(1)),
    ("r3", "m", "Lever arm r3", PassengerField::R(2)),
    ("r4", "m", "Lever arm r4", PassengerField::R(3)),
    ("r5", "m", "Lever arm r5", PassengerField::R(4)),
    (
        "r6",
        "m",
        "Lever arm r6 (not used by eqs 7-12)",
        PassengerField::R(5),
    ),
    ("Ihr", "kg.m2", "Head roll inertia", PassengerField::Ihr),
    ("Ihp", "kg.m2", "Head pitch inertia", PassengerField::Ihp),
];

/// The f64 a parameter binding refers to.
pub fn param_mut(p: &mut PlantParams, which: Param) -> &mut f64 {
    match which {
        Param::Vehicle(i) => (VEHICLE_PARAMS[i.min(VEHICLE_PARAMS.len() - 1)].3)(p),
        Param::SeatPos(k, 0) => &mut p.seats[k].px,
        Param::SeatPos(k, 1) => &mut p.seats[k].py,
        Param::SeatPos(k, _) => &mut p.seats[k].pz,
        Param::Passenger(k, f) => {
            let q = &mut p.seats[k].passenger;
            match f {
                PassengerField::Mb => &mut q.mb,
                PassengerField::Mh => &mut q.mh,
                PassengerField::Kp(i) => &mut q.kp[i],
                PassengerField::Cp(i) => &mut q.cp[i],
                PassengerField::R(i) => &mut q.r[i],
                PassengerField::Ihr => &mut q.ihr,
                PassengerField::Ihp => &mut q.ihp,
            }
        }
    }
}

/// Integration methods of the `method` parameter (enumeration items 1, 2).
pub const METHOD_EXACT: i32 = 1;
pub const METHOD_RK4: i32 = 2;

const UNITS: [(&str, [i32; 8]); 13] = [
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
    // Inputs occupy value references 0..8 in the order of u.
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
        vars.push(Variable::real_output(
            &format!("sensor.a{}", i + 1),
            "m/s2",
            &format!(
                "Sampled measurement for a digital controller: a{} at the end of the last step, with the force held over it (no direct feedthrough)",
                i + 1
            ),
            vec![],
            Binding::Sensor(i),
        ));
    }
    let mut p = defaults;
    for (i, (name, unit, desc, _)) in VEHICLE_PARAMS.iter().enumerate() {
        let start = *param_mut(&mut p, Param::Vehicle(i));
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
            let start = *param_mut(&mut p, Param::SeatPos(k, a));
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
            binding: Binding::Occupied(k),
        });
    }
    for k in 0..4 {
        let n = k + 1;
        for (suffix, unit, desc, f) in PASSENGER_FIELDS.iter() {
            let start = *param_mut(&mut p, Param::Passenger(k, *f));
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
            },
            dependencies: None,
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
            binding: Binding::Liftoff(i),
        });
    }
    ModelSpec::new(
        "VehiclePassenger",
        "VehiclePassenger",
        "Linear 7-DOF full vehicle with active suspension and 6-DOF seated passengers (Suzuki & Takahashi, Robust Active Suspension Control for Vibration Reduction of Passenger's Body)",
        env!("CARGO_PKG_VERSION"),
        Capabilities {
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
