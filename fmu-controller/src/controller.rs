//! The `HinfController` model: a discrete state-space controller run at its sample period.
//!
//! Co-simulation: the sample instants are t_k = t0 + k·T (t0 the time of the first step). A
//! `fmi2DoStep(t, h)` samples, at each instant in [t, t + h), the inputs set at t, and the
//! force of the last one is the output after the step (on the grid h = T: `fmi2DoStep(t_k, T)`
//! samples the inputs set at t_k, and a Jacobi master applies the force over
//! [t_{k+1}, t_{k+2})); a step without an instant holds the output.
//! Model Exchange gives the same loop with time events at t0 + k·T: at each instant the output
//! becomes the force computed at the previous instant (0 at t0), and the inputs as they were
//! at `fmi2EnterEventMode` (at t0: at the end of initialization) are sampled for the next one.

use crate::anti_windup::{for_controller, ModelRecovery};
use crate::variables::{design_of, spec, Binding, Variables};
use fmi_cs::declare::Variables as _;
use fmi_cs::{
    ByteReader, ByteWrite, Described, EventUpdate, FmuModel, InstanceContext, Log, ModelError,
    SampleClock, StepError, StepStatus,
};
use hinf::io::StateSpaceJson;
use hinf::realization::is_quasi_triangular;
use nalgebra::DMatrix;
use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, OnceLock};
use suspension_designs::checked::{
    delays_beside, first_noise_scale, synthesize_checked, CheckedRequest, NOISE_SCALES,
};
use suspension_designs::output::{AS_SYNTHESIZED, RESOURCE_FORMAT, SCHUR};
use suspension_designs::{Design, Weights, DESIGN_DELAY};
// the step kernel (plain slices, AVX2 + FMA dispatched at run time), shared with the plant
use vehicle_model::kernel::Fused;
use vehicle_model::PlantParams;

/// One shipped controller.
#[derive(Debug, Clone)]
pub struct Shipped {
    pub kw1: f64,
    pub gamma: f64,
    /// γ_opt of the shipped synthesis (the γ hint of a re-synthesis at another period).
    pub gamma_opt: Option<f64>,
    pub k: Matrices,
    /// The running coordinates of `k` ([`schur_coordinates`]), computed at the first
    /// initialization that runs it and reused by every later one and by fmi2Reset.
    coordinates: OnceLock<Option<Matrices>>,
}

impl Shipped {
    /// A shipped controller with its synthesis record.
    pub fn new(kw1: f64, gamma: f64, gamma_opt: Option<f64>, k: Matrices) -> Self {
        Shipped {
            kw1,
            gamma,
            gamma_opt,
            k,
            coordinates: OnceLock::new(),
        }
    }

    /// A shipped controller whose running coordinates are known (`Some(None)`: run it in its
    /// own coordinates), or computed at the first initialization that runs it (`None`).
    pub fn with_coordinates(
        kw1: f64,
        gamma: f64,
        gamma_opt: Option<f64>,
        k: Matrices,
        coordinates: Option<Option<Matrices>>,
    ) -> Self {
        let s = Shipped::new(kw1, gamma, gamma_opt, k);
        if let Some(c) = coordinates {
            let _ = s.coordinates.set(c);
        }
        s
    }

    /// The running coordinates if they are known yet: `Some(Some(m))` the Schur coordinates
    /// `m`, `Some(None)` the controller's own.
    pub fn known_coordinates(&self) -> Option<&Option<Matrices>> {
        self.coordinates.get()
    }

    fn coordinates(&self) -> Option<Matrices> {
        self.coordinates
            .get_or_init(|| schur_coordinates(&self.k))
            .clone()
    }
}

/// x+ = A x + B y, v = C x + D y.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrices {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

impl From<hinf::StateSpace> for Matrices {
    fn from(s: hinf::StateSpace) -> Self {
        Matrices {
            a: s.a,
            b: s.b,
            c: s.c,
            d: s.d,
        }
    }
}

impl Matrices {
    /// As a discrete system (`None` if the dimensions disagree or an entry is not finite).
    fn to_state_space(&self) -> Option<hinf::StateSpace> {
        hinf::StateSpace::new(
            self.a.clone(),
            self.b.clone(),
            self.c.clone(),
            self.d.clone(),
            None,
        )
        .ok()
    }
}

/// The resource file's content.
#[derive(Debug, Clone)]
pub struct Resources {
    pub sample_period: f64,
    pub weights: Weights,
    pub designs: Vec<(Design, Shipped)>,
}

/// `controllers.json` as written: one typed pass over its 10⁵ numbers (three times faster
/// than a `serde_json::Value` tree, and than keeping the designs as raw text to parse later).
#[derive(Deserialize)]
struct ResourceJson {
    #[serde(default)]
    format: Option<String>,
    #[serde(default)]
    sample_period: Option<f64>,
    #[serde(default)]
    weights: Option<Weights>,
    #[serde(default)]
    designs: HashMap<String, DesignJson>,
}

/// One design of `controllers.json` (`suspension_designs::output::resource_file`).
#[derive(Deserialize)]
struct DesignJson {
    #[serde(default)]
    controller: Option<StateSpaceJson>,
    #[serde(default)]
    kw1: Option<f64>,
    #[serde(default)]
    gamma: Option<f64>,
    #[serde(default)]
    gamma_opt: Option<f64>,
    /// The coordinates the controller is written in: [`SCHUR`] or [`AS_SYNTHESIZED`]; absent:
    /// not known (the FMU tries the Schur form at the first initialization that runs it).
    #[serde(default)]
    coordinates: Option<String>,
}

impl Resources {
    /// Reads and checks `controllers.json` (written by
    /// `suspension_designs::output::resource_file`; each controller in the state-space JSON
    /// form of [`hinf::io::StateSpaceJson`]). A controller written in its Schur coordinates
    /// ([`SCHUR`], quasi-upper-triangular) runs as it is, one whose Schur form was refused
    /// ([`AS_SYNTHESIZED`]) runs in its own coordinates; for one without `coordinates` the
    /// Schur form is tried at the first initialization that runs it ([`schur_coordinates`]).
    pub fn load(dir: &Path) -> Result<Self, ModelError> {
        let path = dir.join("controllers.json");
        let bad = |reason: String| ModelError::Resource {
            path: path.clone(),
            reason,
        };
        let text = std::fs::read_to_string(&path)
            .map_err(|e| bad(format!("cannot read the controller resource: {e}")))?;
        let v: ResourceJson = serde_json::from_str(&text)
            .map_err(|e| bad(format!("corrupt controller resource: {e}")))?;
        if v.format.as_deref() != Some(RESOURCE_FORMAT) {
            return Err(bad(format!("not a '{RESOURCE_FORMAT}' file")));
        }
        let sample_period = v
            .sample_period
            .filter(|t| *t > 0.0)
            .ok_or_else(|| bad("sample_period missing".into()))?;
        let weights = v.weights.ok_or_else(|| bad("weights missing".into()))?;
        let mut designs = Vec::new();
        let mut entries = v.designs;
        for d in Design::ALL {
            let name = d.fmu_name();
            let e = entries
                .remove(name)
                .ok_or_else(|| bad(format!("{name}.controller missing")))?;
            let system = |key: &str, s: Option<StateSpaceJson>| {
                s.ok_or_else(|| bad(format!("{name}.{key} missing")))?
                    .into_state_space()
                    .map_err(|e| bad(format!("{name}.{key}: {e}")))
            };
            let k = system("controller", e.controller)?;
            if k.b.ncols() != 4 || k.c.nrows() != 4 {
                return Err(bad(format!(
                    "{name}.controller has {} inputs and {} outputs, expected 4 and 4",
                    k.b.ncols(),
                    k.c.nrows()
                )));
            }
            let number =
                |key: &str, x: Option<f64>| x.ok_or_else(|| bad(format!("{name}.{key} missing")));
            let kw1 = number("kw1", e.kw1)?;
            let gamma = number("gamma", e.gamma)?;
            let gamma_opt = e.gamma_opt.filter(|g| g.is_finite() && *g > 0.0);
            let running = match e.coordinates.as_deref() {
                None => None,
                Some(SCHUR) if is_quasi_triangular(&k.a) => Some(Some(Matrices::from(k.clone()))),
                Some(AS_SYNTHESIZED) => Some(None),
                Some(SCHUR) => {
                    return Err(bad(format!(
                        "{name}.controller is not quasi-upper-triangular, but its coordinates \
                         are '{SCHUR}'"
                    )))
                }
                Some(other) => {
                    return Err(bad(format!(
                        "{name}.coordinates is '{other}', expected '{SCHUR}' or \
                         '{AS_SYNTHESIZED}'"
                    )))
                }
            };
            designs.push((
                d,
                Shipped::with_coordinates(kw1, gamma, gamma_opt, Matrices::from(k), running),
            ));
        }
        Ok(Resources {
            sample_period,
            weights,
            designs,
        })
    }

    fn get(&self, d: Design) -> Option<&Shipped> {
        self.designs.iter().find(|(x, _)| *x == d).map(|(_, s)| s)
    }
}

/// The loop delays [samples] a controller synthesized for `delay` is checked at: the one
/// below, its own and the one above (0, 1, 2 for the design delay of one sample, the check
/// the shipped designs' records carry).
pub fn checked_delays(delay: usize) -> Vec<usize> {
    delays_beside(delay)
}

/// The running coordinates of `k`: its balanced real Schur coordinates if
/// [`hinf::realization::schur_coordinates`] accepts them, `None` (run as it is) if not.
fn schur_coordinates(k: &Matrices) -> Option<Matrices> {
    hinf::realization::schur_coordinates(&k.to_state_space()?).map(Matrices::from)
}

/// Running controller: matrices, state and buffers (no allocation per sample).
///
/// One sample is one matrix–vector product `[v; x̃⁺] = M [x̃; y]` with the fused column-major
/// `M = [[C̃, D], [T, B̃]]` of the controller in real Schur coordinates
/// ([`schur_coordinates`]): column j of T has only j + 2 leading non-zeros, so the product
/// touches 4435 instead of 7921 entries for the 85-state Passenger design. The change of
/// coordinates (exact powers of 2 and an orthogonal Q) changes the forces by rounding only (≈ 4e-12 relative to their peak,
/// `tests/abi.rs`, which allows 1e-11). If the Schur form is not available, the shipped
/// coordinates are used as they are.
#[derive(Debug, Clone)]
struct Running {
    /// The matrices as shipped or synthesized (the serialized state; the Schur form is
    /// recomputed from them, deterministically).
    k: Matrices,
    fused: Fused,
    /// `[x̃; y; 0 padding]`: the state (running coordinates) and the input.
    w: Vec<f64>,
    /// `[v; x̃⁺]`.
    out: Vec<f64>,
    /// The measurements y of the communication step (held over its samples).
    y: [f64; 4],
    /// Model-recovery anti-windup ([`crate::anti_windup`]) when force_limit > 0, anti_windup is
    /// on and the controller is open-loop unstable.
    aw: Option<ModelRecovery>,
}

impl Running {
    /// Runs `k` in `coords` (its [`schur_coordinates`]) if given, in its own dense ones if not.
    fn new(k: Matrices, coords: Option<Matrices>) -> Self {
        let n = k.a.nrows();
        let (tri, m) = match coords {
            Some(m) => (true, m),
            None => (false, k.clone()),
        };
        let fused = Fused::new(
            4 + n,
            n + 4,
            |i, j| match (i < 4, j < n) {
                (true, true) => m.c[(i, j)],
                (true, false) => m.d[(i, j - n)],
                (false, true) => m.a[(i - 4, j)],
                (false, false) => m.b[(i - 4, j - n)],
            },
            |j| {
                if tri && j < n {
                    4 + (j + 2).min(n)
                } else {
                    4 + n
                }
            },
        );
        let w = vec![0.0; fused.cols()];
        let out = vec![0.0; fused.rows()];
        Running {
            k,
            fused,
            w,
            out,
            y: [0.0; 4],
            aw: None,
        }
    }

    /// One sample: the controller reads `y − ŷ` (ŷ = 0 without anti-windup), `[v; x⁺] = M [x; y −
    /// ŷ]`, x ← x⁺, then the anti-windup model advances with v and the applied sat(v). Returns
    /// false on inconsistent buffers.
    fn sample(&mut self, lim: f64) -> bool {
        let n = self.n();
        let corr = self.aw.as_ref().map_or([0.0; 4], |m| *m.correction());
        for ((w, y), c) in self.w[n..n + 4].iter_mut().zip(self.y).zip(corr) {
            *w = y - c;
        }
        if !self.fused.apply(&self.w, &mut self.out) {
            return false;
        }
        self.w[..n].copy_from_slice(&self.out[4..4 + n]);
        if let (true, Some(m)) = (lim > 0.0, self.aw.as_mut()) {
            let v: [f64; 4] = std::array::from_fn(|i| self.out[i]);
            let u = v.map(|x| x.clamp(-lim, lim));
            if m.advance(&v, &u).is_err() {
                return false;
            }
        }
        true
    }

    fn n(&self) -> usize {
        self.k.a.nrows()
    }

    /// The state x.
    fn x(&self) -> &[f64] {
        &self.w[..self.n()]
    }

    fn x_mut(&mut self) -> &mut [f64] {
        let n = self.n();
        &mut self.w[..n]
    }

    /// The last output v = C x + D y.
    fn v(&self) -> &[f64] {
        &self.out[..4]
    }
}

/// Where a sample instant lies relative to a communication step, as a fraction of the sample
/// period T: an instant t0 + k·T less than `INSTANT_TOLERANCE`·T before a step's end t + h
/// belongs to the next step (it is that step's first instant). Masters that accumulate their
/// time (`t += h`) are off k·T by rounding that grows with the number of steps: 1.7e-5·T after
/// 10⁶ steps of h = T (T = 1 ms, 1000 s; from 2e-6·T to 2.2e-5·T for the h from 0.1 to 2 ms),
/// 60 times less than this tolerance, while a master that means to end a step short of an
/// instant by 1 µs (at T = 1 ms) sees that instant in the next step, where it is anyway.
pub const INSTANT_TOLERANCE: f64 = 1e-3;

/// The largest force |F| [N] a controller in its loop can command: 1000 times the designs'
/// 1000 N RMS force (a few thousand newtons at their peaks) and far beyond any car's
/// suspension actuator. An output beyond it means an open-loop unstable controller is not in
/// its loop; the FMU says so once (the values themselves are not changed).
pub const FORCE_RANGE: f64 = 1e6;

/// The co-simulation sample instants t0 + k·T (t0 the time of the first step, T the sample
/// period; computed from k, so they do not drift whatever the master's grid).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grid {
    t0: f64,
    /// Index of the next instant to process.
    next: u64,
}

impl Grid {
    /// Instant k.
    fn instant(&self, k: u64, ts: f64) -> f64 {
        self.t0 + k as f64 * ts
    }

    /// Whether a step from `t` follows the instants processed so far: the next instant is not
    /// before t, the last processed one not at or after t (each with a margin of the tolerance
    /// `tol`, within which a following step's t never is: an instant is processed iff it is
    /// before the step's end minus `tol`). The
    /// co-simulation layer already refuses a `currentCommunicationPoint` that does not continue
    /// the FMU's time (unless an FMU state was set, which sets the grid too); this keeps the
    /// grid consistent whatever the caller.
    fn check_follows(&self, t: f64, ts: f64, tol: f64) -> Result<(), ModelError> {
        let next = self.instant(self.next, ts);
        let skipped = next < t - 2.0 * tol;
        let repeated = self.next > 0 && self.instant(self.next - 1, ts) >= t - 0.5 * tol;
        if skipped || repeated {
            return Err(ModelError::InvalidState {
                reason: format!(
                    "currentCommunicationPoint {t} does not follow the controller's last step \
                     (its next sample instant is {next} s): a master that skips or repeats time \
                     must set an FMU state first"
                ),
            });
        }
        Ok(())
    }
}

/// One controller instance.
#[derive(Debug, Clone)]
pub struct Controller {
    res: Arc<Resources>,
    /// The values the importer sees: inputs a1..a4, outputs F1..F4 and the parameters.
    vars: Variables,
    run: Option<Running>,
    /// A communication step of several sample periods has been reported (once per instance).
    warned_coarse_step: bool,
    /// A force beyond [`FORCE_RANGE`] has been reported (once per instance).
    warned_force_range: bool,
    /// Co-simulation: the sample instants (from the first step).
    grid: Option<Grid>,
    /// Model Exchange: the sample instants (from the end of initialization).
    clock: Option<SampleClock>,
    /// Model Exchange: the inputs at the last `fmi2EnterEventMode` (the left limit).
    left_y: [f64; 4],
    /// Model Exchange: the force computed at the last sample instant, output from the next.
    pending: [f64; 4],
}

impl Controller {
    /// A controller on the given resources, at the start values.
    pub fn with_resources(res: Arc<Resources>) -> Self {
        Controller {
            res,
            vars: Variables::start(),
            run: None,
            warned_coarse_step: false,
            warned_force_range: false,
            grid: None,
            clock: None,
            left_y: [0.0; 4],
            pending: [0.0; 4],
        }
    }

    /// Logs, once per instance, that a force is beyond [`FORCE_RANGE`]; true if it did now.
    fn check_force_range(&mut self, log: &Log) -> bool {
        let out = |f: &[f64; 4]| f.iter().position(|v| v.abs() > FORCE_RANGE);
        let Some(i) = out(&self.vars.force).filter(|_| !self.warned_force_range) else {
            return false;
        };
        self.warned_force_range = true;
        log.warning(&format!(
            "F{} = {:e} N is beyond {FORCE_RANGE:e} N, more than any car's actuator: the \
             controller is open-loop unstable and probably not in its loop (its inputs a1..a4 \
             must be the accelerations of the plant its forces F1..F4 act on; alone or fed a \
             signal its state grows without bound, until it is no longer finite and the step \
             is discarded). force_limit bounds the forces",
            i + 1,
            self.vars.force[i]
        ));
        true
    }

    /// The parameters are fixed from the end of initialization on; the inputs can always be
    /// set.
    fn check_settable(&self, b: Binding) -> Result<(), ModelError> {
        if self.run.is_some() && !matches!(b, Binding::Accel(_)) {
            Err(ModelError::ChangeAfterInitialization)
        } else {
            Ok(())
        }
    }

    /// The controller matrices for the current parameters: shipped, or synthesized.
    fn matrices(&self, log: &Log) -> Result<Matrices, ModelError> {
        let d = design_of(self.vars.design).ok_or_else(|| ModelError::InvalidValue {
            name: "design".into(),
            value: self.vars.design.into(),
            requirement: format!("must be one of 1..{}", Design::ALL.len()),
        })?;
        let shipped = self
            .res
            .get(d)
            .ok_or(ModelError::Internal("no shipped controller for the design"))?;
        let t = self.vars.sample_period;
        let delay = self.delay();
        if (t - self.res.sample_period).abs() <= 1e-12 * t && delay == DESIGN_DELAY {
            log.info(&format!(
                "{} controller loaded (K_w1 = {:.1}, gamma = {:.3})",
                d.fmu_name(),
                shipped.kw1,
                shipped.gamma
            ));
            return Ok(shipped.k.clone());
        }
        let t0 = std::time::Instant::now();
        let failed = |e: hinf::HinfError| ModelError::Synthesis {
            design: d.fmu_name().into(),
            sample_period: t,
            reason: e.to_string(),
        };
        let w = &self.res.weights;
        // The master's delay is known (loop_delay set): exactly its loop. Assumed (the default
        // Jacobi delay): the first noise weight that is also stable at delays 0 and 2.
        let (scales, start): (&[f64], usize) = if delay == DESIGN_DELAY {
            (
                &NOISE_SCALES,
                first_noise_scale(&NOISE_SCALES, t, self.res.sample_period),
            )
        } else {
            (&NOISE_SCALES[..1], 0)
        };
        let c = synthesize_checked(&CheckedRequest {
            gamma_hint: shipped.gamma_opt,
            check: checked_delays(delay),
            scales: scales.to_vec(),
            start,
            // the candidates two at a time on two threads where there are two cores (the
            // result is the same on one)
            threads: std::thread::available_parallelism().map_or(1, |n| n.get().min(2)),
            ..CheckedRequest::new(d, *w, shipped.kw1, t, delay)
        })
        .map_err(failed)?;
        let f = c.rms_force_n;
        log.info(&format!(
            "{} controller synthesized for sample_period {t} s and loop_delay {delay} at K_w1 = {:.1}, sensor-noise weight x{}: gamma = {:.3}, RMS force {:.1} N, {:.2} s",
            d.fmu_name(),
            shipped.kw1,
            c.noise_scale,
            c.synthesized.solution.gamma,
            f,
            t0.elapsed().as_secs_f64()
        ));
        if c.noise_scale > 1.0 {
            log.info(&format!(
                "sensor-noise weight x{} keeps the loop stable at loop delays {:?} (x1 is not); \
                 set loop_delay to the master's delay to have a controller synthesized for \
                 exactly that loop with the design's own weight",
                c.noise_scale,
                checked_delays(delay)
            ));
        }
        let radii = &c.radii;
        let list = |pick: fn(f64) -> bool| -> Vec<String> {
            radii
                .iter()
                .filter(|(_, r)| pick(*r))
                .map(|(d, r)| format!("{d} (spectral radius {r:.6})"))
                .collect()
        };
        let (stable, unstable) = (list(|r| r < 1.0), list(|r| r >= 1.0));
        if unstable.is_empty() {
            log.info(&format!(
                "the synthesized loop is stable at loop delays {} samples",
                stable.join(", ")
            ));
        } else {
            log.warning(&format!(
                "the synthesized loop is unstable at loop delay {} samples (stable at {}): \
                 a master with that delay (0: sequential, 1: Jacobi, 2: Jacobi with one \
                 sample of latency) will diverge at sample_period {t} s; set loop_delay to \
                 the master's delay to have a controller synthesized for it",
                unstable.join(", "),
                if stable.is_empty() {
                    "none".to_string()
                } else {
                    stable.join(", ")
                }
            ));
        }
        let k = c.synthesized.implemented;
        Ok(Matrices {
            a: k.a,
            b: k.b,
            c: k.c,
            d: k.d,
        })
    }

    /// The loop delay parameter as a number of samples (checked when it is set).
    fn delay(&self) -> usize {
        usize::try_from(self.vars.loop_delay).unwrap_or(DESIGN_DELAY)
    }

    /// The anti-windup's plant model at the sample period and loop delay.
    fn plant_model(&self) -> Result<ModelRecovery, ModelError> {
        ModelRecovery::with_delay(
            &PlantParams::default(),
            self.vars.sample_period,
            self.delay(),
        )
        .map_err(|e| ModelError::Numerical {
            reason: format!(
                "anti-windup plant model: {e} (set anti_windup = false for plain clipping)"
            ),
        })
    }

    /// Runs `k` from the zero state: in the Schur coordinates cached with the resources if it
    /// is a shipped controller, computed now if not.
    fn start(&mut self, k: Matrices) {
        let coords = match self.res.designs.iter().find(|(_, s)| s.k == k) {
            Some((_, s)) => s.coordinates(),
            None => schur_coordinates(&k),
        };
        self.run = Some(Running::new(k, coords));
        self.vars.force = [0.0; 4];
    }
}

impl FmuModel for Controller {
    type Binding = Binding;
    /// 6: the variables as the block `Variables::save` writes, and the co-simulation sample
    /// grid after the Model Exchange clock, sampled inputs and pending force.
    const STATE_VERSION: u32 = 6;

    fn spec() -> &'static Described<Binding> {
        spec()
    }

    fn instantiate(ctx: &InstanceContext, _log: &Log) -> Result<Self, ModelError> {
        let dir = ctx
            .resource_dir
            .as_ref()
            .map_err(|e| ModelError::ResourceLocation { reason: e.clone() })?;
        Ok(Controller::with_resources(Arc::new(Resources::load(dir)?)))
    }

    /// Start values again, with the resources read at instantiation (not read again).
    fn reset(&mut self, _ctx: &InstanceContext, _log: &Log) -> Result<(), ModelError> {
        *self = Controller::with_resources(self.res.clone());
        Ok(())
    }

    fn get_real(&mut self, b: Binding) -> Result<f64, ModelError> {
        self.vars.get_real(b)
    }

    fn set_real(&mut self, b: Binding, v: f64) -> Result<(), ModelError> {
        self.check_settable(b)?;
        self.vars.set_real(b, v)
    }

    fn get_boolean(&mut self, b: Binding) -> Result<bool, ModelError> {
        self.vars.get_boolean(b)
    }

    fn set_boolean(&mut self, b: Binding, v: bool) -> Result<(), ModelError> {
        self.check_settable(b)?;
        self.vars.set_boolean(b, v)
    }

    fn get_integer(&mut self, b: Binding) -> Result<i32, ModelError> {
        self.vars.get_integer(b)
    }

    fn set_integer(&mut self, b: Binding, v: i32) -> Result<(), ModelError> {
        self.check_settable(b)?;
        self.vars.set_integer(b, v)
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        let k = self.matrices(log)?;
        let aw = if self.vars.force_limit > 0.0 && self.vars.anti_windup {
            let aw = for_controller(&k.a, self.vars.sample_period, self.delay()).map_err(|e| {
                ModelError::Numerical {
                    reason: format!("{e} (set anti_windup = false for plain clipping)"),
                }
            })?;
            log.info(&format!(
                "force_limit {} N, {}",
                self.vars.force_limit,
                if aw.is_some() {
                    "model-recovery anti-windup (open-loop unstable controller)"
                } else {
                    "plain clipping (open-loop stable controller)"
                }
            ));
            aw
        } else {
            None
        };
        self.start(k);
        if let Some(run) = self.run.as_mut() {
            run.aw = aw;
        }
        Ok(())
    }

    /// A step over [t, t + h] processes the sample instants t0 + k·T in [t, t + h) (t0 the
    /// time of the first step; an instant within [`INSTANT_TOLERANCE`]·T of t + h belongs to the
    /// next step), each with the inputs set at t, and outputs the force of the last one; a step
    /// without an instant holds the output.
    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<StepStatus, StepError> {
        let ts = self.vars.sample_period;
        let tol = INSTANT_TOLERANCE * ts;
        let grid = *self.grid.get_or_insert(Grid { t0: t, next: 0 });
        grid.check_follows(t, ts, tol).map_err(StepError::Error)?;
        // Several samples per communication step: the input is held over them and the force
        // changes once per step, a loop the controller was neither designed nor verified for
        // (the designs diverge at 2-10 ms steps). Say so once, and how to get the right one.
        let mut status = StepStatus::Ok;
        if h > ts + tol && !self.warned_coarse_step {
            self.warned_coarse_step = true;
            status = StepStatus::Warning;
            let periods = (h / ts * 1e3).round() / 1e3;
            log.warning(&format!(
                "communicationStepSize {h} s is {periods} sample periods of {ts} s: the controller \
                 holds its measurements over them and the plant sees one force per step, a loop \
                 this controller was not designed or verified for (it can diverge). Set the \
                 parameter sample_period = {h} to have a controller synthesized for this step at \
                 initialization"
            ));
        }
        let run = self
            .run
            .as_mut()
            .ok_or(StepError::Error(ModelError::Internal(
                "controller not initialized",
            )))?;
        let lim = self.vars.force_limit;
        let end = t + h - tol;
        let mut next = grid.next;
        while grid.instant(next, ts) < end {
            if next == grid.next {
                // the measurements set at t, held over the step's instants
                run.y = self.vars.accel;
            }
            // [v; x⁺] = [[C, D], [A, B]] [x; y − ŷ]
            if !run.sample(lim) {
                return Err(StepError::Error(ModelError::Internal(
                    "controller buffers have inconsistent sizes",
                )));
            }
            next += 1;
        }
        if next == grid.next {
            // no instant in [t, t + h): the output holds (a step shorter than the period, or
            // a rounding residual)
            return Ok(status);
        }
        if run.x().iter().any(|v| !v.is_finite()) || run.v().iter().any(|v| !v.is_finite()) {
            return Err(StepError::Discard(ModelError::NotFinite {
                what: "the controller state",
            }));
        }
        for (f, v) in self.vars.force.iter_mut().zip(run.v()) {
            *f = if lim > 0.0 { v.clamp(-lim, lim) } else { *v };
        }
        self.grid = Some(Grid { next, ..grid });
        if self.check_force_range(log) {
            status = StepStatus::Warning;
        }
        Ok(status)
    }

    fn partial_derivative(&mut self, unknown: Binding, known: Binding) -> Result<f64, ModelError> {
        match (unknown, known) {
            (Binding::Force(_), Binding::Accel(_)) => Ok(0.0),
            _ => Err(ModelError::NoDerivative {
                reason: "directional derivatives are defined for outputs with respect to inputs",
            }),
        }
    }

    fn start_model_exchange(&mut self, t: f64, _log: &Log) -> Result<(), ModelError> {
        self.clock = Some(SampleClock::new(t, self.vars.sample_period));
        self.left_y = self.vars.accel;
        self.pending = self.vars.force;
        Ok(())
    }

    fn enter_event_mode(&mut self, _t: f64) -> Result<(), ModelError> {
        self.left_y = self.vars.accel;
        Ok(())
    }

    fn update_discrete_states(&mut self, t: f64, log: &Log) -> Result<EventUpdate, ModelError> {
        let clock = self
            .clock
            .as_mut()
            .ok_or(ModelError::Internal("the sample clock is not started"))?;
        if clock.take_due(t) {
            let run = self
                .run
                .as_mut()
                .ok_or(ModelError::Internal("controller not initialized"))?;
            self.vars.force = self.pending;
            run.y = self.left_y;
            let lim = self.vars.force_limit;
            if !run.sample(lim) {
                return Err(ModelError::Internal(
                    "controller buffers have inconsistent sizes",
                ));
            }
            if run.x().iter().any(|v| !v.is_finite()) || run.v().iter().any(|v| !v.is_finite()) {
                return Err(ModelError::NotFinite {
                    what: "the controller state",
                });
            }
            for (p, v) in self.pending.iter_mut().zip(run.v()) {
                *p = if lim > 0.0 { v.clamp(-lim, lim) } else { *v };
            }
            self.check_force_range(log);
        }
        Ok(EventUpdate {
            next_event_time: self.clock.map(|c| c.next_time()),
            states_changed: false,
        })
    }

    /// The variables (the generated block: inputs, outputs, parameters), then the running
    /// controller (its matrices, state, sampled inputs and anti-windup model state), the Model
    /// Exchange clock, the inputs at the last event, the pending force and the co-simulation
    /// sample grid.
    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), ModelError> {
        self.vars.save(&(), spec(), out)?;
        match &self.run {
            None => out.put_u8(0),
            Some(r) => {
                out.put_u8(1);
                let n = r.k.a.nrows() as u32;
                out.put_u32(n);
                for m in [&r.k.a, &r.k.b, &r.k.c, &r.k.d] {
                    out.put_f64s(m.as_slice());
                }
                out.put_f64s(r.x());
                out.put_f64s(&r.y);
                match &r.aw {
                    None => out.put_u8(0),
                    Some(m) => {
                        out.put_u8(1);
                        out.put_u32(m.n_states() as u32);
                        out.put_f64s(&m.state().collect::<Vec<f64>>());
                    }
                }
            }
        }
        SampleClock::write_optional(self.clock.as_ref(), out);
        out.put_f64s(&self.left_y);
        out.put_f64s(&self.pending);
        match self.grid {
            None => out.put_u8(0),
            Some(g) => {
                out.put_u8(1);
                out.put_f64(g.t0);
                out.put_u64(g.next);
            }
        }
        Ok(())
    }

    fn load_state(&mut self, r: &mut ByteReader<'_>) -> Result<(), ModelError> {
        let mut c = Controller::with_resources(self.res.clone());
        // the variables through the checks of their set functions
        c.vars.load(&mut (), spec(), r)?;
        let invalid = |reason: &str| ModelError::InvalidState {
            reason: format!("state: {reason}"),
        };
        match r.u8()? {
            0 => {}
            1 => {
                let n = r.u32()? as usize;
                if n > 10_000 {
                    return Err(invalid("controller order out of range"));
                }
                let mut read = |rows: usize, cols: usize| -> Result<DMatrix<f64>, ModelError> {
                    let mut m = DMatrix::zeros(rows, cols);
                    r.f64s_into(m.as_mut_slice())?;
                    Ok(m)
                };
                let k = Matrices {
                    a: read(n, n)?,
                    b: read(n, 4)?,
                    c: read(4, n)?,
                    d: read(4, 4)?,
                };
                // a state of this instance's own controller: its running coordinates and
                // anti-windup model are reused (they are computed from the matrices
                // deterministically)
                let own = self.run.as_ref().filter(|run| {
                    run.k == k
                        && self.vars.sample_period == c.vars.sample_period
                        && self.vars.loop_delay == c.vars.loop_delay
                });
                let f = c.vars.force;
                match own {
                    Some(run) => c.run = Some(run.clone()),
                    None => c.start(k),
                }
                c.vars.force = f;
                let own_model = own.and_then(|run| run.aw.clone());
                if let Some(run) = c.run.as_mut() {
                    r.f64s_into(run.x_mut())?;
                    r.f64s_into(&mut run.y)?;
                }
                let aw = match r.u8()? {
                    0 => None,
                    1 => {
                        let mut m = match own_model {
                            Some(m) => m,
                            None => c.plant_model()?,
                        };
                        if r.u32()? as usize != m.n_states() {
                            return Err(invalid("anti-windup model size differs"));
                        }
                        let mut s = vec![0.0; m.state_len()];
                        r.f64s_into(&mut s)?;
                        if !m.set_state(&s) {
                            return Err(invalid("anti-windup model state"));
                        }
                        Some(m)
                    }
                    _ => return Err(invalid("invalid anti-windup marker")),
                };
                if let Some(run) = c.run.as_mut() {
                    run.aw = aw;
                }
            }
            _ => return Err(invalid("invalid controller marker")),
        }
        c.clock = SampleClock::read_optional(r)?;
        r.f64s_into(&mut c.left_y)?;
        r.f64s_into(&mut c.pending)?;
        c.grid = match r.u8()? {
            0 => None,
            1 => {
                let g = Grid {
                    t0: r.f64()?,
                    next: r.u64()?,
                };
                if !g.t0.is_finite() {
                    return Err(invalid("invalid sample grid start"));
                }
                Some(g)
            }
            _ => return Err(invalid("invalid sample grid marker")),
        };
        *self = c;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    /// A 3-state controller with an unstable pole at 1.5 (or stable, scaled to 0.5).
    fn matrices(unstable: bool) -> Matrices {
        let p = if unstable { 1.5 } else { 0.5 };
        Matrices {
            a: DMatrix::from_row_slice(3, 3, &[p, 0.1, 0.0, 0.0, 0.8, 0.2, 0.0, -0.2, 0.8]),
            b: DMatrix::from_fn(3, 4, |i, j| ((i + 2 * j) % 3) as f64 - 1.0),
            c: DMatrix::from_fn(4, 3, |i, j| 100.0 * (((i * 3 + j) % 5) as f64 - 2.0) + 50.0),
            d: DMatrix::from_fn(4, 4, |i, j| if i == j { 10.0 } else { 0.0 }),
        }
    }

    fn run(k: &Matrices, lim: f64, aw: bool, steps: usize) -> Vec<[f64; 4]> {
        let mut r = Running::new(k.clone(), schur_coordinates(k));
        if aw {
            r.aw = Some(ModelRecovery::new(&PlantParams::default(), 1e-3).unwrap());
        }
        let mut out = vec![];
        for s in 0..steps {
            for (i, y) in r.y.iter_mut().enumerate() {
                *y = ((s * 7 + i * 3) as f64 * 0.37).sin();
            }
            assert!(r.sample(lim));
            out.push(std::array::from_fn(|i| r.v()[i].clamp(-lim, lim)));
        }
        out
    }

    /// The loop of the plant (exact ZOH, a road of four sines) and a controller under a Jacobi
    /// exchange (the command of sample k applied from t_{k+1}): the unlimited commands v_k.
    fn plant_loop(k: &Matrices, lim: f64, aw: bool, steps: usize) -> Vec<[f64; 4]> {
        let p = PlantParams::default();
        let lin = p.build().unwrap();
        let zoh = vehicle_model::ZohDiscretization::new(&lin.a, &lin.b, 1e-3).unwrap();
        let rows: Vec<usize> = (1..=4)
            .map(|i| lin.output_index(&format!("a{i}")).unwrap())
            .collect();
        let mut r = Running::new(k.clone(), schur_coordinates(k));
        if aw {
            r.aw = Some(ModelRecovery::new(&p, 1e-3).unwrap());
        }
        let n = lin.a.nrows();
        let (mut x, mut s) = (DVector::zeros(n), DVector::zeros(n));
        let mut u = DVector::zeros(8);
        let mut f = [0.0; 4];
        let mut vs = vec![];
        for step in 0..steps {
            for i in 0..4 {
                u[i] = 0.01 * ((step as f64) * 0.013 * (i + 1) as f64).sin();
                u[4 + i] = f[i];
            }
            zoh.step(&mut x, &u, &mut s).unwrap();
            assert!(r.sample(lim));
            let v: [f64; 4] = std::array::from_fn(|i| r.v()[i]);
            f = v.map(|x| if lim > 0.0 { x.clamp(-lim, lim) } else { x });
            vs.push(v);
            let y = &lin.c * &x + &lin.d * &u;
            for (yi, &j) in r.y.iter_mut().zip(&rows) {
                *yi = y[j];
            }
        }
        vs
    }

    /// A folder of its own under the system's temporary directory.
    fn temp_dir(tag: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("fmu-controller-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn resource_errors_name_the_file_and_the_field() {
        let d = temp_dir("resources");
        let err = |text: &str| {
            std::fs::write(d.join("controllers.json"), text).unwrap();
            match Resources::load(&d) {
                Err(ModelError::Resource { path, reason }) => {
                    assert_eq!(path, d.join("controllers.json"));
                    reason
                }
                other => panic!("{other:?}"),
            }
        };
        assert!(err("{").starts_with("corrupt controller resource"));
        assert!(err("{}").contains("hinf-suspension-controllers/1"));
        let (c4, d4) = (
            "[[1],[1],[1],[1]]",
            "[[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,0]]",
        );
        let k = |b: &str, c: &str, dm: &str| {
            format!(
                r#"{{"format": "{RESOURCE_FORMAT}", "sample_period": 0.001, "weights": {},
                   "designs": {{"Passenger": {{"kw1": 1, "gamma": 2,
                   "controller": {{"A": [[0.5]], "B": {b}, "C": {c}, "D": {dm}}}}}}}}}"#,
                serde_json::to_string(&Weights::default()).unwrap()
            )
        };
        let r = err(&k("[[1, 2, 3, \"x\"]]", c4, d4));
        assert_eq!(
            r,
            "corrupt controller resource: invalid type: string \"x\", expected f64 at line 3 \
             column 67"
        );
        assert_eq!(
            err(&k("[[1, 2, 3]]", c4, d4)),
            "Passenger.controller: io: B must be 1x4, row 0 has 3 entries"
        );
        assert_eq!(
            err(&k(
                "[[1, 2, 3, 4]]",
                "[[1],[1],[1]]",
                "[[0,0,0,0],[0,0,0,0],[0,0,0,0]]"
            )),
            "Passenger.controller has 4 inputs and 3 outputs, expected 4 and 4"
        );
        // the Passenger entry is valid: the missing next design is reported
        assert!(err(&k("[[1, 2, 3, 4]]", c4, d4)).starts_with("SeatPosition.controller"));
        std::fs::remove_dir_all(&d).unwrap();
        match Resources::load(&d) {
            Err(ModelError::Resource { reason, .. }) => {
                assert!(reason.starts_with("cannot read the controller resource"))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn parameter_errors_name_the_parameter() {
        let res = Resources {
            sample_period: 1e-3,
            weights: Weights::default(),
            designs: vec![],
        };
        let mut c = Controller::with_resources(Arc::new(res));
        let e = c.set_real(Binding::SamplePeriod, 0.0).unwrap_err();
        assert_eq!(e.to_string(), "sample_period must be > 0, got 0");
        assert!(matches!(&e, ModelError::InvalidValue { name, .. } if name == "sample_period"));
        let e = c.set_real(Binding::ForceLimit, -1.0).unwrap_err();
        assert_eq!(e.to_string(), "force_limit must be >= 0 (0 = off), got -1");
        c.set_integer(Binding::Design, 7).unwrap();
        assert!(matches!(
            c.exit_initialization(&Log::silent()),
            Err(ModelError::InvalidValue { name, value, .. }) if name == "design" && value == 7.0
        ));
    }

    #[test]
    fn checked_delays_are_the_neighbours() {
        assert_eq!(checked_delays(0), vec![0, 1]);
        assert_eq!(checked_delays(DESIGN_DELAY), vec![0, 1, 2]);
        assert_eq!(checked_delays(5), vec![4, 5, 6]);
    }

    /// A controller written in Schur coordinates runs as it is, one refused in its own
    /// coordinates, one without a word on them gets its Schur form tried when it first runs;
    /// a wrong word is an error.
    #[test]
    fn the_resource_file_says_which_coordinates_its_controllers_are_in() {
        let d = temp_dir("coordinates");
        let k = matrices(false);
        let mut dense = k.clone();
        dense.a[(2, 0)] = 0.3;
        let load = |k: &Matrices, coordinates: Option<&str>| {
            let mut designs = serde_json::Map::new();
            for x in Design::ALL {
                let mut e = serde_json::json!({"kw1": 1, "gamma": 2,
                    "controller": hinf::io::ss_to_json(&k.to_state_space().unwrap())});
                if let Some(c) = coordinates {
                    e["coordinates"] = c.into();
                }
                designs.insert(x.fmu_name().into(), e);
            }
            let v = serde_json::json!({"format": RESOURCE_FORMAT, "sample_period": 1e-3,
                "weights": Weights::default(), "designs": designs});
            std::fs::write(d.join("controllers.json"), v.to_string()).unwrap();
            Resources::load(&d)
        };
        let known =
            |r: Result<Resources, ModelError>| r.unwrap().designs[0].1.known_coordinates().cloned();
        assert_eq!(known(load(&k, Some(SCHUR))), Some(Some(k.clone())));
        assert_eq!(known(load(&dense, Some(AS_SYNTHESIZED))), Some(None));
        assert_eq!(known(load(&dense, None)), None);
        let reason = |r: Result<Resources, ModelError>| match r {
            Err(ModelError::Resource { reason, .. }) => reason,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            reason(load(&dense, Some(SCHUR))),
            "Passenger.controller is not quasi-upper-triangular, but its coordinates are 'schur'"
        );
        assert_eq!(
            reason(load(&k, Some("modal"))),
            "Passenger.coordinates is 'modal', expected 'schur' or 'as_synthesized'"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// The running coordinates of a shipped controller are computed once per resources, by the
    /// first initialization, and the instance runs in them.
    #[test]
    fn shipped_coordinates_are_computed_once_per_resources() {
        let res = Arc::new(Resources {
            sample_period: 1e-3,
            weights: Weights::default(),
            designs: vec![(
                Design::Passenger,
                Shipped::new(1.0, 1.0, None, matrices(false)),
            )],
        });
        assert!(res.designs[0].1.coordinates.get().is_none());
        for _ in 0..2 {
            let mut c = Controller::with_resources(res.clone());
            c.exit_initialization(&Log::silent()).unwrap();
            assert!(c.run.is_some());
        }
        let cached = res.designs[0].1.coordinates.get().unwrap();
        assert_eq!(cached, &schur_coordinates(&matrices(false)));
        assert!(
            cached.is_some(),
            "a 3-state controller has Schur coordinates"
        );
    }

    /// The grid's own check (the layer refuses such steps before they reach the model): a step
    /// may start anywhere after the last instant processed and not after the next one.
    #[test]
    fn the_grid_refuses_a_step_that_skips_or_repeats_an_instant() {
        let ts = 1e-3;
        let tol = INSTANT_TOLERANCE * ts;
        // instants 0, 1 and 2 ms processed
        let g = Grid { t0: 0.0, next: 3 };
        for t in [2.5e-3, 3e-3 - 1e-13, 3e-3, 3e-3 + 1e-9] {
            assert!(g.check_follows(t, ts, tol).is_ok(), "{t}");
        }
        for t in [4e-3, 3.5e-3, 2e-3, 1.5e-3, 0.0] {
            let e = g.check_follows(t, ts, tol).unwrap_err().to_string();
            assert!(e.contains("does not follow"), "{t}: {e}");
        }
        assert!(Grid { t0: 0.5, next: 0 }
            .check_follows(0.5, ts, tol)
            .is_ok());
        assert!(Grid { t0: 0.5, next: 0 }
            .check_follows(0.502, ts, tol)
            .is_err());
    }

    #[test]
    fn anti_windup_is_inactive_without_saturation() {
        let k = matrices(true);
        // a limit never reached: the correction is exactly zero (bit-identical outputs)
        let free = run(&k, 1e300, false, 200);
        assert_eq!(run(&k, 1e300, true, 200), free);
    }

    /// What model recovery is: with the plant model equal to the plant, the saturated loop's
    /// unlimited commands are those of the unconstrained loop (the controller reads the
    /// measurement the unlimited command would have produced), while plain clipping changes
    /// them.
    #[test]
    fn model_recovery_keeps_the_unconstrained_commands() {
        let mut k = matrices(false);
        k.c /= 100.0;
        let free = plant_loop(&k, 0.0, false, 3000);
        let peak = free.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        let lim = 0.3 * peak;
        let aw = plant_loop(&k, lim, true, 3000);
        let clip = plant_loop(&k, lim, false, 3000);
        let dev = |a: &[[f64; 4]]| {
            a.iter()
                .flatten()
                .zip(free.iter().flatten())
                .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
                / peak
        };
        assert!(dev(&aw) < 1e-9, "model recovery: {}", dev(&aw));
        assert!(dev(&clip) > 1e-2, "plain clipping: {}", dev(&clip));
    }

    fn saved(c: &Controller) -> Vec<u8> {
        let mut out = Vec::new();
        c.save_state(&mut out).unwrap();
        out
    }

    /// The offset of a variable's value in the controller's FMU state (the block of
    /// `Variables::save`: f64, i32 or one byte per variable in value-reference order).
    fn offset(name: &str) -> usize {
        spec()
            .variables
            .iter()
            .take_while(|v| v.name != name)
            .map(|v| match v.kind.base_type() {
                fmi_cs::spec::BaseType::Real => 8,
                fmi_cs::spec::BaseType::Integer => 4,
                _ => 1,
            })
            .sum()
    }

    fn loaded(res: &Arc<Resources>, bytes: &[u8]) -> Result<(Controller, usize), ModelError> {
        let mut c = Controller::with_resources(res.clone());
        let mut r = ByteReader::new(bytes);
        c.load_state(&mut r)?;
        Ok((c, r.remaining()))
    }

    /// A saturated controller with anti-windup (open-loop unstable), stepped 30 samples.
    fn running() -> (Arc<Resources>, Controller) {
        let res = Arc::new(Resources {
            sample_period: 1e-3,
            weights: Weights::default(),
            designs: vec![(
                Design::Passenger,
                Shipped::new(1.0, 1.0, None, matrices(true)),
            )],
        });
        let log = Log::silent();
        let mut c = Controller::with_resources(res.clone());
        c.set_real(Binding::ForceLimit, 50.0).unwrap();
        c.exit_initialization(&log).unwrap();
        assert!(c.run.as_ref().is_some_and(|r| r.aw.is_some()));
        for k in 0..30 {
            c.set_real(Binding::Accel(k % 4), (k as f64 * 0.7).sin())
                .unwrap();
            c.do_step(k as f64 * 1e-3, 1e-3, &log).unwrap();
        }
        (res, c)
    }

    #[test]
    fn fmu_state_round_trip_gives_the_same_bytes_and_steps() {
        let log = Log::silent();
        let (res, mut c) = running();
        let fresh = Controller::with_resources(res.clone());
        let before = saved(&fresh);
        assert_eq!(saved(&loaded(&res, &before).unwrap().0), before);
        let bytes = saved(&c);
        let (mut d, left) = loaded(&res, &bytes).unwrap();
        assert_eq!(left, 0);
        assert_eq!(saved(&d), bytes, "save, load, save");
        for k in 30..60 {
            for x in [&mut c, &mut d] {
                x.set_real(Binding::Accel(1), (k as f64 * 0.3).cos())
                    .unwrap();
                x.do_step(k as f64 * 1e-3, 1e-3, &log).unwrap();
            }
            assert_eq!(c.vars.force, d.vars.force);
        }
        assert!(c.vars.force.iter().any(|f| f.abs() == 50.0), "saturated");
        assert_eq!(saved(&c), saved(&d));
    }

    #[test]
    fn a_state_a_set_function_would_refuse_is_refused_with_its_message() {
        let (res, c) = running();
        let bytes = saved(&c);
        let refused = |name: &str, value: &[u8]| {
            let mut b = bytes.clone();
            let at = offset(name);
            b[at..at + value.len()].copy_from_slice(value);
            match loaded(&res, &b) {
                Err(e @ ModelError::InvalidState { .. }) => e.to_string(),
                other => panic!("{name}: {:?}", other.map(|_| ())),
            }
        };
        assert_eq!(
            &bytes[offset("force_limit")..offset("force_limit") + 8],
            &50.0f64.to_le_bytes()
        );
        assert_eq!(
            refused("design", &9i32.to_le_bytes()),
            "FMU state: value 9 for enumeration 'design' is not in 1..=4"
        );
        assert_eq!(
            refused("sample_period", &0.0f64.to_le_bytes()),
            "FMU state: 'sample_period': sample_period must be > 0, got 0"
        );
        assert_eq!(
            refused("force_limit", &(-1.0f64).to_le_bytes()),
            "FMU state: 'force_limit': force_limit must be >= 0 (0 = off), got -1"
        );
        assert_eq!(
            refused("a3", &f64::NAN.to_le_bytes()),
            "FMU state: value NaN for 'a3' is not finite"
        );
        assert_eq!(
            refused("anti_windup", &[2]),
            "FMU state: value 2 for 'anti_windup' is not a boolean (0 or 1)"
        );
        assert_eq!(
            refused("loop_delay", &99i32.to_le_bytes()),
            format!(
                "FMU state: 'loop_delay': loop_delay must be a number of samples from 0 to \
                 {}, got 99",
                suspension_designs::MAX_DELAY
            )
        );
        for n in [0, offset("design"), bytes.len() / 2, bytes.len() - 1] {
            assert!(
                matches!(
                    loaded(&res, &bytes[..n]),
                    Err(ModelError::InvalidState { .. })
                ),
                "{n} bytes"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(loaded(&res, &longer).map(|l| l.1).ok(), Some(1));
    }
}
