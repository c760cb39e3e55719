//! Parameters of the vehicle–passenger plant (paper Tables 1, 2 and 4, corrected as MODEL.md says).

use crate::error::ModelError;
use fmi_derive::Parameters;

/// Vehicle parameters (paper Table 1 plus the passive dampers `Cf`, `Cr` and `g`).
///
/// FMU-style names in brackets are the names used in validation errors.
///
/// The fields are in the order of the FMU's parameters (`#[param]`: their FMU names, units
/// and descriptions, [`VehicleParams::PARAMETERS`]).
#[derive(Debug, Clone, Copy, PartialEq, Parameters)]
pub struct VehicleParams {
    /// Sprung (body) mass [kg] (`Mb`).
    #[param(name = "Mb", unit = "kg", description = "Sprung (body) mass (Table 1)")]
    pub mb: f64,
    /// Body roll inertia [kg m²] (`Ir`).
    #[param(
        name = "Ir",
        unit = "kg.m2",
        description = "Body roll inertia (Table 1)"
    )]
    pub ir: f64,
    /// Body pitch inertia [kg m²] (`Ip`).
    #[param(
        name = "Ip",
        unit = "kg.m2",
        description = "Body pitch inertia (Table 1)"
    )]
    pub ip: f64,
    /// Unsprung mass of each wheel [kg] (`Mt`).
    #[param(
        name = "Mt",
        unit = "kg",
        description = "Unsprung mass of each wheel (Table 1)"
    )]
    pub mt: f64,
    /// Front suspension spring [N/m] (`Kf`).
    #[param(
        name = "Kf",
        unit = "N/m",
        description = "Front suspension spring (Table 1)"
    )]
    pub kf: f64,
    /// Rear suspension spring [N/m] (`Kr`).
    #[param(
        name = "Kr",
        unit = "N/m",
        description = "Rear suspension spring (Table 1)"
    )]
    pub kr: f64,
    /// Tire stiffness [N/m] (`Kt`).
    #[param(name = "Kt", unit = "N/m", description = "Tire stiffness (Table 1)")]
    pub kt: f64,
    /// Front passive damper [N s/m] (`Cf`); not in the paper, default 2000 (MODEL.md).
    #[param(
        name = "Cf",
        unit = "N.s/m",
        description = "Front passive damper (not in the paper; see MODEL.md)"
    )]
    pub cf: f64,
    /// Rear passive damper [N s/m] (`Cr`); not in the paper, default 2000 (MODEL.md).
    #[param(
        name = "Cr",
        unit = "N.s/m",
        description = "Rear passive damper (not in the paper; see MODEL.md)"
    )]
    pub cr: f64,
    /// Distance CoG – front axle [m] (`Lf`).
    #[param(
        name = "Lf",
        unit = "m",
        description = "Distance CoG to front axle (Table 1)"
    )]
    pub lf: f64,
    /// Distance CoG – rear axle [m] (`Lr`).
    #[param(
        name = "Lr",
        unit = "m",
        description = "Distance CoG to rear axle (Table 1)"
    )]
    pub lr: f64,
    /// Front track [m] (`Tf`).
    #[param(name = "Tf", unit = "m", description = "Front track (Table 1)")]
    pub tf: f64,
    /// Rear track [m] (`Tr`).
    #[param(name = "Tr", unit = "m", description = "Rear track (Table 1)")]
    pub tr: f64,
    /// Roll centre – CoG distance [m] (`Hr`).
    #[param(
        name = "Hr",
        unit = "m",
        description = "Roll centre to CoG distance (Table 1)"
    )]
    pub hr: f64,
    /// Pitch centre – CoG distance [m] (`Hp`).
    #[param(
        name = "Hp",
        unit = "m",
        description = "Pitch centre to CoG distance (Table 1)"
    )]
    pub hp: f64,
    /// Gravitational acceleration [m/s²] (`g`); only enters the roll/pitch terms of eqs (2), (3).
    #[param(
        name = "g",
        unit = "m/s2",
        description = "Gravitational acceleration (eqs 2, 3)"
    )]
    pub g: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        VehicleParams {
            mb: 1900.0,
            mt: 50.0,
            ir: 600.0,
            ip: 3000.0,
            kf: 33.0e3,
            kr: 31.0e3,
            kt: 260.0e3,
            cf: 2000.0,
            cr: 2000.0,
            lf: 1.34,
            lr: 1.46,
            tf: 1.53,
            tr: 1.50,
            hr: 0.45,
            hp: 0.53,
            g: 9.81,
        }
    }
}

/// Parameters of one seated passenger (paper Table 2, §2.2, corrected as MODEL.md says).
///
/// Index `i` of `kp`, `cp`, `r` is the paper's `k_p(i+1)`, `c_p(i+1)`, `r_(i+1)`.
/// Units: `kp[1]`, `kp[5]` in N m/rad, the others in N/m; `cp[1]`, `cp[5]` in N m s/rad,
/// the others in N s/m; `r` in m. `r[5]` (r6) appears in Table 2 but in none of the
/// equations (7)–(13); it is kept (and validated) for completeness.
///
/// `#[param]`: the FMU's names (`passengerN.` + name), units and descriptions of the fields,
/// [`PassengerParams::PARAMETERS`].
#[derive(Debug, Clone, Copy, PartialEq, Parameters)]
pub struct PassengerParams {
    /// Trunk ("body") mass [kg] (`passengerN.mb`).
    #[param(unit = "kg", description = "Trunk (body) mass")]
    pub mb: f64,
    /// Head mass [kg] (`passengerN.mh`).
    #[param(unit = "kg", description = "Head mass")]
    pub mh: f64,
    /// Springs kp1..kp6 (`passengerN.kp1` ..).
    #[param(
        name = "kp{n}",
        units = ["N/m", "N.m/rad", "N/m", "N/m", "N/m", "N.m/rad"],
        descriptions = [
            "Trunk-head vertical spring",
            "Head pitch spring",
            "Seat-trunk vertical spring",
            "Seat-trunk longitudinal spring (each of two)",
            "Seat-trunk lateral spring (each of two)",
            "Head roll spring",
        ]
    )]
    pub kp: [f64; 6],
    /// Dampers cp1..cp6 (`passengerN.cp1` ..).
    #[param(
        name = "cp{n}",
        units = ["N.s/m", "N.m.s/rad", "N.s/m", "N.s/m", "N.s/m", "N.m.s/rad"],
        descriptions = [
            "Trunk-head vertical damper",
            "Head pitch damper",
            "Seat-trunk vertical damper",
            "Seat-trunk longitudinal damper (each of two)",
            "Seat-trunk lateral damper (each of two)",
            "Head roll damper",
        ]
    )]
    pub cp: [f64; 6],
    /// Lever arms r1..r6 [m] (`passengerN.r1` ..).
    #[param(
        name = "r{n}",
        unit = "m",
        descriptions = [
            "Lever arm r1 (head roll)",
            "Lever arm r2 (head pitch)",
            "Lever arm r3",
            "Lever arm r4",
            "Lever arm r5",
            "Lever arm r6 (not used by eqs 7-12)",
        ]
    )]
    pub r: [f64; 6],
    /// Head roll inertia [kg m²] (`passengerN.Ihr`).
    #[param(name = "Ihr", unit = "kg.m2", description = "Head roll inertia")]
    pub ihr: f64,
    /// Head pitch inertia [kg m²] (`passengerN.Ihp`).
    #[param(name = "Ihp", unit = "kg.m2", description = "Head pitch inertia")]
    pub ihp: f64,
}

impl Default for PassengerParams {
    fn default() -> Self {
        PassengerParams {
            mb: 45.0,
            mh: 7.5,
            kp: [40000.0, 15.0, 96000.0, 22500.0, 2000.0, 20.0],
            cp: [2000.0, 0.9, 1120.0, 600.0, 400.0, 1.2],
            r: [0.1, 0.1, 0.05, 0.2, 0.3, 0.3],
            ihr: 8.3e-2,
            ihp: 5.5e-2,
        }
    }
}

/// Passenger presets of the paper's Table 4 (corrected as MODEL.md says: the paper's
/// `960000` is a typo for Table 2's `96000`, and the subjects scale accordingly).
/// Only `kp3` / `cp3` (the seat–trunk vertical spring and damper) differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subject {
    /// kp3 = 96000 N/m, cp3 = 1120 N s/m (Table 2).
    Nominal,
    /// kp3 = 132000 N/m, cp3 = 1150 N s/m.
    Subject1,
    /// kp3 = 57600 N/m, cp3 = 960 N s/m.
    Subject2,
    /// kp3 = 96000 N/m, cp3 = 2550 N s/m.
    Subject3,
}

impl Subject {
    /// All presets, in table order.
    pub const ALL: [Subject; 4] = [
        Subject::Nominal,
        Subject::Subject1,
        Subject::Subject2,
        Subject::Subject3,
    ];

    /// `(kp3 [N/m], cp3 [N s/m])` of the preset.
    pub fn kp3_cp3(self) -> (f64, f64) {
        match self {
            Subject::Nominal => (96000.0, 1120.0),
            Subject::Subject1 => (132000.0, 1150.0),
            Subject::Subject2 => (57600.0, 960.0),
            Subject::Subject3 => (96000.0, 2550.0),
        }
    }

    /// The passenger parameters of the preset (Table 2 with kp3/cp3 replaced).
    pub fn passenger(self) -> PassengerParams {
        let (k3, c3) = self.kp3_cp3();
        let mut p = PassengerParams::default();
        p.kp[2] = k3;
        p.cp[2] = c3;
        p
    }
}

/// One seat: its position relative to the body CoG, whether it is occupied, and the
/// parameters of its passenger (used only when `occupied`).
///
/// Positions [m]: `px` forward, `py` to the left, `pz` up (Table 1: front seats
/// px = 0.04, py = ±0.4, pz = −0.045). Seat motion, eq (14):
/// `x_p = (Hp + pz) θ`, `y_p = −(Hr + pz) φ`, `z_p = zcg + py φ − px θ`.
///
/// `#[param]`: the FMU's names (`seatN.` + name), units and descriptions (after "Seat N
/// (front-left)") of the positions, [`Seat::PARAMETERS`].
#[derive(Debug, Clone, Copy, PartialEq, Parameters)]
pub struct Seat {
    /// Longitudinal position [m] (`seatN.px`).
    #[param(
        unit = "m",
        description = "longitudinal (forward) position relative to the CoG"
    )]
    pub px: f64,
    /// Lateral position [m] (`seatN.py`), positive to the left (seat 1 is front-left).
    #[param(
        unit = "m",
        description = "lateral (to the left) position relative to the CoG"
    )]
    pub py: f64,
    /// Vertical position [m] (`seatN.pz`).
    #[param(unit = "m", description = "vertical (up) position relative to the CoG")]
    pub pz: f64,
    /// Whether a passenger sits there (`seatN.occupied`). Only occupied seats get states.
    pub occupied: bool,
    /// The passenger's parameters.
    pub passenger: PassengerParams,
}

/// All plant parameters. `Default` is the paper's configuration: Table 1 vehicle with
/// `Cf = Cr = 2000` N s/m, two nominal passengers in the front seats, rear seats empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    /// Vehicle parameters.
    pub vehicle: VehicleParams,
    /// Seats 1 FL, 2 FR, 3 RL, 4 RR.
    pub seats: [Seat; 4],
}

/// Rear seat longitudinal position [m] (not in the paper, see MODEL.md).
pub const REAR_SEAT_PX: f64 = -0.85;
/// Lateral seat offset [m] (Table 1 for the front; reused for the rear).
pub const SEAT_PY: f64 = 0.4;
/// Vertical seat position [m] (Table 1 for the front; reused for the rear).
pub const SEAT_PZ: f64 = -0.045;
/// Front seat longitudinal position [m] (Table 1).
pub const FRONT_SEAT_PX: f64 = 0.04;

impl Default for PlantParams {
    fn default() -> Self {
        let seat = |px: f64, py: f64, occupied: bool| Seat {
            px,
            py,
            pz: SEAT_PZ,
            occupied,
            passenger: PassengerParams::default(),
        };
        PlantParams {
            vehicle: VehicleParams::default(),
            seats: [
                seat(FRONT_SEAT_PX, SEAT_PY, true),
                seat(FRONT_SEAT_PX, -SEAT_PY, true),
                seat(REAR_SEAT_PX, SEAT_PY, false),
                seat(REAR_SEAT_PX, -SEAT_PY, false),
            ],
        }
    }
}

fn invalid(name: String, value: f64, requirement: &'static str) -> ModelError {
    ModelError::InvalidParameter {
        name,
        value,
        requirement,
    }
}

fn positive(name: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(name.to_string(), v, "must be finite and > 0"))
    }
}

fn non_negative(name: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(name.to_string(), v, "must be finite and >= 0"))
    }
}

fn finite(name: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(name.to_string(), v, "must be finite"))
    }
}

impl VehicleParams {
    /// Checks every value: masses, inertias, springs, lengths and tracks finite and > 0;
    /// dampers, `Hr`, `Hp` and `g` finite and >= 0.
    pub fn validate(&self) -> Result<(), ModelError> {
        positive("Mb", self.mb)?;
        positive("Mt", self.mt)?;
        positive("Ir", self.ir)?;
        positive("Ip", self.ip)?;
        positive("Kf", self.kf)?;
        positive("Kr", self.kr)?;
        positive("Kt", self.kt)?;
        non_negative("Cf", self.cf)?;
        non_negative("Cr", self.cr)?;
        positive("Lf", self.lf)?;
        positive("Lr", self.lr)?;
        positive("Tf", self.tf)?;
        positive("Tr", self.tr)?;
        non_negative("Hr", self.hr)?;
        non_negative("Hp", self.hp)?;
        non_negative("g", self.g)?;
        Ok(())
    }

    /// Static vertical load of each tyre [N], wheel order 1 FL, 2 FR, 3 RL, 4 RR: the load at
    /// the static equilibrium about which the linear model is written (its tyre deformations
    /// `zt_i` are deviations from it).
    ///
    /// Method: statics of the body on four supports. The sprung weight `Mb g` is split between
    /// the axles by the moment balance about the CoG (front `Lr/(Lf+Lr)`, rear
    /// `Lf/(Lf+Lr)`), each axle's share equally between its two wheels (the CoG lies on the
    /// centre line, eq (5)), and each tyre also carries the unsprung weight `Mt g`. The
    /// passengers are part of `Mb` (MODEL.md, *One-way coupling*). Reference: T. D. Gillespie,
    /// *Fundamentals of Vehicle Dynamics*, SAE 1992, ch. 2 (static axle loads).
    pub fn static_wheel_loads(&self) -> [f64; 4] {
        let l = self.lf + self.lr;
        let front = self.mb * self.g * self.lr / l / 2.0 + self.mt * self.g;
        let rear = self.mb * self.g * self.lf / l / 2.0 + self.mt * self.g;
        [front, front, rear, rear]
    }

    /// Static tyre deflection of each wheel [m]: `δ_i = W_i / Kt` with the static loads
    /// `W_i` of [`VehicleParams::static_wheel_loads`] (linear tyre spring, eq (4)).
    ///
    /// The tyre keeps contact while its total compression `δ_i + zt_i` is positive; the
    /// linear model's `zt_i < −δ_i` means the tyre would have to pull the wheel to the road:
    /// the wheel has lifted off and the model has left its range of validity.
    pub fn static_tyre_deflections(&self) -> [f64; 4] {
        self.static_wheel_loads().map(|w| w / self.kt)
    }
}

impl PassengerParams {
    /// Checks every value; `prefix` is the name stem used in errors, e.g. `"passenger2"`.
    /// Masses, inertias, springs and lever arms must be finite and > 0, dampers finite and >= 0.
    pub fn validate_named(&self, prefix: &str) -> Result<(), ModelError> {
        positive(&format!("{prefix}.mb"), self.mb)?;
        positive(&format!("{prefix}.mh"), self.mh)?;
        for (i, &k) in self.kp.iter().enumerate() {
            positive(&format!("{prefix}.kp{}", i + 1), k)?;
        }
        for (i, &c) in self.cp.iter().enumerate() {
            non_negative(&format!("{prefix}.cp{}", i + 1), c)?;
        }
        for (i, &r) in self.r.iter().enumerate() {
            positive(&format!("{prefix}.r{}", i + 1), r)?;
        }
        positive(&format!("{prefix}.Ihr"), self.ihr)?;
        positive(&format!("{prefix}.Ihp"), self.ihp)?;
        Ok(())
    }

    /// [`validate_named`](Self::validate_named) with the prefix `"passenger"`.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.validate_named("passenger")
    }
}

impl PlantParams {
    /// Validates the vehicle, every seat position (`seatN.px/py/pz` finite) and every
    /// seat's passenger (`passengerN.*`, occupied or not). Returns the first error found.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.vehicle.validate()?;
        for (k, seat) in self.seats.iter().enumerate() {
            let n = k + 1;
            finite(&format!("seat{n}.px"), seat.px)?;
            finite(&format!("seat{n}.py"), seat.py)?;
            finite(&format!("seat{n}.pz"), seat.pz)?;
            seat.passenger.validate_named(&format!("passenger{n}"))?;
        }
        Ok(())
    }

    /// Number of occupied seats.
    pub fn n_passengers(&self) -> usize {
        self.seats.iter().filter(|s| s.occupied).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_tyre_deflections_balance_the_weight() {
        let v = VehicleParams::default();
        let w = v.static_wheel_loads();
        let total = (v.mb + 4.0 * v.mt) * v.g;
        assert!((w.iter().sum::<f64>() - total).abs() < 1e-9 * total);
        // moment balance of the sprung part about the CoG
        let sprung = |x: f64| x - v.mt * v.g;
        let m = (sprung(w[0]) + sprung(w[1])) * v.lf - (sprung(w[2]) + sprung(w[3])) * v.lr;
        assert!(m.abs() < 1e-9 * total, "{m}");
        // by hand: front (1900·1.46/2.80/2 + 50)·9.81/260e3, rear (1900·1.34/2.80/2 + 50)·9.81/260e3
        let d = v.static_tyre_deflections();
        assert!((d[0] - 0.020_576_74).abs() < 1e-8, "{}", d[0]);
        assert!((d[2] - 0.019_040_56).abs() < 1e-8, "{}", d[2]);
        assert_eq!((d[0], d[2]), (d[1], d[3]));
        let no_g = VehicleParams { g: 0.0, ..v };
        assert_eq!(no_g.static_tyre_deflections(), [0.0; 4]);
    }
}
