//! The names of the plant's scalar parameters, as the plant FMU (`VehiclePassenger`) declares
//! them: the vehicle's (`Mb`, `Kf`, ...), the seat positions (`seat2.py`) and the passengers'
//! (`passenger1.kp3`), with units and descriptions, and the field of [`PlantParams`] each one
//! is. The tables are the `#[derive(Parameters)]` constants of the parameter structs
//! ([`VehicleParams`], [`Seat`], [`PassengerParams`]), declared on their fields. The FMU's
//! variable table and the analytic loop statistics of design studies (`fmu-controller`'s
//! `loop-statistics`) both read them here.

use crate::{PassengerParams, PlantParams, Seat, VehicleParams};

/// A scalar parameter of [`PlantParams`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// Vehicle parameter by position in [`VEHICLE_PARAMS`].
    Vehicle(usize),
    /// Seat `k` (0-based) position by position in [`SEAT_PARAMS`]: 0 px, 1 py, 2 pz.
    SeatPos(usize, usize),
    /// Passenger of seat `k` (0-based): the field by position in [`PASSENGER_PARAMS`].
    Passenger(usize, usize),
}

/// A real parameter of a `T` as `#[derive(Parameters)]` declares it: (name, unit,
/// description, accessor).
pub type Field<T> = (
    &'static str,
    &'static str,
    &'static str,
    fn(&mut T) -> &mut f64,
);

/// The vehicle's parameters (`Mb`, `Kf`, ...), in the order of the FMU's value references.
pub const VEHICLE_PARAMS: &[Field<VehicleParams>] = &VehicleParams::PARAMETERS;

/// A seat's positions (`px`, `py`, `pz`; the FMU's `seatN.px`), in that order.
pub const SEAT_PARAMS: &[Field<Seat>] = &Seat::PARAMETERS;

/// A passenger's parameters (`mb`, ..., `kp1`, ...; the FMU's `passengerN.kp1`), in order.
pub const PASSENGER_PARAMS: &[Field<PassengerParams>] = &PassengerParams::PARAMETERS;

/// The f64 a parameter binding refers to; `None` for an index out of range (a vehicle
/// parameter beyond [`VEHICLE_PARAMS`], a seat beyond 4, an axis beyond 3, a passenger field
/// beyond [`PASSENGER_PARAMS`]): every index is checked, none is clamped.
pub fn param_mut(p: &mut PlantParams, which: Param) -> Option<&mut f64> {
    match which {
        Param::Vehicle(i) => VEHICLE_PARAMS.get(i).map(|f| (f.3)(&mut p.vehicle)),
        Param::SeatPos(k, a) => {
            let s = p.seats.get_mut(k)?;
            SEAT_PARAMS.get(a).map(|f| (f.3)(s))
        }
        Param::Passenger(k, i) => {
            let q = &mut p.seats.get_mut(k)?.passenger;
            PASSENGER_PARAMS.get(i).map(|f| (f.3)(q))
        }
    }
}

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
            let a = SEAT_PARAMS.iter().position(|x| x.0 == field)?;
            return Some(Param::SeatPos(k, a));
        }
        let k = seat("passenger")?;
        let i = PASSENGER_PARAMS.iter().position(|p| p.0 == field)?;
        Some(Param::Passenger(k, i))
    }

    /// The name of the parameter (the inverse of [`Param::parse`]).
    pub fn name(self) -> String {
        match self {
            Param::Vehicle(i) => VEHICLE_PARAMS
                .get(i)
                .map_or_else(|| format!("vehicle{i}"), |v| v.0.to_string()),
            Param::SeatPos(k, a) => {
                format!("seat{}.{}", k + 1, SEAT_PARAMS.get(a).map_or("?", |f| f.0))
            }
            Param::Passenger(k, i) => {
                let suffix = PASSENGER_PARAMS.get(i).map_or("?", |p| p.0);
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
            all.extend((0..PASSENGER_PARAMS.len()).map(|i| Param::Passenger(k, i)));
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
            Param::Passenger(4, 0),
            Param::Passenger(0, 22),
            Param::Passenger(0, 99),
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

    /// The FMU's value references follow these tables: their order is fixed.
    #[test]
    fn the_tables_keep_their_order() {
        let names = |t: &[&str]| t.join(" ");
        let v: Vec<&str> = VEHICLE_PARAMS.iter().map(|f| f.0).collect();
        assert_eq!(names(&v), "Mb Ir Ip Mt Kf Kr Kt Cf Cr Lf Lr Tf Tr Hr Hp g");
        let s: Vec<&str> = SEAT_PARAMS.iter().map(|f| f.0).collect();
        assert_eq!(names(&s), "px py pz");
        let p: Vec<&str> = PASSENGER_PARAMS.iter().map(|f| f.0).collect();
        assert_eq!(
            names(&p),
            "mb mh kp1 kp2 kp3 kp4 kp5 kp6 cp1 cp2 cp3 cp4 cp5 cp6 r1 r2 r3 r4 r5 r6 Ihr Ihp"
        );
        // each accessor is its own field: writing through one changes only that field
        let base = PlantParams::default();
        for (i, f) in PASSENGER_PARAMS.iter().enumerate() {
            let mut q = base;
            *(f.3)(&mut q.seats[0].passenger) = -1.0;
            let changed = (0..PASSENGER_PARAMS.len())
                .filter(|&j| {
                    param_mut(&mut q, Param::Passenger(0, j)).map(|x| *x)
                        != param_mut(&mut base.clone(), Param::Passenger(0, j)).map(|x| *x)
                })
                .collect::<Vec<_>>();
            assert_eq!(changed, [i], "{}", f.0);
        }
        assert_eq!(PASSENGER_PARAMS[3].1, "N.m/rad"); // kp2
        assert_eq!(PASSENGER_PARAMS[9].2, "Head pitch damper"); // cp2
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
