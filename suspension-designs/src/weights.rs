//! What a design weighs and with what: [`Design`], the signal its z1 weighs, and
//! [`Weights`], every number of its generalized plant apart from K_w1 (the frequency weights
//! W1–W4 of paper §3.2, Fig. 7 — missing from our copy, so the shapes are ours, chosen as the
//! text describes them; see the crate README — the road model, the measurement filters and
//! the sensor noise of each design).

use crate::tf::tf2ss;
use hinf::{HinfError, StateSpace};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The main controlled output z1 of a design (paper §3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Design {
    /// "Passenger Control": the vertical head acceleration of passenger 1 (front-left).
    Passenger,
    /// "Seat Position Control": the vertical acceleration of seat 1.
    SeatPosition,
    /// "Vehicle CoG Control": the vertical acceleration of the body's centre of gravity.
    VehicleCoG,
    /// Every occupant: the vertical head accelerations of the occupied seats (both front seats
    /// by default), each through W1 with its relative weight ([`Weights::occupants_head`]).
    Occupants,
}

impl Design {
    /// Every design, in the order of the controller FMU's `design` enumeration (1-based).
    pub const ALL: [Design; 4] = [
        Design::Passenger,
        Design::SeatPosition,
        Design::VehicleCoG,
        Design::Occupants,
    ];

    /// The paper's three designs.
    pub const PAPER: [Design; 3] = [Design::Passenger, Design::SeatPosition, Design::VehicleCoG];

    /// The plant outputs weighted by W1 (z1) with their relative weights: one for the paper's
    /// designs, the head of each seat with a positive [`Weights::occupants_head`] weight for
    /// [`Design::Occupants`].
    pub fn z1_outputs(self, w: &Weights) -> Vec<(&'static str, f64)> {
        const HEADS: [&str; 4] = ["head1.az", "head2.az", "head3.az", "head4.az"];
        match self {
            Design::Passenger => vec![("head1.az", 1.0)],
            Design::SeatPosition => vec![("seat1.az", 1.0)],
            Design::VehicleCoG => vec![("cog.az", 1.0)],
            Design::Occupants => HEADS
                .iter()
                .zip(w.occupants_head())
                .filter(|(_, g)| *g > 0.0)
                .map(|(h, g)| (*h, g))
                .collect(),
        }
    }

    /// What z1 is, for documentation ("head1.az", "head1.az + head2.az").
    pub fn z1_label(self, w: &Weights) -> String {
        let z = self.z1_outputs(w);
        z.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(" + ")
    }

    /// Lower-case name used in file names and reports.
    pub fn key(self) -> &'static str {
        match self {
            Design::Passenger => "passenger",
            Design::SeatPosition => "seat",
            Design::VehicleCoG => "cog",
            Design::Occupants => "occupants",
        }
    }

    /// The name of the FMU's enumeration item.
    pub fn fmu_name(self) -> &'static str {
        match self {
            Design::Passenger => "Passenger",
            Design::SeatPosition => "SeatPosition",
            Design::VehicleCoG => "VehicleCoG",
            Design::Occupants => "Occupants",
        }
    }
}

/// Every number of the generalized plant apart from K_w1. The same for every design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weights {
    /// W1: band-pass peaking (gain 1) at the passenger's head resonance [Hz].
    pub w1_hz: f64,
    /// W1 damping (sets its bandwidth). Default 1.0: the half-power band of the band-pass,
    /// f0·(√(1+ζ²) ∓ ζ) = 2.65–15.5 Hz, has the width of that of the ISO 2631-1 Wk curve
    /// (2.9–16.6 Hz, ratio 5.7) the paper says W1 follows. (With 0.5, a 4.0–10.4 Hz band,
    /// the Seat design beats the Passenger design on head 1, see the crate README.)
    pub w1_zeta: f64,
    /// W2: first-order low-pass on the sprung vertical velocity, corner [Hz].
    pub w2_hz: f64,
    /// W3: band-pass on the tire deformations, peak (gain 1) [Hz] (wheel hop).
    pub w3_hz: f64,
    /// W3 damping.
    pub w3_zeta: f64,
    /// W4: high-pass (s + ω_z)/(s + ω_p) on the actuator forces: zero [Hz]...
    pub w4_zero_hz: f64,
    /// ...and pole [Hz]; gain ω_z/ω_p at DC, 1 at high frequency.
    pub w4_pole_hz: f64,
    /// Paper: K_w2 = 400.
    pub kw2: f64,
    /// Paper: K_w3 = 5000.
    pub kw3: f64,
    /// Paper: K_w4 = 1.31.
    pub kw4: f64,
    /// Road shaping filter Q_d of eq (16): ω_d / 2π = 50 Hz...
    pub road_filter_hz: f64,
    /// ...ξ_d = 0.706.
    pub road_zeta: f64,
    /// Low-frequency cut-off of the road velocity → displacement integration [cycle/m].
    pub road_cutoff_cycles_per_m: f64,
    /// Vehicle speed [m/s] (paper: 16.6).
    pub speed: f64,
    /// ISO 8608 G_d(n0) of the road class [m³] (class C: 256e-6), n0 = 0.1 cycle/m.
    pub road_gd_n0: f64,
    /// Corner [Hz] of the first-order washout s/(s + ω_w) on each measurement inside the
    /// generalized plant, before the sensor noise enters (0: none). It puts a zero at
    /// s = 0 (z = 1) into the implemented controller: no steady force from a sensor bias.
    pub washout_hz: f64,
    /// Accelerometer-noise weight σ_n [m/s²] of the Passenger design's measurements (D21
    /// full row rank). Larger values lower the controller's gain where the measurements
    /// are poor and buy robustness to the loop delay and the car (crate README).
    pub sensor_noise_passenger: f64,
    /// σ_n of the SeatPosition design.
    pub sensor_noise_seat: f64,
    /// σ_n of the VehicleCoG design.
    pub sensor_noise_cog: f64,
    /// Corner [Hz] of a second-order Butterworth low-pass on the Passenger design's
    /// measurements, before the noise (0: none); part of the implemented controller.
    pub lowpass_hz_passenger: f64,
    /// The low-pass of the SeatPosition design (0: none).
    pub lowpass_hz_seat: f64,
    /// The low-pass of the VehicleCoG design (0: none).
    pub lowpass_hz_cog: f64,
    /// σ_n of the Occupants design.
    pub sensor_noise_occupants: f64,
    /// The low-pass of the Occupants design (0: none).
    pub lowpass_hz_occupants: f64,
    /// Relative weight of the head of seat 1 (front-left) in the Occupants design's z1 (its
    /// W1 channel is K_w1 times it); 0 leaves it out. Seats 1 and 2 are occupied in that
    /// design's plant whatever their weight.
    pub occupants_head1: f64,
    /// Relative weight of the head of seat 2 (front-right).
    pub occupants_head2: f64,
    /// Relative weight of the head of seat 3 (rear-left); > 0 also seats a passenger there
    /// in the Occupants design's plant.
    pub occupants_head3: f64,
    /// Relative weight of the head of seat 4 (rear-right), like `occupants_head3`.
    pub occupants_head4: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            w1_hz: 6.4,
            w1_zeta: 1.0,
            w2_hz: 2.0,
            w3_hz: 12.2,
            w3_zeta: 0.5,
            w4_zero_hz: 0.5,
            w4_pole_hz: 10.0,
            kw2: 400.0,
            kw3: 5000.0,
            kw4: 1.31,
            road_filter_hz: 50.0,
            road_zeta: 0.706,
            road_cutoff_cycles_per_m: 0.01,
            speed: 16.6,
            road_gd_n0: 256e-6,
            washout_hz: 0.2,
            sensor_noise_passenger: 0.04,
            sensor_noise_seat: 0.03,
            sensor_noise_cog: 0.02,
            lowpass_hz_passenger: 30.0,
            lowpass_hz_seat: 0.0,
            lowpass_hz_cog: 0.0,
            sensor_noise_occupants: 0.06,
            lowpass_hz_occupants: 30.0,
            occupants_head1: 1.0,
            occupants_head2: 1.0,
            occupants_head3: 0.0,
            occupants_head4: 0.0,
        }
    }
}

fn band_pass(f_hz: f64, zeta: f64, k: f64) -> Result<StateSpace, HinfError> {
    let w = 2.0 * PI * f_hz;
    tf2ss(&[k * 2.0 * zeta * w, 0.0], &[1.0, 2.0 * zeta * w, w * w])
}

impl Weights {
    /// The filters that 0 switches off.
    const MAY_BE_ZERO: [&'static str; 9] = [
        "washout_hz",
        "lowpass_hz_passenger",
        "lowpass_hz_seat",
        "lowpass_hz_cog",
        "lowpass_hz_occupants",
        "occupants_head1",
        "occupants_head2",
        "occupants_head3",
        "occupants_head4",
    ];

    /// The Occupants design's head weights of seats 1..4.
    pub fn occupants_head(&self) -> [f64; 4] {
        [
            self.occupants_head1,
            self.occupants_head2,
            self.occupants_head3,
            self.occupants_head4,
        ]
    }

    /// σ_n of `design`'s measurements.
    pub fn sensor_noise(&self, design: Design) -> f64 {
        match design {
            Design::Passenger => self.sensor_noise_passenger,
            Design::SeatPosition => self.sensor_noise_seat,
            Design::VehicleCoG => self.sensor_noise_cog,
            Design::Occupants => self.sensor_noise_occupants,
        }
    }

    /// These weights with `design`'s σ_n multiplied by `factor`.
    pub fn with_sensor_noise_scaled(&self, design: Design, factor: f64) -> Weights {
        let mut w = *self;
        let n = match design {
            Design::Passenger => &mut w.sensor_noise_passenger,
            Design::SeatPosition => &mut w.sensor_noise_seat,
            Design::VehicleCoG => &mut w.sensor_noise_cog,
            Design::Occupants => &mut w.sensor_noise_occupants,
        };
        *n *= factor;
        w
    }

    /// The low-pass corner of `design`'s measurements (0: none).
    pub fn lowpass_hz(&self, design: Design) -> f64 {
        match design {
            Design::Passenger => self.lowpass_hz_passenger,
            Design::SeatPosition => self.lowpass_hz_seat,
            Design::VehicleCoG => self.lowpass_hz_cog,
            Design::Occupants => self.lowpass_hz_occupants,
        }
    }

    /// Every field must be finite and positive (frequencies, dampings, gains, the sensor
    /// noise, the speed and the road level); the filters of [`Self::MAY_BE_ZERO`] may be 0.
    pub fn validate(&self) -> Result<(), String> {
        let v = serde_json::to_value(self).map_err(|e| e.to_string())?;
        let Some(m) = v.as_object() else {
            return Err("weights: not an object".into());
        };
        for (k, x) in m {
            match x.as_f64() {
                Some(f)
                    if f.is_finite()
                        && (f > 0.0 || (Self::MAY_BE_ZERO.contains(&k.as_str()) && f == 0.0)) => {}
                _ => {
                    return Err(format!(
                        "weights: {k} must be a positive finite number, got {x}"
                    ))
                }
            }
        }
        if self.occupants_head().iter().all(|g| *g == 0.0) {
            return Err("weights: the Occupants design needs a positive occupants_head1..4".into());
        }
        Ok(())
    }

    /// The default weights with the fields of the JSON object `text` replacing theirs (for
    /// instance `{"w1_zeta": 1.0, "w1_hz": 5.5}`). Unknown keys and invalid values are errors
    /// that name them.
    pub fn with_overrides(text: &str) -> Result<Weights, String> {
        let over: serde_json::Value =
            serde_json::from_str(text).map_err(|e| format!("weights: {e}"))?;
        let Some(over) = over.as_object() else {
            return Err("weights: expected a JSON object of field: number".into());
        };
        let mut base = serde_json::to_value(Weights::default()).map_err(|e| e.to_string())?;
        let Some(map) = base.as_object_mut() else {
            return Err("weights: internal: not an object".into());
        };
        for (k, v) in over {
            if !map.contains_key(k) {
                let known: Vec<&str> = map.keys().map(|s| s.as_str()).collect();
                return Err(format!(
                    "weights: unknown field '{k}' (fields: {})",
                    known.join(", ")
                ));
            }
            map.insert(k.clone(), v.clone());
        }
        let w: Weights = serde_json::from_value(base).map_err(|e| format!("weights: {e}"))?;
        w.validate()?;
        Ok(w)
    }

    /// K_w1 · W1(s) = K_w1 · 2ζω s / (s² + 2ζω s + ω²).
    pub fn w1(&self, kw1: f64) -> Result<StateSpace, HinfError> {
        band_pass(self.w1_hz, self.w1_zeta, kw1)
    }
    /// K_w2 · W2(s) = K_w2 · ω / (s + ω).
    pub fn w2(&self) -> Result<StateSpace, HinfError> {
        let w = 2.0 * PI * self.w2_hz;
        tf2ss(&[self.kw2 * w], &[1.0, w])
    }
    /// K_w3 · W3(s), a band-pass like W1.
    pub fn w3(&self) -> Result<StateSpace, HinfError> {
        band_pass(self.w3_hz, self.w3_zeta, self.kw3)
    }
    /// K_w4 · W4(s) = K_w4 · (s + ω_z) / (s + ω_p).
    pub fn w4(&self) -> Result<StateSpace, HinfError> {
        let (z, p) = (2.0 * PI * self.w4_zero_hz, 2.0 * PI * self.w4_pole_hz);
        tf2ss(&[self.kw4, self.kw4 * z], &[1.0, p])
    }
    /// The washout s/(s + ω_w) on one measurement (`washout_hz` > 0).
    pub fn washout(&self) -> Result<StateSpace, HinfError> {
        let w = 2.0 * PI * self.washout_hz;
        tf2ss(&[1.0, 0.0], &[1.0, w])
    }
    /// The measurement filter of one channel of `design`: the washout and the low-pass
    /// where set (None: neither).
    pub fn measurement_filter(&self, design: Design) -> Result<Option<StateSpace>, HinfError> {
        let mut f: Option<StateSpace> = None;
        if self.washout_hz > 0.0 {
            f = Some(self.washout()?);
        }
        let lp_hz = self.lowpass_hz(design);
        if lp_hz > 0.0 {
            let w = 2.0 * PI * lp_hz;
            let lp = tf2ss(&[w * w], &[1.0, 2.0 * 0.707 * w, w * w])?;
            f = Some(match f {
                Some(h) => h.series(&lp)?,
                None => lp,
            });
        }
        Ok(f)
    }
    /// b of the road filter z_r = b/(s + a) w with unit white noise w: b² = 2π² n0² G_d(n0) v
    /// reproduces the one-sided ISO 8608 displacement PSD G_d(n0)(n0/n)² above the cut-off.
    pub fn road_velocity_gain(&self) -> f64 {
        let n0 = 0.1;
        (2.0 * PI * PI * n0 * n0 * self.road_gd_n0 * self.speed).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_and_errors() {
        let w = Weights::with_overrides(r#"{"w1_zeta": 1.0, "w1_hz": 5.5}"#).unwrap();
        assert_eq!((w.w1_zeta, w.w1_hz), (1.0, 5.5));
        assert_eq!(w.kw2, Weights::default().kw2);
        assert!(Weights::default().validate().is_ok());
        for (text, needle) in [
            (r#"{"w1_zta": 1.0}"#, "unknown field 'w1_zta'"),
            (r#"{"w1_zeta": -1.0}"#, "w1_zeta must be a positive"),
            (r#"{"w1_zeta": 0}"#, "w1_zeta must be a positive"),
            (r#"{"speed": "fast"}"#, "weights:"),
            (r#"[1, 2]"#, "expected a JSON object"),
            ("{", "weights:"),
        ] {
            let e = Weights::with_overrides(text).unwrap_err();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
