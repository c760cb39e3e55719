//! The FMI 2.0 co-simulation and Model Exchange state machines of the layer, on a tiny model
//! (a first-order lag y' = (gain·u − y)/τ, whose state y is its output), called through the
//! same generic C functions the FMUs export.

use fmi_cs::ffi::{fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2Status};
use fmi_cs::spec::{Causality, Initial, Kind, Variability};
use fmi_cs::*;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use fmi2Status::*;

#[derive(Clone, Copy)]
enum B {
    U,
    Y,
    Tau,
    Gain,
    DerY,
}

#[derive(Clone)]
struct Lag {
    u: f64,
    y: f64,
    tau: f64,
    gain: f64,
}

impl FmuModel for Lag {
    type Binding = B;
    const STATE_VERSION: u32 = 1;
    fn spec() -> &'static Described<B> {
        static S: OnceLock<Described<B>> = OnceLock::new();
        S.get_or_init(|| {
            let mut gain = Variable::real_parameter("gain", "", 1.0, "tunable gain", B::Gain);
            gain.variability = Variability::Tunable;
            Described::new(ModelSpec::new(
                "Lag",
                "Lag",
                "first-order lag",
                "1",
                Capabilities {
                    model_exchange: true,
                    can_handle_variable_communication_step_size: true,
                    can_get_and_set_fmu_state: true,
                    can_serialize_fmu_state: true,
                    provides_directional_derivative: false,
                },
                None,
                vec![UnitDef::new("s", [0, 0, 1, 0, 0, 0, 0, 0])],
                vec![],
                vec![
                    Variable::real_input("u", "", 0.0, "input", B::U),
                    Variable::real_output("y", "", "output", vec![], B::Y),
                    Variable::real_parameter("tau", "s", 0.5, "time constant", B::Tau),
                    gain,
                    Variable::real_derivative("der(y)", "", "dy/dt", 1, vec![0, 1], B::DerY),
                ],
            ))
        })
    }
    fn instantiate(_: &InstanceContext, _: &Log) -> Result<Self, ModelError> {
        Ok(Lag {
            u: 0.0,
            y: 0.0,
            tau: 0.5,
            gain: 1.0,
        })
    }
    fn get_real(&mut self, b: B) -> Result<f64, ModelError> {
        Ok(match b {
            B::U => self.u,
            B::Y => self.y,
            B::Tau => self.tau,
            B::Gain => self.gain,
            B::DerY => (self.gain * self.u - self.y) / self.tau,
        })
    }
    fn set_real(&mut self, b: B, v: f64) -> Result<(), ModelError> {
        match b {
            B::U => self.u = v,
            B::Tau => self.tau = v,
            B::Gain => self.gain = v,
            B::Y | B::DerY => return Err(ModelError::NotSettable),
        }
        Ok(())
    }
    fn exit_initialization(&mut self, _: &Log) -> Result<(), ModelError> {
        if self.tau > 0.0 {
            Ok(())
        } else {
            Err(ModelError::InvalidParameter {
                name: "tau".into(),
                value: self.tau,
                reason: "must be > 0".into(),
            })
        }
    }
    fn do_step(&mut self, _t: f64, h: f64, _: &Log) -> Result<StepStatus, StepError> {
        if self.u.abs() > 1e300 {
            return Err(StepError::Discard(ModelError::NotFinite { what: "y" }));
        }
        let a = (-h / self.tau).exp();
        self.y = a * self.y + (1.0 - a) * self.gain * self.u;
        Ok(StepStatus::Ok)
    }
    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), ModelError> {
        x[0] = self.y;
        Ok(())
    }
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), ModelError> {
        self.y = x[0];
        Ok(())
    }
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), ModelError> {
        dx[0] = (self.gain * self.u - self.y) / self.tau;
        Ok(())
    }
    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), ModelError> {
        out.put_f64s(&[self.u, self.y, self.tau, self.gain]);
        Ok(())
    }
    fn load_state(&mut self, r: &mut ByteReader<'_>) -> Result<(), ModelError> {
        let mut v = [0.0; 4];
        r.f64s_into(&mut v)?;
        [self.u, self.y, self.tau, self.gain] = v;
        Ok(())
    }
}

fmi_cs::export_fmi2!(Lag);
use __fmi2_exports as f;

fn new() -> fmi2Component {
    new_as(1)
}

/// An instance for `fmu_type` (0 Model Exchange, 1 co-simulation).
fn new_as(fmu_type: i32) -> fmi2Component {
    let cb = Box::leak(Box::new(fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }));
    let guid = CString::new(Lag::spec().xml_and_guid().unwrap().1).unwrap();
    let name = CString::new("lag").unwrap();
    let c = unsafe { f::fmi2Instantiate(name.as_ptr(), fmu_type, guid.as_ptr(), null(), cb, 0, 0) };
    assert!(!c.is_null());
    c
}

fn set(c: fmi2Component, vr: u32, v: f64) -> fmi2Status {
    unsafe { f::fmi2SetReal(c, &vr, 1, &v) }
}

fn get(c: fmi2Component, vr: u32) -> (fmi2Status, f64) {
    let mut v = f64::NAN;
    let s = unsafe { f::fmi2GetReal(c, &vr, 1, &mut v) };
    (s, v)
}

fn init(c: fmi2Component) {
    unsafe {
        assert_eq!(f::fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 10.0), fmi2OK);
        assert_eq!(f::fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(f::fmi2ExitInitializationMode(c), fmi2OK);
    }
}

#[test]
fn a_correct_run() {
    let c = new();
    init(c);
    assert_eq!(set(c, 0, 1.0), fmi2OK);
    for k in 0..1000 {
        assert_eq!(
            unsafe { f::fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1) },
            fmi2OK
        );
    }
    let (s, y) = get(c, 1);
    assert_eq!(s, fmi2OK);
    assert!((y - (1.0 - (-2.0f64).exp())).abs() < 1e-12, "{y}");
    unsafe {
        assert_eq!(f::fmi2Terminate(c), fmi2OK);
        f::fmi2FreeInstance(c);
    }
}

#[test]
fn calls_in_forbidden_states_are_errors() {
    let c = new();
    unsafe {
        // instantiated: no get, no doStep, no exit, no terminate
        assert_eq!(get(c, 1).0, fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(f::fmi2DoStep(c, 0.0, 1e-3, 0), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(f::fmi2ExitInitializationMode(c), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(f::fmi2Terminate(c), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        // initialization mode: no second enter, no setup, no doStep
        assert_eq!(f::fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(f::fmi2EnterInitializationMode(c), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(f::fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(f::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        // after an error only reset/free/get are allowed
        assert_eq!(f::fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(f::fmi2DoStep(c, 0.0, 1e-3, 0), fmi2Error);
        assert_eq!(
            f::fmi2ExitInitializationMode(c),
            fmi2Error,
            "still in the error state"
        );
        assert_eq!(
            get(c, 2),
            (fmi2OK, 0.5),
            "get is allowed in the error state"
        );
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        // slave initialized: fixed parameters are frozen, tunable ones and inputs are not
        init(c);
        assert_eq!(set(c, 3, 2.0), fmi2OK, "tunable");
        assert_eq!(set(c, 0, 2.0), fmi2OK, "input");
        assert_eq!(set(c, 2, 2.0), fmi2Error, "fixed");
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        init(c);
        assert_eq!(set(c, 1, 2.0), fmi2Error, "an output is never set");
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        // terminated: only reset/free/get
        init(c);
        assert_eq!(f::fmi2Terminate(c), fmi2OK);
        assert_eq!(f::fmi2DoStep(c, 0.0, 1e-3, 0), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        init(c);
        assert_eq!(f::fmi2DoStep(c, 0.0, 1e-3, 0), fmi2OK);
        f::fmi2FreeInstance(c);
    }
}

#[test]
fn step_arguments_are_checked() {
    let c = new();
    unsafe {
        for (t, h) in [
            (0.0, 0.0),
            (0.0, -1e-3),
            (0.0, f64::NAN),
            (0.0, f64::INFINITY),
            (f64::NAN, 1e-3),
            (0.5, 1e-3),
            (0.0, 11.0),
        ] {
            init(c);
            assert_eq!(f::fmi2DoStep(c, t, h, 0), fmi2Error, "t={t} h={h}");
            assert_eq!(f::fmi2Reset(c), fmi2OK);
        }
        init(c);
        assert_eq!(f::fmi2DoStep(c, 0.0, 1e-3, 0), fmi2OK);
        assert_eq!(f::fmi2DoStep(c, 0.0, 1e-3, 0), fmi2Error, "repeating time");
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        init(c);
        assert_eq!(set(c, 0, 1e301), fmi2OK);
        assert_eq!(f::fmi2DoStep(c, 0.0, 1e-3, 0), fmi2Discard);
        assert_eq!(
            f::fmi2DoStep(c, 1e-3, 1e-3, 0),
            fmi2Error,
            "stepFailed allows no step"
        );
        let mut t = 0.0;
        assert_eq!(f::fmi2GetRealStatus(c, 2, &mut t), fmi2Error, "error state");
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        f::fmi2FreeInstance(c);
    }
}

#[test]
fn invalid_parameters_and_values() {
    let c = new();
    unsafe {
        assert_eq!(set(c, 2, -1.0), fmi2OK);
        assert_eq!(f::fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(f::fmi2ExitInitializationMode(c), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(set(c, 0, f64::NAN), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(set(c, 99, 1.0), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        let vr = 0u32;
        let mut i = 0;
        init(c);
        assert_eq!(
            f::fmi2GetInteger(c, &vr, 1, &mut i),
            fmi2Error,
            "wrong type"
        );
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        init(c);
        assert_eq!(f::fmi2GetReal(c, null(), 2, null_mut()), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        init(c);
        assert_eq!(
            f::fmi2GetReal(c, null(), 0, null_mut()),
            fmi2OK,
            "empty arrays may be NULL"
        );
        assert_eq!(
            f::fmi2EnterEventMode(c),
            fmi2Error,
            "Model Exchange function"
        );
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        f::fmi2FreeInstance(c);
        f::fmi2FreeInstance(null_mut());
        assert_eq!(f::fmi2Reset(null_mut()), fmi2Error);
    }
}

#[test]
fn fmu_state_round_trip_and_rejection() {
    let c = new();
    init(c);
    unsafe {
        assert_eq!(set(c, 0, 1.0), fmi2OK);
        assert_eq!(f::fmi2DoStep(c, 0.0, 0.1, 0), fmi2OK);
        let mut s = null_mut();
        assert_eq!(f::fmi2GetFMUstate(c, &mut s), fmi2OK);
        let y1 = get(c, 1).1;
        assert_eq!(f::fmi2DoStep(c, 0.1, 0.1, 0), fmi2OK);
        let y2 = get(c, 1).1;
        assert_eq!(f::fmi2SetFMUstate(c, s), fmi2OK);
        assert_eq!(get(c, 1).1, y1);
        assert_eq!(f::fmi2DoStep(c, 0.1, 0.1, 0), fmi2OK, "time restored too");
        assert_eq!(get(c, 1).1, y2);
        let mut n = 0;
        assert_eq!(f::fmi2SerializedFMUstateSize(c, s, &mut n), fmi2OK);
        let mut buf: Vec<c_char> = vec![0; n];
        assert_eq!(
            f::fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), n - 1),
            fmi2Error,
            "buffer too small"
        );
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(f::fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), n), fmi2OK);
        let mut s2 = null_mut();
        let junk: Vec<c_char> = (0..n).map(|i| (i * 7919 % 251) as u8 as c_char).collect();
        assert_eq!(
            f::fmi2DeSerializeFMUstate(c, junk.as_ptr(), n, &mut s2),
            fmi2Error
        );
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(
            f::fmi2DeSerializeFMUstate(c, buf.as_ptr(), n, &mut s2),
            fmi2OK
        );
        assert_eq!(f::fmi2SetFMUstate(c, s2), fmi2OK);
        assert_eq!(get(c, 1).1, y1);
        assert_eq!(f::fmi2FreeFMUstate(c, &mut s), fmi2OK);
        assert_eq!(f::fmi2SetFMUstate(c, null_mut()), fmi2Error);
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        assert_eq!(f::fmi2FreeFMUstate(c, &mut s2), fmi2OK);
        f::fmi2FreeInstance(c);
    }
}

#[test]
fn instantiate_checks_its_arguments() {
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    let guid = CString::new(Lag::spec().xml_and_guid().unwrap().1).unwrap();
    let name = CString::new("lag").unwrap();
    let empty = CString::new("").unwrap();
    let bad = CString::new("{nope}").unwrap();
    let uri = CString::new("file:///tmp/x%20y").unwrap();
    unsafe {
        assert!(f::fmi2Instantiate(name.as_ptr(), 1, bad.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(f::fmi2Instantiate(name.as_ptr(), 1, null(), null(), &cb, 0, 0).is_null());
        assert!(f::fmi2Instantiate(name.as_ptr(), 2, guid.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(f::fmi2Instantiate(name.as_ptr(), -1, guid.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(f::fmi2Instantiate(empty.as_ptr(), 1, guid.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(f::fmi2Instantiate(null(), 1, guid.as_ptr(), null(), &cb, 0, 0).is_null());
        assert!(
            f::fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), null(), null(), 0, 0).is_null()
        );
        let c = f::fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), &cb, 0, 1);
        assert!(!c.is_null());
        f::fmi2FreeInstance(c);
    }
}

#[test]
fn generated_xml_is_valid_and_lists_the_table() {
    let (xml, guid) = Lag::spec().xml_and_guid().unwrap();
    let d = modeldescription::FmiModelDescription::from_xml(xml).unwrap();
    assert_eq!(d.guid, guid);
    assert!(d.validate().is_empty(), "{:?}", d.validate());
    assert_eq!(d.model_variables.variables.len(), 5);
    assert!(d.model_exchange.is_some());
    assert_eq!(d.model_structure.derivatives[0].index, 5);
    assert_eq!(
        d.model_structure.derivatives[0].dependencies,
        Some(vec![1, 2])
    );
    assert_eq!(d.model_structure.outputs[0].index, 2);
    assert_eq!(d.model_structure.outputs[0].dependencies, Some(vec![]));
    let _ = (
        Causality::Input,
        Initial::Exact,
        Kind::Boolean { start: None },
    );
}

/// A serialized state of a fresh, initialized instance with one field overwritten and the
/// checksum recomputed (what a corrupted-but-consistent or hand-made buffer looks like).
fn crafted_state(patch: impl Fn(&mut Vec<u8>, usize)) -> Vec<c_char> {
    let c = new();
    init(c);
    unsafe {
        let mut s = null_mut();
        assert_eq!(f::fmi2GetFMUstate(c, &mut s), fmi2OK);
        let mut n = 0;
        assert_eq!(f::fmi2SerializedFMUstateSize(c, s, &mut n), fmi2OK);
        let mut buf: Vec<c_char> = vec![0; n];
        assert_eq!(f::fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), n), fmi2OK);
        assert_eq!(f::fmi2FreeFMUstate(c, &mut s), fmi2OK);
        f::fmi2FreeInstance(c);
        let mut b: Vec<u8> = buf.iter().map(|x| *x as u8).collect();
        let guid = Lag::spec().xml_and_guid().unwrap().1.len();
        // magic, format, "Lag", guid, model state version -> the machine state byte
        let at = 8 + 4 + (8 + 3) + (8 + guid) + 4;
        patch(&mut b, at);
        let body = b.len() - 8;
        let sum = fmi_cs::bytes::fnv1a(&b[..body]);
        b[body..].copy_from_slice(&sum.to_le_bytes());
        b.iter().map(|x| *x as c_char).collect()
    }
}

fn deserialize(c: fmi2Component, buf: &[c_char]) -> fmi2Status {
    let mut s = null_mut();
    let st = unsafe { f::fmi2DeSerializeFMUstate(c, buf.as_ptr(), buf.len(), &mut s) };
    if !s.is_null() {
        unsafe {
            assert_eq!(f::fmi2SetFMUstate(c, s), fmi2OK);
            assert_eq!(f::fmi2FreeFMUstate(c, &mut s), fmi2OK);
        }
    }
    st
}

#[test]
fn a_state_buffer_cannot_claim_the_fatal_state() {
    // A checksum-valid buffer with machine state 'fatal' (6) must be rejected: applied, it would
    // leave an instance that even fmi2Reset refuses.
    let fatal = crafted_state(|b, at| b[at] = 6);
    let c = new();
    assert_eq!(deserialize(c, &fatal), fmi2Error);
    assert_eq!(unsafe { f::fmi2Reset(c) }, fmi2OK);
    init(c);
    // An unchanged buffer (machine state stepComplete) is still accepted.
    let ok = crafted_state(|_, _| {});
    assert_eq!(deserialize(c, &ok), fmi2OK);
    assert_eq!(unsafe { f::fmi2DoStep(c, 0.0, 0.1, 1) }, fmi2OK);
    unsafe { f::fmi2FreeInstance(c) };
}

#[test]
fn a_state_buffer_with_a_non_finite_time_is_rejected() {
    // A NaN time must be rejected: with it every currentCommunicationPoint would pass the
    // "continues the FMU's time" check of fmi2DoStep (NaN comparisons are false).
    let c = new();
    init(c);
    for (what, off) in [("time", 2), ("start time", 10)] {
        for v in [f64::NAN, f64::INFINITY] {
            let buf =
                crafted_state(|b, at| b[at + off..at + off + 8].copy_from_slice(&v.to_le_bytes()));
            assert_eq!(deserialize(c, &buf), fmi2Error, "{what} = {v}");
            assert_eq!(unsafe { f::fmi2Reset(c) }, fmi2OK);
            init(c);
        }
    }
    // A negative tolerance is as invalid in a buffer as in fmi2SetupExperiment.
    let buf = crafted_state(|b, at| b[at + 26..at + 34].copy_from_slice(&(-1.0f64).to_le_bytes()));
    assert_eq!(deserialize(c, &buf), fmi2Error);
    assert_eq!(unsafe { f::fmi2Reset(c) }, fmi2OK);
    init(c);
    // A co-simulation state that claims to be of a Model Exchange instance.
    let buf = crafted_state(|b, at| b[at + 1] = 0);
    assert_eq!(deserialize(c, &buf), fmi2Error);
    unsafe { f::fmi2FreeInstance(c) };
}

/// The model's typed errors reach the layer's messages: the failing function, the variable
/// and the model's `Display` text, with the status and state FMI 2.0 prescribes.
#[test]
fn model_errors_become_the_logged_messages() {
    use fmi_cs::instance::{Failure, Instance, Interface, State};
    let ctx = InstanceContext {
        instance_name: "lag".into(),
        resource_dir: Err("none".into()),
        visible: false,
    };
    let mut i = Instance::<Lag>::new(ctx, Log::silent(), Interface::CoSimulation).unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    let tau = Lag::spec().vr("tau").unwrap();
    i.set_real(&[tau], &[-1.0]).unwrap();
    match i.exit_initialization_mode() {
        Err(Failure::Error(m)) => assert_eq!(m, "invalid parameter tau = -1: must be > 0"),
        other => panic!("{other:?}"),
    }
    i.reset().unwrap();
    i.setup_experiment(None, 0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let u = Lag::spec().vr("u").unwrap();
    i.set_real(&[u], &[1e301]).unwrap();
    let r = i.do_step(0.0, 0.1);
    match &r {
        Err(Failure::Discard(m)) => {
            assert_eq!(m, "y is no longer finite (inputs too large?)")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(i.finish("fmi2DoStep", r), fmi2Discard);
    assert_eq!(i.state(), State::StepFailed);
}

fn event_info() -> fmi2EventInfo {
    fmi2EventInfo {
        newDiscreteStatesNeeded: 1,
        terminateSimulation: 1,
        nominalsOfContinuousStatesChanged: 1,
        valuesOfContinuousStatesChanged: 1,
        nextEventTimeDefined: 1,
        nextEventTime: -1.0,
    }
}

/// A Model Exchange instance through initialization and the initial event iteration, in
/// continuous-time mode at t = 0.
fn init_me(c: fmi2Component) {
    unsafe {
        init(c);
        let mut e = event_info();
        assert_eq!(f::fmi2NewDiscreteStates(c, &mut e), fmi2OK);
        assert_eq!(
            (
                e.newDiscreteStatesNeeded,
                e.terminateSimulation,
                e.nextEventTimeDefined
            ),
            (0, 0, 0)
        );
        assert_eq!(f::fmi2EnterContinuousTimeMode(c), fmi2OK);
    }
}

/// An importer's integration loop (explicit Euler, as fmpy's 'Euler' solver) reproduces the
/// lag's solution, and the co-simulation functions are refused on the instance.
#[test]
fn model_exchange_run() {
    let c = new_as(0);
    init_me(c);
    assert_eq!(
        set(c, 0, 1.0),
        fmi2OK,
        "a continuous input in continuous-time mode"
    );
    let (h, n) = (1e-4, 10_000);
    let (mut x, mut dx) = ([0.0], [0.0]);
    unsafe {
        for k in 0..n {
            assert_eq!(f::fmi2SetTime(c, k as f64 * h), fmi2OK);
            assert_eq!(f::fmi2GetContinuousStates(c, x.as_mut_ptr(), 1), fmi2OK);
            assert_eq!(f::fmi2GetDerivatives(c, dx.as_mut_ptr(), 1), fmi2OK);
            x[0] += h * dx[0];
            assert_eq!(f::fmi2SetContinuousStates(c, x.as_ptr(), 1), fmi2OK);
            let (mut ev, mut term): (fmi2Boolean, fmi2Boolean) = (1, 1);
            assert_eq!(
                f::fmi2CompletedIntegratorStep(c, 1, &mut ev, &mut term),
                fmi2OK
            );
            assert_eq!((ev, term), (0, 0));
        }
        // y(1) = 1 - exp(-2); explicit Euler's global error is O(h)
        let (s, y) = get(c, 1);
        assert_eq!(s, fmi2OK);
        assert!((y - (1.0 - (-2.0f64).exp())).abs() < 1e-4, "{y}");
        let mut nom = [0.0];
        assert_eq!(
            f::fmi2GetNominalsOfContinuousStates(c, nom.as_mut_ptr(), 1),
            fmi2OK
        );
        assert_eq!(nom, [1.0]);
        assert_eq!(f::fmi2GetEventIndicators(c, null_mut(), 0), fmi2OK);
        // the directional derivative of the state derivative: d(der y)/du = gain/tau
        let (vu, vk, dk) = (4u32, 0u32, 1.0);
        let mut du = 0.0;
        assert_eq!(
            f::fmi2GetDirectionalDerivative(c, &vu, 1, &vk, 1, &dk, &mut du),
            fmi2Error,
            "the lag provides no directional derivatives"
        );
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        init_me(c);
        assert_eq!(
            f::fmi2DoStep(c, 0.0, 1e-3, 1),
            fmi2Error,
            "a co-simulation call"
        );
        assert_eq!(f::fmi2Reset(c), fmi2OK);
        init_me(c);
        assert_eq!(f::fmi2EnterEventMode(c), fmi2OK);
        assert_eq!(f::fmi2Terminate(c), fmi2OK, "terminate from event mode");
        f::fmi2FreeInstance(c);
    }
}

/// The Model Exchange state machine (FMI 2.0 section 3.2.3): every call outside its states,
/// with wrong lengths, NULL pointers or non-finite values is an fmi2Error; reset recovers.
#[test]
fn model_exchange_calls_in_forbidden_states_are_errors() {
    let c = new_as(0);
    let mut x = [0.0];
    let mut e = event_info();
    let (mut ev, mut term): (fmi2Boolean, fmi2Boolean) = (0, 0);
    unsafe {
        let again = |c| {
            assert_eq!(f::fmi2Reset(c), fmi2OK);
        };
        // instantiated
        assert_eq!(f::fmi2EnterEventMode(c), fmi2Error);
        again(c);
        assert_eq!(f::fmi2NewDiscreteStates(c, &mut e), fmi2Error);
        again(c);
        assert_eq!(f::fmi2GetDerivatives(c, x.as_mut_ptr(), 1), fmi2Error);
        again(c);
        assert_eq!(f::fmi2SetTime(c, 0.0), fmi2Error);
        again(c);
        assert_eq!(
            f::fmi2GetNominalsOfContinuousStates(c, x.as_mut_ptr(), 1),
            fmi2OK
        );
        // initialization mode
        assert_eq!(f::fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(f::fmi2GetContinuousStates(c, x.as_mut_ptr(), 1), fmi2OK);
        assert_eq!(f::fmi2GetDerivatives(c, x.as_mut_ptr(), 1), fmi2Error);
        again(c);
        // event mode
        init(c);
        assert_eq!(f::fmi2SetContinuousStates(c, x.as_ptr(), 1), fmi2Error);
        again(c);
        init(c);
        assert_eq!(
            f::fmi2CompletedIntegratorStep(c, 1, &mut ev, &mut term),
            fmi2Error
        );
        again(c);
        init(c);
        assert_eq!(set(c, 3, 2.0), fmi2OK, "a tunable parameter in event mode");
        assert_eq!(set(c, 2, 2.0), fmi2Error, "a fixed one");
        again(c);
        init(c);
        assert_eq!(f::fmi2NewDiscreteStates(c, null_mut()), fmi2Error);
        again(c);
        // continuous-time mode
        init_me(c);
        assert_eq!(f::fmi2NewDiscreteStates(c, &mut e), fmi2Error);
        again(c);
        init_me(c);
        assert_eq!(f::fmi2EnterContinuousTimeMode(c), fmi2Error);
        again(c);
        init_me(c);
        assert_eq!(
            set(c, 3, 2.0),
            fmi2Error,
            "a tunable parameter needs event mode"
        );
        again(c);
        init_me(c);
        assert_eq!(
            f::fmi2SetContinuousStates(c, x.as_ptr(), 2),
            fmi2Error,
            "nx = 2"
        );
        again(c);
        init_me(c);
        assert_eq!(f::fmi2SetContinuousStates(c, null(), 1), fmi2Error);
        again(c);
        init_me(c);
        assert_eq!(
            f::fmi2SetContinuousStates(c, [f64::NAN].as_ptr(), 1),
            fmi2Error
        );
        again(c);
        init_me(c);
        assert_eq!(f::fmi2SetTime(c, f64::INFINITY), fmi2Error);
        again(c);
        init_me(c);
        assert_eq!(
            f::fmi2GetDerivatives(c, x.as_mut_ptr(), 0),
            fmi2Error,
            "nx = 0"
        );
        again(c);
        init_me(c);
        assert_eq!(
            f::fmi2GetEventIndicators(c, x.as_mut_ptr(), 1),
            fmi2Error,
            "ni = 1"
        );
        again(c);
        init_me(c);
        assert_eq!(
            f::fmi2CompletedIntegratorStep(c, 1, null_mut(), &mut term),
            fmi2Error
        );
        again(c);
        init_me(c);
        assert_eq!(
            f::fmi2GetRealStatus(c, 2, x.as_mut_ptr()),
            fmi2Error,
            "a CS status"
        );
        // the error state keeps the reads and FMU states, not the ME transitions
        assert_eq!(f::fmi2GetContinuousStates(c, x.as_mut_ptr(), 1), fmi2OK);
        assert_eq!(f::fmi2EnterEventMode(c), fmi2Error);
        again(c);
        // terminated
        init_me(c);
        assert_eq!(f::fmi2Terminate(c), fmi2OK);
        assert_eq!(f::fmi2EnterEventMode(c), fmi2Error);
        again(c);
        // an FMU state of the ME instance restores into it, not into a CS one
        init_me(c);
        let mut s = null_mut();
        assert_eq!(f::fmi2GetFMUstate(c, &mut s), fmi2OK);
        assert_eq!(f::fmi2SetFMUstate(c, s), fmi2OK);
        assert_eq!(
            f::fmi2SetContinuousStates(c, x.as_ptr(), 1),
            fmi2OK,
            "back in CT mode"
        );
        let cs = new();
        assert_eq!(f::fmi2SetFMUstate(cs, s), fmi2Error);
        assert_eq!(f::fmi2FreeFMUstate(c, &mut s), fmi2OK);
        f::fmi2FreeInstance(cs);
        f::fmi2FreeInstance(c);
        // the ME functions on a co-simulation instance
        let c = new();
        init(c);
        assert_eq!(f::fmi2EnterEventMode(c), fmi2Error);
        again(c);
        init(c);
        assert_eq!(f::fmi2GetDerivatives(c, x.as_mut_ptr(), 1), fmi2Error);
        f::fmi2FreeInstance(c);
        // NULL components
        assert_eq!(f::fmi2EnterEventMode(null_mut()), fmi2Error);
        assert_eq!(f::fmi2NewDiscreteStates(null_mut(), &mut e), fmi2Error);
        assert_eq!(f::fmi2SetTime(null_mut(), 0.0), fmi2Error);
        assert_eq!(
            f::fmi2GetDerivatives(null_mut(), x.as_mut_ptr(), 1),
            fmi2Error
        );
    }
}
