//! The controller FMU through its C ABI: shipped controllers reproduced sample by sample,
//! sampling on any communication grid, saturation, resources errors, FMU state, re-synthesis at another
//! sample period.

use fmi_cs::ffi::{fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2FMUstate, fmi2Status};
use fmu_controller::__fmi2_exports as fmi;
use fmu_controller::variables::spec;
use std::ffi::{c_char, CStr, CString};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};
use std::sync::OnceLock;
use suspension_designs::design::{design_at, DesignRecord, Kind};
use suspension_designs::output::resource_file;
use suspension_designs::{Design, Weights};

use fmi2Status::*;

/// A resource directory with controllers of every design at a moderate K_w1 (fast to
/// synthesize; the shipped ones are tuned to 1000 N by `suspension-designs`).
fn resources() -> &'static PathBuf {
    &setup().0
}

/// The designs of [`resources`], as synthesized (the resource file may hold each controller in
/// other coordinates).
fn synthesized() -> &'static [DesignRecord] {
    &setup().1
}

fn setup() -> &'static (PathBuf, Vec<DesignRecord>) {
    static DIR: OnceLock<(PathBuf, Vec<DesignRecord>)> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("hinfctl-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let w = Weights::default();
        let recs: Vec<_> = Design::ALL
            .iter()
            .map(|d| design_at(*d, Kind::Sampled { dt: 1e-3 }, &w, 300.0).unwrap())
            .collect();
        let refs: Vec<_> = recs.iter().collect();
        std::fs::write(
            dir.join("controllers.json"),
            resource_file(1e-3, &refs).to_string(),
        )
        .unwrap();
        (dir, recs)
    })
}

fn guid() -> CString {
    let xml = unsafe { CStr::from_ptr(fmi::fmi2csModelDescription()) }
        .to_str()
        .unwrap();
    CString::new(
        modeldescription::FmiModelDescription::from_xml(xml)
            .unwrap()
            .guid,
    )
    .unwrap()
}

fn uri(dir: &Path) -> CString {
    CString::new(format!("file://{}", dir.display())).unwrap()
}

fn callbacks() -> &'static fmi2CallbackFunctions {
    Box::leak(Box::new(fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }))
}

fn instantiate(dir: &Path) -> fmi2Component {
    instantiate_as(dir, 1)
}

/// An instance for `fmu_type` (0 Model Exchange, 1 co-simulation).
fn instantiate_as(dir: &Path, fmu_type: i32) -> fmi2Component {
    let n = CString::new("ctl").unwrap();
    unsafe {
        fmi::fmi2Instantiate(
            n.as_ptr(),
            fmu_type,
            guid().as_ptr(),
            uri(dir).as_ptr(),
            callbacks(),
            0,
            0,
        )
    }
}

fn vr(name: &str) -> u32 {
    spec().vr(name).unwrap()
}

fn init(c: fmi2Component, design: i32) {
    unsafe {
        let d = vr("design");
        assert_eq!(fmi::fmi2SetInteger(c, &d, 1, &design), fmi2OK);
        assert_eq!(fmi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi::fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi::fmi2ExitInitializationMode(c), fmi2OK);
    }
}

fn inputs() -> [u32; 4] {
    [vr("a1"), vr("a2"), vr("a3"), vr("a4")]
}
fn outputs() -> [u32; 4] {
    [vr("F1"), vr("F2"), vr("F3"), vr("F4")]
}

fn y_at(k: usize) -> [f64; 4] {
    let t = k as f64 * 1e-3;
    std::array::from_fn(|i| {
        (2.0 * std::f64::consts::PI * (1.5 + i as f64) * t).sin() * (0.5 + 0.1 * i as f64)
    })
}

fn run(c: fmi2Component, steps: usize, h_samples: usize) -> Vec<[f64; 4]> {
    let mut out = Vec::new();
    for k in 0..steps {
        let y = y_at(k * h_samples);
        let mut f = [0.0; 4];
        unsafe {
            assert_eq!(
                fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y.as_ptr()),
                fmi2OK
            );
            let t = (k * h_samples) as f64 * 1e-3;
            assert_eq!(fmi::fmi2DoStep(c, t, h_samples as f64 * 1e-3, 1), fmi2OK);
            assert_eq!(
                fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f.as_mut_ptr()),
                fmi2OK
            );
        }
        out.push(f);
    }
    out
}

#[test]
fn shipped_controller_is_reproduced_sample_by_sample() {
    for (idx, rec) in synthesized().iter().enumerate() {
        let design = rec.design;
        let c = instantiate(resources());
        assert!(!c.is_null());
        init(c, idx as i32 + 1);
        let got = run(c, 500, 1);
        let k = &rec.controller;
        let mut x = nalgebra::DVector::zeros(k.a.nrows());
        // the FMU runs the controller in real Schur coordinates (an orthogonal similarity, as
        // the resource file holds it): equal up to rounding, measured against the peak
        // command of the run
        let (mut err, mut peak) = (0.0_f64, 0.0_f64);
        for (s, g) in got.iter().enumerate() {
            let y = nalgebra::DVector::from_row_slice(&y_at(s));
            let v = &k.c * &x + &k.d * &y;
            x = &k.a * &x + &k.b * &y;
            for i in 0..4 {
                err = err.max((v[i] - g[i]).abs());
                peak = peak.max(v[i].abs());
            }
        }
        println!(
            "{design:?}: max |F - F_ref| / max |F_ref| = {:.2e}",
            err / peak
        );
        assert!(err <= 1e-11 * peak, "{design:?}: {err:e} vs peak {peak:e}");
        assert!(
            got.iter().any(|f| f[0].abs() > 1.0),
            "{design:?}: the controller acts"
        );
        unsafe { fmi::fmi2FreeInstance(c) };
    }
}

/// The resource file holds each controller in the coordinates it runs in, said by
/// `coordinates`: the Schur coordinates where they keep the synthesized controller's impulse
/// response, so no initialization computes a Schur form.
#[test]
fn resource_file_ships_each_controller_in_its_running_coordinates() {
    let res = fmu_controller::Resources::load(resources()).unwrap();
    for ((design, shipped), rec) in res.designs.iter().zip(synthesized()) {
        assert_eq!(*design, rec.design);
        let k = &shipped.k;
        let ss = hinf::StateSpace::new(k.a.clone(), k.b.clone(), k.c.clone(), k.d.clone(), None)
            .unwrap();
        let known = shipped.known_coordinates();
        assert!(known.is_some(), "{design:?}: coordinates not said");
        if known.unwrap().is_some() {
            assert!(hinf::realization::is_quasi_triangular(&k.a), "{design:?}");
            assert!(
                hinf::realization::same_markov_parameters(&rec.controller, &ss),
                "{design:?}"
            );
        } else {
            assert_eq!(k.a, rec.controller.a, "{design:?}: as synthesized");
        }
    }
}

/// A step of several sample periods holds the input over its instants (equal to steps of one
/// period with the same input), and the first one returns fmi2Warning.
#[test]
fn steps_of_several_sample_periods_hold_the_input_and_warn_once() {
    let c = instantiate(resources());
    init(c, 1);
    unsafe {
        assert_eq!(fmi::fmi2DoStep(c, 0.0, 2.5e-3, 1), fmi2Warning);
        assert_eq!(fmi::fmi2Reset(c), fmi2OK);
        assert_eq!(
            fmi::fmi2DoStep(c, 0.0, 1e-3, 1),
            fmi2Error,
            "not initialized after reset"
        );
        fmi::fmi2FreeInstance(c);
    }
    // samples with the input held equal one step of several sample periods
    let a = instantiate(resources());
    let b = instantiate(resources());
    init(a, 2);
    init(b, 2);
    let y = [0.3, -0.2, 0.1, 0.4];
    let mut fa = [0.0; 4];
    let mut fb = [0.0; 4];
    unsafe {
        assert_eq!(
            fmi::fmi2SetReal(a, inputs().as_ptr(), 4, y.as_ptr()),
            fmi2OK
        );
        assert_eq!(
            fmi::fmi2SetReal(b, inputs().as_ptr(), 4, y.as_ptr()),
            fmi2OK
        );
        // the first step of several sample periods is done with a warning (once)
        assert_eq!(fmi::fmi2DoStep(a, 0.0, 3e-3, 1), fmi2Warning);
        assert_eq!(fmi::fmi2DoStep(a, 3e-3, 3e-3, 1), fmi2OK);
        assert_eq!(fmi::fmi2DoStep(a, 6e-3, 1e-3, 1), fmi2OK);
        for k in 0..3 {
            assert_eq!(fmi::fmi2DoStep(b, k as f64 * 1e-3, 1e-3, 1), fmi2OK);
        }
        for k in 3..7 {
            assert_eq!(fmi::fmi2DoStep(b, k as f64 * 1e-3, 1e-3, 1), fmi2OK);
        }
        fmi::fmi2GetReal(a, outputs().as_ptr(), 4, fa.as_mut_ptr());
        fmi::fmi2GetReal(b, outputs().as_ptr(), 4, fb.as_mut_ptr());
        fmi::fmi2FreeInstance(a);
        fmi::fmi2FreeInstance(b);
    }
    assert_eq!(fa, fb);
}

// ---- sampling on any communication grid ----

/// The sample period of [`resources`].
const TS: f64 = 1e-3;

/// What the master sets at communication point t: a smooth signal of time (0.3-0.7 m/s²,
/// 1.5-4.5 Hz).
fn y_of(t: f64) -> [f64; 4] {
    std::array::from_fn(|i| {
        (2.0 * std::f64::consts::PI * (1.5 + i as f64) * t + 0.3 * i as f64).sin()
            * (0.3 + 0.1 * i as f64)
    })
}

/// The communication points 0, h_0, h_0 + h_1, … as a master that accumulates its time
/// computes them (`t += h`).
fn points(steps: &[f64]) -> Vec<f64> {
    let mut t = vec![0.0];
    for h in steps {
        let last = *t.last().unwrap();
        t.push(last + h);
    }
    t
}

/// Steps instance `c` over `steps` (time by addition), setting [`y_of`] at each communication
/// point: the outputs and the status after each step.
fn run_grid(c: fmi2Component, steps: &[f64]) -> (Vec<[f64; 4]>, Vec<fmi2Status>) {
    let t = points(steps);
    let (mut out, mut status) = (vec![], vec![]);
    for (j, h) in steps.iter().enumerate() {
        let y = y_of(t[j]);
        let mut f = [f64::NAN; 4];
        unsafe {
            assert_eq!(
                fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y.as_ptr()),
                fmi2OK
            );
            status.push(fmi::fmi2DoStep(c, t[j], *h, 1));
            assert_eq!(
                fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f.as_mut_ptr()),
                fmi2OK
            );
        }
        out.push(f);
    }
    (out, status)
}

/// The outputs after each of `steps` of a controller that samples the master's inputs at the
/// instants k·T: a second instance stepped exactly once per sample period (t = k·T), fed at
/// instant k the input the master set at the start of the step the instant lies in (an
/// instant within `INSTANT_TOLERANCE`·T of a communication point lies in the step that starts
/// there); after step j, the force of the last instant before its end (0 before the first).
fn reference(design: i32, steps: &[f64]) -> Vec<[f64; 4]> {
    let tol = fmu_controller::controller::INSTANT_TOLERANCE * TS;
    let t = points(steps);
    let end = *t.last().unwrap();
    // the step each instant lies in
    let mut ys = vec![];
    let mut j = 0;
    for k in 0.. {
        let tk = k as f64 * TS;
        if tk >= end - tol {
            break;
        }
        while tk >= t[j + 1] - tol {
            j += 1;
        }
        ys.push(y_of(t[j]));
    }
    let c = instantiate(resources());
    init(c, design);
    let mut v = vec![];
    for (k, y) in ys.iter().enumerate() {
        let mut f = [0.0; 4];
        unsafe {
            assert_eq!(
                fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y.as_ptr()),
                fmi2OK
            );
            assert_eq!(fmi::fmi2DoStep(c, k as f64 * TS, TS, 1), fmi2OK);
            assert_eq!(
                fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f.as_mut_ptr()),
                fmi2OK
            );
        }
        v.push(f);
    }
    unsafe { fmi::fmi2FreeInstance(c) };
    t[1..]
        .iter()
        .map(|te| {
            let n = v.len().min(((te - tol) / TS).ceil().max(0.0) as usize);
            if n == 0 {
                [0.0; 4]
            } else {
                v[n - 1]
            }
        })
        .collect()
}

/// Steps of h = T hit the instants: the same bits whether the master computes t = k·T or
/// accumulates it, equal to the controller's recursion run sample by sample (as in
/// `shipped_controller_is_reproduced_sample_by_sample`), and with the bits of a reference
/// instance fed the same inputs.
#[test]
fn steps_of_one_sample_period_are_the_samples() {
    let design = 1;
    let steps = vec![TS; 400];
    let c = instantiate(resources());
    init(c, design);
    let (acc, status) = run_grid(c, &steps);
    unsafe { fmi::fmi2FreeInstance(c) };
    assert!(status.iter().all(|s| *s == fmi2OK));
    assert_ne!(
        points(&steps)[400],
        0.4,
        "the accumulated time is off the grid"
    );
    let c = instantiate(resources());
    init(c, design);
    let mut exact = vec![];
    for k in 0..400 {
        let t = k as f64 * TS;
        let mut f = [0.0; 4];
        unsafe {
            fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y_of(points(&steps)[k]).as_ptr());
            assert_eq!(fmi::fmi2DoStep(c, t, TS, 1), fmi2OK);
            fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f.as_mut_ptr());
        }
        exact.push(f);
    }
    unsafe { fmi::fmi2FreeInstance(c) };
    assert_eq!(acc, exact);
    assert_eq!(acc, reference(design, &steps));
    // the recursion v_k = C x_k + D y_k, x_k+1 = A x_k + B y_k of the synthesized controller
    let k = &synthesized()[0].controller;
    let mut x = nalgebra::DVector::zeros(k.a.nrows());
    let (mut err, mut peak) = (0.0_f64, 0.0_f64);
    for (j, g) in acc.iter().enumerate() {
        let y = nalgebra::DVector::from_row_slice(&y_of(points(&steps)[j]));
        let v = &k.c * &x + &k.d * &y;
        x = &k.a * &x + &k.b * &y;
        for i in 0..4 {
            err = err.max((v[i] - g[i]).abs());
            peak = peak.max(v[i].abs());
        }
    }
    assert!(err <= 1e-11 * peak, "{err:e} vs peak {peak:e}");
}

/// Any communication step: shorter than the period (the output held between the instants),
/// not a multiple, longer, random; each instant samples the input of the step it lies in, the
/// outputs are those of the reference bit for bit. Only a step of more than one period warns
/// (once).
#[test]
fn any_communication_grid_samples_at_the_instants() {
    // a small linear congruential generator: steps in [0.2, 1]·T
    let mut seed = 0x2545_f491_u64;
    let mut uniform = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let random: Vec<f64> = (0..500).map(|_| (0.2 + 0.8 * uniform()) * TS).collect();
    let grids: [(&str, Vec<f64>); 5] = [
        ("T/2", vec![TS / 2.0; 600]),
        ("T/3", vec![TS / 3.0; 900]),
        ("0.7 T", vec![0.7 * TS; 430]),
        ("1.5 T", vec![1.5 * TS; 200]),
        ("random in [0.2, 1] T", random),
    ];
    for design in [1, 3] {
        for (name, steps) in &grids {
            let c = instantiate(resources());
            init(c, design);
            let (got, status) = run_grid(c, steps);
            unsafe { fmi::fmi2FreeInstance(c) };
            let want = reference(design, steps);
            assert_eq!(got.len(), want.len());
            for (j, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(g, w, "design {design}, steps of {name}: step {j}");
            }
            assert!(
                got.iter().any(|f| f[0].abs() > 1.0),
                "design {design}, {name}: the controller acts"
            );
            let coarse = steps[0] > TS;
            assert_eq!(
                status[0],
                if coarse { fmi2Warning } else { fmi2OK },
                "{name}"
            );
            assert!(status[1..].iter().all(|s| *s == fmi2OK), "{name}");
        }
    }
    // T/2: the output changes at the steps that start at an instant and holds over the others
    let c = instantiate(resources());
    init(c, 1);
    let (got, _) = run_grid(c, &vec![TS / 2.0; 40]);
    unsafe { fmi::fmi2FreeInstance(c) };
    for j in (1..40).step_by(2) {
        assert_eq!(got[j], got[j - 1], "held over step {j}");
    }
}

/// A master that accumulates time ends 2000 steps of 1 ms at 1.9999999999998905 and takes a
/// last step of 1.1e-13 s to its stop time: fmi2OK, the outputs unchanged, and the instant at
/// 2 s is the next step's (the same forces as without the residual step).
#[test]
fn a_rounding_residual_step_changes_nothing() {
    let steps = vec![TS; 2000];
    let end = points(&steps)[2000];
    assert!(end < 2.0 && 2.0 - end < 1e-12, "{end}");
    let a = instantiate(resources());
    let b = instantiate(resources());
    init(a, 1);
    init(b, 1);
    let (fa, _) = run_grid(a, &steps);
    let (fb, _) = run_grid(b, &steps);
    assert_eq!(fa, fb);
    let state = |c: fmi2Component| unsafe {
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi::fmi2GetFMUstate(c, &mut s), fmi2OK);
        let mut n = 0;
        assert_eq!(fmi::fmi2SerializedFMUstateSize(c, s, &mut n), fmi2OK);
        let mut buf = vec![0 as c_char; n];
        assert_eq!(
            fmi::fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), n),
            fmi2OK
        );
        fmi::fmi2FreeFMUstate(c, &mut s);
        buf
    };
    unsafe {
        let y = y_of(end);
        fmi::fmi2SetReal(a, inputs().as_ptr(), 4, y.as_ptr());
    }
    let before = state(a);
    let mut f = [f64::NAN; 4];
    unsafe {
        assert_eq!(fmi::fmi2DoStep(a, end, 2.0 - end, 1), fmi2OK);
        fmi::fmi2GetReal(a, outputs().as_ptr(), 4, f.as_mut_ptr());
    }
    assert_eq!(f, fa[1999], "the output holds");
    let after = state(a);
    // the state is unchanged but for the instance's time (one f64) and the checksum at the end
    assert_eq!(before.len(), after.len());
    let n = before.len() - 8;
    let differ: Vec<usize> = (0..n).filter(|i| before[*i] != after[*i]).collect();
    assert!(
        differ.last().unwrap() - differ[0] < 8,
        "bytes {differ:?} of the state changed"
    );
    // both continue with the instant at 2 s
    let next = |c: fmi2Component| unsafe {
        let mut f = [f64::NAN; 4];
        fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y_of(2.0).as_ptr());
        assert_eq!(fmi::fmi2DoStep(c, 2.0, TS, 1), fmi2OK);
        fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f.as_mut_ptr());
        f
    };
    let (na, nb) = (next(a), next(b));
    assert_eq!(na, nb);
    assert_ne!(na, fa[1999], "the instant at 2 s is sampled");
    unsafe {
        fmi::fmi2FreeInstance(a);
        fmi::fmi2FreeInstance(b);
    }
}

/// A step that does not start where the last one ended (skips time or goes back) is an error
/// (the instance then needs an FMU state or a reset); after fmi2SetFMUstate the master
/// continues from the state's time, mid-period included.
#[test]
fn a_step_that_jumps_is_an_error_unless_a_state_was_set() {
    let go = |c: fmi2Component| {
        let mut out = vec![];
        let mut t = 1.4 * TS;
        for k in 0..50 {
            let h = if k % 2 == 0 { 0.7 * TS } else { 0.9 * TS };
            let mut f = [0.0; 4];
            unsafe {
                fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y_of(t).as_ptr());
                assert_eq!(fmi::fmi2DoStep(c, t, h, 1), fmi2OK, "{k}");
                fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f.as_mut_ptr());
            }
            out.push(f);
            t += h;
        }
        (out, t)
    };
    let start = |c: fmi2Component| unsafe {
        init(c, 1);
        fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y_of(0.0).as_ptr());
        assert_eq!(fmi::fmi2DoStep(c, 0.0, 0.7 * TS, 1), fmi2OK);
        fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y_of(0.7 * TS).as_ptr());
        assert_eq!(fmi::fmi2DoStep(c, 0.7 * TS, 0.7 * TS, 1), fmi2OK);
    };
    let fresh = instantiate(resources());
    start(fresh);
    let (want, _) = go(fresh);
    unsafe { fmi::fmi2FreeInstance(fresh) };
    let c = instantiate(resources());
    start(c);
    unsafe {
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi::fmi2GetFMUstate(c, &mut s), fmi2OK);
        assert_eq!(fmi::fmi2DoStep(c, 4.4 * TS, TS, 1), fmi2Error, "skips");
        assert_eq!(fmi::fmi2SetFMUstate(c, s), fmi2OK);
        assert_eq!(fmi::fmi2DoStep(c, 0.5 * TS, TS, 1), fmi2Error, "goes back");
        assert_eq!(fmi::fmi2SetFMUstate(c, s), fmi2OK);
        let (first, t_end) = go(c);
        assert_eq!(first, want);
        // back to 1.4 T with the state (a master that repeats steps)
        assert_eq!(fmi::fmi2SetFMUstate(c, s), fmi2OK);
        let (again, _) = go(c);
        assert_eq!(again, want);
        assert_eq!(
            fmi::fmi2DoStep(c, 1.4 * TS, TS, 1),
            fmi2Error,
            "back without a state"
        );
        assert_eq!(fmi::fmi2SetFMUstate(c, s), fmi2OK);
        assert_eq!(
            fmi::fmi2DoStep(c, t_end, TS, 1),
            fmi2Error,
            "ahead of the state"
        );
        fmi::fmi2FreeFMUstate(c, &mut s);
        fmi::fmi2FreeInstance(c);
    }
}

/// The Passenger controller alone (no plant) fed a 0.5 m/s² sine: an open-loop unstable
/// controller out of its loop, whose forces grow without bound. The first force beyond
/// `FORCE_RANGE` gets one warning (fmi2Warning), naming force_limit; every output stays
/// finite, and once the state overflows the step is discarded with a message.
#[test]
fn a_controller_out_of_its_loop_is_reported_once() {
    let logged: Logged = std::sync::Mutex::new(vec![]);
    let c = instantiate_logged(shipped_passenger(), &logged);
    init(c, 1);
    let range = fmu_controller::controller::FORCE_RANGE;
    let (mut warned_at, mut discarded_at, mut peak) = (None, None, 0.0_f64);
    for k in 0..200_000 {
        let t = k as f64 * TS;
        let y = [0.5 * (2.0 * std::f64::consts::PI * t).sin(); 4];
        let mut f = [f64::NAN; 4];
        let st = unsafe {
            fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y.as_ptr());
            let st = fmi::fmi2DoStep(c, t, TS, 1);
            assert_eq!(
                fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f.as_mut_ptr()),
                fmi2OK
            );
            st
        };
        assert!(f.iter().all(|v| v.is_finite()), "step {k}: {f:?}");
        peak = peak.max(f.iter().fold(0.0, |m, v| m.max(v.abs())));
        match st {
            fmi2OK => assert!(warned_at.is_some() || peak <= range, "step {k}: {peak:e}"),
            fmi2Warning => {
                assert!(warned_at.is_none(), "warned twice");
                assert!(peak > range);
                warned_at = Some(k);
            }
            fmi2Discard => {
                discarded_at = Some(k);
                break;
            }
            other => panic!("step {k}: {other:?}"),
        }
    }
    unsafe { fmi::fmi2FreeInstance(c) };
    let warned_at = warned_at.expect("the range warning");
    println!(
        "out of range after {warned_at} samples, discarded after {discarded_at:?}, peak \
         {peak:e} N"
    );
    let log = logged.lock().unwrap();
    let warnings: Vec<_> = log
        .iter()
        .filter(|(st, _, m)| *st == fmi2Warning as i32 && m.contains("open-loop unstable"))
        .collect();
    assert_eq!(warnings.len(), 1, "{log:?}");
    assert!(warnings[0].2.contains("force_limit"), "{}", warnings[0].2);
    if discarded_at.is_some() {
        assert!(
            log.iter().any(|(_, _, m)| m.contains("no longer finite")),
            "{log:?}"
        );
    }
}

/// A resource directory whose Passenger controller is synthesized at the shipped K_w1 (the
/// 1000 N design, open-loop unstable), the other designs those of [`resources`].
fn shipped_passenger() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("hinfctl-passenger-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let w = Weights::default();
        let p = design_at(Design::Passenger, Kind::Sampled { dt: 1e-3 }, &w, 1.333e5).unwrap();
        let mut refs: Vec<_> = synthesized().iter().collect();
        refs[0] = &p;
        std::fs::write(
            dir.join("controllers.json"),
            resource_file(1e-3, &refs).to_string(),
        )
        .unwrap();
        dir
    })
}

/// Messages logged by one instance: (status, category, message).
type Logged = std::sync::Mutex<Vec<(i32, String, String)>>;

/// A logger with the six register arguments of the variadic `fmi2CallbackLogger` (as in
/// fmu-plant/tests/abi.rs: on x86-64 and AArch64 Linux the one variadic `char*` arrives like a
/// fixed argument; the layer always passes the format "%s" and the message).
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

/// A co-simulation instance whose log messages are recorded in `logged` (which must outlive
/// it).
fn instantiate_logged(dir: &Path, logged: &Logged) -> fmi2Component {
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
    let cb = Box::leak(Box::new(fmi2CallbackFunctions {
        logger,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: logged as *const Logged as *mut std::ffi::c_void,
    }));
    let n = CString::new("ctl").unwrap();
    unsafe { fmi::fmi2Instantiate(n.as_ptr(), 1, guid().as_ptr(), uri(dir).as_ptr(), cb, 0, 1) }
}

#[test]
fn force_limit_saturates() {
    let c = instantiate(resources());
    unsafe {
        let l = vr("force_limit");
        assert_eq!(fmi::fmi2SetReal(c, &l, 1, &0.5), fmi2OK);
    }
    init(c, 1);
    let got = run(c, 300, 1);
    assert!(got.iter().flatten().all(|f| f.abs() <= 0.5));
    assert!(got.iter().flatten().any(|f| f.abs() == 0.5));
    unsafe { fmi::fmi2FreeInstance(c) };
}

#[test]
fn missing_or_corrupt_resources_fail_instantiation() {
    let empty = std::env::temp_dir().join(format!("hinfctl-empty-{}", std::process::id()));
    std::fs::create_dir_all(&empty).unwrap();
    assert!(instantiate(&empty).is_null(), "missing controllers.json");
    std::fs::write(empty.join("controllers.json"), "{not json").unwrap();
    assert!(instantiate(&empty).is_null(), "corrupt controllers.json");
    let text = std::fs::read_to_string(resources().join("controllers.json")).unwrap();
    std::fs::write(
        empty.join("controllers.json"),
        text.replace("\"A\"", "\"X\""),
    )
    .unwrap();
    assert!(instantiate(&empty).is_null(), "matrices missing");
    let n = CString::new("ctl").unwrap();
    let c =
        unsafe { fmi::fmi2Instantiate(n.as_ptr(), 1, guid().as_ptr(), null(), callbacks(), 0, 0) };
    assert!(c.is_null(), "no resource location");
}

#[test]
fn fmu_state_round_trip_continues_identically() {
    let c = instantiate(resources());
    init(c, 3);
    run(c, 100, 1);
    let mut s: fmi2FMUstate = null_mut();
    unsafe { assert_eq!(fmi::fmi2GetFMUstate(c, &mut s), fmi2OK) };
    let cont = |c| {
        let mut out = Vec::new();
        for k in 100..200 {
            let y = y_at(k);
            let mut f = [0.0; 4];
            unsafe {
                fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y.as_ptr());
                assert_eq!(fmi::fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), fmi2OK);
                fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f.as_mut_ptr());
            }
            out.push(f);
        }
        out
    };
    let first = cont(c);
    let mut n = 0;
    let mut buf: Vec<c_char>;
    unsafe {
        assert_eq!(fmi::fmi2SerializedFMUstateSize(c, s, &mut n), fmi2OK);
        buf = vec![0; n];
        assert_eq!(
            fmi::fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), n),
            fmi2OK
        );
    }
    let d = instantiate(resources());
    let mut s2: fmi2FMUstate = null_mut();
    unsafe {
        assert_eq!(
            fmi::fmi2DeSerializeFMUstate(d, buf.as_ptr(), n, &mut s2),
            fmi2OK
        );
        assert_eq!(fmi::fmi2SetFMUstate(d, s2), fmi2OK);
    }
    assert_eq!(cont(d), first);
    unsafe {
        fmi::fmi2FreeFMUstate(c, &mut s);
        fmi::fmi2FreeFMUstate(d, &mut s2);
        fmi::fmi2FreeInstance(c);
        fmi::fmi2FreeInstance(d);
    }
}

#[test]
fn another_sample_period_synthesizes_at_initialization() {
    let c = instantiate(resources());
    unsafe {
        let t = vr("sample_period");
        assert_eq!(fmi::fmi2SetReal(c, &t, 1, &2e-3), fmi2OK);
    }
    init(c, 3);
    let got = run(c, 100, 2);
    assert!(got.iter().flatten().all(|f| f.is_finite()));
    assert!(got.iter().any(|f| f[0].abs() > 1.0));
    // steps of 1 ms: the instant at 0.2 s is sampled, the output holds over [0.201, 0.202]
    let mut f = [[f64::NAN; 4]; 2];
    unsafe {
        let y = y_at(200);
        fmi::fmi2SetReal(c, inputs().as_ptr(), 4, y.as_ptr());
        assert_eq!(fmi::fmi2DoStep(c, 0.2, 1e-3, 1), fmi2OK);
        fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f[0].as_mut_ptr());
        assert_eq!(fmi::fmi2DoStep(c, 0.201, 1e-3, 1), fmi2OK);
        fmi::fmi2GetReal(c, outputs().as_ptr(), 4, f[1].as_mut_ptr());
        fmi::fmi2FreeInstance(c);
    }
    assert_ne!(f[0], got[99], "sampled at 0.2 s");
    assert_eq!(f[1], f[0], "held between the instants");
}

/// `loop_delay` selects a controller synthesized for the master's loop delay: 1 (a Jacobi
/// master) is the shipped controller, another value synthesizes one at initialization, which
/// commands other forces for the same measurements; values outside 0..=20 are refused, and the
/// parameter is kept in the FMU state.
#[test]
fn loop_delay_synthesizes_a_controller_for_the_masters_delay() {
    let ld = vr("loop_delay");
    let forces = |delay: i32| {
        let c = instantiate(resources());
        unsafe {
            assert_eq!(fmi::fmi2SetInteger(c, &ld, 1, &delay), fmi2OK);
        }
        init(c, 2);
        let mut got = 0;
        unsafe {
            assert_eq!(fmi::fmi2GetInteger(c, &ld, 1, &mut got), fmi2OK);
        }
        assert_eq!(got, delay);
        let f = run(c, 200, 1);
        unsafe { fmi::fmi2FreeInstance(c) };
        f
    };
    let (shipped, d0, d2) = (forces(1), forces(0), forces(2));
    assert!(d0.iter().chain(&d2).flatten().all(|f| f.is_finite()));
    let differ = |a: &[[f64; 4]], b: &[[f64; 4]]| {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert!(
        differ(&shipped, &d0) > 1e-3,
        "delay 0 is another controller"
    );
    assert!(
        differ(&shipped, &d2) > 1e-3,
        "delay 2 is another controller"
    );
    for bad in [-1, 21, i32::MAX] {
        let c = instantiate(resources());
        unsafe {
            assert_eq!(fmi::fmi2SetInteger(c, &ld, 1, &bad), fmi2Error, "{bad}");
            fmi::fmi2FreeInstance(c);
        }
    }
    let c = instantiate(resources());
    unsafe {
        assert_eq!(fmi::fmi2SetInteger(c, &ld, 1, &2), fmi2OK);
    }
    init(c, 2);
    unsafe {
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi::fmi2GetFMUstate(c, &mut s), fmi2OK);
        let mut size = 0;
        assert_eq!(fmi::fmi2SerializedFMUstateSize(c, s, &mut size), fmi2OK);
        let mut buf = vec![0 as c_char; size];
        assert_eq!(
            fmi::fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), size),
            fmi2OK
        );
        let other = instantiate(resources());
        init(other, 2);
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi::fmi2DeSerializeFMUstate(other, buf.as_ptr(), size, &mut s2),
            fmi2OK
        );
        assert_eq!(fmi::fmi2SetFMUstate(other, s2), fmi2OK);
        let mut got = 0;
        assert_eq!(fmi::fmi2GetInteger(other, &ld, 1, &mut got), fmi2OK);
        assert_eq!(got, 2, "loop_delay restored from the state");
        assert_eq!(
            run(other, 50, 1),
            run(c, 50, 1),
            "same controller after the restore"
        );
        fmi::fmi2FreeFMUstate(c, &mut s);
        fmi::fmi2FreeFMUstate(other, &mut s2);
        fmi::fmi2FreeInstance(other);
        assert_eq!(
            fmi::fmi2SetInteger(c, &ld, 1, &1),
            fmi2Error,
            "fixed after initialization"
        );
        fmi::fmi2FreeInstance(c);
    }
}

/// `loop-statistics` gives the design records' analytic statistics for the nominal car and
/// says which cases it cannot evaluate.
#[test]
fn loop_statistics_reproduces_the_records_and_names_bad_cases() {
    let dir = resources();
    let work = dir.join("loop-statistics");
    std::fs::create_dir_all(&work).unwrap();
    let w = Weights::default();
    let mut cases: Vec<serde_json::Value> = synthesized()
        .iter()
        .map(|r| serde_json::json!({"design": r.design.fmu_name(), "params": {}, "speed": w.speed, "gd_n0": w.road_gd_n0}))
        .collect();
    cases.push(serde_json::json!({"design": "Passenger", "params": {"passenger1.mass": 1.0}}));
    cases.push(serde_json::json!({"design": "Passenger", "params": {"passenger1.mb": -3.0}}));
    cases.push(serde_json::json!({"design": null, "params": {"passenger1.kp3": 57600.0}}));
    let inp = work.join("in.json");
    let out = work.join("out.json");
    std::fs::write(
        &inp,
        serde_json::json!({"resources": dir, "cases": cases}).to_string(),
    )
    .unwrap();
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_loop-statistics"))
        .arg(&inp)
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let got = v["cases"].as_array().unwrap();
    for (rec, g) in synthesized().iter().zip(got) {
        let head1 = g["weighted_rms"]["head1.az"].as_f64().unwrap();
        let force = g["rms_force_n"].as_f64().unwrap();
        assert!(
            (head1 / rec.stats.weighted_rms[3] - 1.0).abs() < 1e-9,
            "{:?}: {head1} vs {}",
            rec.design,
            rec.stats.weighted_rms[3]
        );
        assert!((force / rec.stats.rms_force_n - 1.0).abs() < 1e-9);
        assert!(g["spectral_radius"].as_f64().unwrap() < 1.0);
    }
    let n = synthesized().len();
    assert_eq!(
        got[n]["error"],
        "the plant has no parameter \"passenger1.mass\""
    );
    assert_eq!(
        got[n + 1]["error"],
        "invalid parameter passenger1.mb = -3: must be finite and > 0"
    );
    // zero up to the rounding of the Stein equation's Schur method (3.7e-14 N measured)
    let passive = got[n + 2]["rms_force_n"].as_f64().unwrap();
    assert!(
        (0.0..1e-9).contains(&passive),
        "the passive car: {passive} N"
    );
}

/// The controller through Model Exchange: time events every sample period; the force over
/// [t_k, t_k+1) is the one computed from the inputs of t_k-1, so the ME outputs after each
/// event equal, bit for bit, the CS outputs a Jacobi master applies at the same instant (the
/// output of the step before). The inputs are sampled as they were at fmi2EnterEventMode.
#[test]
fn model_exchange_matches_co_simulation_sample_by_sample() {
    for design in [1, 4] {
        let cs = instantiate(resources());
        init(cs, design);
        let want = run(cs, 200, 1);
        let me = instantiate_as(resources(), 0);
        assert!(!me.is_null());
        let mut info = fmi2EventInfo {
            newDiscreteStatesNeeded: 1,
            terminateSimulation: 1,
            nominalsOfContinuousStatesChanged: 1,
            valuesOfContinuousStatesChanged: 1,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        let mut f = [f64::NAN; 4];
        unsafe {
            let d = vr("design");
            assert_eq!(fmi::fmi2SetInteger(me, &d, 1, &design), fmi2OK);
            assert_eq!(fmi::fmi2SetupExperiment(me, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            assert_eq!(fmi::fmi2EnterInitializationMode(me), fmi2OK);
            let y0 = y_at(0);
            assert_eq!(
                fmi::fmi2SetReal(me, inputs().as_ptr(), 4, y0.as_ptr()),
                fmi2OK
            );
            assert_eq!(fmi::fmi2ExitInitializationMode(me), fmi2OK);
            let mut nx = [0.0; 1];
            assert_eq!(fmi::fmi2GetContinuousStates(me, nx.as_mut_ptr(), 0), fmi2OK);
            assert_eq!(
                fmi::fmi2GetContinuousStates(me, nx.as_mut_ptr(), 1),
                fmi2Error,
                "nx = 0"
            );
            assert_eq!(fmi::fmi2Reset(me), fmi2OK);
            assert_eq!(fmi::fmi2SetInteger(me, &d, 1, &design), fmi2OK);
            assert_eq!(fmi::fmi2SetupExperiment(me, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            assert_eq!(fmi::fmi2EnterInitializationMode(me), fmi2OK);
            assert_eq!(
                fmi::fmi2SetReal(me, inputs().as_ptr(), 4, y0.as_ptr()),
                fmi2OK
            );
            assert_eq!(fmi::fmi2ExitInitializationMode(me), fmi2OK);
            for k in 0..=200 {
                let t = k as f64 * 1e-3;
                if k > 0 {
                    // inputs set in continuous-time mode (as an integrator does), then the event
                    let y = y_at(k);
                    assert_eq!(
                        fmi::fmi2SetReal(me, inputs().as_ptr(), 4, y.as_ptr()),
                        fmi2OK
                    );
                    assert_eq!(fmi::fmi2SetTime(me, t), fmi2OK);
                    assert_eq!(fmi::fmi2EnterEventMode(me), fmi2OK);
                    // a value set during the event iteration is not this instant's sample
                    let junk = [1e3; 4];
                    assert_eq!(
                        fmi::fmi2SetReal(me, inputs().as_ptr(), 4, junk.as_ptr()),
                        fmi2OK
                    );
                }
                assert_eq!(fmi::fmi2NewDiscreteStates(me, &mut info), fmi2OK);
                assert_eq!(info.nextEventTimeDefined, 1);
                assert!((info.nextEventTime - (k + 1) as f64 * 1e-3).abs() < 1e-15);
                assert_eq!(
                    fmi::fmi2GetReal(me, outputs().as_ptr(), 4, f.as_mut_ptr()),
                    fmi2OK
                );
                let expected = if k == 0 { [0.0; 4] } else { want[k - 1] };
                assert_eq!(f, expected, "design {design}, t = {t}");
                // a second update at the same instant changes nothing
                assert_eq!(fmi::fmi2NewDiscreteStates(me, &mut info), fmi2OK);
                let mut g = [f64::NAN; 4];
                assert_eq!(
                    fmi::fmi2GetReal(me, outputs().as_ptr(), 4, g.as_mut_ptr()),
                    fmi2OK
                );
                assert_eq!(f, g);
                let y = y_at(k);
                assert_eq!(
                    fmi::fmi2SetReal(me, inputs().as_ptr(), 4, y.as_ptr()),
                    fmi2OK
                );
                assert_eq!(fmi::fmi2EnterContinuousTimeMode(me), fmi2OK);
            }
            assert!(want[100].iter().any(|v| v.abs() > 1.0), "a nonzero command");
            fmi::fmi2FreeInstance(me);
            fmi::fmi2FreeInstance(cs);
        }
    }
}
