//! The `VehiclePassenger` model behind the FMI layer: parameters, inputs, state, the
//! integration over a communication step (co-simulation) and the derivatives and sampling
//! events of Model Exchange. Plain Rust; the FMI layer does all checking of calls, states and
//! value references.
//!
//! Model Exchange: the state vector is that of the plant with every seat occupied
//! ([`crate::variables::N_STATES`]); the states of an unoccupied seat are 0 with derivative 0.
//! `sensor.a*` are sampled at time events every `sensor_sample_period` (the value a* had at
//! `fmi2EnterEventMode`, i.e. with the force held, as co-simulation samples at the end of a
//! step), and the stroke and lift-off flags are evaluated at the same events.

use crate::variables::{
    internal_state, param_mut, spec, state_names, Binding, ParamRow, Variables, METHOD_RK4,
    N_STATES, STROKE_LIMIT_NAMES, WHEEL_NAMES,
};
use fmi_cs::declare::{ServedRows, Variables as _};
use fmi_cs::{
    ByteReader, ByteWrite, Described, EventUpdate, FmuModel, InstanceContext, Log, ModelError,
    SampleClock, StepError, StepStatus,
};
use nalgebra::{DMatrix, DVector};
use vehicle_model::{LinearPlant, PlantParams, Rk4, ZohDiscretization, INPUT_F, N_INPUTS};

/// Most rk4 sub-steps one communication step may take (a bound on the time of a doStep).
const MAX_RK4_SUBSTEPS: f64 = 1e7;

/// How many step sizes' exact discretizations are kept (variable step sizes reuse them).
const ZOH_CACHE: usize = 4;

/// A vehicle-model error as the model's error: a rejected parameter keeps its name, value and
/// requirement; anything else is a numerical failure.
fn model_error(e: vehicle_model::ModelError) -> ModelError {
    match e {
        vehicle_model::ModelError::InvalidParameter {
            name,
            value,
            requirement,
        } => ModelError::InvalidParameter {
            name,
            value,
            reason: requirement.to_string(),
        },
        e => ModelError::Numerical {
            reason: e.to_string(),
        },
    }
}

const NOT_BUILT: ModelError = ModelError::Internal("plant not built");
/// A parameter binding out of range (the table's bindings are checked by its unit test).
const BAD_PARAM: ModelError = ModelError::Internal("parameter binding out of range");

/// Where a suspension stroke `zs` [m] (body minus wheel, from the static position) stands
/// against the stops: -1 beyond the compression limit (`zs < -compression`), +1 beyond the
/// extension limit (`zs > extension`), 0 within. A limit of 0 disables its side.
pub fn stroke_state(zs: f64, compression: f64, extension: f64) -> i32 {
    if compression > 0.0 && zs < -compression {
        -1
    } else if extension > 0.0 && zs > extension {
        1
    } else {
        0
    }
}

/// Whether a tyre has lifted off: its total compression `static_deflection + zt` is negative
/// (`zt` = road minus wheel, from the static position; MODEL.md, *Limits of the linear model*).
pub fn lifted_off(zt: f64, static_deflection: f64) -> bool {
    static_deflection + zt < 0.0
}

/// One output row `y_j = C_j x + D_j u` as its non-zero entries: the strokes and tyre
/// deformations checked after every step have 2-5 of them (MODEL.md, eq (5)), so the check
/// costs a few multiplications instead of a dense row.
#[derive(Debug, Clone)]
struct SparseRow {
    x: Vec<(usize, f64)>,
    u: Vec<(usize, f64)>,
}

impl SparseRow {
    fn new(lin: &LinearPlant, j: usize) -> Self {
        let nz = |m: &DMatrix<f64>| -> Vec<(usize, f64)> {
            m.row(j)
                .iter()
                .enumerate()
                .filter(|(_, c)| **c != 0.0)
                .map(|(i, c)| (i, *c))
                .collect()
        };
        SparseRow {
            x: nz(&lin.c),
            u: nz(&lin.d),
        }
    }

    /// `C_j x + D_j u` over the non-zero entries (no allocation).
    fn eval(&self, x: &DVector<f64>, u: &DVector<f64>) -> f64 {
        let dot = |e: &[(usize, f64)], v: &DVector<f64>| -> f64 {
            e.iter()
                .map(|&(i, c)| c * v.get(i).copied().unwrap_or(0.0))
                .sum()
        };
        dot(&self.x, x) + dot(&self.u, u)
    }
}

/// Simulation data built from the parameters at `fmi2ExitInitializationMode`.
#[derive(Debug, Clone)]
struct Sim {
    lin: LinearPlant,
    /// Cᵀ and Dᵀ, so that one output is a contiguous dot product.
    ct: DMatrix<f64>,
    dt: DMatrix<f64>,
    /// Output rows of the four wheel-position body accelerations a1..a4.
    a_rows: [usize; 4],
    /// Exact discretizations with the fused sensor rows (`ZohDiscretization::with_outputs`).
    zoh: Vec<ZohDiscretization>,
    rk4: Option<Rk4>,
    /// Work buffer of the fused exact step (sized when a discretization is built).
    work: Vec<f64>,
    /// Rows of C and D of the sensors a1..a4.
    c_a: DMatrix<f64>,
    d_a: DMatrix<f64>,
    /// The strokes zs1..zs4 and the tyre deformations zt1..zt4 as sparse output rows.
    zs: [SparseRow; 4],
    zt: [SparseRow; 4],
    /// Model Exchange: the plant's state index of each full-occupancy state.
    full_to_internal: Vec<Option<usize>>,
    /// Model Exchange: work buffer of the derivatives A x + B u.
    dx: DVector<f64>,
}

/// One instance of the plant.
#[derive(Debug, Clone)]
pub struct Plant {
    params: PlantParams,
    /// The values the importer sees that are not the vehicle model's: the inputs, the
    /// sampled sensors, the flags per wheel (evaluated at the end of every step), the
    /// integration and range-of-validity parameters.
    vars: Variables,
    /// The inputs as the model uses them, u = [zr1..zr4, F1..F4]: written with
    /// `vars.zr` and `vars.force` (set_real and load_state are their only writers).
    u: DVector<f64>,
    x: DVector<f64>,
    /// Built lazily for outputs read in initialization mode, and at its exit.
    sim: Option<Sim>,
    initialized: bool,
    /// Start values of the full-occupancy states (`state.*`), applied when the plant is built.
    x_start: Vec<f64>,
    /// Model Exchange: the sampling clock (set when Event Mode is first entered, if
    /// `sensor_sample_period` > 0).
    clock: Option<SampleClock>,
    /// Model Exchange: a1..a4 at the last `fmi2EnterEventMode` (the left limit).
    left_sensors: [f64; 4],
}

impl Plant {
    /// A plant with the paper's parameters, zero inputs and the equilibrium state.
    pub fn new() -> Self {
        Plant {
            params: PlantParams::default(),
            vars: Variables::start(),
            u: DVector::zeros(N_INPUTS),
            x: DVector::zeros(0),
            sim: None,
            initialized: false,
            x_start: vec![0.0; N_STATES],
            clock: None,
            left_sensors: [0.0; 4],
        }
    }

    /// Builds the linear plant from the current parameters (validating them).
    fn build(&mut self) -> Result<&mut Sim, ModelError> {
        if self.sim.is_none() {
            self.params.validate().map_err(model_error)?;
            let lin = self.params.build().map_err(model_error)?;
            let rows = |prefix: &str| -> Result<[usize; 4], ModelError> {
                let mut r = [0; 4];
                for (i, r) in r.iter_mut().enumerate() {
                    *r = lin
                        .output_index(&format!("{prefix}{}", i + 1))
                        .map_err(model_error)?;
                }
                Ok(r)
            };
            let (a_rows, zs_rows, zt_rows) = (rows("a")?, rows("zs")?, rows("zt")?);
            let n = lin.a.nrows();
            // a new build happens only before initialization: the state starts at state.*
            let full_to_internal: Vec<Option<usize>> =
                (0..N_STATES).map(|k| internal_state(&lin, k)).collect();
            self.x = DVector::zeros(n);
            for (k, j) in full_to_internal.iter().enumerate() {
                if let (Some(j), Some(v)) = (j, self.x_start.get(k)) {
                    if *j < n {
                        self.x[*j] = *v;
                    }
                }
            }
            let c_a = DMatrix::from_fn(4, n, |i, j| lin.c[(a_rows[i], j)]);
            let d_a = DMatrix::from_fn(4, lin.d.ncols(), |i, j| lin.d[(a_rows[i], j)]);
            let zs = zs_rows.map(|j| SparseRow::new(&lin, j));
            let zt = zt_rows.map(|j| SparseRow::new(&lin, j));
            // the calculated parameters wheelN.static_tyre_deflection, read by the limit checks
            self.vars.static_tyre_deflection = self.params.vehicle.static_tyre_deflections();
            self.sim = Some(Sim {
                ct: lin.c.transpose(),
                dt: lin.d.transpose(),
                lin,
                a_rows,
                zoh: Vec::new(),
                rk4: None,
                work: Vec::new(),
                c_a,
                d_a,
                zs,
                zt,
                full_to_internal,
                dx: DVector::zeros(n),
            });
        }
        self.sim.as_mut().ok_or(NOT_BUILT)
    }

    /// `u` from the inputs `vars.zr` and `vars.force`: u = [zr1..zr4, F1..F4].
    fn sync_inputs(&mut self) {
        let inputs = self.vars.zr.iter().chain(self.vars.force.iter());
        for (u, v) in self.u.iter_mut().zip(inputs) {
            *u = *v;
        }
    }

    fn invalidate(&mut self) -> Result<(), ModelError> {
        if self.initialized {
            return Err(ModelError::ChangeAfterInitialization);
        }
        self.sim = None;
        Ok(())
    }

    /// Output `j` from the current state and the inputs last set: y_j = C_j x + D_j u.
    fn output(&mut self, j: usize) -> Result<f64, ModelError> {
        let (x, u) = (&self.x, &self.u);
        let sim = self.sim.as_ref().ok_or(NOT_BUILT)?;
        // contiguous columns of Cᵀ and Dᵀ: no allocation, no strided access
        Ok(sim.ct.column(j).dot(x) + sim.dt.column(j).dot(u))
    }

    fn update_sensors(&mut self) -> Result<(), ModelError> {
        self.vars.sensor = self.body_accelerations()?;
        Ok(())
    }

    /// Evaluates the stroke and lift-off flags at the end of the step to `t_end` (state after
    /// the step, inputs held over it) and logs one warning (category `logStatusWarning`) for
    /// every flag that leaves 0: once per excursion, per wheel and per limit. Returns
    /// `StepStatus::Warning` if any was logged. Allocates only to format such a warning.
    fn check_limits(&mut self, t_end: f64, log: &Log) -> Result<StepStatus, ModelError> {
        let sim = self.sim.as_ref().ok_or(NOT_BUILT)?;
        let delta = self.vars.static_tyre_deflection;
        let [compression, extension] = self.vars.stroke_limit;
        let mut status = StepStatus::Ok;
        for i in 0..4 {
            let zs = sim.zs[i].eval(&self.x, &self.u);
            let zt = sim.zt[i].eval(&self.x, &self.u);
            let stroke = stroke_state(zs, compression, extension);
            let liftoff = lifted_off(zt, delta[i]);
            let n = i + 1;
            if stroke != 0 && stroke != self.vars.stroke_stop[i] {
                status = StepStatus::Warning;
                let (stop, limit, name) = if stroke < 0 {
                    ("compression (bump)", -compression, STROKE_LIMIT_NAMES[0])
                } else {
                    ("extension (rebound)", extension, STROKE_LIMIT_NAMES[1])
                };
                log.warning(&format!(
                    "wheel {n} ({}) beyond its {stop} stop at t = {t_end:.6} s: stroke zs{n} = {zs:.6} m, limit {limit} m ({name}); the linear model goes on without the stop, its results are outside its range of validity while wheel{n}.stroke_stop = {stroke}",
                    WHEEL_NAMES[i]
                ));
            }
            if liftoff && !self.vars.liftoff[i] {
                status = StepStatus::Warning;
                log.warning(&format!(
                    "wheel {n} ({}) tyre lifted off at t = {t_end:.6} s: tyre deformation zt{n} = {zt:.6} m is below -wheel{n}.static_tyre_deflection = -{:.6} m; the linear model goes on with a tyre that pulls the wheel down, its results are outside its range of validity while wheel{n}.liftoff = true",
                    WHEEL_NAMES[i], delta[i]
                ));
            }
            self.vars.stroke_stop[i] = stroke;
            self.vars.liftoff[i] = liftoff;
        }
        Ok(status)
    }

    /// The state index in the built plant of full-occupancy state `k` (`None`: the state of an
    /// unoccupied seat, or the plant is not built).
    fn internal(&self, k: usize) -> Option<usize> {
        self.sim
            .as_ref()
            .and_then(|s| s.full_to_internal.get(k).copied().flatten())
    }

    /// a1..a4 from the current state and inputs.
    fn body_accelerations(&mut self) -> Result<[f64; 4], ModelError> {
        let rows = self.sim.as_ref().ok_or(NOT_BUILT)?.a_rows;
        let mut a = [0.0; 4];
        for (ai, r) in a.iter_mut().zip(rows) {
            *ai = self.output(r)?;
        }
        Ok(a)
    }

    /// The linear plant the FMU simulates (after initialization).
    pub fn linear_plant(&self) -> Option<&LinearPlant> {
        self.sim.as_ref().map(|s| &s.lin)
    }
}

impl Default for Plant {
    fn default() -> Self {
        Self::new()
    }
}

impl FmuModel for Plant {
    type Binding = Binding;
    /// 4: the variables as the block `Variables::save` writes (3: with the state start values
    /// and the Model Exchange sampling; 2: the stroke limits and the per-wheel flags).
    const STATE_VERSION: u32 = 4;

    fn spec() -> &'static Described<Binding> {
        spec()
    }

    fn instantiate(_ctx: &InstanceContext, _log: &Log) -> Result<Self, ModelError> {
        Ok(Plant::new())
    }

    fn get_real(&mut self, b: Binding) -> Result<f64, ModelError> {
        match b {
            Binding::Output(j) => {
                self.build()?;
                self.output(j)
            }
            Binding::Param(ParamRow::Real(p)) => {
                param_mut(&mut self.params, p).map(|x| *x).ok_or(BAD_PARAM)
            }
            Binding::StaticTyreDeflection(_) => {
                self.build()?;
                self.vars.get_real(b)
            }
            Binding::State(k) => {
                self.build()?;
                Ok(self.internal(k).map_or(0.0, |j| self.x[j]))
            }
            Binding::Derivative(k) => {
                self.build()?;
                let Some(i) = self.internal(k) else {
                    return Ok(0.0);
                };
                let lin = &self.sim.as_ref().ok_or(NOT_BUILT)?.lin;
                let ax: f64 = (0..lin.a.ncols()).map(|j| lin.a[(i, j)] * self.x[j]).sum();
                let bu: f64 = (0..lin.b.ncols()).map(|j| lin.b[(i, j)] * self.u[j]).sum();
                Ok(ax + bu)
            }
            _ => self.vars.get_real(b),
        }
    }

    fn set_real(&mut self, b: Binding, v: f64) -> Result<(), ModelError> {
        match b {
            Binding::Zr(i) | Binding::Force(i) => {
                self.vars.set_real(b, v)?;
                let k = if matches!(b, Binding::Zr(_)) {
                    i
                } else {
                    INPUT_F[0] + i
                };
                *self.u.get_mut(k).ok_or(fmi_cs::declare::OUT_OF_RANGE)? = v;
                Ok(())
            }
            Binding::Param(ParamRow::Real(p)) => {
                self.invalidate()?;
                *param_mut(&mut self.params, p).ok_or(BAD_PARAM)? = v;
                Ok(())
            }
            // tunable: no effect on the dynamics, checked from the next step on
            Binding::StrokeLimit(_) => self.vars.set_real(b, v),
            Binding::Rk4Step | Binding::SensorSamplePeriod => {
                self.invalidate()?;
                self.vars.set_real(b, v)
            }
            Binding::State(k) => {
                // a start value (the layer allows it before the end of initialization)
                if self.initialized {
                    return Err(ModelError::ChangeAfterInitialization);
                }
                let slot = self
                    .x_start
                    .get_mut(k)
                    .ok_or(ModelError::Internal("state index out of range"))?;
                *slot = v;
                if let Some(j) = self.internal(k) {
                    self.x[j] = v;
                }
                Ok(())
            }
            _ => Err(ModelError::NotSettable),
        }
    }

    fn get_integer(&mut self, b: Binding) -> Result<i32, ModelError> {
        self.vars.get_integer(b)
    }

    fn set_integer(&mut self, b: Binding, v: i32) -> Result<(), ModelError> {
        if b == Binding::Method {
            self.invalidate()?;
        }
        self.vars.set_integer(b, v)
    }

    fn get_boolean(&mut self, b: Binding) -> Result<bool, ModelError> {
        match b {
            Binding::Param(ParamRow::Occupied(k)) => self
                .params
                .seats
                .get(k)
                .map(|s| s.occupied)
                .ok_or(BAD_PARAM),
            _ => self.vars.get_boolean(b),
        }
    }

    fn set_boolean(&mut self, b: Binding, v: bool) -> Result<(), ModelError> {
        match b {
            Binding::Param(ParamRow::Occupied(k)) => {
                self.invalidate()?;
                self.params.seats.get_mut(k).ok_or(BAD_PARAM)?.occupied = v;
                Ok(())
            }
            _ => self.vars.set_boolean(b, v),
        }
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        let rk4_step = self.vars.rk4_step;
        let method = self.vars.method;
        self.build()?;
        // a start value given to a state that does not exist would be lost silently
        for (k, v) in self.x_start.iter().enumerate() {
            if *v != 0.0 && self.internal(k).is_none() {
                let name = state_names().get(k).map_or("?", |n| n.as_str());
                let seat =
                    (k - vehicle_model::N_VEHICLE_STATES) / vehicle_model::N_PASSENGER_STATES + 1;
                return Err(ModelError::InvalidParameter {
                    name: format!("state.{name}"),
                    value: *v,
                    reason: format!(
                        "seat {seat} is unoccupied, so its passenger has no states (set seat{seat}.occupied = true, or leave the start value 0)"
                    ),
                });
            }
        }
        let sim = self.sim.as_mut().ok_or(NOT_BUILT)?;
        if method == METHOD_RK4 {
            sim.rk4 = Some(Rk4::new(&sim.lin.a, &sim.lin.b, rk4_step).map_err(model_error)?);
        }
        let n = sim.lin.a.nrows();
        let np = self.params.n_passengers();
        self.update_sensors()?;
        self.initialized = true;
        log.info(&format!(
            "VehiclePassenger initialized: {n} states ({np} passengers), method {}",
            if method == METHOD_RK4 { "rk4" } else { "exact" }
        ));
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<StepStatus, StepError> {
        let method = self.vars.method;
        let sim = self.sim.as_mut().ok_or(StepError::Error(NOT_BUILT))?;
        if method == METHOD_RK4 {
            if h / self.vars.rk4_step > MAX_RK4_SUBSTEPS {
                return Err(StepError::Error(ModelError::InvalidStepSize {
                    h,
                    reason: format!(
                        "needs more than {MAX_RK4_SUBSTEPS:e} rk4 sub-steps of rk4_step = {} s",
                        self.vars.rk4_step
                    ),
                }));
            }
            let rk4 = sim
                .rk4
                .as_mut()
                .ok_or(StepError::Error(ModelError::Internal("rk4 not prepared")))?;
            rk4.step(&mut self.x, &self.u, h)
                .map_err(|e| StepError::Error(model_error(e)))?;
            if self.x.iter().any(|v| !v.is_finite()) {
                return Err(StepError::Discard(ModelError::NotFinite {
                    what: "the state",
                }));
            }
            self.update_sensors().map_err(StepError::Error)?;
        } else {
            let pos = match sim.zoh.iter().position(|z| z.h() == h) {
                Some(p) => p,
                None => {
                    let z = ZohDiscretization::with_outputs(
                        &sim.lin.a, &sim.lin.b, &sim.c_a, &sim.d_a, h,
                    )
                    .map_err(|e| StepError::Error(model_error(e)))?;
                    if sim.zoh.len() == ZOH_CACHE {
                        sim.zoh.remove(0);
                    }
                    sim.work.resize(z.work_len(), 0.0);
                    sim.zoh.push(z);
                    sim.zoh.len() - 1
                }
            };
            // x ← Φx + Γu and the sensors at the new state in one product (no allocation);
            // on failure the state is unchanged
            let mut sensors = [0.0; 4];
            sim.zoh[pos]
                .step_with_outputs(
                    self.x.as_mut_slice(),
                    self.u.as_slice(),
                    &mut sensors,
                    &mut sim.work,
                )
                .map_err(|e| StepError::Error(model_error(e)))?;
            if self.x.iter().any(|v| !v.is_finite()) {
                return Err(StepError::Discard(ModelError::NotFinite {
                    what: "the state",
                }));
            }
            self.vars.sensor = sensors;
        }
        if self.vars.sensor.iter().any(|v| !v.is_finite()) {
            return Err(StepError::Discard(ModelError::NotFinite {
                what: "a sensor output",
            }));
        }
        self.check_limits(t + h, log).map_err(StepError::Error)
    }

    /// The exact Jacobian [A B; C D]: ∂(der(state), output)/∂(state, input); the sampled
    /// sensors and the states of unoccupied seats have zero partials.
    fn partial_derivative(&mut self, unknown: Binding, known: Binding) -> Result<f64, ModelError> {
        self.build()?;
        // the column: a state (None for one of an unoccupied seat) or an input
        let col = match known {
            Binding::Zr(i) => Ok(i),
            Binding::Force(i) => Ok(INPUT_F[0] + i),
            Binding::State(k) => Err(self.internal(k)),
            _ => {
                return Err(ModelError::NoDerivative {
                    reason: "directional derivatives are defined with respect to states and inputs",
                })
            }
        };
        let sim = self.sim.as_ref().ok_or(NOT_BUILT)?;
        let lin = &sim.lin;
        match unknown {
            Binding::Output(j) => Ok(match col {
                Ok(i) => lin.d[(j, i)],
                Err(Some(x)) => lin.c[(j, x)],
                Err(None) => 0.0,
            }),
            Binding::Derivative(k) => {
                let Some(r) = self.internal(k) else {
                    return Ok(0.0);
                };
                Ok(match col {
                    Ok(i) => lin.b[(r, i)],
                    Err(Some(x)) => lin.a[(r, x)],
                    Err(None) => 0.0,
                })
            }
            Binding::Sensor(_) => Ok(0.0),
            _ => Err(ModelError::NoDerivative {
                reason: "directional derivatives are defined for outputs and state derivatives",
            }),
        }
    }

    fn continuous_states(&mut self, out: &mut [f64]) -> Result<(), ModelError> {
        self.build()?;
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.internal(k).map_or(0.0, |j| self.x[j]);
        }
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), ModelError> {
        let sim = self.sim.as_ref().ok_or(NOT_BUILT)?;
        for (k, v) in x.iter().enumerate() {
            // the states of an unoccupied seat do not exist: their derivative is 0, and an
            // integrator that sets them sets the 0 it read
            if let Some(Some(j)) = sim.full_to_internal.get(k) {
                self.x[*j] = *v;
            }
        }
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), ModelError> {
        // FMI 3.0 reads them in Initialization Mode already, where the plant may not be built
        self.build()?;
        let sim = self.sim.as_mut().ok_or(NOT_BUILT)?;
        sim.lin
            .derivatives(&self.x, &self.u, &mut sim.dx)
            .map_err(model_error)?;
        for (d, j) in dx.iter_mut().zip(&sim.full_to_internal) {
            *d = j.map_or(0.0, |j| sim.dx[j]);
        }
        Ok(())
    }

    fn nominals(&mut self, out: &mut [f64]) -> Result<(), ModelError> {
        for (o, name) in out.iter_mut().zip(state_names()) {
            *o = crate::variables::state_units(name).2;
        }
        Ok(())
    }

    fn start_model_exchange(&mut self, t: f64, _log: &Log) -> Result<(), ModelError> {
        // the sample at t0 is the one of exit_initialization (sensors = a(t0))
        self.left_sensors = self.vars.sensor;
        let period = self.vars.sensor_sample_period;
        self.clock = (period > 0.0).then(|| {
            let mut c = SampleClock::new(t, period);
            c.take_due(t);
            c
        });
        Ok(())
    }

    fn enter_event_mode(&mut self, _t: f64) -> Result<(), ModelError> {
        self.left_sensors = self.body_accelerations()?;
        Ok(())
    }

    fn update_discrete_states(&mut self, t: f64, log: &Log) -> Result<EventUpdate, ModelError> {
        let Some(clock) = self.clock.as_mut() else {
            // sensor_sample_period = 0: no events
            return Ok(EventUpdate {
                next_event_time: None,
                states_changed: false,
            });
        };
        if clock.take_due(t) {
            self.vars.sensor = self.left_sensors;
            self.check_limits(t, log)?;
        }
        Ok(EventUpdate {
            next_event_time: self.clock.map(|c| c.next_time()),
            states_changed: false,
        })
    }

    /// The variables (the generated block: inputs, sensors, the vehicle model's parameters,
    /// the FMU's own parameters, flags), then whether the plant is initialized, its state
    /// vector (empty while not built), the start values of the states, the Model Exchange
    /// clock and the sensors at the last event.
    fn save_state(&self, out: &mut Vec<u8>) -> Result<(), ModelError> {
        self.vars.save(&self.params, spec(), out)?;
        out.put_u8(u8::from(self.initialized));
        let x: &[f64] = if self.sim.is_some() {
            self.x.as_slice()
        } else {
            &[]
        };
        out.put_f64s(x);
        out.put_f64s(&self.x_start);
        SampleClock::write_optional(self.clock.as_ref(), out);
        out.put_f64s(&self.left_sensors);
        Ok(())
    }

    fn load_state(&mut self, r: &mut ByteReader<'_>) -> Result<(), ModelError> {
        let invalid = |reason: String| ModelError::InvalidState {
            reason: format!("FMU state: {reason}"),
        };
        let mut fresh = Plant::new();
        // the variables through the checks of their set functions
        let mut vars = Variables::start();
        vars.load(&mut fresh.params, spec(), r)?;
        let initialized = match r.u8()? {
            0 => false,
            1 => true,
            b => return Err(invalid(format!("invalid initialized flag {b}"))),
        };
        let x = r.f64s()?;
        let x_start = r.f64s()?;
        if x_start.len() != N_STATES {
            return Err(invalid(format!(
                "{} state start values, expected {N_STATES}",
                x_start.len()
            )));
        }
        for (v, name) in x_start.iter().zip(state_names()) {
            if !v.is_finite() {
                return Err(invalid(format!(
                    "value {v} for 'state.{name}' is not finite"
                )));
            }
        }
        fresh.x_start = x_start;
        let clock = SampleClock::read_optional(r)?;
        let mut left_sensors = [0.0; 4];
        r.f64s_into(&mut left_sensors)?;
        fresh.vars = vars.clone();
        fresh.sync_inputs();
        if initialized || !x.is_empty() {
            fresh.build()?;
            if fresh.x.len() != x.len() {
                return Err(invalid(format!(
                    "{} plant states, the parameters give {}",
                    x.len(),
                    fresh.x.len()
                )));
            }
            fresh.x.as_mut_slice().copy_from_slice(&x);
        }
        if initialized {
            fresh.exit_initialization(&Log::silent())?;
        }
        // the outputs as they were saved (initialization recomputes the sensors)
        fresh.vars = vars;
        fresh.clock = clock;
        fresh.left_sensors = left_sensors;
        *self = fresh;
        Ok(())
    }
}

/// The parameters of the vehicle model are the plant's rows `Binding::Param`, saved in the
/// FMU state by the derived [`Variables::save`] and set by [`Variables::load`] after the
/// layer's checks.
impl ServedRows<Binding> for PlantParams {
    fn get_real(&self, b: Binding) -> Result<f64, ModelError> {
        let Binding::Param(ParamRow::Real(p)) = b else {
            return Err(BAD_PARAM);
        };
        let mut copy = *self;
        param_mut(&mut copy, p).map(|x| *x).ok_or(BAD_PARAM)
    }

    fn set_real(&mut self, b: Binding, v: f64) -> Result<(), ModelError> {
        let Binding::Param(ParamRow::Real(p)) = b else {
            return Err(BAD_PARAM);
        };
        *param_mut(self, p).ok_or(BAD_PARAM)? = v;
        Ok(())
    }

    fn get_boolean(&self, b: Binding) -> Result<bool, ModelError> {
        match b {
            Binding::Param(ParamRow::Occupied(k)) => {
                self.seats.get(k).map(|s| s.occupied).ok_or(BAD_PARAM)
            }
            _ => Err(BAD_PARAM),
        }
    }

    fn set_boolean(&mut self, b: Binding, v: bool) -> Result<(), ModelError> {
        match b {
            Binding::Param(ParamRow::Occupied(k)) => {
                self.seats.get_mut(k).ok_or(BAD_PARAM)?.occupied = v;
                Ok(())
            }
            _ => Err(BAD_PARAM),
        }
    }
}

/// Sanity: F inputs follow the road inputs in u.
const _: () = assert!(INPUT_F[0] == N_INPUTS / 2);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::stroke_limit_ok;

    fn binding(name: &str) -> Binding {
        let vr = spec().vr(name).unwrap();
        spec().variable(vr).unwrap().binding
    }

    #[test]
    fn errors_name_the_parameter() {
        let log = Log::silent();
        let mut p = Plant::new();
        p.set_real(binding("Mb"), -1.0).unwrap();
        match p.exit_initialization(&log) {
            Err(ModelError::InvalidParameter { name, value, .. }) => {
                assert_eq!((name.as_str(), value), ("Mb", -1.0))
            }
            other => panic!("{other:?}"),
        }
        let e = p.set_real(binding("rk4_step"), 2.0).unwrap_err();
        assert_eq!(e.to_string(), "rk4_step must lie in [1e-9, 1] s, got 2");
        assert!(matches!(e, ModelError::InvalidValue { value, .. } if value == 2.0));

        let mut p = Plant::new();
        p.exit_initialization(&log).unwrap();
        assert_eq!(
            p.set_real(binding("Mb"), 1500.0),
            Err(ModelError::ChangeAfterInitialization)
        );
        for name in ["zr1", "zr2", "zr3", "zr4", "F1", "F2", "F3", "F4"] {
            p.set_real(binding(name), 1e308).unwrap();
        }
        let mut discarded = false;
        for _ in 0..10 {
            match p.do_step(0.0, 1.0, &log) {
                Ok(_) => {}
                Err(StepError::Discard(ModelError::NotFinite { .. })) => {
                    discarded = true;
                    break;
                }
                Err(e) => panic!("{e:?}"),
            }
        }
        assert!(discarded, "inputs of 1e308 must overflow the state");
    }

    #[test]
    fn stroke_and_liftoff_classify_against_the_limits() {
        assert_eq!(stroke_state(-0.0801, 0.08, 0.08), -1);
        assert_eq!(stroke_state(-0.08, 0.08, 0.08), 0, "on the limit is within");
        assert_eq!(stroke_state(0.0801, 0.08, 0.08), 1);
        assert_eq!(stroke_state(0.0, 0.08, 0.08), 0);
        assert_eq!(stroke_state(-1.0, 0.0, 0.08), 0, "0 disables compression");
        assert_eq!(stroke_state(1.0, 0.08, 0.0), 0, "0 disables extension");
        assert!(lifted_off(-0.0206, 0.0205));
        assert!(!lifted_off(-0.0205, 0.0205), "zero load is contact");
        assert!(!lifted_off(0.01, 0.0205));
        assert!(stroke_limit_ok(0.0).is_ok());
        for v in [-1e-9, f64::NAN, f64::INFINITY] {
            let e = stroke_limit_ok(v).unwrap_err();
            assert!(e.starts_with("must be finite and >= 0 m"));
        }
    }

    #[test]
    fn flags_are_set_once_per_excursion() {
        let log = Log::silent();
        let mut p = Plant::new();
        p.exit_initialization(&log).unwrap();
        assert_eq!(
            p.get_real(binding("wheel3.static_tyre_deflection")),
            Ok(PlantParams::default().vehicle.static_tyre_deflections()[2])
        );
        p.set_real(binding("zr2"), -0.05).unwrap();
        let mut statuses = Vec::new();
        for k in 0..300 {
            statuses.push(p.do_step(k as f64 * 1e-3, 1e-3, &log).unwrap());
            if k == 0 {
                assert_eq!(p.get_boolean(binding("wheel2.liftoff")), Ok(true));
                assert_eq!(p.get_boolean(binding("wheel1.liftoff")), Ok(false));
            }
        }
        assert_eq!(statuses[0], StepStatus::Warning);
        assert!(statuses[1..].iter().all(|s| *s == StepStatus::Ok));
        // the sparse rows of the check are the dense outputs zs_i, zt_i
        p.set_real(binding("F3"), 800.0).unwrap();
        p.do_step(0.3, 1e-3, &log).unwrap();
        for i in 0..4 {
            let sim = p.sim.clone().unwrap();
            for (row, name) in [(&sim.zs[i], "zs"), (&sim.zt[i], "zt")] {
                let dense = p.get_real(binding(&format!("{name}{}", i + 1))).unwrap();
                let sparse = row.eval(&p.x, &p.u);
                assert!(
                    (sparse - dense).abs() <= 1e-15 * dense.abs().max(1e-3),
                    "{name}{i}: {sparse} vs {dense}"
                );
                assert!(row.x.len() + row.u.len() <= 5);
            }
        }
        assert_eq!(p.get_boolean(binding("wheel2.liftoff")), Ok(false));
        assert_eq!(p.get_integer(binding("wheel2.stroke_stop")), Ok(0));
    }

    /// The plant's FMU state: its bytes and, for crafting one, the offset of a variable's
    /// value in it (the block of `Variables::save`: f64, i32 or one byte per variable in
    /// value-reference order, the computed rows, states and derivatives taking none).
    fn saved(p: &Plant) -> Vec<u8> {
        let mut out = Vec::new();
        p.save_state(&mut out).unwrap();
        out
    }

    fn offset(name: &str) -> usize {
        spec()
            .variables
            .iter()
            .take_while(|v| v.name != name)
            .map(|v| match (v.binding, v.kind.base_type()) {
                (Binding::Output(_) | Binding::State(_) | Binding::Derivative(_), _) => 0,
                (_, fmi_cs::spec::BaseType::Real) => 8,
                (_, fmi_cs::spec::BaseType::Integer) => 4,
                _ => 1,
            })
            .sum()
    }

    fn loaded(bytes: &[u8]) -> Result<(Plant, usize), ModelError> {
        let mut p = Plant::new();
        let mut r = ByteReader::new(bytes);
        p.load_state(&mut r)?;
        Ok((p, r.remaining()))
    }

    /// A plant run with rk4, a second passenger, a heavier body and a road input, stepped
    /// into a stroke stop.
    fn running() -> Plant {
        let log = Log::silent();
        let mut p = Plant::new();
        p.set_integer(binding("method"), METHOD_RK4).unwrap();
        p.set_boolean(binding("seat2.occupied"), true).unwrap();
        p.set_real(binding("Mb"), 1500.0).unwrap();
        p.set_real(binding("stroke_limit_extension"), 0.01).unwrap();
        p.exit_initialization(&log).unwrap();
        for k in 0..50 {
            p.set_real(binding("zr1"), 0.02 * (k as f64 * 0.3).sin())
                .unwrap();
            p.set_real(binding("F2"), 400.0).unwrap();
            p.do_step(k as f64 * 1e-3, 1e-3, &log).unwrap();
        }
        p
    }

    #[test]
    fn fmu_state_round_trip_gives_the_same_bytes_and_steps() {
        let log = Log::silent();
        let mut built = Plant::new();
        built.set_real(binding("state.zcg"), 0.001).unwrap();
        built.get_real(binding("a1")).unwrap();
        for mut p in [Plant::new(), built, running()] {
            let bytes = saved(&p);
            let (mut q, left) = loaded(&bytes).unwrap();
            assert_eq!(left, 0);
            assert_eq!(saved(&q), bytes, "save, load, save");
            if !p.initialized {
                continue;
            }
            for k in 50..80 {
                for x in [&mut p, &mut q] {
                    x.set_real(binding("zr3"), -0.01).unwrap();
                    x.do_step(k as f64 * 1e-3, 1e-3, &log).unwrap();
                }
                assert_eq!(p.x.as_slice(), q.x.as_slice());
                assert_eq!(p.vars.sensor, q.vars.sensor);
            }
            assert_eq!(saved(&q), saved(&p));
        }
    }

    #[test]
    fn a_state_a_set_function_would_refuse_is_refused_with_its_message() {
        let bytes = saved(&running());
        let refused = |name: &str, value: &[u8]| {
            let mut b = bytes.clone();
            let at = offset(name);
            b[at..at + value.len()].copy_from_slice(value);
            match loaded(&b) {
                Err(e @ ModelError::InvalidState { .. }) => e.to_string(),
                other => panic!("{name}: {other:?}"),
            }
        };
        assert_eq!(
            &bytes[offset("Mb")..offset("Mb") + 8],
            &1500.0f64.to_le_bytes()
        );
        assert_eq!(
            refused("method", &7i32.to_le_bytes()),
            "FMU state: value 7 for enumeration 'method' is not in 1..=2"
        );
        assert_eq!(
            refused("rk4_step", &2.0f64.to_le_bytes()),
            "FMU state: 'rk4_step': rk4_step must lie in [1e-9, 1] s, got 2"
        );
        assert_eq!(
            refused("seat1.px", &f64::NAN.to_le_bytes()),
            "FMU state: value NaN for 'seat1.px' is not finite"
        );
        assert_eq!(
            refused("stroke_limit_compression", &(-0.1f64).to_le_bytes()),
            "FMU state: 'stroke_limit_compression': stroke_limit_compression must be finite \
             and >= 0 m (0 disables the check), got -0.1"
        );
        assert_eq!(
            refused("sensor_sample_period", &f64::INFINITY.to_le_bytes()),
            "FMU state: value inf for 'sensor_sample_period' is not finite"
        );
        assert_eq!(
            refused("wheel2.stroke_stop", &2i32.to_le_bytes()),
            "FMU state: 'wheel2.stroke_stop': wheel2.stroke_stop must lie in [-1, 1], got 2"
        );
        assert_eq!(
            refused("seat3.occupied", &[2]),
            "FMU state: value 2 for 'seat3.occupied' is not a boolean (0 or 1)"
        );
    }

    #[test]
    fn truncated_and_extended_states() {
        let bytes = saved(&running());
        for n in [0, 9, offset("method"), bytes.len() / 2, bytes.len() - 1] {
            assert!(
                matches!(loaded(&bytes[..n]), Err(ModelError::InvalidState { .. })),
                "{n} bytes"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        // the layer refuses what the model leaves unread ("trailing bytes")
        assert_eq!(loaded(&longer).unwrap().1, 1);
    }
}
