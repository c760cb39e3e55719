//! The plant through its C ABI, exactly as an importer calls it: the whole variable table,
//! exact vs rk4, FMU state round trips, directional derivatives and basic misuse.

use fmi_cs::ffi::{fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Status};
use fmu_plant::__fmi2_exports as fmi;
use fmu_plant::variables::spec;
use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};

use fmi2Status::*;

fn xml() -> String {
    let p = fmi::fmi2csModelDescription();
    assert!(!p.is_null());
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
}

fn guid() -> CString {
    let d = modeldescription::FmiModelDescription::from_xml(&xml()).unwrap();
    CString::new(d.guid).unwrap()
}

struct Fmu {
    c: fmi2Component,
    _cb: Box<fmi2CallbackFunctions>,
}

/// fmi2DeSerializeFMUstate of `bytes` into `g`, then fmi2SetFMUstate: the new state handle.
fn restore(g: &Fmu, bytes: &[c_char]) -> fmi2FMUstate {
    let mut s2: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(
            fmi::fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), bytes.len(), &mut s2),
            fmi2OK
        );
        assert_eq!(fmi::fmi2SetFMUstate(g.c, s2), fmi2OK);
    }
    s2
}

/// fmi2SerializeFMUstate of the state `s` of `f` into a buffer of fmi2SerializedFMUstateSize.
fn serialize(f: &Fmu, s: fmi2FMUstate) -> Vec<c_char> {
    let mut n = 0usize;
    unsafe {
        assert_eq!(fmi::fmi2SerializedFMUstateSize(f.c, s, &mut n), fmi2OK);
        let mut buf: Vec<c_char> = vec![0; n];
        assert_eq!(
            fmi::fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr(), n),
            fmi2OK
        );
        buf
    }
}

impl Fmu {
    fn new() -> Fmu {
        let cb = Box::new(fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        });
        let name = CString::new("plant").unwrap();
        let g = guid();
        let c = unsafe { fmi::fmi2Instantiate(name.as_ptr(), 1, g.as_ptr(), null(), &*cb, 0, 0) };
        assert!(!c.is_null());
        Fmu { c, _cb: cb }
    }
    fn vr(name: &str) -> u32 {
        spec()
            .vr(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }
    fn init(&self) {
        unsafe {
            assert_eq!(
                fmi::fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0),
                fmi2OK
            );
            assert_eq!(fmi::fmi2EnterInitializationMode(self.c), fmi2OK);
            assert_eq!(fmi::fmi2ExitInitializationMode(self.c), fmi2OK);
        }
    }
    fn set(&self, name: &str, v: f64) -> fmi2Status {
        let vr = Self::vr(name);
        unsafe { fmi::fmi2SetReal(self.c, &vr, 1, &v) }
    }
    fn get(&self, name: &str) -> f64 {
        let vr = Self::vr(name);
        let mut v = f64::NAN;
        assert_eq!(
            unsafe { fmi::fmi2GetReal(self.c, &vr, 1, &mut v) },
            fmi2OK,
            "get {name}"
        );
        v
    }
    fn get_all(&self, vrs: &[u32]) -> Vec<f64> {
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { fmi::fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) },
            fmi2OK
        );
        v
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi::fmi2DoStep(self.c, t, h, 1) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi::fmi2FreeInstance(self.c) }
    }
}

/// The Real outputs (the Integer and Boolean flag outputs are read with their own calls).
fn output_vrs() -> Vec<u32> {
    spec()
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.causality == fmi_cs::Causality::Output && matches!(v.kind, fmi_cs::Kind::Real { .. })
        })
        .map(|(i, _)| i as u32)
        .collect()
}

fn drive(f: &Fmu, t: f64) {
    let w = 2.0 * std::f64::consts::PI;
    for (i, (a, fr)) in [(0.01, 1.3), (0.008, 2.1), (0.012, 3.7), (0.005, 5.5)]
        .iter()
        .enumerate()
    {
        assert_eq!(
            f.set(&format!("zr{}", i + 1), a * (w * fr * t).sin()),
            fmi2OK
        );
        assert_eq!(
            f.set(
                &format!("F{}", i + 1),
                300.0 * (w * (fr + 1.0) * t + i as f64).sin()
            ),
            fmi2OK
        );
    }
}

#[test]
fn xml_lists_exactly_the_variable_table() {
    let d = modeldescription::FmiModelDescription::from_xml(&xml()).unwrap();
    assert!(d.validate().is_empty(), "{:?}", d.validate());
    let vars = &d.model_variables.variables;
    assert_eq!(vars.len(), spec().variables.len());
    for (i, (x, s)) in vars.iter().zip(&spec().variables).enumerate() {
        assert_eq!(x.name, s.name);
        assert_eq!(x.value_reference, i as u32);
    }
    // Outputs: body-point accelerations depend directly on the forces, passenger ones on no
    // input; the continuous outputs depend on states, the sampled ones on nothing.
    let n_inputs = 8;
    let all_deps = |name: &str| {
        let idx = vars.iter().position(|v| v.name == name).unwrap() as u32 + 1;
        d.model_structure
            .outputs
            .iter()
            .find(|u| u.index == idx)
            .unwrap()
            .dependencies
            .clone()
            .unwrap()
    };
    let deps = |name: &str| -> Vec<u32> {
        all_deps(name)
            .into_iter()
            .filter(|i| *i <= n_inputs)
            .collect()
    };
    let state_index = |name: &str| Fmu::vr(&format!("state.{name}")) + 1;
    assert!(all_deps("a1").contains(&state_index("zcg")));
    assert!(all_deps("head1.az").contains(&state_index("passenger1.zh")));
    assert!(!all_deps("head1.az").contains(&state_index("passenger2.zh")));
    assert!(all_deps("head3.az").contains(&state_index("passenger3.zh")));
    assert!(all_deps("sensor.a1").is_empty() && all_deps("wheel1.liftoff").is_empty());
    // Derivatives: one per state, in state order; der(zcg) = zcg_dot, der(zcg_dot) depends on
    // the forces
    let ders = &d.model_structure.derivatives;
    assert_eq!(ders.len(), fmu_plant::variables::N_STATES);
    let der_of = |name: &str| {
        let idx = Fmu::vr(&format!("der(state.{name})")) + 1;
        ders.iter()
            .find(|u| u.index == idx)
            .and_then(|u| u.dependencies.clone())
            .unwrap()
    };
    assert_eq!(der_of("zcg"), vec![state_index("zcg_dot")]);
    let f_vr: Vec<u32> = (1..=4).map(|i| Fmu::vr(&format!("F{i}")) + 1).collect();
    assert!(f_vr.iter().all(|i| der_of("zcg_dot").contains(i)));
    let f_idx: Vec<u32> = (1..=4).map(|i| Fmu::vr(&format!("F{i}")) + 1).collect();
    assert_eq!(deps("a1"), f_idx);
    assert_eq!(deps("seat1.az"), f_idx);
    assert_eq!(deps("cog.az"), f_idx);
    assert!(deps("head1.az").is_empty());
    assert!(deps("body1.az").is_empty());
    assert!(deps("sensor.a1").is_empty());
    assert_eq!(deps("zt1"), vec![Fmu::vr("zr1") + 1]);
    assert!(deps("wheel1.liftoff").is_empty());
    assert!(deps("wheel4.stroke_stop").is_empty());
    // InitialUnknowns: every output, the four calculated static tyre deflections and the
    // state derivatives.
    assert_eq!(
        d.model_structure.initial_unknowns.len(),
        d.model_structure.outputs.len() + 4 + fmu_plant::variables::N_STATES
    );
}

#[test]
fn every_variable_set_and_read_back_by_value_reference() {
    let f = Fmu::new();
    let mut expected = Vec::new();
    for (i, v) in spec().variables.iter().enumerate() {
        let vr = i as u32;
        unsafe {
            match &v.kind {
                fmi_cs::Kind::Real { start, .. }
                    if v.causality != fmi_cs::Causality::Output
                        && v.causality != fmi_cs::Causality::CalculatedParameter
                        && v.derivative_of.is_none() =>
                {
                    // states start near the equilibrium (µm), within the stroke limits
                    let x = if v.name.starts_with("state.") {
                        1e-7 * (i as f64 + 1.0)
                    } else {
                        start.unwrap_or(0.0) * 1.25 + 0.001 * (i as f64 + 1.0)
                    };
                    assert_eq!(fmi::fmi2SetReal(f.c, &vr, 1, &x), fmi2OK, "{}", v.name);
                    expected.push((vr, x));
                }
                fmi_cs::Kind::Boolean { .. } if v.causality == fmi_cs::Causality::Parameter => {
                    let b = 1;
                    assert_eq!(fmi::fmi2SetBoolean(f.c, &vr, 1, &b), fmi2OK);
                }
                fmi_cs::Kind::Enumeration { .. } => {
                    let m = 2;
                    assert_eq!(fmi::fmi2SetInteger(f.c, &vr, 1, &m), fmi2OK);
                }
                _ => {}
            }
        }
    }
    unsafe {
        assert_eq!(fmi::fmi2EnterInitializationMode(f.c), fmi2OK);
    }
    for (vr, x) in &expected {
        let mut got = f64::NAN;
        assert_eq!(unsafe { fmi::fmi2GetReal(f.c, vr, 1, &mut got) }, fmi2OK);
        assert_eq!(got, *x, "{}", spec().variables[*vr as usize].name);
    }
    unsafe {
        assert_eq!(fmi::fmi2ExitInitializationMode(f.c), fmi2OK);
        for (i, v) in spec().variables.iter().enumerate() {
            let vr = i as u32;
            match &v.kind {
                fmi_cs::Kind::Boolean { .. } => {
                    let mut b = 0;
                    assert_eq!(fmi::fmi2GetBoolean(f.c, &vr, 1, &mut b), fmi2OK);
                    // parameters were set to true; the lift-off flags are false before a step
                    let set = v.causality == fmi_cs::Causality::Parameter;
                    assert_eq!(b, set as i32, "{}", v.name);
                }
                fmi_cs::Kind::Integer { .. } => {
                    let mut m = 7;
                    assert_eq!(fmi::fmi2GetInteger(f.c, &vr, 1, &mut m), fmi2OK);
                    assert_eq!(m, 0, "{}: no stroke stop before a step", v.name);
                }
                fmi_cs::Kind::Enumeration { .. } => {
                    let mut m = 0;
                    assert_eq!(fmi::fmi2GetInteger(f.c, &vr, 1, &mut m), fmi2OK);
                    assert_eq!(m, 2);
                }
                _ => {
                    let mut x = f64::NAN;
                    assert_eq!(fmi::fmi2GetReal(f.c, &vr, 1, &mut x), fmi2OK);
                    assert!(x.is_finite(), "{}", v.name);
                }
            }
        }
    }
    // With all four seats occupied the plant has 14 + 4·12 states.
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
}

#[test]
fn exact_and_rk4_agree_to_1e6_relative_on_every_output() {
    let vrs = output_vrs();
    let run = |method: i32| {
        let f = Fmu::new();
        let vr = Fmu::vr("method");
        assert_eq!(unsafe { fmi::fmi2SetInteger(f.c, &vr, 1, &method) }, fmi2OK);
        f.init();
        let mut rows = Vec::new();
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            drive(&f, t);
            assert_eq!(f.step(t, 1e-3), fmi2OK);
            rows.push(f.get_all(&vrs));
        }
        rows
    };
    let (e, r) = (run(1), run(2));
    for j in 0..vrs.len() {
        let scale = e.iter().map(|row| row[j].abs()).fold(0.0, f64::max);
        if scale == 0.0 {
            continue; // unoccupied seats
        }
        let err = e
            .iter()
            .zip(&r)
            .map(|(a, b)| (a[j] - b[j]).abs())
            .fold(0.0, f64::max);
        assert!(
            err <= 1e-6 * scale,
            "{}: max error {err:e} vs scale {scale:e}",
            spec().variables[vrs[j] as usize].name
        );
    }
}

#[test]
fn variable_step_sizes_match_uniform_steps() {
    let vrs = output_vrs();
    let a = Fmu::new();
    let b = Fmu::new();
    a.init();
    b.init();
    drive(&a, 0.3);
    drive(&b, 0.3);
    // a: 10 steps of 1 ms; b: 2, 3, 5 ms
    for k in 0..10 {
        assert_eq!(a.step(k as f64 * 1e-3, 1e-3), fmi2OK);
    }
    let mut t = 0.0;
    for h in [2e-3, 3e-3, 5e-3] {
        assert_eq!(b.step(t, h), fmi2OK);
        t += h;
    }
    for (x, y) in a.get_all(&vrs).iter().zip(b.get_all(&vrs)) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-6), "{x} vs {y}");
    }
}

#[test]
fn state_get_set_serialize_continues_bit_identically() {
    let vrs = output_vrs();
    let f = Fmu::new();
    f.init();
    for k in 0..200 {
        drive(&f, k as f64 * 1e-3);
        assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
    }
    let mut s: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(fmi::fmi2GetFMUstate(f.c, &mut s), fmi2OK);
    }
    let cont = |f: &Fmu| {
        let mut out = Vec::new();
        for k in 200..400 {
            drive(f, k as f64 * 1e-3);
            assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
            out.push(f.get_all(&vrs));
        }
        out
    };
    let first = cont(&f);
    unsafe {
        assert_eq!(fmi::fmi2SetFMUstate(f.c, s), fmi2OK);
    }
    assert_eq!(cont(&f), first, "get/set state");
    // serialize, then restore into a fresh instance
    let bytes = serialize(&f, s);
    let n = bytes.len();
    let g = Fmu::new();
    let mut s2 = restore(&g, &bytes);
    assert_eq!(
        cont(&g),
        first,
        "serialize/deserialize into another instance"
    );
    // a corrupted buffer is rejected, and the instance can be reset
    let mut bad = bytes.clone();
    bad[n / 2] ^= 0x55;
    let mut s3: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(
            fmi::fmi2DeSerializeFMUstate(g.c, bad.as_ptr(), n, &mut s3),
            fmi2Error
        );
        assert!(s3.is_null());
        assert_eq!(
            fmi::fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), n - 9, &mut s3),
            fmi2Error
        );
        assert_eq!(fmi::fmi2Reset(g.c), fmi2OK);
        assert_eq!(fmi::fmi2FreeFMUstate(f.c, &mut s), fmi2OK);
        assert_eq!(fmi::fmi2FreeFMUstate(g.c, &mut s2), fmi2OK);
        assert!(s.is_null());
    }
}

#[test]
fn directional_derivatives_are_the_feedthrough_matrix() {
    let f = Fmu::new();
    f.init();
    let lin = fmu_plant::model::PlantParams::default().build().unwrap();
    let known: Vec<u32> = (1..=4).map(|i| Fmu::vr(&format!("F{i}"))).collect();
    let unknown = [Fmu::vr("a1"), Fmu::vr("head1.az"), Fmu::vr("sensor.a2")];
    let dk = [1.0, 0.0, 0.0, 0.0];
    let mut du = [f64::NAN; 3];
    unsafe {
        assert_eq!(
            fmi::fmi2GetDirectionalDerivative(
                f.c,
                unknown.as_ptr(),
                3,
                known.as_ptr(),
                4,
                dk.as_ptr(),
                du.as_mut_ptr()
            ),
            fmi2OK
        );
    }
    let a1 = lin.output_index("a1").unwrap();
    assert_eq!(du[0], lin.d[(a1, 4)]);
    assert!(
        du[0] > 0.0,
        "a force pushing the body up accelerates it upward"
    );
    assert_eq!(du[1], 0.0);
    assert_eq!(du[2], 0.0);
}

#[test]
fn outputs_see_the_force_just_set_and_sensors_do_not() {
    let f = Fmu::new();
    f.init();
    assert_eq!(f.get("a1"), 0.0);
    assert_eq!(f.set("F1", 1000.0), fmi2OK);
    let a1 = f.get("a1");
    assert!(a1 > 0.0, "a1 reacts to F1 at once: {a1}");
    assert_eq!(
        f.get("sensor.a1"),
        0.0,
        "the sampled sensor waits for the step"
    );
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
    let s = f.get("sensor.a1");
    assert_eq!(
        s,
        f.get("a1"),
        "after the step the sensor holds a1 with the held force"
    );
}

#[test]
fn misuse_is_an_error_and_reset_recovers() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(
            fmi::fmi2DoStep(f.c, 0.0, 1e-3, 0),
            fmi2Error,
            "doStep before initialization"
        );
        assert_eq!(fmi::fmi2Reset(f.c), fmi2OK);
        let vr = 100_000u32;
        let mut v = 0.0;
        assert_eq!(fmi::fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(
            fmi::fmi2GetReal(f.c, &vr, 1, &mut v),
            fmi2Error,
            "unknown vr"
        );
        assert_eq!(fmi::fmi2Reset(f.c), fmi2OK);
        assert_eq!(
            fmi::fmi2GetReal(f.c, null(), 1, null_mut()),
            fmi2Error,
            "NULL arrays"
        );
        assert_eq!(fmi::fmi2Reset(f.c), fmi2OK);
        assert_eq!(f.set("Mb", -5.0), fmi2OK);
        assert_eq!(fmi::fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(
            fmi::fmi2ExitInitializationMode(f.c),
            fmi2Error,
            "negative mass"
        );
        assert_eq!(fmi::fmi2Reset(f.c), fmi2OK);
        assert_eq!(f.set("F1", f64::NAN), fmi2Error, "NaN input");
        assert_eq!(fmi::fmi2Reset(f.c), fmi2OK);
        f.init();
        assert_eq!(
            f.set("Kf", 1.0),
            fmi2Error,
            "fixed parameter after initialization"
        );
        assert_eq!(fmi::fmi2Reset(f.c), fmi2OK);
        f.init();
        assert_eq!(f.step(0.0, 1e-3), fmi2OK);
        assert_eq!(f.step(0.5, 1e-3), fmi2Error, "skipping time");
        assert_eq!(fmi::fmi2Reset(f.c), fmi2OK);
        f.init();
        assert_eq!(f.step(0.0, -1.0), fmi2Error);
        assert_eq!(
            fmi::fmi2DoStep(null_mut(), 0.0, 1e-3, 0),
            fmi2Error,
            "NULL component"
        );
        let g = CString::new("{wrong}").unwrap();
        let n = CString::new("x").unwrap();
        let cb = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        };
        assert!(fmi::fmi2Instantiate(n.as_ptr(), 1, g.as_ptr(), null(), &cb, 0, 0).is_null());
        let gg = guid();
        let me = fmi::fmi2Instantiate(n.as_ptr(), 0, gg.as_ptr(), null(), &cb, 0, 0);
        assert!(!me.is_null(), "Model Exchange");
        assert_eq!(fmi::fmi2DoStep(me, 0.0, 1e-3, 1), fmi2Error, "doStep on ME");
        fmi::fmi2FreeInstance(me);
        assert!(fmi::fmi2Instantiate(n.as_ptr(), 2, gg.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(fmi::fmi2Instantiate(n.as_ptr(), 1, gg.as_ptr(), null(), null(), 0, 0).is_null());
    }
    // ...and after all of that a correct run works.
    assert_eq!(f.reset_and_run(), fmi2OK);
}

impl Fmu {
    fn reset_and_run(&self) -> fmi2Status {
        unsafe { fmi::fmi2Reset(self.c) };
        self.init();
        drive(self, 0.0);
        self.step(0.0, 1e-3)
    }
}

#[test]
fn instances_on_threads_match_serial_runs() {
    let run = |seed: usize| {
        let f = Fmu::new();
        f.init();
        let vrs = output_vrs();
        let mut last = Vec::new();
        for k in 0..300 {
            let t = k as f64 * 1e-3;
            drive(&f, t + seed as f64);
            assert_eq!(f.step(t, 1e-3), fmi2OK);
            last = f.get_all(&vrs);
        }
        last
    };
    let serial: Vec<_> = (0..8).map(run).collect();
    let threads: Vec<_> = (0..8).map(|s| std::thread::spawn(move || run(s))).collect();
    for (h, s) in threads.into_iter().zip(serial) {
        assert_eq!(h.join().unwrap(), s);
    }
}

#[test]
fn parameters_set_before_initialization_change_the_model() {
    let run = |name: Option<(&str, f64)>| {
        let f = Fmu::new();
        if let Some((n, v)) = name {
            assert_eq!(f.set(n, v), fmi2OK);
        }
        f.init();
        assert_eq!(f.set("F1", 1000.0), fmi2OK);
        let a0 = f.get("a1");
        for k in 0..200 {
            assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
        }
        (a0, f.get("head1.az"), f.get("zs1"))
    };
    let base = run(None);
    let heavier = run(Some(("Mb", 2500.0)));
    // a1 = F (1/Mb + (Tf/2)²/Ir + Lf²/Ip): only the heave term changes with Mb
    let expected = 1000.0 * (1.0 / 1900.0 - 1.0 / 2500.0);
    assert!(
        (base.0 - heavier.0 - expected).abs() < 1e-12,
        "{heavier:?} vs {base:?}"
    );
    assert_ne!(heavier.2, base.2);
    let softer = run(Some(("passenger1.kp3", 50000.0)));
    assert_eq!(
        softer.0, base.0,
        "the passenger does not load the body (one-way coupling)"
    );
    assert_ne!(softer.1, base.1, "the passenger's own response changes");
    let rk4 = {
        let f = Fmu::new();
        let m = Fmu::vr("method");
        assert_eq!(unsafe { fmi::fmi2SetInteger(f.c, &m, 1, &2) }, fmi2OK);
        assert_eq!(f.set("rk4_step", 5e-4), fmi2OK);
        f.init();
        assert_eq!(f.set("F1", 1000.0), fmi2OK);
        for k in 0..200 {
            assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK);
        }
        f.get("zs1")
    };
    assert!(
        (rk4 - base.2).abs() < 1e-6 * base.2.abs(),
        "{rk4} vs {}",
        base.2
    );
}

#[test]
fn rk4_work_per_step_is_bounded() {
    let f = Fmu::new();
    let m = Fmu::vr("method");
    assert_eq!(unsafe { fmi::fmi2SetInteger(f.c, &m, 1, &2) }, fmi2OK);
    assert_eq!(f.set("rk4_step", 1e-300), fmi2Error, "absurd internal step");
    unsafe { fmi::fmi2Reset(f.c) };
    assert_eq!(unsafe { fmi::fmi2SetInteger(f.c, &m, 1, &2) }, fmi2OK);
    f.init();
    assert_eq!(
        f.step(0.0, 1e6),
        fmi2Error,
        "1e9 sub-steps would hang the host"
    );
}

// ---- the range of validity of the linear model: stroke limits and tyre lift-off ----

/// Messages logged by one instance: (status, category, message).
type Logged = std::sync::Mutex<Vec<(i32, String, String)>>;

/// A logger with the six register arguments of the variadic `fmi2CallbackLogger` (as in
/// src/fuzz_driver.rs: on x86-64 and AArch64 Linux the one variadic `char*` arrives
/// like a fixed argument; the layer always passes the format "%s" and the message).
unsafe extern "C" fn record6(
    env: *mut std::ffi::c_void,
    _name: *const c_char,
    status: std::ffi::c_int,
    category: *const c_char,
    _fmt: *const c_char,
    msg: *const c_char,
) {
    let logged = &*(env as *const Logged);
    let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    logged.lock().unwrap().push((status, s(category), s(msg)));
}

impl Fmu {
    /// An instance whose log messages are recorded in `logged` (which must outlive it).
    fn with_log(logged: &Logged) -> Fmu {
        // SAFETY: same register ABI as the variadic type on the supported targets (see above).
        let logger = Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(
                    *mut std::ffi::c_void,
                    *const c_char,
                    std::ffi::c_int,
                    *const c_char,
                    *const c_char,
                    *const c_char,
                ),
                unsafe extern "C" fn(
                    *mut std::ffi::c_void,
                    *const c_char,
                    fmi2Status,
                    *const c_char,
                    *const c_char,
                    ...
                ),
            >(record6)
        });
        let cb = Box::new(fmi2CallbackFunctions {
            logger,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: logged as *const Logged as *mut std::ffi::c_void,
        });
        let name = CString::new("plant").unwrap();
        let g = guid();
        let c = unsafe { fmi::fmi2Instantiate(name.as_ptr(), 1, g.as_ptr(), null(), &*cb, 0, 0) };
        assert!(!c.is_null());
        Fmu { c, _cb: cb }
    }
    fn liftoff(&self, wheel: usize) -> bool {
        let vr = Self::vr(&format!("wheel{wheel}.liftoff"));
        let mut b = -1;
        assert_eq!(
            unsafe { fmi::fmi2GetBoolean(self.c, &vr, 1, &mut b) },
            fmi2OK
        );
        assert!(b == 0 || b == 1);
        b == 1
    }
    fn stroke_stop(&self, wheel: usize) -> i32 {
        let vr = Self::vr(&format!("wheel{wheel}.stroke_stop"));
        let mut m = 7;
        assert_eq!(
            unsafe { fmi::fmi2GetInteger(self.c, &vr, 1, &mut m) },
            fmi2OK
        );
        m
    }
}

fn warnings(logged: &Logged) -> Vec<String> {
    logged
        .lock()
        .unwrap()
        .iter()
        .filter(|(s, c, _)| *s == fmi2Warning as i32 && c == "logStatusWarning")
        .map(|(_, _, m)| m.clone())
        .collect()
}

/// Steps `n` steps of 1 ms from `t0`, returning each step's status and wheel 1's flags after it.
fn run_flags(f: &Fmu, t0: f64, n: usize) -> Vec<(fmi2Status, bool, i32)> {
    (0..n)
        .map(|k| {
            let s = f.step(t0 + k as f64 * 1e-3, 1e-3);
            (s, f.liftoff(1), f.stroke_stop(1))
        })
        .collect()
}

#[test]
fn a_pothole_lifts_the_wheel_off_with_one_warning_per_excursion() {
    let logged = Logged::default();
    let f = Fmu::with_log(&logged);
    f.init();
    let delta = f.get("wheel1.static_tyre_deflection");
    assert!((delta - 0.020_576_74).abs() < 1e-8, "{delta}");
    // a 5 cm drop of the road under wheel 1: the tyre deformation jumps to -5 cm < -delta
    assert_eq!(f.set("zr1", -0.05), fmi2OK);
    let run = run_flags(&f, 0.0, 500);
    assert_eq!(
        run[0],
        (fmi2Warning, true, 0),
        "the first step ends lifted off"
    );
    let statuses: Vec<_> = run.iter().map(|r| r.0).collect();
    assert_eq!(
        statuses.iter().filter(|s| **s == fmi2Warning).count(),
        1,
        "one fmi2Warning for the excursion"
    );
    assert!(statuses.iter().all(|s| *s == fmi2OK || *s == fmi2Warning));
    let lifted = run.iter().take_while(|r| r.1).count();
    assert!(
        (2..100).contains(&lifted),
        "the wheel falls back within 0.1 s: {lifted} steps"
    );
    assert!(
        run[lifted..].iter().all(|r| !r.1),
        "back on the road for good"
    );
    assert!(
        run.iter().all(|r| r.2 == 0),
        "no stroke stop on a 5 cm drop"
    );
    assert!((2..=4).all(|w| !f.liftoff(w)));
    let w = warnings(&logged);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("wheel 1 (front-left) tyre lifted off at t = 0.001000 s")
            && w[0].contains(
                "zt1 = -0.049872 m is below -wheel1.static_tyre_deflection = -0.020577 m"
            ),
        "{}",
        w[0]
    );
    // a second drop is a second excursion: one more warning
    assert_eq!(f.set("zr1", -0.10), fmi2OK);
    assert_eq!(f.step(0.5, 1e-3), fmi2Warning);
    assert!(f.liftoff(1));
    assert_eq!(warnings(&logged).len(), 2);
    // fmi2Reset clears the flags
    unsafe { assert_eq!(fmi::fmi2Reset(f.c), fmi2OK) };
    f.init();
    assert!(!f.liftoff(1));
}

#[test]
fn a_bump_reaches_the_compression_stop_and_a_limit_of_zero_disables_it() {
    let run = |limit: Option<f64>| {
        let logged = Logged::default();
        let f = Fmu::with_log(&logged);
        if let Some(l) = limit {
            assert_eq!(f.set("stroke_limit_compression", l), fmi2OK);
        }
        f.init();
        // a 15 cm step up under wheel 1: the wheel rises faster than the body (and then
        // bounces off the road: a lift-off warning, not counted here)
        assert_eq!(f.set("zr1", 0.15), fmi2OK);
        let r = run_flags(&f, 0.0, 300);
        let w: Vec<String> = warnings(&logged)
            .into_iter()
            .filter(|m| m.contains("wheel 1 ") && m.contains(" stop "))
            .collect();
        (r, w)
    };
    let (r, w) = run(None);
    let first = r
        .iter()
        .position(|x| x.2 == -1)
        .expect("reaches the bump stop");
    assert_eq!(r[first].0, fmi2Warning);
    assert!(r.iter().all(|x| x.2 <= 0), "never on the rebound stop");
    assert!(r.last().unwrap().2 == 0, "back within the travel");
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("compression (bump) stop")
            && w[0].contains("limit -0.08 m (stroke_limit_compression)"),
        "{}",
        w[0]
    );
    let (r, w) = run(Some(0.0));
    assert!(r.iter().all(|x| x.2 == 0), "0 disables the check");
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn invalid_stroke_limits_are_errors_and_tunable_ones_apply() {
    let logged = Logged::default();
    let f = Fmu::with_log(&logged);
    assert_eq!(f.set("stroke_limit_compression", -0.01), fmi2Error);
    let last = logged.lock().unwrap().last().cloned().unwrap();
    assert_eq!(last.0, fmi2Error as i32);
    assert!(
        last.2
            .contains("stroke_limit_compression must be finite and >= 0 m"),
        "{}",
        last.2
    );
    unsafe { assert_eq!(fmi::fmi2Reset(f.c), fmi2OK) };
    assert_eq!(f.set("stroke_limit_extension", f64::NAN), fmi2Error);
    unsafe { assert_eq!(fmi::fmi2Reset(f.c), fmi2OK) };
    assert_eq!(f.get_start("stroke_limit_extension"), 0.08);
    f.init();
    // tunable in stepComplete: a tight extension limit flags the next step's rebound
    assert_eq!(f.set("stroke_limit_extension", -1.0), fmi2Error);
    unsafe { assert_eq!(fmi::fmi2Reset(f.c), fmi2OK) };
    f.init();
    assert_eq!(f.set("stroke_limit_extension", 1e-4), fmi2OK);
    assert_eq!(f.set("zr1", -0.01), fmi2OK);
    let r = run_flags(&f, 0.0, 50);
    assert!(
        r.iter().any(|x| x.2 == 1),
        "the 0.1 mm rebound limit is reached"
    );
    assert_eq!(f.get("stroke_limit_extension"), 1e-4);
}

impl Fmu {
    /// A parameter's value before anything is set (read in initialization mode).
    fn get_start(&self, name: &str) -> f64 {
        unsafe {
            assert_eq!(
                fmi::fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0),
                fmi2OK
            );
            assert_eq!(fmi::fmi2EnterInitializationMode(self.c), fmi2OK);
        }
        let v = self.get(name);
        unsafe { assert_eq!(fmi::fmi2Reset(self.c), fmi2OK) };
        v
    }
}

#[test]
fn the_flags_survive_get_set_and_serialized_fmu_states() {
    let logged = Logged::default();
    let f = Fmu::with_log(&logged);
    f.init();
    assert_eq!(f.set("zr1", -0.05), fmi2OK);
    assert_eq!(f.step(0.0, 1e-3), fmi2Warning);
    assert!(f.liftoff(1));
    let mut s: fmi2FMUstate = null_mut();
    unsafe { assert_eq!(fmi::fmi2GetFMUstate(f.c, &mut s), fmi2OK) };
    let cont = |f: &Fmu| run_flags(f, 1e-3, 200);
    let first = cont(&f);
    assert!(!first.last().unwrap().1, "back on the road");
    unsafe { assert_eq!(fmi::fmi2SetFMUstate(f.c, s), fmi2OK) };
    assert!(f.liftoff(1), "the restored state is lifted off");
    let again = cont(&f);
    assert_eq!(again, first, "the same excursion: no second warning");
    assert_eq!(warnings(&logged).len(), 1);
    // serialized into another instance
    let bytes = serialize(&f, s);
    let logged_g = Logged::default();
    let g = Fmu::with_log(&logged_g);
    let mut s2 = restore(&g, &bytes);
    assert!(g.liftoff(1));
    assert_eq!(cont(&g), first);
    assert!(warnings(&logged_g).is_empty());
    unsafe {
        assert_eq!(fmi::fmi2FreeFMUstate(f.c, &mut s), fmi2OK);
        assert_eq!(fmi::fmi2FreeFMUstate(g.c, &mut s2), fmi2OK);
    }
}
