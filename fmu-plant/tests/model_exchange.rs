//! The plant's Model Exchange interface through its C ABI: the state vector, derivatives and
//! Jacobian against the vehicle model's matrices, the states of unoccupied seats, and the
//! sampling events of `sensor.a*` against the co-simulation interface.

use fmi_cs::ffi::{fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2Status};
use fmu_plant::__fmi2_exports as fmi;
use fmu_plant::variables::{spec, state_names, N_STATES};
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};
use vehicle_model::PlantParams;

use fmi2Status::*;

struct Fmu {
    c: fmi2Component,
    _cb: Box<fmi2CallbackFunctions>,
}

fn vr(name: &str) -> u32 {
    spec()
        .vr(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

impl Fmu {
    /// An instance for `fmu_type` (0 Model Exchange, 1 co-simulation).
    fn new(fmu_type: i32) -> Fmu {
        let cb = Box::new(fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let xml = unsafe { CStr::from_ptr(fmi::fmi2csModelDescription()) }
            .to_str()
            .unwrap()
            .to_string();
        let d = modeldescription::FmiModelDescription::from_xml(&xml).unwrap();
        let g = CString::new(d.guid).unwrap();
        let name = CString::new("plant").unwrap();
        let c = unsafe {
            fmi::fmi2Instantiate(name.as_ptr(), fmu_type, g.as_ptr(), null(), &*cb, 0, 0)
        };
        assert!(!c.is_null());
        Fmu { c, _cb: cb }
    }
    fn set(&self, name: &str, v: f64) -> fmi2Status {
        let vr = vr(name);
        unsafe { fmi::fmi2SetReal(self.c, &vr, 1, &v) }
    }
    fn get(&self, name: &str) -> f64 {
        let vr = vr(name);
        let mut v = f64::NAN;
        assert_eq!(unsafe { fmi::fmi2GetReal(self.c, &vr, 1, &mut v) }, fmi2OK);
        v
    }
    fn enter_init(&self) -> fmi2Status {
        unsafe {
            assert_eq!(
                fmi::fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0),
                fmi2OK
            );
            assert_eq!(fmi::fmi2EnterInitializationMode(self.c), fmi2OK);
            fmi::fmi2ExitInitializationMode(self.c)
        }
    }
    /// The event update; returns the next event time, if any.
    fn event_update(&self) -> Option<f64> {
        let mut e = fmi2EventInfo {
            newDiscreteStatesNeeded: 1,
            terminateSimulation: 1,
            nominalsOfContinuousStatesChanged: 1,
            valuesOfContinuousStatesChanged: 1,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        assert_eq!(
            unsafe { fmi::fmi2NewDiscreteStates(self.c, &mut e) },
            fmi2OK
        );
        assert_eq!((e.newDiscreteStatesNeeded, e.terminateSimulation), (0, 0));
        (e.nextEventTimeDefined != 0).then_some(e.nextEventTime)
    }
    fn states(&self) -> Vec<f64> {
        let mut x = vec![f64::NAN; N_STATES];
        assert_eq!(
            unsafe { fmi::fmi2GetContinuousStates(self.c, x.as_mut_ptr(), N_STATES) },
            fmi2OK
        );
        x
    }
    fn derivatives(&self, x: &[f64]) -> Vec<f64> {
        let mut dx = vec![f64::NAN; N_STATES];
        unsafe {
            assert_eq!(
                fmi::fmi2SetContinuousStates(self.c, x.as_ptr(), N_STATES),
                fmi2OK
            );
            assert_eq!(
                fmi::fmi2GetDerivatives(self.c, dx.as_mut_ptr(), N_STATES),
                fmi2OK
            );
        }
        dx
    }
    /// Classical RK4 with `n` steps over [t, t + h] through the ME calls.
    fn rk4(&self, t: f64, h: f64, n: usize) {
        let dt = h / n as f64;
        let mut x = self.states();
        let add = |x: &[f64], k: &[f64], s: f64| -> Vec<f64> {
            x.iter().zip(k).map(|(a, b)| a + s * b).collect()
        };
        for i in 0..n {
            let t0 = t + i as f64 * dt;
            let time = |s: f64| assert_eq!(unsafe { fmi::fmi2SetTime(self.c, s) }, fmi2OK);
            time(t0);
            let k1 = self.derivatives(&x);
            time(t0 + dt / 2.0);
            let k2 = self.derivatives(&add(&x, &k1, dt / 2.0));
            let k3 = self.derivatives(&add(&x, &k2, dt / 2.0));
            time(t0 + dt);
            let k4 = self.derivatives(&add(&x, &k3, dt));
            for j in 0..N_STATES {
                x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
            unsafe {
                assert_eq!(
                    fmi::fmi2SetContinuousStates(self.c, x.as_ptr(), N_STATES),
                    fmi2OK
                );
                let (mut ev, mut term): (fmi2Boolean, fmi2Boolean) = (1, 1);
                assert_eq!(
                    fmi::fmi2CompletedIntegratorStep(self.c, 1, &mut ev, &mut term),
                    fmi2OK
                );
                assert_eq!((ev, term), (0, 0));
            }
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi::fmi2FreeInstance(self.c) };
    }
}

/// A state of the default plant (seats 1 and 2 occupied) away from the equilibrium.
const START: [(&str, f64); 4] = [
    ("state.zcg", 0.01),
    ("state.phi", 0.002),
    ("state.passenger1.zh", 0.005),
    ("state.zu3_dot", -0.05),
];

#[test]
fn derivatives_and_jacobian_are_the_plant_matrices() {
    let f = Fmu::new(0);
    for (n, v) in START {
        assert_eq!(f.set(n, v), fmi2OK);
    }
    assert_eq!(f.set("F2", 300.0), fmi2OK);
    assert_eq!(f.set("zr4", 0.01), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    let lin = PlantParams::default().build().unwrap();
    let x = f.states();
    // the full-occupancy state k is the plant's state of the same name, or 0 for seats 3, 4
    let names = state_names();
    let mut xi = nalgebra::DVector::zeros(lin.n_states());
    for (k, name) in names.iter().enumerate() {
        match lin.state_index(name) {
            Ok(j) => xi[j] = x[k],
            Err(_) => assert_eq!(x[k], 0.0, "{name} of an unoccupied seat"),
        }
    }
    for (n, v) in START {
        assert_eq!(
            x[names
                .iter()
                .position(|s| format!("state.{s}") == n)
                .unwrap()],
            v
        );
    }
    let mut u = nalgebra::DVector::zeros(8);
    u[5] = 300.0;
    u[3] = 0.01;
    let want = &lin.a * &xi + &lin.b * &u;
    let mut dx = vec![f64::NAN; N_STATES];
    assert_eq!(
        unsafe { fmi::fmi2GetDerivatives(f.c, dx.as_mut_ptr(), N_STATES) },
        fmi2OK,
        "derivatives in event mode"
    );
    for (k, name) in names.iter().enumerate() {
        let w = lin.state_index(name).map_or(0.0, |j| want[j]);
        assert!(
            (dx[k] - w).abs() <= 1e-12 * w.abs().max(1e-9),
            "der({name})"
        );
        assert_eq!(
            f.get(&format!("der(state.{name})")),
            dx[k],
            "der({name}) by get"
        );
    }
    // the Jacobian: d der(zcg_dot) / d zcg, d der(zcg_dot) / d F1, d a1 / d phi, d a1 / d F1
    let dd = |unknown: &str, known: &str| {
        let (vu, vk, one) = (vr(unknown), vr(known), 1.0);
        let mut d = f64::NAN;
        assert_eq!(
            unsafe { fmi::fmi2GetDirectionalDerivative(f.c, &vu, 1, &vk, 1, &one, &mut d) },
            fmi2OK,
            "d {unknown} / d {known}"
        );
        d
    };
    let s = |n: &str| lin.state_index(n).unwrap();
    let a1 = lin.output_index("a1").unwrap();
    assert_eq!(
        dd("der(state.zcg_dot)", "state.zcg"),
        lin.a[(s("zcg_dot"), s("zcg"))]
    );
    assert_eq!(dd("der(state.zcg_dot)", "F1"), lin.b[(s("zcg_dot"), 4)]);
    assert_eq!(dd("a1", "state.phi"), lin.c[(a1, s("phi"))]);
    assert_eq!(dd("a1", "F1"), lin.d[(a1, 4)]);
    assert_eq!(
        dd("a1", "state.passenger3.zh"),
        0.0,
        "a state of an empty seat"
    );
    assert_eq!(dd("der(state.passenger3.zh_dot)", "F1"), 0.0);
    assert_eq!(dd("sensor.a1", "F1"), 0.0, "the sampled sensor");
    // the whole Jacobian row of der(zcg_dot) against the states, in one call
    let vu = vr("der(state.zcg_dot)");
    let knowns: Vec<u32> = names.iter().map(|n| vr(&format!("state.{n}"))).collect();
    let mut d = f64::NAN;
    assert_eq!(
        unsafe {
            fmi::fmi2GetDirectionalDerivative(
                f.c,
                &vu,
                1,
                knowns.as_ptr(),
                N_STATES,
                x.as_ptr(),
                &mut d,
            )
        },
        fmi2OK
    );
    let w = (lin.a.row(s("zcg_dot")) * &xi)[0];
    assert!((d - w).abs() <= 1e-12 * w.abs(), "{d} vs {w}");
}

#[test]
fn a_start_value_on_an_empty_seat_is_an_error() {
    let f = Fmu::new(0);
    assert_eq!(f.set("state.passenger3.zb", 0.01), fmi2OK);
    assert_eq!(f.enter_init(), fmi2Error);
    assert_eq!(unsafe { fmi::fmi2Reset(f.c) }, fmi2OK);
    // with the seat occupied the state exists
    let occupied = vr("seat3.occupied");
    assert_eq!(
        unsafe { fmi::fmi2SetBoolean(f.c, &occupied, 1, &1) },
        fmi2OK
    );
    assert_eq!(f.set("state.passenger3.zb", 0.01), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.get("state.passenger3.zb"), 0.01);
    assert_eq!(
        f.set("sensor_sample_period", -1.0),
        fmi2Error,
        "fixed, and < 0"
    );
}

/// Sampled at the events of `sensor_sample_period`, `sensor.a*` hold a* of the left limit:
/// the values the co-simulation interface gives at the end of each step (the ME trajectory by
/// RK4 with 100 sub-steps per millisecond: ~1e-12 relative to the exact discretization).
#[test]
fn sensors_are_sampled_at_their_events_as_in_co_simulation() {
    let me = Fmu::new(0);
    let cs = Fmu::new(1);
    for f in [&me, &cs] {
        for (n, v) in START {
            assert_eq!(f.set(n, v), fmi2OK);
        }
        assert_eq!(f.set("F1", 500.0), fmi2OK);
        assert_eq!(f.enter_init(), fmi2OK);
    }
    let mut held = me.get("a1");
    assert_eq!(me.get("sensor.a1"), held, "sampled at initialization");
    assert_eq!(me.event_update(), Some(1e-3));
    assert_eq!(unsafe { fmi::fmi2EnterContinuousTimeMode(me.c) }, fmi2OK);
    let h = 1e-3;
    for k in 0..20 {
        let t = k as f64 * h;
        me.rk4(t, h, 100);
        assert_eq!(unsafe { fmi::fmi2DoStep(cs.c, t, h, 1) }, fmi2OK);
        assert_eq!(me.get("sensor.a1"), held, "held until the event");
        unsafe {
            assert_eq!(fmi::fmi2SetTime(me.c, t + h), fmi2OK);
            assert_eq!(fmi::fmi2EnterEventMode(me.c), fmi2OK);
        }
        // the force changes in the event: the sample keeps the left limit
        let left = me.get("a1");
        let force = 500.0 + 10.0 * k as f64;
        assert_eq!(me.set("F1", force), fmi2OK);
        let next = me.event_update().unwrap();
        assert!((next - (t + 2.0 * h)).abs() < 1e-15, "next event {next}");
        assert_eq!(me.event_update(), Some(next), "one sample per instant");
        let s = me.get("sensor.a1");
        assert_eq!(s, left);
        let c = cs.get("sensor.a1");
        assert!(
            (s - c).abs() <= 1e-9 * c.abs(),
            "t = {}: ME {s} vs CS {c}",
            t + h
        );
        unsafe { assert_eq!(fmi::fmi2EnterContinuousTimeMode(me.c), fmi2OK) };
        assert_eq!(cs.set("F1", force), fmi2OK);
        held = s;
    }
}
