//! The fuzz drivers of the plant's C ABI (feature `fuzzing`), written once and used by both
//! - the cargo-fuzz targets in `fuzz/fuzz_targets/*.rs` (the fuzz crate depends on `fmu-plant`
//!   with `features = ["fuzzing"]`), and
//! - the replay test `fmu-plant/tests/fuzz_replay.rs`, which runs every file of
//!   `fuzz/corpus/<target>/` through the same function in the normal test suite (the package's
//!   dev-dependency on itself turns the feature on for its tests).
//!
//! The module is test code compiled into the library only with the feature: the shipped FMU
//! (built without it) neither contains nor calls it, and its asserting callbacks never reach
//! an importer.
//!
//! Both drivers call the exported `fmi2*` functions of `crate::__fmi2_exports` exactly as
//! an importer calls the shared library, and assert: no panic escapes, every status is a valid
//! `fmi2Status` other than `fmi2Fatal` and `fmi2Pending` (the layer turns a caught panic into
//! `fmi2Fatal`, so a fatal status means the model panicked), every log message is a valid C
//! string, and after anything `fmi2Reset` brings the instance back to a state in which a short
//! run works.
//!
//! Known limitation excluded on purpose (see tests/misuse/README.md): with `method = rk4` the
//! plant sub-steps a communication step in `h / rk4_step` internal steps without a bound, so a
//! tiny `rk4_step` (e.g. 1e-300) or a huge step size makes `fmi2DoStep` run practically
//! forever. The call-sequence driver therefore sets `method = 2` only with `rk4_step` values
//! ≥ 1e-4 and step sizes ≤ 0.1 s, and the state driver does not step a restored rk4 state.
use crate::__fmi2_exports as fmi;
use crate::variables::N_STATES;
use fmi_cs::ffi::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2FMUstate, fmi2Status,
};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

/// Log messages received (all drivers, all threads).
pub static LOG_COUNT: AtomicUsize = AtomicUsize::new(0);

/// A logger with the six register arguments of the variadic `fmi2CallbackLogger` (on x86-64
/// and AArch64 Linux the one variadic `char*` arrives like a fixed argument; the layer always
/// passes the format "%s" and the message).
unsafe extern "C" fn logger6(
    _env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    fmt: *const c_char,
    msg: *const c_char,
) {
    assert!((0..=5).contains(&status), "logger status {status}");
    for p in [name, category, fmt, msg] {
        assert!(!p.is_null());
        // Must be a valid NUL-terminated string.
        let _ = CStr::from_ptr(p).to_bytes().len();
    }
    assert_eq!(CStr::from_ptr(fmt).to_bytes(), b"%s");
    LOG_COUNT.fetch_add(1, Ordering::Relaxed);
}

fn callbacks(with_logger: bool) -> &'static fmi2CallbackFunctions {
    // SAFETY: same register ABI as the variadic type on the supported targets (see above).
    let logger = with_logger.then(|| unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(
                *mut c_void,
                *const c_char,
                c_int,
                *const c_char,
                *const c_char,
                *const c_char,
            ),
            unsafe extern "C" fn(
                *mut c_void,
                *const c_char,
                fmi2Status,
                *const c_char,
                *const c_char,
                ...
            ),
        >(logger6)
    });
    static WITH: OnceLock<usize> = OnceLock::new();
    static WITHOUT: OnceLock<usize> = OnceLock::new();
    let make = || {
        Box::leak(Box::new(fmi2CallbackFunctions {
            logger,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        })) as *const fmi2CallbackFunctions as usize
    };
    let p = if with_logger {
        *WITH.get_or_init(make)
    } else {
        *WITHOUT.get_or_init(make)
    };
    unsafe { &*(p as *const fmi2CallbackFunctions) }
}

pub fn guid() -> &'static CString {
    static G: OnceLock<CString> = OnceLock::new();
    G.get_or_init(|| {
        let xml = unsafe { CStr::from_ptr(fmi::fmi2csModelDescription()) }
            .to_str()
            .unwrap();
        let i = xml.find("guid=\"").unwrap() + 6;
        let j = xml[i..].find('"').unwrap();
        CString::new(&xml[i..i + j]).unwrap()
    })
}

fn vr(name: &str) -> u32 {
    crate::variables::spec()
        .vr(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// Checks a status: a valid enum value, never fatal (a caught panic) nor pending.
pub fn ok_status(s: fmi2Status, what: &str) -> fmi2Status {
    let code = s as i32;
    assert!(
        (0..=5).contains(&code),
        "{what}: status {code} out of range"
    );
    assert!(
        s != fmi2Status::fmi2Fatal,
        "{what}: fmi2Fatal (a panic in the FMU)"
    );
    assert!(s != fmi2Status::fmi2Pending, "{what}: fmi2Pending");
    s
}

unsafe fn instantiate(logger: bool, logging_on: bool) -> fmi2Component {
    instantiate_as(1, logger, logging_on)
}

/// An instance for `fmu_type` (0 Model Exchange, 1 co-simulation).
unsafe fn instantiate_as(fmu_type: c_int, logger: bool, logging_on: bool) -> fmi2Component {
    let name = c"fuzz";
    let c = fmi::fmi2Instantiate(
        name.as_ptr(),
        fmu_type,
        guid().as_ptr(),
        null(),
        callbacks(logger),
        0,
        logging_on as c_int,
    );
    assert!(!c.is_null());
    c
}

fn event_info() -> fmi2EventInfo {
    fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    }
}

/// After anything: fmi2Reset must work and a short run must give finite outputs (`me`: a
/// Model Exchange instance, run by explicit Euler through the ME functions).
unsafe fn check_recovers(c: fmi2Component, me: bool) {
    use fmi2Status::fmi2OK;
    assert_eq!(
        ok_status(fmi::fmi2Reset(c), "reset"),
        fmi2OK,
        "fmi2Reset failed"
    );
    assert_eq!(fmi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    assert_eq!(fmi::fmi2EnterInitializationMode(c), fmi2OK);
    assert_eq!(fmi::fmi2ExitInitializationMode(c), fmi2OK);
    let zr1 = vr("zr1");
    let a1 = vr("a1");
    if me {
        let mut e = event_info();
        assert_eq!(fmi::fmi2NewDiscreteStates(c, &mut e), fmi2OK);
        assert_eq!(fmi::fmi2EnterContinuousTimeMode(c), fmi2OK);
    }
    let (mut x, mut dx) = ([0.0; N_STATES], [0.0; N_STATES]);
    for k in 0..5 {
        let v = 0.01 * (k as f64 * 0.3).sin();
        assert_eq!(fmi::fmi2SetReal(c, &zr1, 1, &v), fmi2OK);
        if me {
            assert_eq!(fmi::fmi2SetTime(c, k as f64 * 1e-4), fmi2OK);
            assert_eq!(
                fmi::fmi2GetContinuousStates(c, x.as_mut_ptr(), N_STATES),
                fmi2OK
            );
            assert_eq!(
                fmi::fmi2GetDerivatives(c, dx.as_mut_ptr(), N_STATES),
                fmi2OK
            );
            for (x, d) in x.iter_mut().zip(&dx) {
                *x += 1e-4 * d;
            }
            assert_eq!(
                fmi::fmi2SetContinuousStates(c, x.as_ptr(), N_STATES),
                fmi2OK
            );
        } else {
            assert_eq!(fmi::fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), fmi2OK);
        }
    }
    let mut y = f64::NAN;
    assert_eq!(fmi::fmi2GetReal(c, &a1, 1, &mut y), fmi2OK);
    assert!(y.is_finite());
}

// ------------------------------------------------------------------------------------------
// Target 1: arbitrary bytes -> fmi2DeSerializeFMUstate (+ fmi2SetFMUstate if accepted).

/// FNV-1a 64 (the checksum of the layer's state format).
pub fn fnv1a(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in data {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// `data[0]`: bit 0 — replace the last 8 bytes by the right checksum (so that the fuzzer
/// reaches the parser behind the checksum); bit 1 — deserialize in initialization mode
/// instead of stepComplete; bit 2 — reuse an existing FMU state object. The rest: the buffer.
pub fn deserialize_state(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut buf = rest.to_vec();
    if mode & 1 != 0 && buf.len() >= 8 {
        let n = buf.len() - 8;
        let sum = fnv1a(&buf[..n]);
        buf[n..].copy_from_slice(&sum.to_le_bytes());
    }
    unsafe {
        use fmi2Status::*;
        let c = instantiate(true, false);
        assert_eq!(fmi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi::fmi2EnterInitializationMode(c), fmi2OK);
        if mode & 2 == 0 {
            assert_eq!(fmi::fmi2ExitInitializationMode(c), fmi2OK);
        }
        let mut s: fmi2FMUstate = null_mut();
        if mode & 4 != 0 {
            assert_eq!(fmi::fmi2GetFMUstate(c, &mut s), fmi2OK);
        }
        let st = ok_status(
            fmi::fmi2DeSerializeFMUstate(c, buf.as_ptr() as *const c_char, buf.len(), &mut s),
            "fmi2DeSerializeFMUstate",
        );
        if st == fmi2OK {
            assert!(!s.is_null());
            let mut n = 0usize;
            assert_eq!(fmi::fmi2SerializedFMUstateSize(c, s, &mut n), fmi2OK);
            assert_eq!(n, buf.len());
            let set = ok_status(fmi::fmi2SetFMUstate(c, s), "fmi2SetFMUstate");
            if set == fmi2OK {
                exercise_restored(c);
            }
        } else if mode & 4 == 0 {
            assert!(s.is_null(), "a rejected buffer must not create a state");
        }
        if !s.is_null() {
            assert_eq!(fmi::fmi2FreeFMUstate(c, &mut s), fmi2OK);
            assert!(s.is_null());
        }
        check_recovers(c, false);
        fmi::fmi2FreeInstance(c);
    }
}

/// A few calls on a restored (possibly odd) state; only the statuses are checked.
unsafe fn exercise_restored(c: fmi2Component) {
    let outs: Vec<u32> = crate::variables::spec()
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == fmi_cs::Causality::Output)
        .map(|(i, _)| i as u32)
        .collect();
    let mut y = vec![0.0; outs.len()];
    ok_status(
        fmi::fmi2GetReal(c, outs.as_ptr(), outs.len(), y.as_mut_ptr()),
        "GetReal",
    );
    let mut t = f64::NAN;
    ok_status(fmi::fmi2GetRealStatus(c, 2, &mut t), "GetRealStatus");
    // A restored rk4 state may need up to 1e7 rk4 sub-steps per doStep (the plant's bound),
    // too slow for the fuzzer: do not step it.
    let (m, r) = (vr("method"), vr("rk4_step"));
    let mut method = 0;
    let mut rk4_step = 0.0;
    let sm = fmi::fmi2GetInteger(c, &m, 1, &mut method);
    let sr = fmi::fmi2GetReal(c, &r, 1, &mut rk4_step);
    let safe = sm == fmi2Status::fmi2OK
        && sr == fmi2Status::fmi2OK
        && (method == 1 || (rk4_step.is_finite() && rk4_step >= 1e-4));
    if safe && t.is_finite() {
        ok_status(fmi::fmi2DoStep(c, t, 1e-3, 1), "DoStep");
        ok_status(
            fmi::fmi2GetReal(c, outs.as_ptr(), outs.len(), y.as_mut_ptr()),
            "GetReal",
        );
    }
    ok_status(fmi::fmi2Terminate(c), "Terminate");
}

// ------------------------------------------------------------------------------------------
// Target 2: bytes -> a sequence of ABI calls with arbitrary arguments.

/// Reads choices from the fuzzer's bytes (zeros when exhausted).
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data, pos: 0 }
    }
    pub fn done(&self) -> bool {
        self.pos >= self.data.len()
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    pub fn f64_raw(&mut self) -> f64 {
        let mut b = [0u8; 8];
        for x in b.iter_mut() {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }
    pub fn bytes(&mut self, n: usize) -> &'a [u8] {
        let a = self.pos.min(self.data.len());
        let b = (self.pos + n).min(self.data.len());
        self.pos += n;
        &self.data[a..b]
    }
}

const SPECIAL: [f64; 14] = [
    0.0,
    1e-3,
    -1e-3,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -0.0,
    5e-324,
    1.0,
    0.01,
    2e-3,
    -1.0,
    1e6,
];

struct Seq {
    c: fmi2Component,
    /// A Model Exchange instance.
    me: bool,
    time: f64,
    rk4_allowed: bool,
    states: [fmi2FMUstate; 3],
    blobs: Vec<Vec<u8>>,
    nvars: u32,
}

impl Seq {
    fn value(&self, b: &mut Bytes) -> f64 {
        let k = b.u8();
        if (k as usize) < SPECIAL.len() * 2 {
            SPECIAL[k as usize % SPECIAL.len()]
        } else if k < 200 {
            (k as f64 - 100.0) * 0.013
        } else {
            b.f64_raw()
        }
    }

    fn step_size(&self, b: &mut Bytes) -> f64 {
        let h = self.value(b);
        if self.rk4_allowed && h.is_finite() && h.abs() > 0.1 {
            0.1_f64.copysign(h)
        } else {
            h
        }
    }

    fn vr(&self, b: &mut Bytes) -> u32 {
        let k = b.u8();
        match k {
            0..=199 => k as u32 % (self.nvars + 2),
            200..=249 => vr([
                "zr1",
                "F1",
                "a1",
                "Mb",
                "seat1.occupied",
                "method",
                "rk4_step",
                "passenger1.mh",
                "sensor.a1",
                "seat1.px",
            ][(k - 200) as usize % 10]),
            _ => b.u32(),
        }
    }

    fn vrs(&self, b: &mut Bytes) -> Vec<u32> {
        let n = (b.u8() % 4) as usize;
        (0..n).map(|_| self.vr(b)).collect()
    }

    unsafe fn op(&mut self, b: &mut Bytes) {
        let c = self.c;
        let op = b.u8() % 32;
        let r = |s: fmi2Status, what: &str| ok_status(s, what);
        match op {
            0 => {
                let (td, tol, t0, sd, t1) = (
                    b.u8() & 1,
                    self.value(b),
                    self.value(b),
                    b.u8() & 1,
                    self.value(b),
                );
                if r(
                    fmi::fmi2SetupExperiment(c, td as c_int, tol, t0, sd as c_int, t1),
                    "Setup",
                ) == fmi2Status::fmi2OK
                {
                    self.time = t0;
                }
            }
            1 => {
                r(fmi::fmi2EnterInitializationMode(c), "Enter");
            }
            2 => {
                r(fmi::fmi2ExitInitializationMode(c), "Exit");
            }
            3..=5 => {
                let t = if b.u8() < 230 {
                    self.time
                } else {
                    self.value(b)
                };
                let h = self.step_size(b);
                if r(fmi::fmi2DoStep(c, t, h, b.u8() as c_int & 1), "DoStep") == fmi2Status::fmi2OK
                {
                    self.time = t + h;
                }
            }
            6 | 7 => {
                let vrs = self.vrs(b);
                let mut vals: Vec<f64> = vrs.iter().map(|_| self.value(b)).collect();
                if self.rk4_allowed {
                    let rs = vr("rk4_step");
                    for (v, x) in vrs.iter().zip(vals.iter_mut()) {
                        if *v == rs && x.is_finite() && *x > 0.0 && *x < 1e-4 {
                            *x = 1e-4;
                        }
                    }
                }
                r(
                    fmi::fmi2SetReal(c, vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                    "SetReal",
                );
            }
            8 | 9 => {
                let vrs = self.vrs(b);
                let mut out = vec![0.0; vrs.len()];
                r(
                    fmi::fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                    "GetReal",
                );
            }
            10 => {
                let vrs = self.vrs(b);
                let m = vr("method");
                let vals: Vec<c_int> = vrs
                    .iter()
                    .map(|v| {
                        let x = b.u8() as i8 as c_int;
                        if *v == m && x == 2 && !self.rk4_allowed {
                            1
                        } else {
                            x
                        }
                    })
                    .collect();
                r(
                    fmi::fmi2SetInteger(c, vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                    "SetInteger",
                );
            }
            11 => {
                let vrs = self.vrs(b);
                let mut out = vec![0; vrs.len()];
                r(
                    fmi::fmi2GetInteger(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                    "GetInteger",
                );
            }
            12 => {
                let vrs = self.vrs(b);
                let vals: Vec<c_int> = vrs.iter().map(|_| b.u8() as c_int - 1).collect();
                r(
                    fmi::fmi2SetBoolean(c, vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                    "SetBoolean",
                );
            }
            13 => {
                let vrs = self.vrs(b);
                let mut out = vec![0; vrs.len()];
                r(
                    fmi::fmi2GetBoolean(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                    "GetBoolean",
                );
            }
            14 => {
                let vrs = self.vrs(b);
                let mut out = vec![null(); vrs.len()];
                r(
                    fmi::fmi2GetString(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                    "GetString",
                );
                let vals: Vec<*const c_char> = vrs.iter().map(|_| c"x%s%n".as_ptr()).collect();
                r(
                    fmi::fmi2SetString(c, vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                    "SetString",
                );
            }
            15 => {
                r(fmi::fmi2Terminate(c), "Terminate");
            }
            16 => {
                if r(fmi::fmi2Reset(c), "Reset") == fmi2Status::fmi2OK {
                    self.time = 0.0;
                }
            }
            17 => {
                let k = b.u8() as usize % 3;
                r(fmi::fmi2GetFMUstate(c, &mut self.states[k]), "GetFMUstate");
            }
            18 => {
                let k = b.u8() as usize % 3;
                if r(fmi::fmi2SetFMUstate(c, self.states[k]), "SetFMUstate") == fmi2Status::fmi2OK {
                    let mut t = f64::NAN;
                    fmi::fmi2GetRealStatus(c, 2, &mut t);
                    self.time = if t.is_finite() { t } else { 0.0 };
                }
            }
            19 => {
                let k = b.u8() as usize % 3;
                r(
                    fmi::fmi2FreeFMUstate(c, &mut self.states[k]),
                    "FreeFMUstate",
                );
            }
            20 => {
                let k = b.u8() as usize % 3;
                let mut n = 0usize;
                if r(
                    fmi::fmi2SerializedFMUstateSize(c, self.states[k], &mut n),
                    "Size",
                ) == fmi2Status::fmi2OK
                {
                    let short = b.u8() < 30;
                    let len = if short { n / 2 } else { n };
                    let mut buf = vec![0u8; len];
                    if r(
                        fmi::fmi2SerializeFMUstate(
                            c,
                            self.states[k],
                            buf.as_mut_ptr() as *mut c_char,
                            len,
                        ),
                        "Serialize",
                    ) == fmi2Status::fmi2OK
                    {
                        self.blobs.push(buf);
                    }
                }
            }
            21 => {
                let k = b.u8() as usize % 3;
                let mut blob = if !self.blobs.is_empty() && b.u8() < 200 {
                    let i = b.u8() as usize % self.blobs.len();
                    self.blobs[i].clone()
                } else {
                    let n = b.u8() as usize;
                    b.bytes(n).to_vec()
                };
                if !blob.is_empty() && b.u8() < 60 {
                    let i = b.u32() as usize % blob.len();
                    blob[i] ^= b.u8() | 1;
                }
                r(
                    fmi::fmi2DeSerializeFMUstate(
                        c,
                        blob.as_ptr() as *const c_char,
                        blob.len(),
                        &mut self.states[k],
                    ),
                    "DeSerialize",
                );
            }
            22 => {
                let vu = self.vrs(b);
                let vk = self.vrs(b);
                let dk: Vec<f64> = vk.iter().map(|_| self.value(b)).collect();
                let mut du = vec![0.0; vu.len()];
                r(
                    fmi::fmi2GetDirectionalDerivative(
                        c,
                        vu.as_ptr(),
                        vu.len(),
                        vk.as_ptr(),
                        vk.len(),
                        dk.as_ptr(),
                        du.as_mut_ptr(),
                    ),
                    "GetDirectionalDerivative",
                );
            }
            23 => {
                let cats = [
                    c"logStatusError".as_ptr(),
                    c"logCalls".as_ptr(),
                    c"bogus%s".as_ptr(),
                    c"logEvents".as_ptr(),
                ];
                let n = (b.u8() % 5) as usize;
                let start = (b.u8() % 4) as usize;
                let sel: Vec<*const c_char> = (0..n).map(|i| cats[(start + i) % 4]).collect();
                r(
                    fmi::fmi2SetDebugLogging(c, b.u8() as c_int & 1, sel.len(), sel.as_ptr()),
                    "SetDebugLogging",
                );
            }
            24 => {
                let kind = b.u8() as i8 as c_int;
                let mut i = 0;
                let mut x = 0.0;
                let mut s: *const c_char = null();
                r(fmi::fmi2GetStatus(c, kind, &mut i), "GetStatus");
                r(fmi::fmi2GetRealStatus(c, kind, &mut x), "GetRealStatus");
                r(
                    fmi::fmi2GetIntegerStatus(c, kind, &mut i),
                    "GetIntegerStatus",
                );
                r(
                    fmi::fmi2GetBooleanStatus(c, kind, &mut i),
                    "GetBooleanStatus",
                );
                r(fmi::fmi2GetStringStatus(c, kind, &mut s), "GetStringStatus");
            }
            25 => {
                r(fmi::fmi2CancelStep(c), "CancelStep");
                r(fmi::fmi2EnterEventMode(c), "EnterEventMode");
                r(fmi::fmi2SetTime(c, self.value(b)), "SetTime");
                let mut x = [0.0; 4];
                r(
                    fmi::fmi2GetDerivatives(c, x.as_mut_ptr(), 4),
                    "GetDerivatives",
                );
                // the Model Exchange calls with the right lengths and fuzzed values
                let mut e = event_info();
                r(fmi::fmi2NewDiscreteStates(c, &mut e), "NewDiscreteStates");
                r(
                    fmi::fmi2EnterContinuousTimeMode(c),
                    "EnterContinuousTimeMode",
                );
                let mut xs = [0.0; N_STATES];
                r(
                    fmi::fmi2GetContinuousStates(c, xs.as_mut_ptr(), N_STATES),
                    "GetContinuousStates",
                );
                let k = b.u8() as usize % N_STATES;
                xs[k] = self.value(b);
                r(
                    fmi::fmi2SetContinuousStates(c, xs.as_ptr(), N_STATES),
                    "SetContinuousStates",
                );
                r(
                    fmi::fmi2GetDerivatives(c, xs.as_mut_ptr(), N_STATES),
                    "GetDerivatives nx",
                );
                r(
                    fmi::fmi2GetNominalsOfContinuousStates(c, xs.as_mut_ptr(), N_STATES),
                    "GetNominals",
                );
                r(
                    fmi::fmi2GetEventIndicators(c, null_mut(), 0),
                    "GetEventIndicators",
                );
                let (mut ev, mut term): (fmi2Boolean, fmi2Boolean) = (0, 0);
                r(
                    fmi::fmi2CompletedIntegratorStep(c, 1, &mut ev, &mut term),
                    "CompletedIntegratorStep",
                );
                let vr0 = 0u32;
                let o = 1;
                r(
                    fmi::fmi2SetRealInputDerivatives(c, &vr0, 1, &o, x.as_ptr()),
                    "SetRealInputDerivatives",
                );
                r(
                    fmi::fmi2GetRealOutputDerivatives(c, &vr0, 1, &o, x.as_mut_ptr()),
                    "GetRealOutputDerivatives",
                );
            }
            26 => {
                // NULL arrays: allowed with length 0, an error with a nonzero length.
                let n = (b.u8() % 3) as usize;
                r(fmi::fmi2GetReal(c, null(), n, null_mut()), "GetReal NULL");
                r(fmi::fmi2SetReal(c, null(), n, null()), "SetReal NULL");
                r(
                    fmi::fmi2GetInteger(c, null(), n, null_mut()),
                    "GetInteger NULL",
                );
                r(fmi::fmi2SetBoolean(c, null(), n, null()), "SetBoolean NULL");
                r(
                    fmi::fmi2GetString(c, null(), n, null_mut()),
                    "GetString NULL",
                );
                r(
                    fmi::fmi2SetDebugLogging(c, 1, n, null()),
                    "SetDebugLogging NULL",
                );
                r(
                    fmi::fmi2DeSerializeFMUstate(c, null(), n, &mut self.states[0]),
                    "DeSerialize NULL",
                );
                r(fmi::fmi2GetFMUstate(c, null_mut()), "GetFMUstate NULL");
                r(
                    fmi::fmi2SerializedFMUstateSize(c, self.states[1], null_mut()),
                    "Size NULL",
                );
                r(fmi::fmi2SetFMUstate(c, null_mut()), "SetFMUstate NULL");
            }
            27 => {
                // NULL component: always fmi2Error, no crash.
                assert_eq!(
                    fmi::fmi2DoStep(null_mut(), 0.0, 1e-3, 1),
                    fmi2Status::fmi2Error
                );
                assert_eq!(fmi::fmi2Reset(null_mut()), fmi2Status::fmi2Error);
                let v = 0u32;
                let mut x = 0.0;
                assert_eq!(
                    fmi::fmi2GetReal(null_mut(), &v, 1, &mut x),
                    fmi2Status::fmi2Error
                );
                fmi::fmi2FreeInstance(null_mut());
            }
            28 => {
                // Free and re-instantiate (states belong to the instance's model: keep them).
                for s in self.states.iter_mut() {
                    if !s.is_null() {
                        assert_eq!(fmi::fmi2FreeFMUstate(c, s), fmi2Status::fmi2OK);
                    }
                }
                fmi::fmi2FreeInstance(c);
                let k = b.u8();
                self.c = instantiate_as(self.me as c_int ^ 1, k & 1 != 0, k & 2 != 0);
                self.time = 0.0;
            }
            29 => {
                // Bad instantiations: all must return NULL (or a valid instance) without crash.
                let k = b.u8();
                let guid = if k & 1 != 0 {
                    c"{bad}".as_ptr()
                } else {
                    guid().as_ptr()
                };
                let ty = (k >> 1) as c_int % 3;
                let name = if k & 8 != 0 { null() } else { c"x".as_ptr() };
                let res = [
                    null(),
                    c"file:///nonexistent".as_ptr(),
                    c"http://x/%s".as_ptr(),
                    c"file:///x%2".as_ptr(),
                ][(k >> 4) as usize % 4];
                let c2 = fmi::fmi2Instantiate(
                    name,
                    ty,
                    guid,
                    res,
                    callbacks(k & 64 != 0),
                    0,
                    (k >> 7) as c_int,
                );
                // fmuType 0 (Model Exchange) and 1 (co-simulation) are both served
                let valid = k & 1 == 0 && ty <= 1 && k & 8 == 0;
                assert_eq!(!c2.is_null(), valid, "instantiate k={k}");
                fmi::fmi2FreeInstance(c2);
            }
            _ => {
                // a few steps at the FMU's own time (cheap progress for the fuzzer)
                for _ in 0..(b.u8() % 4) {
                    if fmi::fmi2DoStep(c, self.time, 1e-3, 1) == fmi2Status::fmi2OK {
                        self.time += 1e-3;
                    }
                }
            }
        }
    }
}

/// `data[0]` bit 0: rk4 may be selected (then with rk4_step ≥ 1e-4 and steps ≤ 0.1 s);
/// bit 1: a logger; bit 2: debug logging on; bit 3: a Model Exchange instance. Then
/// operations until the bytes run out (at most 64).
pub fn call_sequence(data: &[u8]) {
    let mut b = Bytes::new(data);
    let flags = b.u8();
    let me = flags & 8 != 0;
    unsafe {
        let c = instantiate_as(me as c_int ^ 1, flags & 2 != 0, flags & 4 != 0);
        let mut s = Seq {
            c,
            me,
            time: 0.0,
            rk4_allowed: flags & 1 != 0,
            states: [null_mut(); 3],
            blobs: Vec::new(),
            nvars: crate::variables::spec().variables.len() as u32,
        };
        let mut n = 0;
        while !b.done() && n < 64 {
            s.op(&mut b);
            n += 1;
        }
        for st in s.states.iter_mut() {
            if !st.is_null() {
                assert_eq!(
                    ok_status(fmi::fmi2FreeFMUstate(s.c, st), "free"),
                    fmi2Status::fmi2OK
                );
            }
        }
        check_recovers(s.c, s.me);
        fmi::fmi2FreeInstance(s.c);
    }
}
