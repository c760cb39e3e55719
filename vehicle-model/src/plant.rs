//! Assembly of the linear plant `ẋ = A x + B u`, `y = C x + D u` (paper §2).

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::ModelError;
use crate::params::{PassengerParams, PlantParams, Seat};

/// Number of vehicle states (7 positions + 7 velocities).
pub const N_VEHICLE_STATES: usize = 14;
/// Number of states of one seated passenger (6 positions + 6 velocities).
pub const N_PASSENGER_STATES: usize = 12;
/// Number of inputs: `zr1..zr4`, `F1..F4`.
pub const N_INPUTS: usize = 8;
/// Number of outputs (fixed, independent of seat occupancy).
pub const N_OUTPUTS: usize = 52;
/// Input indices of the road displacements `zr1..zr4` [m].
pub const INPUT_ZR: [usize; 4] = [0, 1, 2, 3];
/// Input indices of the actuator forces `F1..F4` [N].
pub const INPUT_F: [usize; 4] = [4, 5, 6, 7];

/// Vehicle generalized coordinate indices (state index of the position; add 7 for the velocity).
pub const ZU: [usize; 4] = [0, 1, 2, 3];
/// Index of `zcg` in the vehicle coordinates.
pub const ZCG: usize = 4;
/// Index of `phi` (roll) in the vehicle coordinates.
pub const PHI: usize = 5;
/// Index of `theta` (pitch) in the vehicle coordinates.
pub const THETA: usize = 6;
const NQ: usize = 7;

/// Passenger coordinate indices relative to the passenger's state offset
/// (add 6 for the velocity).
pub const XB: usize = 0;
/// Lateral trunk displacement.
pub const YB: usize = 1;
/// Vertical trunk displacement.
pub const ZB: usize = 2;
/// Vertical head displacement.
pub const ZH: usize = 3;
/// Head roll angle.
pub const PHIH: usize = 4;
/// Head pitch angle.
pub const THETAH: usize = 5;
const NP: usize = 6;

const VEHICLE_COORD_NAMES: [&str; NQ] = ["zu1", "zu2", "zu3", "zu4", "zcg", "phi", "theta"];
const PASSENGER_COORD_NAMES: [&str; NP] = ["xb", "yb", "zb", "zh", "phih", "thetah"];
const INPUT_NAMES: [&str; N_INPUTS] = ["zr1", "zr2", "zr3", "zr4", "F1", "F2", "F3", "F4"];

/// The linear plant. Sizes: `n = 14 + 12·(occupied seats)` states, 8 inputs, 52 outputs.
///
/// State order: `zu1..zu4, zcg, phi, theta`, then their derivatives (`zu1_dot`, ...,
/// `theta_dot`); then for every occupied seat k in seat order `passengerk.xb, .yb, .zb,
/// .zh, .phih, .thetah` and their derivatives (`passengerk.xb_dot`, ...).
/// Input and output order: see [`LinearPlant::output_names`] and MODEL.md.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearPlant {
    /// System matrix (n × n).
    pub a: DMatrix<f64>,
    /// Input matrix (n × 8).
    pub b: DMatrix<f64>,
    /// Output matrix (52 × n).
    pub c: DMatrix<f64>,
    /// Feedthrough matrix (52 × 8).
    pub d: DMatrix<f64>,
    /// State names, length n.
    pub state_names: Vec<String>,
    /// Input names: `zr1..zr4, F1..F4`.
    pub input_names: Vec<String>,
    /// Output names, length 52 (order documented in MODEL.md).
    pub output_names: Vec<String>,
    /// For every output, the sorted input indices it depends on directly (structural
    /// non-zeros of D). Every numerically non-zero D entry is listed; a listed entry may
    /// be numerically zero for special parameter values.
    pub direct_feedthrough: Vec<Vec<usize>>,
    /// State offset of the passenger of seat k (index 0..4), `None` if unoccupied.
    pub passenger_offsets: [Option<usize>; 4],
    /// The parameters the plant was built from.
    pub params: PlantParams,
}

/// A passenger alone, driven by prescribed seat motion `s = [x_p, y_p, z_p]`:
/// `q̇ = A q + B_pos s + B_vel ṡ` with the 12 passenger states (positions, then velocities).
/// With `s = 0` it is the passenger on a clamped seat.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatDrivenPassenger {
    /// 12 × 12 system matrix.
    pub a: DMatrix<f64>,
    /// 12 × 3 input matrix of the seat displacements.
    pub b_pos: DMatrix<f64>,
    /// 12 × 3 input matrix of the seat velocities.
    pub b_vel: DMatrix<f64>,
}

/// Rows of the passenger accelerations `q̈_p = L w` over
/// `w = [q_p (6), q̇_p (6), s (3), ṡ (3)]`, eqs (7)–(12) with the corrections of MODEL.md.
type PassengerRows = [[f64; 18]; NP];

fn passenger_rows(p: &PassengerParams) -> PassengerRows {
    let [kp1, kp2, kp3, kp4, kp5, kp6] = p.kp;
    let [cp1, cp2, cp3, cp4, cp5, cp6] = p.cp;
    let [r1, r2, r3, r4, r5, _r6] = p.r;
    let mbh = p.mb + p.mh;
    let mhbh = p.mh / (p.mb + p.mh);
    const V: usize = 6; // velocity offset in w
    const S: usize = 12; // seat displacement offset in w
    const SV: usize = 15; // seat velocity offset in w

    let mut t_theta = [0.0; 18]; // −cp2 θ̇h − kp2 θh
    t_theta[THETAH] = -kp2;
    t_theta[V + THETAH] = -cp2;
    let mut t_phi = [0.0; 18]; // −cp6 φ̇h − kp6 φh
    t_phi[PHIH] = -kp6;
    t_phi[V + PHIH] = -cp6;
    let mut fx = [0.0; 18]; // 2kp4(xp − xb) + 2cp4(ẋp − ẋb)
    fx[S] = 2.0 * kp4;
    fx[XB] = -2.0 * kp4;
    fx[SV] = 2.0 * cp4;
    fx[V + XB] = -2.0 * cp4;
    let mut fy = [0.0; 18]; // 2kp5(yp − yb) + 2cp5(ẏp − ẏb)
    fy[S + 1] = 2.0 * kp5;
    fy[YB] = -2.0 * kp5;
    fy[SV + 1] = 2.0 * cp5;
    fy[V + YB] = -2.0 * cp5;
    let mut fz1 = [0.0; 18]; // kp1(zb − zh) + cp1(żb − żh)
    fz1[ZB] = kp1;
    fz1[ZH] = -kp1;
    fz1[V + ZB] = cp1;
    fz1[V + ZH] = -cp1;
    let mut fz3 = [0.0; 18]; // kp3(zp − zb) + cp3(żp − żb)
    fz3[S + 2] = kp3;
    fz3[ZB] = -kp3;
    fz3[SV + 2] = cp3;
    fz3[V + ZB] = -cp3;

    let comb = |terms: &[(f64, &[f64; 18])], scale: f64| {
        let mut row = [0.0; 18];
        for (w, t) in terms {
            for (r, v) in row.iter_mut().zip(t.iter()) {
                *r += w * v;
            }
        }
        for r in row.iter_mut() {
            *r *= scale;
        }
        row
    };

    let mut rows = [[0.0; 18]; NP];
    // (7) m_bh ẍ_b = Fx + Tθ/r4
    rows[XB] = comb(&[(1.0, &fx), (1.0 / r4, &t_theta)], 1.0 / mbh);
    // (8) m_bh ÿ_b = Fy − Tφ/r5
    rows[YB] = comb(&[(1.0, &fy), (-1.0 / r5, &t_phi)], 1.0 / mbh);
    // (9) m_b z̈_b = Fz3 − Fz1 + Tθ/r3
    rows[ZB] = comb(
        &[(1.0, &fz3), (-1.0, &fz1), (1.0 / r3, &t_theta)],
        1.0 / p.mb,
    );
    // (10) m_h z̈_h = Fz1 − Tθ/r3
    rows[ZH] = comb(&[(1.0, &fz1), (-1.0 / r3, &t_theta)], 1.0 / p.mh);
    // (11) I_hr φ̈_h = Tφ + m_hbh r1 [Fy − Tφ/r5]
    rows[PHIH] = comb(
        &[(1.0, &t_phi), (mhbh * r1, &fy), (-mhbh * r1 / r5, &t_phi)],
        1.0 / p.ihr,
    );
    // (12) I_hp θ̈_h = Tθ + r3 Fz1 − m_hbh r2 [Fx + Tθ/r4]
    rows[THETAH] = comb(
        &[
            (1.0, &t_theta),
            (r3, &fz1),
            (-mhbh * r2, &fx),
            (-mhbh * r2 / r4, &t_theta),
        ],
        1.0 / p.ihp,
    );
    rows
}

/// Seat kinematics, eq (14): rows of `[x_p, y_p, z_p]` over the 7 vehicle coordinates.
fn seat_rows(seat: &Seat, hr: f64, hp: f64) -> [[f64; NQ]; 3] {
    let mut p = [[0.0; NQ]; 3];
    p[0][THETA] = hp + seat.pz; // x_p = (Hp + pz) θ
    p[1][PHI] = -(hr + seat.pz); // y_p = −(Hr + pz) φ
    p[2][ZCG] = 1.0; // z_p = zcg + py φ − px θ
    p[2][PHI] = seat.py;
    p[2][THETA] = -seat.px;
    p
}

impl PassengerParams {
    /// The passenger alone, driven by prescribed seat motion (validates first).
    pub fn seat_driven(&self) -> Result<SeatDrivenPassenger, ModelError> {
        self.validate()?;
        let rows = passenger_rows(self);
        let mut a = DMatrix::zeros(2 * NP, 2 * NP);
        let mut b_pos = DMatrix::zeros(2 * NP, 3);
        let mut b_vel = DMatrix::zeros(2 * NP, 3);
        for i in 0..NP {
            a[(i, NP + i)] = 1.0;
            for j in 0..2 * NP {
                a[(NP + i, j)] = rows[i][j];
            }
            for j in 0..3 {
                b_pos[(NP + i, j)] = rows[i][12 + j];
                b_vel[(NP + i, j)] = rows[i][15 + j];
            }
        }
        Ok(SeatDrivenPassenger { a, b_pos, b_vel })
    }
}

impl SeatDrivenPassenger {
    /// `|Q_state(jω) / S_axis(jω)|` at `freq_hz`: the displacement transmissibility from
    /// seat axis `axis` (0 = x, 1 = y, 2 = z) to passenger coordinate `coord`
    /// ([`XB`] ..= [`THETAH`]; for the angles the unit is rad/m).
    /// The vertical seat-to-head transmissibility is `transmissibility(f, ZH, 2)`.
    pub fn transmissibility(
        &self,
        freq_hz: f64,
        coord: usize,
        axis: usize,
    ) -> Result<f64, ModelError> {
        if coord >= NP {
            return Err(ModelError::DimensionMismatch {
                what: "coord",
                expected: NP,
                found: coord,
            });
        }
        if axis >= 3 {
            return Err(ModelError::DimensionMismatch {
                what: "axis",
                expected: 3,
                found: axis,
            });
        }
        if !freq_hz.is_finite() || freq_hz < 0.0 {
            return Err(ModelError::InvalidParameter {
                name: "freq_hz".into(),
                value: freq_hz,
                requirement: "must be finite and >= 0",
            });
        }
        let n = 2 * NP;
        let w = 2.0 * std::f64::consts::PI * freq_hz;
        let jw = Complex::new(0.0, w);
        let m = DMatrix::from_fn(n, n, |i, j| {
            let diag = if i == j { jw } else { Complex::new(0.0, 0.0) };
            diag - Complex::new(self.a[(i, j)], 0.0)
        });
        let rhs = DVector::from_fn(n, |i, _| {
            Complex::new(self.b_pos[(i, axis)], 0.0) + jw * self.b_vel[(i, axis)]
        });
        let sol = m
            .lu()
            .solve(&rhs)
            .ok_or_else(|| ModelError::Numerical("singular jωI − A in transmissibility".into()))?;
        Ok(sol[coord].norm())
    }
}

/// A weighted sum of rows of (A, B): `[(row, weight), ...]`.
type Combo = Vec<(usize, f64)>;

/// How an output depends directly on the inputs.
#[derive(Clone, Copy)]
enum Feedthrough {
    None,
    Forces,
    Road(usize),
}

impl PlantParams {
    /// Validates the parameters and assembles the linear plant.
    pub fn build(&self) -> Result<LinearPlant, ModelError> {
        self.validate()?;
        let v = &self.vehicle;
        let mut passenger_offsets = [None; 4];
        let mut n = N_VEHICLE_STATES;
        for (k, seat) in self.seats.iter().enumerate() {
            if seat.occupied {
                passenger_offsets[k] = Some(n);
                n += N_PASSENGER_STATES;
            }
        }

        // --- vehicle, eqs (1)–(6) -------------------------------------------------
        // Corner geometry z_ci = zcg + s_i T_i/2 φ + l_i θ and stroke z_si = z_ci − zu_i.
        let corner = |i: usize| -> [f64; NQ] {
            let (s, t, l) = match i {
                0 => (1.0, v.tf, -v.lf),
                1 => (-1.0, v.tf, -v.lf),
                2 => (1.0, v.tr, v.lr),
                _ => (-1.0, v.tr, v.lr),
            };
            let mut g = [0.0; NQ];
            g[ZCG] = 1.0;
            g[PHI] = s * t / 2.0;
            g[THETA] = l;
            g
        };
        let stroke = |i: usize| -> [f64; NQ] {
            let mut e = corner(i);
            e[ZU[i]] = -1.0;
            e
        };
        let spring = [v.kf, v.kf, v.kr, v.kr];
        let damper = [v.cf, v.cf, v.cr, v.cr];
        let mass = [v.mt, v.mt, v.mt, v.mt, v.mb, v.ir, v.ip];

        // Generalized force Q = Σ_i E_iᵀ f_si + Kt (zr − zu) on the wheels + gravity terms,
        // f_si = −K_i E_i q − C_i E_i q̇ + F_i.
        let mut kq = [[0.0; NQ]; NQ];
        let mut cq = [[0.0; NQ]; NQ];
        for i in 0..4 {
            let e = stroke(i);
            for r in 0..NQ {
                for c in 0..NQ {
                    kq[r][c] += spring[i] * e[r] * e[c];
                    cq[r][c] += damper[i] * e[r] * e[c];
                }
            }
            kq[ZU[i]][ZU[i]] += v.kt;
        }
        kq[PHI][PHI] -= v.mb * v.g * v.hr; // + Mb g Hr φ in eq (2)
        kq[THETA][THETA] -= v.mb * v.g * v.hp; // + Mb g Hp θ in eq (3)

        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, N_INPUTS);
        for r in 0..NQ {
            a[(r, NQ + r)] = 1.0;
            for c in 0..NQ {
                a[(NQ + r, c)] = -kq[r][c] / mass[r];
                a[(NQ + r, NQ + c)] = -cq[r][c] / mass[r];
            }
        }
        for i in 0..4 {
            b[(NQ + ZU[i], INPUT_ZR[i])] = v.kt / mass[ZU[i]];
            let e = stroke(i);
            for r in 0..NQ {
                b[(NQ + r, INPUT_F[i])] = e[r] / mass[r];
            }
        }

        // --- passengers, eqs (7)–(12), (14); one-way coupling ----------------------
        let mut prow: [Option<PassengerRows>; 4] = [None; 4];
        for (k, seat) in self.seats.iter().enumerate() {
            let Some(off) = passenger_offsets[k] else {
                continue;
            };
            let rows = passenger_rows(&seat.passenger);
            let p = seat_rows(seat, v.hr, v.hp);
            for i in 0..NP {
                a[(off + i, off + NP + i)] = 1.0;
                let r = off + NP + i;
                for j in 0..2 * NP {
                    a[(r, off + j)] = rows[i][j];
                }
                for (axis, prow_axis) in p.iter().enumerate() {
                    for c in 0..NQ {
                        a[(r, c)] += rows[i][12 + axis] * prow_axis[c];
                        a[(r, NQ + c)] += rows[i][15 + axis] * prow_axis[c];
                    }
                }
            }
            prow[k] = Some(rows);
        }

        // --- outputs ---------------------------------------------------------------
        let mut c = DMatrix::zeros(N_OUTPUTS, n);
        let mut d = DMatrix::zeros(N_OUTPUTS, N_INPUTS);
        let mut output_names = Vec::with_capacity(N_OUTPUTS);
        let mut feed = Vec::with_capacity(N_OUTPUTS);
        // Output row = Σ w_r · (row r of A, row r of B), i.e. a combination of state derivatives.
        let mut push_acc = |name: String,
                            combo: &[(usize, f64)],
                            ft: Feedthrough,
                            c: &mut DMatrix<f64>,
                            d: &mut DMatrix<f64>| {
            let o = output_names.len();
            for &(r, w) in combo {
                for j in 0..n {
                    c[(o, j)] += w * a[(r, j)];
                }
                for j in 0..N_INPUTS {
                    d[(o, j)] += w * b[(r, j)];
                }
            }
            output_names.push(name);
            feed.push(ft);
        };
        for i in 0..4 {
            let g = corner(i);
            let combo: Vec<(usize, f64)> =
                [ZCG, PHI, THETA].iter().map(|&q| (NQ + q, g[q])).collect();
            push_acc(
                format!("a{}", i + 1),
                &combo,
                Feedthrough::Forces,
                &mut c,
                &mut d,
            );
        }
        push_acc(
            "cog.az".into(),
            &[(NQ + ZCG, 1.0)],
            Feedthrough::Forces,
            &mut c,
            &mut d,
        );
        push_acc(
            "cog.roll_acc".into(),
            &[(NQ + PHI, 1.0)],
            Feedthrough::Forces,
            &mut c,
            &mut d,
        );
        push_acc(
            "cog.pitch_acc".into(),
            &[(NQ + THETA, 1.0)],
            Feedthrough::Forces,
            &mut c,
            &mut d,
        );
        for (k, seat) in self.seats.iter().enumerate() {
            let s = k + 1;
            let p = seat_rows(seat, v.hr, v.hp);
            for (axis, name) in ["ax", "ay", "az"].iter().enumerate() {
                let combo: Vec<(usize, f64)> = [ZCG, PHI, THETA]
                    .iter()
                    .map(|&q| (NQ + q, p[axis][q]))
                    .collect();
                push_acc(
                    format!("seat{s}.{name}"),
                    &combo,
                    Feedthrough::Forces,
                    &mut c,
                    &mut d,
                );
            }
            let (body, head): ([Combo; 3], [Combo; 3]) = match passenger_offsets[k] {
                Some(off) => {
                    let r = &seat.passenger.r;
                    let acc = |q: usize| off + NP + q;
                    (
                        [
                            vec![(acc(XB), 1.0)],
                            vec![(acc(YB), 1.0)],
                            vec![(acc(ZB), 1.0)],
                        ],
                        [
                            vec![(acc(XB), 1.0), (acc(THETAH), r[1])], // ẍ_h = ẍ_b + r2 θ̈_h
                            vec![(acc(YB), 1.0), (acc(PHIH), r[0])],   // ÿ_h = ÿ_b + r1 φ̈_h
                            vec![(acc(ZH), 1.0)],                      // z̈_h
                        ],
                    )
                }
                None => Default::default(),
            };
            for (axis, name) in ["ax", "ay", "az"].iter().enumerate() {
                push_acc(
                    format!("body{s}.{name}"),
                    &body[axis],
                    Feedthrough::None,
                    &mut c,
                    &mut d,
                );
            }
            for (axis, name) in ["ax", "ay", "az"].iter().enumerate() {
                push_acc(
                    format!("head{s}.{name}"),
                    &head[axis],
                    Feedthrough::None,
                    &mut c,
                    &mut d,
                );
            }
        }
        // Strokes, tire deformations, sprung vertical velocity: direct state/input maps.
        let mut names_tail = Vec::new();
        let mut feed_tail = Vec::new();
        let mut o = output_names.len();
        for i in 0..4 {
            let e = stroke(i);
            for (q, &w) in e.iter().enumerate() {
                c[(o, q)] = w;
            }
            names_tail.push(format!("zs{}", i + 1));
            feed_tail.push(Feedthrough::None);
            o += 1;
        }
        for i in 0..4 {
            c[(o, ZU[i])] = -1.0;
            d[(o, INPUT_ZR[i])] = 1.0;
            names_tail.push(format!("zt{}", i + 1));
            feed_tail.push(Feedthrough::Road(INPUT_ZR[i]));
            o += 1;
        }
        c[(o, NQ + ZCG)] = 1.0;
        names_tail.push("vcg".into());
        feed_tail.push(Feedthrough::None);
        output_names.extend(names_tail);
        feed.extend(feed_tail);
        if output_names.len() != N_OUTPUTS {
            return Err(ModelError::DimensionMismatch {
                what: "outputs",
                expected: N_OUTPUTS,
                found: output_names.len(),
            });
        }
        let direct_feedthrough = feed
            .iter()
            .map(|f| match f {
                Feedthrough::None => Vec::new(),
                Feedthrough::Forces => INPUT_F.to_vec(),
                Feedthrough::Road(i) => vec![*i],
            })
            .collect();

        let mut state_names: Vec<String> =
            VEHICLE_COORD_NAMES.iter().map(|s| s.to_string()).collect();
        state_names.extend(VEHICLE_COORD_NAMES.iter().map(|s| format!("{s}_dot")));
        for (k, off) in passenger_offsets.iter().enumerate() {
            if off.is_some() {
                let s = k + 1;
                state_names.extend(
                    PASSENGER_COORD_NAMES
                        .iter()
                        .map(|q| format!("passenger{s}.{q}")),
                );
                state_names.extend(
                    PASSENGER_COORD_NAMES
                        .iter()
                        .map(|q| format!("passenger{s}.{q}_dot")),
                );
            }
        }

        let plant = LinearPlant {
            a,
            b,
            c,
            d,
            state_names,
            input_names: INPUT_NAMES.iter().map(|s| s.to_string()).collect(),
            output_names,
            direct_feedthrough,
            passenger_offsets,
            params: *self,
        };
        if plant
            .a
            .iter()
            .chain(plant.b.iter())
            .chain(plant.c.iter())
            .chain(plant.d.iter())
            .any(|x| !x.is_finite())
        {
            return Err(ModelError::Numerical(
                "non-finite plant matrix entry".into(),
            ));
        }
        Ok(plant)
    }
}

fn find(names: &[String], name: &str) -> Result<usize, ModelError> {
    names
        .iter()
        .position(|n| n == name)
        .ok_or_else(|| ModelError::UnknownName(name.to_string()))
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), ModelError> {
    if expected == found {
        Ok(())
    } else {
        Err(ModelError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

impl LinearPlant {
    /// Number of states n.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs (8).
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs (52).
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }
    /// Index of an output by name, e.g. `"head1.az"`.
    pub fn output_index(&self, name: &str) -> Result<usize, ModelError> {
        find(&self.output_names, name)
    }
    /// Index of an input by name, e.g. `"F3"`.
    pub fn input_index(&self, name: &str) -> Result<usize, ModelError> {
        find(&self.input_names, name)
    }
    /// Index of a state by name, e.g. `"passenger1.zh"` or `"theta_dot"`.
    pub fn state_index(&self, name: &str) -> Result<usize, ModelError> {
        find(&self.state_names, name)
    }

    /// `dx = A x + B u` (no allocation).
    pub fn derivatives(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        dx: &mut DVector<f64>,
    ) -> Result<(), ModelError> {
        check_len("x", self.n_states(), x.len())?;
        check_len("u", self.n_inputs(), u.len())?;
        check_len("dx", self.n_states(), dx.len())?;
        dx.gemv(1.0, &self.a, x, 0.0);
        dx.gemv(1.0, &self.b, u, 1.0);
        Ok(())
    }

    /// `y = C x + D u` (no allocation).
    pub fn outputs(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        y: &mut DVector<f64>,
    ) -> Result<(), ModelError> {
        check_len("x", self.n_states(), x.len())?;
        check_len("u", self.n_inputs(), u.len())?;
        check_len("y", self.n_outputs(), y.len())?;
        y.gemv(1.0, &self.c, x, 0.0);
        y.gemv(1.0, &self.d, u, 1.0);
        Ok(())
    }

    /// Equilibrium state for a constant input: `x = −A⁻¹ B u`.
    pub fn static_state(&self, u: &DVector<f64>) -> Result<DVector<f64>, ModelError> {
        check_len("u", self.n_inputs(), u.len())?;
        let rhs = -(&self.b * u);
        self.a
            .clone()
            .lu()
            .solve(&rhs)
            .ok_or_else(|| ModelError::Numerical("A is singular: no static solution".into()))
    }

    /// Eigenvalues of A, in no particular order (see [`eigenvalues`]).
    pub fn eigenvalues(&self) -> Result<Vec<Complex<f64>>, ModelError> {
        eigenvalues(&self.a)
    }
}

/// Eigenvalues of a square matrix, in no particular order.
///
/// Method: Parlett–Reinsch balancing (nalgebra `balance_parlett_reinsch`, a power-of-2
/// diagonal similarity that leaves the eigenvalues unchanged), then faer's eigenvalue
/// routine (`faer::Mat::eigenvalues`: Hessenberg reduction and the Francis double-shift /
/// multishift QR iteration on the real Schur form, pure Rust). faer is used because
/// nalgebra's real Schur iteration does not converge on the 53- and 61-state H∞
/// generalized plants and closed loops built from this model (measured in the hinf README,
/// section "Eigenvalues: what is used and why"). A non-finite result, or a panic inside
/// faer, is reported as an error.
///
/// References: B. N. Parlett, C. Reinsch, Numer. Math. 13 (1969) 293–304; K. Braman,
/// R. Byers, R. Mathias, SIAM J. Matrix Anal. Appl. 23 (2002) 929–973.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ModelError> {
    check_len("square matrix", m.nrows(), m.ncols())?;
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ModelError::Numerical("non-finite matrix entry".into()));
    }
    let n = m.nrows();
    let mut balanced = m.clone();
    nalgebra::linalg::balancing::balance_parlett_reinsch(&mut balanced);
    let fm = faer::Mat::<f64>::from_fn(n, n, |i, j| balanced[(i, j)]);
    let ev = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        fm.eigenvalues::<faer::complex_native::c64>()
    }))
    .map_err(|_| ModelError::Numerical("eigenvalue iteration failed".into()))?;
    if ev.len() != n || ev.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(ModelError::Numerical(
            "eigenvalue iteration did not converge".into(),
        ));
    }
    Ok(ev.iter().map(|z| Complex::new(z.re, z.im)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn vehicle_entries_match_equations() {
        let p = PlantParams::default();
        let v = p.vehicle;
        let pl = p.build().unwrap();
        let acc = |q: usize| NQ + q;
        // (1): Mb z̈cg = −2(Kf+Kr) zcg + ...
        assert!(rel(pl.a[(acc(ZCG), ZCG)], -2.0 * (v.kf + v.kr) / v.mb) < 1e-15);
        // (2): roll stiffness less the gravity term Mb g Hr
        let kroll = 2.0 * (v.kf * (v.tf / 2.0).powi(2) + v.kr * (v.tr / 2.0).powi(2));
        assert!(rel(pl.a[(acc(PHI), PHI)], -(kroll - v.mb * v.g * v.hr) / v.ir) < 1e-14);
        // (3): pitch damping and gravity
        let cpitch = 2.0 * (v.cf * v.lf * v.lf + v.cr * v.lr * v.lr);
        assert!(rel(pl.a[(acc(THETA), NQ + THETA)], -cpitch / v.ip) < 1e-14);
        // (4): wheel 3 sees Kr + Kt and is pulled by the body corner 3 (+Tr/2 φ, +Lr θ)
        assert!(rel(pl.a[(acc(ZU[2]), ZU[2])], -(v.kr + v.kt) / v.mt) < 1e-15);
        assert!(rel(pl.a[(acc(ZU[2]), PHI)], v.kr * v.tr / 2.0 / v.mt) < 1e-15);
        assert!(rel(pl.a[(acc(ZU[2]), THETA)], v.kr * v.lr / v.mt) < 1e-15);
        // actuator: +F on the body, −F on the wheel
        assert!(rel(pl.b[(acc(ZCG), INPUT_F[0])], 1.0 / v.mb) < 1e-15);
        assert!(rel(pl.b[(acc(ZU[0]), INPUT_F[0])], -1.0 / v.mt) < 1e-15);
        assert!(rel(pl.b[(acc(PHI), INPUT_F[3])], -v.tr / 2.0 / v.ir) < 1e-15);
        assert!(rel(pl.b[(acc(ZU[1]), INPUT_ZR[1])], v.kt / v.mt) < 1e-15);
    }

    #[test]
    fn passenger_entries_match_equations() {
        let p = PlantParams::default();
        let v = p.vehicle;
        let s = p.seats[1];
        let pp = s.passenger;
        let pl = p.build().unwrap();
        let off = pl.passenger_offsets[1].unwrap();
        let acc = |q: usize| off + NP + q;
        let mhbh = pp.mh / (pp.mb + pp.mh);
        // (11): φ̈_h row, coefficient of y_b: m_hbh r1 (−2 kp5) / Ihr
        let want = mhbh * pp.r[0] * (-2.0 * pp.kp[4]) / pp.ihr;
        assert!(rel(pl.a[(acc(PHIH), off + YB)], want) < 1e-14);
        // (11): coefficient of φ: through y_p = −(Hr+pz) φ (2 kp5 m_hbh r1) and nothing else
        let want = mhbh * pp.r[0] * 2.0 * pp.kp[4] * (-(v.hr + s.pz)) / pp.ihr;
        assert!(rel(pl.a[(acc(PHIH), PHI)], want) < 1e-14);
        // (12): θ̈_h row, coefficient of ẋ_b: −m_hbh r2 (−2 cp4) / Ihp
        let want = -mhbh * pp.r[1] * (-2.0 * pp.cp[3]) / pp.ihp;
        assert!(rel(pl.a[(acc(THETAH), off + NP + XB)], want) < 1e-14);
        // (12): coefficient of θ_h: [−kp2 + m_hbh r2 kp2 / r4] / Ihp
        let want = (-pp.kp[1] + mhbh * pp.r[1] * pp.kp[1] / pp.r[3]) / pp.ihp;
        assert!(rel(pl.a[(acc(THETAH), off + THETAH)], want) < 1e-14);
        // (9): z̈_b from the seat: kp3 (zcg + py φ − px θ) / mb
        assert!(rel(pl.a[(acc(ZB), PHI)], pp.kp[2] * s.py / pp.mb) < 1e-14);
        assert!(rel(pl.a[(acc(ZB), NQ + THETA)], -pp.cp[2] * s.px / pp.mb) < 1e-14);
        // (10): z̈_h coefficient of θ_h: −(−kp2)/r3 / mh
        assert!(rel(pl.a[(acc(ZH), off + THETAH)], pp.kp[1] / pp.r[2] / pp.mh) < 1e-14);
        // (7): ẍ_b from x_p = (Hp + pz) θ
        let want = 2.0 * pp.kp[3] * (v.hp + s.pz) / (pp.mb + pp.mh);
        assert!(rel(pl.a[(acc(XB), THETA)], want) < 1e-14);
        // one-way coupling: no vehicle row depends on a passenger state
        for r in 0..N_VEHICLE_STATES {
            for c in N_VEHICLE_STATES..pl.n_states() {
                assert_eq!(pl.a[(r, c)], 0.0);
            }
        }
        // no input acts on a passenger directly
        for r in N_VEHICLE_STATES..pl.n_states() {
            assert!(pl.b.row(r).iter().all(|&x| x == 0.0));
        }
    }

    #[test]
    fn head_outputs_use_lever_arms() {
        let p = PlantParams::default();
        let pl = p.build().unwrap();
        let off = pl.passenger_offsets[0].unwrap();
        let r = p.seats[0].passenger.r;
        let hx = pl.output_index("head1.ax").unwrap();
        let bx = pl.output_index("body1.ax").unwrap();
        for j in 0..pl.n_states() {
            let want = pl.a[(off + NP + XB, j)] + r[1] * pl.a[(off + NP + THETAH, j)];
            assert!((pl.c[(hx, j)] - want).abs() <= 1e-12 * want.abs().max(1.0));
            assert_eq!(pl.c[(bx, j)], pl.a[(off + NP + XB, j)]);
        }
        let hy = pl.output_index("head1.ay").unwrap();
        let j = off + YB;
        let want = pl.a[(off + NP + YB, j)] + r[0] * pl.a[(off + NP + PHIH, j)];
        assert!((pl.c[(hy, j)] - want).abs() <= 1e-12 * want.abs());
    }

    #[test]
    fn eigenvalues_of_known_matrix() {
        let m = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -4.0, 0.0, 0.0, 0.0, 0.0, -3.0]);
        let mut ev = eigenvalues(&m).unwrap();
        ev.sort_by(|a, b| a.im.partial_cmp(&b.im).unwrap());
        assert!((ev[0] - Complex::new(0.0, -2.0)).norm() < 1e-12);
        assert!((ev[1] - Complex::new(-3.0, 0.0)).norm() < 1e-12);
        assert!((ev[2] - Complex::new(0.0, 2.0)).norm() < 1e-12);
        assert!(eigenvalues(&DMatrix::zeros(2, 3)).is_err());
    }
}
