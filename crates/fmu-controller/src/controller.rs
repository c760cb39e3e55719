//! The `HinfController` model: a discrete state-space controller run at its sample period.

use crate::variables::{design_of, spec, Binding, DEFAULT_SAMPLE_PERIOD};
use fmi_cs::{ByteReader, ByteWrite, FmuModel, InstanceContext, Log, ModelSpec, StepError};
use nalgebra::{DMatrix, DVector};
use std::path::Path;
use std::sync::Arc;
use suspension_designs::analysis::evaluation_system;
use suspension_designs::design::{rms_force, synthesize_design, Kind};
use suspension_designs::output::RESOURCE_FORMAT;
use suspension_designs::{Design, Weights};
use vehicle_model::PlantParams;

// The step kernel (plain slices, AVX2 + FMA dispatched at run time), shared with the plant.
#[path = "../../vehicle-model/src/integrate/kernel.rs"]
mod kernel;
use kernel::Fused;

/// One shipped controller.
#[derive(Debug, Clone)]
pub struct Shipped {
    pub kw1: f64,
    pub gamma: f64,
    /// γ_opt of the shipped synthesis (the γ hint of a re-synthesis at another period).
    pub gamma_opt: Option<f64>,
    pub k: Matrices,
}

/// x+ = A x + B y, v = C x + D y.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrices {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// The resource file's content.
#[derive(Debug, Clone)]
pub struct Resources {
    pub sample_period: f64,
    pub weights: Weights,
    pub designs: Vec<(Design, Shipped)>,
}

fn mat(v: &serde_json::Value, what: &str) -> Result<DMatrix<f64>, String> {
    let rows = v
        .as_array()
        .ok_or_else(|| format!("{what} is not an array of rows"))?;
    let nr = rows.len();
    let nc = rows
        .first()
        .and_then(|r| r.as_array())
        .map_or(0, |r| r.len());
    let mut m = DMatrix::zeros(nr, nc);
    for (i, r) in rows.iter().enumerate() {
        let r = r
            .as_array()
            .filter(|r| r.len() == nc)
            .ok_or_else(|| format!("{what}: row {i} is malformed"))?;
        for (j, x) in r.iter().enumerate() {
            m[(i, j)] = x
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{what}[{i}][{j}] is not a finite number"))?;
        }
    }
    Ok(m)
}

impl Resources {
    /// Reads and checks `controllers.json`.
    pub fn load(dir: &Path) -> Result<Self, String> {
        let path = dir.join("controllers.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "cannot read the controller resource {}: {e}",
                path.display()
            )
        })?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| format!("corrupt controller resource {}: {e}", path.display()))?;
        if v["format"] != RESOURCE_FORMAT {
            return Err(format!(
                "{} is not a '{RESOURCE_FORMAT}' file",
                path.display()
            ));
        }
        let sample_period = v["sample_period"]
            .as_f64()
            .filter(|t| *t > 0.0)
            .ok_or("controllers.json: sample_period missing")?;
        let weights: Weights = serde_json::from_value(v["weights"].clone())
            .map_err(|e| format!("controllers.json: weights: {e}"))?;
        let mut designs = Vec::new();
        for d in Design::ALL {
            let e = &v["designs"][d.fmu_name()];
            let what = |m: &str| format!("controllers.json: {}.{m}", d.fmu_name());
            let k = &e["controller"];
            let m = Matrices {
                a: mat(&k["A"], &what("A"))?,
                b: mat(&k["B"], &what("B"))?,
                c: mat(&k["C"], &what("C"))?,
                d: mat(&k["D"], &what("D"))?,
            };
            let n = m.a.nrows();
            if m.a.ncols() != n
                || m.b.shape() != (n, 4)
                || m.c.shape() != (4, n)
                || m.d.shape() != (4, 4)
            {
                return Err(format!(
                    "controllers.json: {} has inconsistent dimensions",
                    d.fmu_name()
                ));
            }
            let kw1 = e["kw1"].as_f64().ok_or_else(|| what("kw1 missing"))?;
            let gamma = e["gamma"].as_f64().ok_or_else(|| what("gamma missing"))?;
            let gamma_opt = e["gamma_opt"]
                .as_f64()
                .filter(|g| g.is_finite() && *g > 0.0);
            designs.push((
                d,
                Shipped {
                    kw1,
                    gamma,
                    gamma_opt,
                    k: m,
                },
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

/// Running controller: matrices, state and buffers (no allocation per sample).
///
/// One sample is one matrix–vector product `[v; x⁺] = M [x; y]` with the fused column-major
/// `M = [[C, D], [A, B]]` (the shipped matrices, in their own coordinates: an orthogonal
/// change to real Schur coordinates would halve the multiply–adds but changes the forces by
/// up to 3.5e-11 relative on the Passenger design, more than the 1e-12 the sample-by-sample
/// test of the shipped controllers allows).
#[derive(Debug, Clone)]
struct Running {
    /// The matrices as shipped or synthesized (the serialized state).
    k: Matrices,
    fused: Fused,
    /// `[x; y; 0 padding]`: the state and the input.
    w: Vec<f64>,
    /// `[v; x⁺]`.
    out: Vec<f64>,
}

impl Running {
    fn new(k: Matrices) -> Self {
        let n = k.a.nrows();
        let fused = Fused::new(
            4 + n,
            n + 4,
            |i, j| match (i < 4, j < n) {
                (true, true) => k.c[(i, j)],
                (true, false) => k.d[(i, j - n)],
                (false, true) => k.a[(i - 4, j)],
                (false, false) => k.b[(i - 4, j - n)],
            },
            |_| 4 + n,
        );
        let w = vec![0.0; fused.cols()];
        let out = vec![0.0; fused.rows()];
        Running { k, fused, w, out }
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

/// One controller instance.
#[derive(Debug, Clone)]
pub struct Controller {
    res: Arc<Resources>,
    design: i32,
    sample_period: f64,
    force_limit: f64,
    y: DVector<f64>,
    f: [f64; 4],
    run: Option<Running>,
}

impl Controller {
    /// A controller on the given resources, at the start values.
    pub fn with_resources(res: Arc<Resources>) -> Self {
        Controller {
            res,
            design: 1,
            sample_period: DEFAULT_SAMPLE_PERIOD,
            force_limit: 0.0,
            y: DVector::zeros(4),
            f: [0.0; 4],
            run: None,
        }
    }

    fn check_not_running(&self) -> Result<(), String> {
        if self.run.is_some() {
            Err("cannot change after initialization".into())
        } else {
            Ok(())
        }
    }

    /// The controller matrices for the current parameters: shipped, or synthesized.
    fn matrices(&self, log: &Log) -> Result<Matrices, String> {
        let d = design_of(self.design)
            .ok_or_else(|| format!("design {} is not one of 1..3", self.design))?;
        let shipped = self
            .res
            .get(d)
            .ok_or_else(|| format!("no shipped controller for {}", d.fmu_name()))?;
        let t = self.sample_period;
        if (t - self.res.sample_period).abs() <= 1e-12 * t {
            log.info(&format!(
                "{} controller loaded (K_w1 = {:.1}, gamma = {:.3})",
                d.fmu_name(),
                shipped.kw1,
                shipped.gamma
            ));
            return Ok(shipped.k.clone());
        }
        let t0 = std::time::Instant::now();
        let failed = |e: hinf::HinfError| {
            format!(
                "synthesis of the {} controller at sample_period {t} s failed: {e}",
                d.fmu_name()
            )
        };
        let w = &self.res.weights;
        let s = synthesize_design(
            d,
            Kind::Sampled { dt: t },
            w,
            shipped.kw1,
            shipped.gamma_opt,
        )
        .map_err(failed)?;
        let eval = evaluation_system(&PlantParams::default(), w, None).map_err(failed)?;
        let f = rms_force(&s, &eval).map_err(failed)?;
        log.info(&format!(
            "{} controller synthesized for sample_period {t} s at K_w1 = {:.1}: gamma = {:.3}, RMS force {:.1} N, {:.2} s",
            d.fmu_name(),
            shipped.kw1,
            s.solution.gamma,
            f,
            t0.elapsed().as_secs_f64()
        ));
        let k = s.solution.controller;
        Ok(Matrices {
            a: k.a,
            b: k.b,
            c: k.c,
            d: k.d,
        })
    }

    fn start(&mut self, k: Matrices) {
        self.run = Some(Running::new(k));
        self.f = [0.0; 4];
    }
}

impl FmuModel for Controller {
    type Binding = Binding;
    const STATE_VERSION: u32 = 1;

    fn spec() -> &'static ModelSpec<Binding> {
        spec()
    }

    fn instantiate(ctx: &InstanceContext, _log: &Log) -> Result<Self, String> {
        let dir = ctx
            .resource_dir
            .as_ref()
            .map_err(|e| format!("the controllers are shipped in resources/, but {e}"))?;
        Ok(Controller::with_resources(Arc::new(Resources::load(dir)?)))
    }

    fn get_real(&mut self, b: Binding) -> Result<f64, String> {
        match b {
            Binding::Input(i) => Ok(self.y[i]),
            Binding::Output(i) => Ok(self.f[i]),
            Binding::SamplePeriod => Ok(self.sample_period),
            Binding::ForceLimit => Ok(self.force_limit),
            Binding::Design => Err("not a real".into()),
        }
    }

    fn set_real(&mut self, b: Binding, v: f64) -> Result<(), String> {
        match b {
            Binding::Input(i) => {
                self.y[i] = v;
                Ok(())
            }
            Binding::SamplePeriod => {
                self.check_not_running()?;
                if v <= 0.0 {
                    return Err(format!("sample_period must be > 0, got {v}"));
                }
                self.sample_period = v;
                Ok(())
            }
            Binding::ForceLimit => {
                self.check_not_running()?;
                if v < 0.0 {
                    return Err(format!("force_limit must be >= 0 (0 = off), got {v}"));
                }
                self.force_limit = v;
                Ok(())
            }
            _ => Err("cannot be set".into()),
        }
    }

    fn get_integer(&mut self, b: Binding) -> Result<i32, String> {
        match b {
            Binding::Design => Ok(self.design),
            _ => Err("not an integer".into()),
        }
    }

    fn set_integer(&mut self, b: Binding, v: i32) -> Result<(), String> {
        match b {
            Binding::Design => {
                self.check_not_running()?;
                self.design = v;
                Ok(())
            }
            _ => Err("not an integer".into()),
        }
    }

    fn exit_initialization(&mut self, log: &Log) -> Result<(), String> {
        let k = self.matrices(log)?;
        self.start(k);
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &Log) -> Result<(), StepError> {
        let t = self.sample_period;
        let n = (h / t).round();
        if n < 1.0 || (n * t - h).abs() > 1e-9 * h {
            return Err(StepError::Error(format!(
                "communicationStepSize {h} s is not a whole multiple of sample_period {t} s"
            )));
        }
        let run = self
            .run
            .as_mut()
            .ok_or_else(|| StepError::Error("internal: controller not initialized".into()))?;
        let nk = run.n();
        let (_, yin) = run.w.split_at_mut(nk);
        for (wi, yi) in yin.iter_mut().zip(self.y.iter()) {
            *wi = *yi;
        }
        for _ in 0..n as u64 {
            // [v; x⁺] = [[C, D], [A, B]] [x; y] (input held over the communication step)
            if !run.fused.apply(&run.w, &mut run.out) {
                return Err(StepError::Error(
                    "internal: controller buffers have inconsistent sizes".into(),
                ));
            }
            for (xi, oi) in run.w.iter_mut().zip(&run.out[4..]) {
                *xi = *oi;
            }
        }
        if run.x().iter().any(|v| !v.is_finite()) || run.v().iter().any(|v| !v.is_finite()) {
            return Err(StepError::Discard(
                "the controller state is no longer finite".into(),
            ));
        }
        let lim = self.force_limit;
        for (f, v) in self.f.iter_mut().zip(run.v()) {
            *f = if lim > 0.0 { v.clamp(-lim, lim) } else { *v };
        }
        Ok(())
    }

    fn partial_derivative(&mut self, unknown: Binding, known: Binding) -> Result<f64, String> {
        match (unknown, known) {
            (Binding::Output(_), Binding::Input(_)) => Ok(0.0),
            _ => {
                Err("directional derivatives are defined for outputs with respect to inputs".into())
            }
        }
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        out.put_u32(self.design as u32);
        out.put_f64(self.sample_period);
        out.put_f64(self.force_limit);
        out.put_f64s(self.y.as_slice());
        out.put_f64s(&self.f);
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
            }
        }
    }

    fn load_state(&mut self, r: &mut ByteReader<'_>) -> Result<(), String> {
        let mut c = Controller::with_resources(self.res.clone());
        c.design = r.u32()? as i32;
        design_of(c.design).ok_or("state: invalid design")?;
        c.sample_period = r.f64()?;
        c.force_limit = r.f64()?;
        r.f64s_into(c.y.as_mut_slice())?;
        r.f64s_into(&mut c.f)?;
        if r.u8()? == 1 {
            let n = r.u32()? as usize;
            if n > 10_000 {
                return Err("state: controller order out of range".into());
            }
            let mut read = |rows: usize, cols: usize| -> Result<DMatrix<f64>, String> {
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
            let f = c.f;
            c.start(k);
            c.f = f;
            if let Some(run) = c.run.as_mut() {
                r.f64s_into(run.x_mut())?;
            }
        }
        *self = c;
        Ok(())
    }
}
