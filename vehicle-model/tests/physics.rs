//! Physics checks of the vehicle–passenger plant. Run with `--nocapture` to see the
//! measured numbers (modal frequencies, transmissibility peak, eigenvalues).

use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use vehicle_model::*;

const TWO_PI: f64 = 2.0 * PI;

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

/// Undamped natural frequencies [Hz] from the eigenvalues ±jω of an undamped A
/// (one value per conjugate pair).
fn undamped_freqs(a: &DMatrix<f64>) -> Vec<f64> {
    let ev = eigenvalues(a).unwrap();
    let scale = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    for l in &ev {
        assert!(
            l.re.abs() <= 1e-7 * scale.max(1.0),
            "undamped system has eigenvalue {l}"
        );
    }
    sorted(
        ev.iter()
            .filter(|l| l.im > 0.0)
            .map(|l| l.im / TWO_PI)
            .collect(),
    )
}

fn undamped_params(all_seats: bool) -> PlantParams {
    let mut p = PlantParams::default();
    p.vehicle.cf = 0.0;
    p.vehicle.cr = 0.0;
    p.vehicle.g = 0.0;
    for s in p.seats.iter_mut() {
        s.passenger.cp = [0.0; 6];
        s.occupied = all_seats;
    }
    p
}

/// Simulates with the exact ZOH stepper; returns the outputs y_k = C x_k + D u_k.
fn simulate_zoh(
    plant: &LinearPlant,
    h: f64,
    steps: usize,
    u_of_t: impl Fn(f64) -> DVector<f64>,
) -> (Vec<DVector<f64>>, DVector<f64>) {
    let zoh = ZohDiscretization::new(&plant.a, &plant.b, h).unwrap();
    let mut x = DVector::zeros(plant.n_states());
    let mut s = DVector::zeros(plant.n_states());
    let mut y = DVector::zeros(plant.n_outputs());
    let mut out = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let u = u_of_t(k as f64 * h);
        plant.outputs(&x, &u, &mut y).unwrap();
        out.push(y.clone());
        if k < steps {
            zoh.step(&mut x, &u, &mut s).unwrap();
        }
    }
    (out, x)
}

fn sin_inputs(t: f64) -> DVector<f64> {
    DVector::from_row_slice(&[
        0.01 * (TWO_PI * 1.3 * t).sin(),
        0.008 * (TWO_PI * 2.1 * t + 0.3).sin(),
        0.006 * (TWO_PI * 5.7 * t + 1.0).sin(),
        0.004 * (TWO_PI * 11.0 * t + 2.0).sin(),
        500.0 * (TWO_PI * 0.9 * t).sin(),
        -300.0 * (TWO_PI * 4.3 * t + 0.5).sin(),
        200.0 * (TWO_PI * 6.5 * t).cos(),
        400.0 * (TWO_PI * 12.5 * t + 0.2).sin(),
    ])
}

#[test]
fn sizes_and_names() {
    let plant = PlantParams::default().build().unwrap();
    assert_eq!(plant.n_states(), 38); // 14 + 2 × 12 (two front passengers)
    assert_eq!(plant.n_inputs(), 8);
    assert_eq!(plant.n_outputs(), 52);
    assert_eq!(plant.output_names[0], "a1");
    assert_eq!(plant.output_index("cog.az").unwrap(), 4);
    assert_eq!(plant.output_index("seat1.ax").unwrap(), 7);
    assert_eq!(plant.output_index("head1.az").unwrap(), 15);
    assert_eq!(plant.output_index("seat2.ax").unwrap(), 16);
    assert_eq!(plant.output_index("zs1").unwrap(), 43);
    assert_eq!(plant.output_index("zt4").unwrap(), 50);
    assert_eq!(plant.output_index("vcg").unwrap(), 51);
    assert_eq!(plant.input_index("F1").unwrap(), 4);
    assert_eq!(plant.state_index("theta_dot").unwrap(), 13);
    assert_eq!(plant.state_index("passenger1.xb").unwrap(), 14);
    assert_eq!(plant.state_index("passenger2.thetah_dot").unwrap(), 37);
    assert!(plant.state_index("passenger3.xb").is_err());
    assert!(matches!(
        plant.output_index("nope"),
        Err(ModelError::UnknownName(_))
    ));
    assert_eq!(plant.passenger_offsets, [Some(14), Some(26), None, None]);
    let all = {
        let mut p = PlantParams::default();
        p.seats.iter_mut().for_each(|s| s.occupied = true);
        p.build().unwrap()
    };
    assert_eq!(all.n_states(), 14 + 4 * 12);
    let none = {
        let mut p = PlantParams::default();
        p.seats.iter_mut().for_each(|s| s.occupied = false);
        p.build().unwrap()
    };
    assert_eq!(none.n_states(), 14);
    assert_eq!(none.output_names, plant.output_names);
}

#[test]
fn unoccupied_seat_rows_are_zero_and_seat_rows_are_not() {
    let plant = PlantParams::default().build().unwrap();
    for k in [3, 4] {
        for part in ["body", "head"] {
            for ax in ["ax", "ay", "az"] {
                let o = plant.output_index(&format!("{part}{k}.{ax}")).unwrap();
                assert!(plant.c.row(o).iter().all(|&v| v == 0.0));
                assert!(plant.d.row(o).iter().all(|&v| v == 0.0));
            }
        }
        for ax in ["ax", "ay", "az"] {
            let o = plant.output_index(&format!("seat{k}.{ax}")).unwrap();
            assert!(plant.c.row(o).amax() > 0.0);
        }
    }
}

#[test]
fn zero_inputs_keep_outputs_at_zero() {
    let plant = PlantParams::default().build().unwrap();
    let (ys, x) = simulate_zoh(&plant, 1e-3, 1000, |_| DVector::zeros(8));
    assert!(ys.iter().all(|y| y.iter().all(|&v| v == 0.0)));
    assert!(x.iter().all(|&v| v == 0.0));
    let mut rk = Rk4::new(&plant.a, &plant.b, 1e-4).unwrap();
    let mut x = DVector::zeros(plant.n_states());
    for _ in 0..100 {
        rk.step(&mut x, &DVector::zeros(8), 1e-3).unwrap();
    }
    assert!(x.iter().all(|&v| v == 0.0));
}

#[test]
fn direct_feedthrough_is_exact_and_structural() {
    let p = PlantParams::default();
    let v = p.vehicle;
    let plant = p.build().unwrap();
    for o in 0..plant.n_outputs() {
        let deps = &plant.direct_feedthrough[o];
        for j in 0..8 {
            if !deps.contains(&j) {
                assert_eq!(plant.d[(o, j)], 0.0, "{} / {}", plant.output_names[o], j);
            }
        }
        let name = &plant.output_names[o];
        let expect: Vec<usize> =
            if name.starts_with('a') || name.starts_with("cog.") || name.starts_with("seat") {
                INPUT_F.to_vec()
            } else if let Some(i) = name.strip_prefix("zt") {
                vec![i.parse::<usize>().unwrap() - 1]
            } else {
                vec![]
            };
        assert_eq!(deps, &expect, "{name}");
        // With the default parameters every structural entry is also numerically non-zero.
        for &j in deps {
            assert!(plant.d[(o, j)] != 0.0, "{name} / {j}");
        }
    }
    // Exact values (hand-derived): a force F1 between body and wheel 1 accelerates corner 1
    // by F1 (1/Mb + (Tf/2)²/Ir + Lf²/Ip), corner 2 by F1 (1/Mb − (Tf/2)²/Ir + Lf²/Ip).
    let a1 = plant.output_index("a1").unwrap();
    let a2 = plant.output_index("a2").unwrap();
    let q = (v.tf / 2.0).powi(2) / v.ir;
    let d11 = 1.0 / v.mb + q + v.lf * v.lf / v.ip;
    let d21 = 1.0 / v.mb - q + v.lf * v.lf / v.ip;
    assert!((plant.d[(a1, 4)] - d11).abs() < 1e-18);
    assert!((plant.d[(a2, 4)] - d21).abs() < 1e-18);
    // Rear force F3 at corner 1: 1/Mb + (Tf/2)(Tr/2)/Ir − Lf Lr/Ip.
    let d13 = 1.0 / v.mb + v.tf * v.tr / 4.0 / v.ir - v.lf * v.lr / v.ip;
    assert!((plant.d[(a1, 6)] - d13).abs() < 1e-18);
    // seat 1 vertical: z_p = zcg + py φ − px θ; F2 contribution nearly cancels (MODEL.md).
    let s1 = plant.output_index("seat1.az").unwrap();
    let ds12 = 1.0 / v.mb - 0.4 * v.tf / 2.0 / v.ir - (0.04) * (-v.lf) / v.ip;
    assert!((plant.d[(s1, 5)] - ds12).abs() < 1e-18);
    println!(
        "D seat1.az: F1 {:.4e}, F2 {:.4e}, F3 {:.4e}, F4 {:.4e} [m/s² per N]",
        plant.d[(s1, 4)],
        plant.d[(s1, 5)],
        plant.d[(s1, 6)],
        plant.d[(s1, 7)]
    );
    let zt3 = plant.output_index("zt3").unwrap();
    assert_eq!(plant.d[(zt3, 2)], 1.0);
    for part in ["body", "head"] {
        for ax in ["ax", "ay", "az"] {
            let o = plant.output_index(&format!("{part}1.{ax}")).unwrap();
            assert!(plant.d.row(o).iter().all(|&x| x == 0.0));
        }
    }
}

/// Body modes with rigid tires, no damping, g = 0.
///
/// With the wheels pinned to the road (Kt → ∞) the body is a rigid plate on four springs.
/// Roll decouples by left–right symmetry: Ir φ̈ = −Σ K_i (T_i/2)² φ
///   ⇒ f_roll = sqrt(2 (Kf (Tf/2)² + Kr (Tr/2)²) / Ir) / 2π = sqrt(73 499.7/600)/2π ≈ 1.762 Hz.
/// Heave and pitch couple through K_hp = Σ K_i l_i = 2 (−Kf Lf + Kr Lr) = 2080 N:
///   M = diag(Mb, Ip), K = [[2(Kf+Kr), K_hp], [K_hp, 2(Kf Lf² + Kr Lr²)]]
///     = [[128 000, 2080], [2080, 250 670.4]],
///   uncoupled 1.306 Hz / 1.455 Hz; the 2×2 problem det(K − ω² M) = 0 is solved exactly.
/// Finite Kt = 1e10 N/m leaves a relative error of about K/(2 Kt) ≈ 2e-6 in the frequency.
#[test]
fn rigid_tire_body_modes() {
    let mut p = undamped_params(false);
    p.vehicle.kt = 1e10;
    let v = p.vehicle;
    let plant = p.build().unwrap();
    let f = undamped_freqs(&plant.a);
    assert_eq!(f.len(), 7);
    let roll =
        (2.0 * (v.kf * (v.tf / 2.0).powi(2) + v.kr * (v.tr / 2.0).powi(2)) / v.ir).sqrt() / TWO_PI;
    let khh = 2.0 * (v.kf + v.kr);
    let khp = 2.0 * (-v.kf * v.lf + v.kr * v.lr);
    let kpp = 2.0 * (v.kf * v.lf * v.lf + v.kr * v.lr * v.lr);
    // det([[khh − w Mb, khp], [khp, kpp − w Ip]]) = 0, w = ω²
    let qa = v.mb * v.ip;
    let qb = -(khh * v.ip + kpp * v.mb);
    let qc = khh * kpp - khp * khp;
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let w_lo = (-qb - disc) / (2.0 * qa);
    let w_hi = (-qb + disc) / (2.0 * qa);
    let heave = w_lo.sqrt() / TWO_PI;
    let pitch = w_hi.sqrt() / TWO_PI;
    let body = &f[0..3];
    println!(
        "rigid-tire body modes [Hz]: library {:.4} {:.4} {:.4}; hand: heave {heave:.4}, pitch {pitch:.4}, roll {roll:.4}",
        body[0], body[1], body[2]
    );
    assert!((heave - 1.3063).abs() < 5e-4 && (pitch - 1.4552).abs() < 5e-4);
    assert!((roll - 1.7617).abs() < 5e-4);
    for (lib, hand) in body.iter().zip([heave, pitch, roll]) {
        assert!((lib - hand).abs() / hand < 1e-5, "{lib} vs {hand}");
    }
    // The four wheel modes are near sqrt(Kt/Mt)/2π ≈ 2251 Hz.
    for &w in &f[3..] {
        assert!(w > 2000.0);
    }
}

/// Wheel hop with the real tire: a wheel between the (much heavier, slower) body and the
/// road sees K_i + Kt ⇒ f = sqrt((K+Kt)/Mt)/2π = 12.18 Hz front, 12.14 Hz rear.
#[test]
fn wheel_hop_modes() {
    let p = undamped_params(false);
    let v = p.vehicle;
    let plant = p.build().unwrap();
    let f = undamped_freqs(&plant.a);
    let front = ((v.kf + v.kt) / v.mt).sqrt() / TWO_PI;
    let rear = ((v.kr + v.kt) / v.mt).sqrt() / TWO_PI;
    println!(
        "real-tire modes [Hz]: body {:.4} {:.4} {:.4}, wheel {:.4} {:.4} {:.4} {:.4} (hand front {front:.4}, rear {rear:.4})",
        f[0], f[1], f[2], f[3], f[4], f[5], f[6]
    );
    for &w in &f[3..] {
        assert!((12.0..14.0).contains(&w), "{w}");
        assert!((w - front).abs() / front < 0.01 || (w - rear).abs() / rear < 0.01);
    }
    // Body modes with the tires in series are lower than on rigid tires.
    assert!(f[0] > 1.1 && f[0] < 1.3063);
}

/// Passenger alone on a clamped seat (x_p = y_p = z_p = 0), no damping. From eqs (7)–(12)
/// with the damping terms removed, M q̈ = −K q for q = [xb, yb, zb, zh, φh, θh]:
///   M = diag(mb+mh, mb+mh, mb, mh, Ihr, Ihp), m_hbh = mh/(mb+mh),
///   K rows:
///   (7)  [2kp4, 0, 0, 0, 0, kp2/r4]
///   (8)  [0, 2kp5, 0, 0, −kp6/r5, 0]
///   (9)  [0, 0, kp3+kp1, −kp1, 0, kp2/r3]
///   (10) [0, 0, −kp1, kp1, 0, −kp2/r3]
///   (11) [0, 2 kp5 m_hbh r1, 0, 0, kp6 (1 − m_hbh r1/r5), 0]
///   (12) [−2 kp4 m_hbh r2, 0, −kp1 r3, kp1 r3, 0, kp2 (1 − m_hbh r2/r4)]
/// ω² are the eigenvalues of M⁻¹K (not symmetric: the coupling is the paper's one-sided
/// form), all real and positive.
#[test]
fn seat_fixed_passenger_modes() {
    let p = PassengerParams::default();
    let [kp1, kp2, kp3, kp4, kp5, kp6] = p.kp;
    let [r1, r2, r3, r4, r5, _] = p.r;
    let mbh = p.mb + p.mh;
    let m = p.mh / mbh;
    #[rustfmt::skip]
    let k = DMatrix::from_row_slice(6, 6, &[
        2.0 * kp4, 0.0, 0.0, 0.0, 0.0, kp2 / r4,
        0.0, 2.0 * kp5, 0.0, 0.0, -kp6 / r5, 0.0,
        0.0, 0.0, kp3 + kp1, -kp1, 0.0, kp2 / r3,
        0.0, 0.0, -kp1, kp1, 0.0, -kp2 / r3,
        0.0, 2.0 * kp5 * m * r1, 0.0, 0.0, kp6 * (1.0 - m * r1 / r5), 0.0,
        -2.0 * kp4 * m * r2, 0.0, -kp1 * r3, kp1 * r3, 0.0, kp2 * (1.0 - m * r2 / r4),
    ]);
    let minv = DMatrix::from_diagonal(&DVector::from_row_slice(&[
        1.0 / mbh,
        1.0 / mbh,
        1.0 / p.mb,
        1.0 / p.mh,
        1.0 / p.ihr,
        1.0 / p.ihp,
    ]));
    let w2 = eigenvalues(&(minv * k)).unwrap();
    let hand = sorted(
        w2.iter()
            .map(|l| {
                assert!(l.im.abs() < 1e-9 * l.re.abs() && l.re > 0.0, "{l}");
                l.re.sqrt() / TWO_PI
            })
            .collect(),
    );

    // Library: the passenger-1 block of the full plant's A (seat clamped = vehicle states 0).
    let mut pp = undamped_params(false);
    pp.seats[0].occupied = true;
    let plant = pp.build().unwrap();
    let off = plant.passenger_offsets[0].unwrap();
    let block = plant.a.view((off, off), (12, 12)).into_owned();
    let lib = undamped_freqs(&block);
    println!("seat-fixed passenger modes [Hz]: hand {hand:.4?}, library {lib:.4?}");
    assert_eq!(lib.len(), 6);
    for (a, b) in lib.iter().zip(&hand) {
        assert!((a - b).abs() / b < 1e-9, "{a} vs {b}");
    }
    // The standalone seat-driven model gives the same block (with damping too).
    let sd = PassengerParams::default().seat_driven().unwrap();
    let plant = PlantParams::default().build().unwrap();
    let block = plant.a.view((14, 14), (12, 12)).into_owned();
    assert!((block - &sd.a).amax() < 1e-12);
    let max_re = eigenvalues(&sd.a)
        .unwrap()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    println!("damped seat-fixed passenger: max Re(λ) = {max_re:.4}");
    assert!(max_re < 0.0);
}

fn mirror_input(u: &DVector<f64>) -> DVector<f64> {
    DVector::from_row_slice(&[u[1], u[0], u[3], u[2], u[5], u[4], u[7], u[6]])
}

/// Mirror image of an output name and its sign under left–right reflection.
fn mirror_output(name: &str) -> (String, f64) {
    let swap = |c: char| match c {
        '1' => '2',
        '2' => '1',
        '3' => '4',
        '4' => '3',
        c => c,
    };
    if name == "cog.roll_acc" {
        return (name.into(), -1.0);
    }
    if name.starts_with("cog.") || name == "vcg" {
        return (name.into(), 1.0);
    }
    let mirrored: String = name.chars().map(swap).collect();
    let sign = if name.ends_with(".ay") { -1.0 } else { 1.0 };
    (mirrored, sign)
}

#[test]
fn left_right_mirror() {
    let mut p = PlantParams::default();
    p.seats.iter_mut().for_each(|s| s.occupied = true);
    let plant = p.build().unwrap();
    let (y, _) = simulate_zoh(&plant, 1e-3, 1000, sin_inputs);
    let (ym, _) = simulate_zoh(&plant, 1e-3, 1000, |t| mirror_input(&sin_inputs(t)));
    let mut worst: f64 = 0.0;
    for o in 0..plant.n_outputs() {
        let (mname, sign) = mirror_output(&plant.output_names[o]);
        let om = plant.output_index(&mname).unwrap();
        let scale = y.iter().map(|v| v[o].abs()).fold(0.0, f64::max);
        assert!(scale > 0.0, "{}", plant.output_names[o]);
        for (a, b) in y.iter().zip(&ym) {
            let e = (a[o] - sign * b[om]).abs() / scale;
            worst = worst.max(e);
            assert!(e < 1e-10, "{} vs {mname}: {e}", plant.output_names[o]);
        }
    }
    println!("mirror test: worst relative mismatch {worst:.2e}");
    // The roll outputs are not identically zero for this asymmetric input.
    let roll = plant.output_index("cog.roll_acc").unwrap();
    assert!(y.iter().any(|v| v[roll].abs() > 0.1));
}

fn static_check(plant: &LinearPlant, u: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
    let xs = plant.static_state(u).unwrap();
    let mut ys = DVector::zeros(plant.n_outputs());
    plant.outputs(&xs, u, &mut ys).unwrap();
    // long simulation from rest converges to the same point
    let (yt, xt) = simulate_zoh(plant, 0.01, 3000, |_| u.clone());
    let yl = yt.last().unwrap();
    // Outputs may be all (numerically) zero, e.g. for a pure lift: scale by the states too.
    let err = (yl - &ys).amax() / ys.amax().max(xs.amax());
    println!("static vs 30 s simulation: relative difference {err:.2e}");
    assert!(err < 1e-8, "{err}");
    assert!((xt - &xs).amax() <= 1e-9 * xs.amax());
    (xs, ys)
}

/// Equal actuator forces F on the four wheels, g = 0: each f_si = −K_i z_si + F must vanish
/// (the body is in equilibrium and no force reaches the tires), so z_si = F/K_i, z_ti = 0.
#[test]
fn static_equal_actuator_forces() {
    let mut p = PlantParams::default();
    p.vehicle.g = 0.0;
    let v = p.vehicle;
    let plant = p.build().unwrap();
    let f = 1000.0;
    let u = DVector::from_row_slice(&[0.0, 0.0, 0.0, 0.0, f, f, f, f]);
    let (xs, ys) = static_check(&plant, &u);
    for (i, k) in [v.kf, v.kf, v.kr, v.kr].iter().enumerate() {
        let zs = ys[plant.output_index(&format!("zs{}", i + 1)).unwrap()];
        let zt = ys[plant.output_index(&format!("zt{}", i + 1)).unwrap()];
        assert!((zs - f / k).abs() < 1e-12, "zs{} = {zs}", i + 1);
        assert!(zt.abs() < 1e-12);
        assert!(xs[i].abs() < 1e-12); // wheels stay on the road
    }
    assert!(xs[PHI].abs() < 1e-14);
    // body: zcg − Lf θ = F/Kf and zcg + Lr θ = F/Kr
    let theta = (f / v.kr - f / v.kf) / (v.lf + v.lr);
    let zcg = f / v.kf + v.lf * theta;
    assert!((xs[ZCG] - zcg).abs() < 1e-12 && (xs[THETA] - theta).abs() < 1e-12);
    // passenger 1 follows the seat statically: z_b = z_h = z_p (θ_h = 0 needs no torque)
    let zp = zcg - p.seats[0].px * theta;
    assert!((xs[plant.state_index("passenger1.zh").unwrap()] - zp).abs() < 1e-12);
    // all accelerations and vcg vanish
    for name in ["a1", "cog.az", "head1.az", "seat2.ax", "vcg"] {
        assert!(ys[plant.output_index(name).unwrap()].abs() < 1e-9);
    }
}

/// A uniform road step d lifts everything by d: zcg = zu_i = z_b = z_h = d, no stroke, no
/// tire deflection (gravity enters only through φ and θ, which stay 0).
#[test]
fn static_uniform_road_step() {
    let plant = PlantParams::default().build().unwrap();
    let d = 0.05;
    let u = DVector::from_row_slice(&[d, d, d, d, 0.0, 0.0, 0.0, 0.0]);
    let (xs, ys) = static_check(&plant, &u);
    assert!((xs[ZCG] - d).abs() < 1e-13);
    assert!(xs[PHI].abs() < 1e-14 && xs[THETA].abs() < 1e-14);
    for i in 1..=4 {
        assert!(ys[plant.output_index(&format!("zs{i}")).unwrap()].abs() < 1e-13);
        assert!(ys[plant.output_index(&format!("zt{i}")).unwrap()].abs() < 1e-13);
    }
    for k in 1..=2 {
        for q in ["zb", "zh"] {
            let i = plant.state_index(&format!("passenger{k}.{q}")).unwrap();
            assert!((xs[i] - d).abs() < 1e-13);
        }
        for q in ["xb", "yb", "phih", "thetah"] {
            let i = plant.state_index(&format!("passenger{k}.{q}")).unwrap();
            assert!(xs[i].abs() < 1e-13);
        }
    }
}

fn transmissibility_peak(p: &PassengerParams) -> (f64, f64) {
    let sd = p.seat_driven().unwrap();
    let mut best = (0.0, 0.0);
    let mut f = 0.5;
    while f <= 20.0 {
        let t = sd.transmissibility(f, ZH, 2).unwrap();
        if t > best.1 {
            best = (f, t);
        }
        f += 0.01;
    }
    best
}

#[test]
fn vertical_seat_to_head_transmissibility() {
    let nominal = PassengerParams::default();
    let sd = nominal.seat_driven().unwrap();
    // Static limit: the head follows the seat one to one.
    assert!((sd.transmissibility(0.0, ZH, 2).unwrap() - 1.0).abs() < 1e-12);
    let (f, t) = transmissibility_peak(&nominal);
    println!("nominal |z_h/z_p| peak {t:.3} at {f:.2} Hz");
    assert!((4.0..=7.0).contains(&f), "{f}");
    assert!(t > 1.5);
    // At 20 Hz the head is isolated.
    assert!(sd.transmissibility(20.0, ZH, 2).unwrap() < 1.0);
    for s in Subject::ALL {
        let (f, t) = transmissibility_peak(&s.passenger());
        println!("{s:?}: |z_h/z_p| peak {t:.3} at {f:.2} Hz");
    }
    // Softer subject 2 (kp3 = 57600) peaks lower than the stiffer subject 1 (132000).
    assert!(
        transmissibility_peak(&Subject::Subject2.passenger()).0
            < transmissibility_peak(&Subject::Subject1.passenger()).0
    );
    // Same transfer through the full plant: z_h / z_p with a seat-clamped comparison is
    // the seat-driven model; check its B matrices against the plant's coupling columns.
    let plant = PlantParams::default().build().unwrap();
    let row = plant.state_index("passenger1.zb_dot").unwrap();
    // z̈_b contains kp3/mb · z_p, z_p = zcg + py φ − px θ
    assert!((plant.a[(row, ZCG)] - nominal.kp[2] / nominal.mb).abs() < 1e-12);
    assert!((sd.b_pos[(8, 2)] - nominal.kp[2] / nominal.mb).abs() < 1e-12);
    assert!((sd.b_vel[(8, 2)] - nominal.cp[2] / nominal.mb).abs() < 1e-12);
}

#[test]
fn default_plant_is_stable() {
    let plant = PlantParams::default().build().unwrap();
    let ev = plant.eigenvalues().unwrap();
    assert_eq!(ev.len(), 38);
    let max_re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    println!("default plant (38 states): max Re(λ) = {max_re:.4}");
    assert!(max_re < -0.1, "{max_re}");
    // Sanity of the eigen solver: Σλ = trace(A), and the imaginary parts cancel.
    let sum = ev
        .iter()
        .fold(nalgebra::Complex::new(0.0, 0.0), |s, l| s + l);
    let tr = plant.a.trace();
    assert!((sum.re - tr).abs() < 1e-9 * tr.abs() && sum.im.abs() < 1e-9 * tr.abs());
    // Every λ really is an eigenvalue: A − λI is singular to working precision.
    let norm = plant.a.norm();
    let ac = plant.a.map(|v| nalgebra::Complex::new(v, 0.0));
    for l in &ev {
        let m = &ac - DMatrix::from_diagonal_element(38, 38, *l);
        let smin = m.singular_values().min();
        assert!(smin <= 1e-9 * norm, "{l}: {smin:e}");
    }
    let zeta_min = ev
        .iter()
        .map(|l| -l.re / l.norm())
        .fold(f64::INFINITY, f64::min);
    println!("default plant: smallest damping ratio -Re/|λ| = {zeta_min:.4}");
    assert!(zeta_min > 0.0);
    // Every configuration of seats and subjects is stable too.
    for s in Subject::ALL {
        let mut p = PlantParams::default();
        for seat in p.seats.iter_mut() {
            seat.occupied = true;
            seat.passenger = s.passenger();
        }
        let plant = p.build().unwrap();
        let max_re = plant
            .eigenvalues()
            .unwrap()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        println!(
            "{s:?}, 4 passengers ({} states): max Re(λ) = {max_re:.4}",
            plant.n_states()
        );
        assert!(max_re < 0.0);
    }
}

fn compare_zoh_rk4(plant: &LinearPlant, h_int: f64, tol: f64) -> f64 {
    let h = 1e-3;
    let steps = 1000;
    let (y_zoh, _) = simulate_zoh(plant, h, steps, sin_inputs);
    let mut rk = Rk4::new(&plant.a, &plant.b, h_int).unwrap();
    let mut x = DVector::zeros(plant.n_states());
    let mut y = DVector::zeros(plant.n_outputs());
    let mut y_rk = Vec::new();
    for k in 0..=steps {
        let u = sin_inputs(k as f64 * h);
        plant.outputs(&x, &u, &mut y).unwrap();
        y_rk.push(y.clone());
        rk.step(&mut x, &u, h).unwrap();
    }
    let mut worst: f64 = 0.0;
    for o in 0..plant.n_outputs() {
        let scale = y_zoh.iter().map(|v| v[o].abs()).fold(0.0, f64::max);
        let err = y_zoh
            .iter()
            .zip(&y_rk)
            .map(|(a, b)| (a[o] - b[o]).abs())
            .fold(0.0, f64::max);
        if scale == 0.0 {
            assert_eq!(err, 0.0);
            continue;
        }
        let rel = err / scale;
        assert!(rel < tol, "{}: {rel:e}", plant.output_names[o]);
        worst = worst.max(rel);
    }
    worst
}

#[test]
fn zoh_and_rk4_agree() {
    let plant = PlantParams::default().build().unwrap();
    let w = compare_zoh_rk4(&plant, 1e-4, 1e-6);
    println!("ZOH vs RK4 (h_int 0.1 ms), default plant: worst relative output error {w:.2e}");
    // All four seats occupied, and an internal step that does not divide the 1 ms step
    // (3 full steps of 0.3 ms + a 0.1 ms remainder).
    let mut p = PlantParams::default();
    p.seats.iter_mut().for_each(|s| s.occupied = true);
    let plant = p.build().unwrap();
    let w = compare_zoh_rk4(&plant, 3e-4, 1e-6);
    println!("ZOH vs RK4 (h_int 0.3 ms), 4 passengers: worst relative output error {w:.2e}");
    // One RK4 step per 1 ms communication step just misses 1e-6 (worst about 1.4e-6, e.g.
    // on head2.ax: the fast head dynamics): sub-stepping is needed for 1e-6.
    let w = compare_zoh_rk4(&plant, 1e-3, 1e-5);
    println!("ZOH vs RK4 (h_int 1 ms), 4 passengers: worst relative output error {w:.2e}");
}

#[test]
fn validation_names_the_parameter() {
    let check = |p: PlantParams, name: &str| {
        let e = p.build().unwrap_err();
        match &e {
            ModelError::InvalidParameter { name: n, .. } => assert_eq!(n, name),
            other => panic!("unexpected {other:?}"),
        }
        assert!(e.to_string().contains(name), "{e}");
    };
    let base = PlantParams::default;
    let mut p = base();
    p.vehicle.mb = 0.0;
    check(p, "Mb");
    let mut p = base();
    p.vehicle.kf = f64::NAN;
    check(p, "Kf");
    let mut p = base();
    p.vehicle.cf = -1.0;
    check(p, "Cf");
    let mut p = base();
    p.vehicle.kt = f64::INFINITY;
    check(p, "Kt");
    let mut p = base();
    p.vehicle.tr = -1.5;
    check(p, "Tr");
    let mut p = base();
    p.vehicle.g = -9.81;
    check(p, "g");
    let mut p = base();
    p.seats[0].px = f64::INFINITY;
    check(p, "seat1.px");
    let mut p = base();
    p.seats[3].pz = f64::NAN;
    check(p, "seat4.pz");
    let mut p = base();
    p.seats[1].passenger.kp[2] = -96000.0;
    check(p, "passenger2.kp3");
    let mut p = base();
    p.seats[2].passenger.ihp = 0.0;
    check(p, "passenger3.Ihp");
    let mut p = base();
    p.seats[0].passenger.cp[5] = -0.1;
    check(p, "passenger1.cp6");
    let mut p = base();
    p.seats[0].passenger.r[4] = 0.0;
    check(p, "passenger1.r5");
    let mut p = base();
    p.seats[1].passenger.mh = -7.5;
    check(p, "passenger2.mh");
    // zero damping is allowed
    let mut p = base();
    p.vehicle.cf = 0.0;
    p.seats[0].passenger.cp = [0.0; 6];
    assert!(p.build().is_ok());
}

#[test]
fn subject_presets() {
    assert_eq!(Subject::Nominal.passenger(), PassengerParams::default());
    let s1 = Subject::Subject1.passenger();
    assert_eq!((s1.kp[2], s1.cp[2]), (132000.0, 1150.0));
    let s2 = Subject::Subject2.passenger();
    assert_eq!((s2.kp[2], s2.cp[2]), (57600.0, 960.0));
    let s3 = Subject::Subject3.passenger();
    assert_eq!((s3.kp[2], s3.cp[2]), (96000.0, 2550.0));
    assert_eq!(s3.kp[0], 40000.0);
}
