//! The names of the plant's scalar parameters, as the plant FMU (`VehiclePassenger`) declares
//! them: the vehicle's (`Mb`, `Kf`, ...), the seat positions (`seat2.py`) and the passengers'
//! (`passenger1.kp3`), with units and descriptions, and the field of [`PlantParams`] each one
//! is. The FMU's variable table and the analytic loop statistics of design studies
//! (`fmu-controller`'s `loop-statistics`) both read them here.

use crate::PlantParams;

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

/// The f64 a parameter binding refers to; `None` for an index out of range (a vehicle
/// parameter beyond [`VEHICLE_PARAMS`], a seat beyond 4, an axis beyond 3, a passenger
/// spring, damper or lever beyond 6): every index is checked, none is clamped.
pub fn param_mut(p: &mut PlantParams, which: Param) -> Option<&mut f64> {
    match which {
        Param::Vehicle(i) => VEHICLE_PARAMS.get(i).map(|v| (v.3)(p)),
        Param::SeatPos(k, a) => {
            let s = p.seats.get_mut(k)?;
            match a {
                0 => Some(&mut s.px),
                1 => Some(&mut s.py),
                2 => Some(&mut s.pz),
                _ => None,
            }
        }
        Param::Passenger(k, f) => {
            let q = &mut p.seats.get_mut(k)?.passenger;
            match f {
                PassengerField::Mb => Some(&mut q.mb),
                PassengerField::Mh => Some(&mut q.mh),
                PassengerField::Kp(i) => q.kp.get_mut(i),
                PassengerField::Cp(i) => q.cp.get_mut(i),
                PassengerField::R(i) => q.r.get_mut(i),
                PassengerField::Ihr => Some(&mut q.ihr),
                PassengerField::Ihp => Some(&mut q.ihp),
            }
        }
    }
}

/// The seat-position axes in their order (`seatN.px`, `.py`, `.pz`).
pub const SEAT_AXES: [&str; 3] = ["px", "py", "pz"];

impl Param {
    /// The parameter named `name` as the plant FMU names it (`Mb`, `seat2.py`,
    /// `passenger1.kp3`), `None` for any other name.
    pub fn parse(name: &str) -> Option<Param> {
        if let Some(i) = VEHICLE_PARAMS.iter().position(|v| v.0 == name) {
            return Some(Param::Vehicle(i));
        }
        let (head, field) = name.split_once('.')?;
        let seat = |prefix: &str| -> Option<usize> {
            let k: usize = head.strip_prefix(prefix)?.parse().ok()?;
            (1..=4).contains(&k).then(|| k - 1)
        };
        if let Some(k) = seat("seat") {
            let a = SEAT_AXES.iter().position(|x| *x == field)?;
            return Some(Param::SeatPos(k, a));
        }
        let k = seat("passenger")?;
        let f = PASSENGER_FIELDS.iter().find(|p| p.0 == field)?;
        Some(Param::Passenger(k, f.3))
    }

    /// The name of the parameter (the inverse of [`Param::parse`]).
    pub fn name(self) -> String {
        match self {
            Param::Vehicle(i) => VEHICLE_PARAMS
                .get(i)
                .map_or_else(|| format!("vehicle{i}"), |v| v.0.to_string()),
            Param::SeatPos(k, a) => {
                format!("seat{}.{}", k + 1, SEAT_AXES.get(a).copied().unwrap_or("?"))
            }
            Param::Passenger(k, f) => {
                let suffix = PASSENGER_FIELDS
                    .iter()
                    .find(|p| p.3 == f)
                    .map_or("?", |p| p.0);
                format!("passenger{}.{suffix}", k + 1)
            }
        }
    }
}

impl PlantParams {
    /// The value of the parameter named `name` (as the plant FMU names it) for writing;
    /// `None` for an unknown name.
    pub fn by_name_mut(&mut self, name: &str) -> Option<&mut f64> {
        Param::parse(name).and_then(|p| param_mut(self, p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_to_its_parameter() {
        let mut all: Vec<Param> = (0..VEHICLE_PARAMS.len()).map(Param::Vehicle).collect();
        for k in 0..4 {
            all.extend((0..3).map(|a| Param::SeatPos(k, a)));
            all.extend(PASSENGER_FIELDS.iter().map(|f| Param::Passenger(k, f.3)));
        }
        assert_eq!(all.len(), 16 + 4 * (3 + 22));
        let mut q = PlantParams::default();
        for p in &all {
            assert!(param_mut(&mut q, *p).is_some(), "{p:?}");
        }
        // out of range is None, not a clamp to the last parameter nor a panic
        for p in [
            Param::Vehicle(16),
            Param::SeatPos(4, 0),
            Param::SeatPos(0, 3),
            Param::Passenger(4, PassengerField::Mb),
            Param::Passenger(0, PassengerField::Kp(6)),
            Param::Passenger(0, PassengerField::R(99)),
        ] {
            assert!(param_mut(&mut q, p).is_none(), "{p:?}");
        }
        for p in all {
            assert_eq!(Param::parse(&p.name()), Some(p), "{}", p.name());
        }
        for bad in [
            "mb",
            "passenger5.kp3",
            "passenger0.kp3",
            "passenger1.kp7",
            "seat1.px2",
            "seat1",
            "",
        ] {
            assert_eq!(Param::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn by_name_writes_the_field() {
        let mut p = PlantParams::default();
        *p.by_name_mut("passenger2.kp3").unwrap() = 1.5e5;
        *p.by_name_mut("Mb").unwrap() = 2000.0;
        *p.by_name_mut("seat3.py").unwrap() = -0.4;
        assert_eq!(p.seats[1].passenger.kp[2], 1.5e5);
        assert_eq!(p.vehicle.mb, 2000.0);
        assert_eq!(p.seats[2].py, -0.4);
        assert!(p.by_name_mut("passenger1.mass").is_none());
    }
}
