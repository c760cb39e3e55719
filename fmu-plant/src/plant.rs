//! The `VehiclePassenger` model behind the FMI layer: parameters, inputs, state and the
//! integration over a communication step. Plain Rust; the FMI layer does all checking of
//! calls, states and value references.

use crate::variables::{
    param_mut, spec, Binding, DEFAULT_STROKE_LIMITS, METHOD_EXACT, METHOD_RK4, STROKE_LIMIT_NAMES,
    WHEEL_NAMES,
};
use fmi_cs::spec::BaseType;
use fmi_cs::{
    ByteReader, ByteWrite, Described, FmuModel, InstanceContext, Log, ModelError, StepError,
    StepStatus,
};
use nalgebra::{DMatrix, DVector};
use vehicle_model::{LinearPlant, PlantParams, Rk4, ZohDiscretization, INPUT_F, N_INPUTS};

/// Smallest accepted `rk4_step` [s].
const MIN_RK4_STEP: f64 = 1e-9;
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

/// Checks a stroke limit value: finite and >= 0 (0 disables the check).
fn check_stroke_limit(k: usize, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ModelError::InvalidValue {
            name: STROKE_LIMIT_NAMES[k.min(1)].into(),
            value: v,
            requirement: "must be finite and >= 0 m (0 disables the check)".into(),
        })
    }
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

/// The range-of-validity flags of one wheel at the end of the last step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct WheelFlags {
    /// -1 / 0 / +1, see [`stroke_state`].
    stroke: i8,
    liftoff: bool,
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
    /// Static tyre deflections [m] (`VehicleParams::static_tyre_deflections`).
    static_deflection: [f64; 4],
}

/// One instance of the plant.
#[derive(Debug, Clone)]
pub struct Plant {
    params: PlantParams,
    method: i32,
    rk4_step: f64,
    u: DVector<f64>,
    x: DVector<f64>,
    sensors: [f64; 4],
    /// Stroke limits [m]: compression, extension (0 = no check).
    stroke_limits: [f64; 2],
    /// Stroke and lift-off flags per wheel, evaluated at the end of every step.
    flags: [WheelFlags; 4],
    /// Built lazily for outputs read in initialization mode, and at its exit.
    sim: Option<Sim>,
    initialized: bool,
}

impl Plant {
    /// A plant with the paper's parameters, zero inputs and the equilibrium state.
    pub fn new() -> Self {
        Plant {
            params: PlantParams::default(),
            method: METHOD_EXACT,
            rk4_step: 1e-3,
            u: DVector::zeros(N_INPUTS),
            x: DVector::zeros(0),
            sensors: [0.0; 4],
            stroke_limits: DEFAULT_STROKE_LIMITS,
            flags: [WheelFlags::default(); 4],
            sim: None,
            initialized: false,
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
            if self.x.len() != n {
                self.x = DVector::zeros(n);
            }
            let c_a = DMatrix::from_fn(4, n, |i, j| lin.c[(a_rows[i], j)]);
            let d_a = DMatrix::from_fn(4, lin.d.ncols(), |i, j| lin.d[(a_rows[i], j)]);
            let zs = zs_rows.map(|j| SparseRow::new(&lin, j));
            let zt = zt_rows.map(|j| SparseRow::new(&lin, j));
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
                static_deflection: self.params.vehicle.static_tyre_deflections(),
            });
        }
        self.sim.as_mut().ok_or(NOT_BUILT)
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
        let rows = self.sim.as_ref().ok_or(NOT_BUILT)?.a_rows;
        for (i, r) in rows.iter().enumerate() {
            self.sensors[i] = self.output(*r)?;
        }
        Ok(())
    }

    /// Evaluates the stroke and lift-off flags at the end of the step to `t_end` (state after
    /// the step, inputs held over it) and logs one warning (category `logStatusWarning`) for
    /// every flag that leaves 0: once per excursion, per wheel and per limit. Returns
    /// `StepStatus::Warning` if any was logged. Allocates only to format such a warning.
    fn check_limits(&mut self, t_end: f64, log: &Log) -> Result<StepStatus, ModelError> {
        let sim = self.sim.as_ref().ok_or(NOT_BUILT)?;
        let delta = sim.static_deflection;
        let [compression, extension] = self.stroke_limits;
        let mut status = StepStatus::Ok;
        for i in 0..4 {
            let zs = sim.zs[i].eval(&self.x, &self.u);
            let zt = sim.zt[i].eval(&self.x, &self.u);
            let stroke = stroke_state(zs, compression, extension) as i8;
            let liftoff = lifted_off(zt, delta[i]);
            let n = i + 1;
            if stroke != 0 && stroke != self.flags[i].stroke {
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
            if liftoff && !self.flags[i].liftoff {
                status = StepStatus::Warning;
                log.warning(&format!(
                    "wheel {n} ({}) tyre lifted off at t = {t_end:.6} s: tyre deformation zt{n} = {zt:.6} m is below -wheel{n}.static_tyre_deflection = -{:.6} m; the linear model goes on with a tyre that pulls the wheel down, its results are outside its range of validity while wheel{n}.liftoff = true",
                    WHEEL_NAMES[i], delta[i]
                ));
            }
            self.flags[i] = WheelFlags { stroke, liftoff };
        }
        Ok(status)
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
    /// 2: with the stroke limits and the per-wheel flags.
    const STATE_VERSION: u32 = 2;

    fn spec() -> &'static Described<Binding> {
        spec()
    }

    fn instantiate(_ctx: &InstanceContext, _log: &Log) -> Result<Self, ModelError> {
        Ok(Plant::new())
    }

    fn get_real(&mut self, b: Binding) -> Result<f64, ModelError> {
        match b {
            Binding::Input(i) => Ok(self.u[i]),
            Binding::Output(j) => {
                self.build()?;
                self.output(j)
            }
            Binding::Sensor(i) => Ok(self.sensors[i]),
            Binding::Real(p) => Ok(*param_mut(&mut self.params, p)),
            Binding::Rk4Step => Ok(self.rk4_step),
            Binding::StrokeLimit(k) => Ok(self.stroke_limits[k]),
            Binding::StaticTyreDeflection(i) => Ok(self.build()?.static_deflection[i]),
            Binding::Occupied(_)
            | Binding::Method
            | Binding::Liftoff(_)
            | Binding::StrokeStop(_) => Err(ModelError::WrongType {
                expected: BaseType::Real,
            }),
        }
    }

    fn set_real(&mut self, b: Binding, v: f64) -> Result<(), ModelError> {
        match b {
            Binding::Input(i) => {
                self.u[i] = v;
                Ok(())
            }
            Binding::Real(p) => {
                self.invalidate()?;
                *param_mut(&mut self.params, p) = v;
                Ok(())
            }
            Binding::Rk4Step => {
                if !(MIN_RK4_STEP..=1.0).contains(&v) {
                    return Err(ModelError::InvalidValue {
                        name: "rk4_step".into(),
                        value: v,
                        requirement: format!("must lie in [{MIN_RK4_STEP:e}, 1] s"),
                    });
                }
                self.invalidate()?;
                self.rk4_step = v;
                Ok(())
            }
            Binding::StrokeLimit(k) => {
                // tunable: no effect on the dynamics, checked from the next step on
                check_stroke_limit(k, v)?;
                self.stroke_limits[k] = v;
                Ok(())
            }
            _ => Err(ModelError::NotSettable),
        }
    }

    fn get_integer(&mut self, b: Binding) -> Result<i32, ModelError> {
        match b {
            Binding::Method => Ok(self.method),
            Binding::StrokeStop(i) => Ok(self.flags[i].stroke as i32),
            _ => Err(ModelError::WrongType {
                expected: BaseType::Integer,
            }),
        }
    }

    fn set_integer(&mut self, b: Binding, v: i32) -> Result<(), ModelError> {
        match b {
            Binding::Method => {
                self.invalidate()?;
                self.method = v;
                Ok(())
            }
            _ => Err(ModelError::WrongType {
                expected: BaseType::Integer,
            }),
        }
    }

    fn get_boolean(&mut self, b: Binding) -> Result<bool, ModelError> {
        match b {
            Binding::Occupied(k) => Ok(self.params.seats[k].occupied),
            Binding::Liftoff(i) => Ok(self.flags[i].liftoff),
            _ => Err(ModelError::WrongType {
                expected: BaseType::Boolean,
            }),
        }
    }

    fn set_boolean(&mut self, b: Binding, v: bool) -> Result<(), ModelError> {
        match b {
            Binding::Occupied(k) => {
                self.invalidate()?;
                self.params.seats[k].occupied = v;
                Ok(())
            }
            _ => Err(ModelError::WrongType {
                expected: BaseType::Boolean,
            }),
        }
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), ModelError> {
        let rk4_step = self.rk4_step;
        let method = self.method;
        for (k, v) in self.stroke_limits.iter().enumerate() {
            check_stroke_limit(k, *v)?;
        }
        let sim = self.build()?;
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
        let method = self.method;
        let sim = self.sim.as_mut().ok_or(StepError::Error(NOT_BUILT))?;
        if method == METHOD_RK4 {
            if h / self.rk4_step > MAX_RK4_SUBSTEPS {
                return Err(StepError::Error(ModelError::InvalidStepSize {
                    h,
                    reason: format!(
                        "needs more than {MAX_RK4_SUBSTEPS:e} rk4 sub-steps of rk4_step = {} s",
                        self.rk4_step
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
            self.sensors = sensors;
        }
        if self.sensors.iter().any(|v| !v.is_finite()) {
            return Err(StepError::Discard(ModelError::NotFinite {
                what: "a sensor output",
            }));
        }
        self.check_limits(t + h, log).map_err(StepError::Error)
    }

    fn partial_derivative(&mut self, unknown: Binding, known: Binding) -> Result<f64, ModelError> {
        let Binding::Input(i) = known else {
            return Err(ModelError::NoDerivative {
                reason: "directional derivatives are defined with respect to inputs only",
            });
        };
        match unknown {
            Binding::Output(j) => {
                let sim = self.build()?;
                Ok(sim.lin.d[(j, i)])
            }
            Binding::Sensor(_) => Ok(0.0),
            _ => Err(ModelError::NoDerivative {
                reason: "directional derivatives are defined for outputs only",
            }),
        }
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        let mut p = self.params;
        let mut reals = Vec::new();
        for v in &spec().variables {
            if let Binding::Real(which) = v.binding {
                reals.push(*param_mut(&mut p, which));
            }
        }
        out.put_f64s(&reals);
        for s in &self.params.seats {
            out.put_u8(s.occupied as u8);
        }
        out.put_u32(self.method as u32);
        out.put_f64(self.rk4_step);
        out.put_u8(self.initialized as u8);
        out.put_f64s(self.u.as_slice());
        out.put_f64s(self.x.as_slice());
        out.put_f64s(&self.sensors);
        out.put_f64s(&self.stroke_limits);
        for f in &self.flags {
            out.put_u8((f.stroke + 1) as u8);
            out.put_u8(f.liftoff as u8);
        }
    }

    fn load_state(&mut self, r: &mut ByteReader<'_>) -> Result<(), ModelError> {
        let reals = r.f64s()?;
        let mut p = PlantParams::default();
        let bindings: Vec<_> = spec()
            .variables
            .iter()
            .filter_map(|v| {
                if let Binding::Real(w) = v.binding {
                    Some(w)
                } else {
                    None
                }
            })
            .collect();
        if reals.len() != bindings.len() {
            return Err(ModelError::InvalidState {
                reason: format!(
                    "state has {} parameters, expected {}",
                    reals.len(),
                    bindings.len()
                ),
            });
        }
        for (w, v) in bindings.iter().zip(&reals) {
            *param_mut(&mut p, *w) = *v;
        }
        for s in p.seats.iter_mut() {
            s.occupied = r.u8()? != 0;
        }
        let method = r.u32()? as i32;
        if method != METHOD_EXACT && method != METHOD_RK4 {
            return Err(ModelError::InvalidState {
                reason: format!("state has an invalid method {method}"),
            });
        }
        let rk4_step = r.f64()?;
        let initialized = r.u8()? != 0;
        let mut fresh = Plant {
            params: p,
            method,
            rk4_step,
            ..Plant::new()
        };
        r.f64s_into(fresh.u.as_mut_slice())?;
        let x = r.f64s()?;
        let mut sensors = [0.0; 4];
        r.f64s_into(&mut sensors)?;
        r.f64s_into(&mut fresh.stroke_limits)?;
        for (k, v) in fresh.stroke_limits.iter().enumerate() {
            check_stroke_limit(k, *v)?;
        }
        let mut flags = [WheelFlags::default(); 4];
        for f in flags.iter_mut() {
            let (stroke, liftoff) = (r.u8()?, r.u8()?);
            if stroke > 2 || liftoff > 1 {
                return Err(ModelError::InvalidState {
                    reason: format!("state has invalid wheel flags {stroke}, {liftoff}"),
                });
            }
            *f = WheelFlags {
                stroke: stroke as i8 - 1,
                liftoff: liftoff == 1,
            };
        }
        if initialized || !x.is_empty() {
            fresh.build()?;
            if fresh.x.len() != x.len() {
                return Err(ModelError::InvalidState {
                    reason: format!(
                        "state has {} plant states, the parameters give {}",
                        x.len(),
                        fresh.x.len()
                    ),
                });
            }
            fresh.x.as_mut_slice().copy_from_slice(&x);
        }
        if initialized {
            fresh.exit_initialization(&Log::silent())?;
        }
        fresh.sensors = sensors;
        fresh.flags = flags;
        *self = fresh;
        Ok(())
    }
}

/// Sanity: F inputs follow the road inputs in u.
const _: () = assert!(INPUT_F[0] == N_INPUTS / 2);

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!(check_stroke_limit(0, 0.0).is_ok());
        for v in [-1e-9, f64::NAN, f64::INFINITY] {
            let e = check_stroke_limit(1, v).unwrap_err();
            assert!(e
                .to_string()
                .starts_with("stroke_limit_extension must be finite and >= 0 m"));
        }
    }

    #[test]
    fn limits_are_checked_at_initialization_and_flags_set_once_per_excursion() {
        let log = Log::silent();
        let mut p = Plant::new();
        // a value that bypassed set_real (as a restored state could carry) fails at exit
        p.stroke_limits[0] = -0.1;
        assert!(matches!(
            p.exit_initialization(&log),
            Err(ModelError::InvalidValue { value, .. }) if value == -0.1
        ));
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
}
