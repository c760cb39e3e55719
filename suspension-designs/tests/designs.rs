//! Every design rebuilt from scratch (synthesis and K_w1 tuning), checked against the
//! requirements: stable loops (continuous, and sampled at 1 ms), verified norms, 1000 N RMS
//! force, the Passenger design's advantage for the head of passenger 1, and robustness to
//! the loop delay, sensor bias and the car.

use hinf::linalg::spectral_radius;
use hinf::{hinf_norm, StateSpace};
use std::sync::OnceLock;
use suspension_designs::analysis::{evaluation_system, SampledLoop};
use suspension_designs::design::{wk, DesignRecord};
use suspension_designs::pipeline::tune_designs;
use suspension_designs::robustness::{dc_gain, max_abs, DC_GAIN_BOUND, DELAYS};
use suspension_designs::{Design, Weights};
use vehicle_model::PlantParams;

const DT: f64 = 1e-3;

fn designs() -> &'static Vec<(DesignRecord, DesignRecord)> {
    static D: OnceLock<Vec<(DesignRecord, DesignRecord)>> = OnceLock::new();
    D.get_or_init(|| {
        let w = Weights::default();
        tune_designs(&Design::ALL, &w, DT, &|s| eprintln!("{s}")).unwrap()
    })
}

fn verify_norm(r: &DesignRecord) {
    let cl = r.plant.lft(&r.synthesized_controller, 4, 4).unwrap();
    let (norm, _) = hinf_norm(&cl, 1e-6).unwrap();
    assert!(
        norm <= r.gamma * (1.0 + 1e-6),
        "{:?} {:?}: ‖T‖∞ = {norm} > γ = {}",
        r.design,
        r.kind,
        r.gamma
    );
    assert!(r.gamma >= r.gamma_opt && r.gamma <= 1.02 * r.gamma_opt);
    assert!(
        (norm - r.closed_loop_norm).abs() <= 1e-4 * norm,
        "recorded norm {} vs {norm}",
        r.closed_loop_norm
    );
}

#[test]
fn loops_are_stable_norms_verified_and_forces_at_1000_n() {
    for (c, s) in designs() {
        assert!(
            c.closed_loop_pole_bound < 0.0,
            "{:?} continuous: max Re = {}",
            c.design,
            c.closed_loop_pole_bound
        );
        assert!(
            s.closed_loop_pole_bound < 1.0,
            "{:?} discrete: ρ = {}",
            s.design,
            s.closed_loop_pole_bound
        );
        assert!(
            s.cosim_spectral_radius_1ms < 1.0,
            "{:?}: the 1 ms co-simulated loop",
            s.design
        );
        verify_norm(c);
        verify_norm(s);
        for r in [c, s] {
            assert!(
                (r.stats.rms_force_n - 1000.0).abs() <= 10.0,
                "{:?} {:?}: {} N",
                r.design,
                r.kind,
                r.stats.rms_force_n
            );
        }
    }
}

#[test]
fn passenger_design_reduces_head1_below_the_cog_design() {
    let d = designs();
    let get = |x: Design| d.iter().find(|(c, _)| c.design == x).unwrap();
    let (pc, ps) = get(Design::Passenger);
    let (cc, cs) = get(Design::VehicleCoG);
    // weighted_rms[3] = head1.az (ISO 2631-1 Wk)
    assert!(
        pc.stats.weighted_rms[3] < cc.stats.weighted_rms[3],
        "continuous: {} vs {}",
        pc.stats.weighted_rms[3],
        cc.stats.weighted_rms[3]
    );
    assert!(
        ps.stats.weighted_rms[3] < cs.stats.weighted_rms[3],
        "discrete: {} vs {}",
        ps.stats.weighted_rms[3],
        cs.stats.weighted_rms[3]
    );
}

/// Propagates the sampled loop x+ = A x from a fixed start and returns log10 of the growth
/// of ‖x‖ over `n` samples (renormalized every step, so divergence does not overflow).
fn log_growth(lp: &SampledLoop, n: usize) -> f64 {
    let nt = lp.a.nrows();
    let mut x = nalgebra::DVector::from_fn(nt, |i, _| ((i * 7919 % 97) as f64 / 97.0) - 0.5);
    x /= x.norm();
    let mut log = 0.0;
    for _ in 0..n {
        x = &lp.a * &x;
        let nx = x.norm();
        log += nx.log10();
        x /= nx;
    }
    log
}

#[test]
fn continuous_controllers_at_1ms_with_zero_order_hold_versus_discrete() {
    let w = Weights::default();
    let eval = evaluation_system(&PlantParams::default(), &w, Some(&wk().unwrap())).unwrap();
    for (c, s) in designs() {
        let kz: StateSpace = hinf::c2d_zoh(&c.controller, DT).unwrap();
        let lc = SampledLoop::new(&eval, &kz, DT).unwrap();
        let rho = spectral_radius(&lc.a).unwrap();
        let g = log_growth(&lc, 20_000);
        // whichever is true: a spectral radius above 1 means the 20 s run diverges
        if rho > 1.0 + 1e-6 {
            assert!(g > 3.0, "{:?}: ρ = {rho} but log10 growth {g}", c.design);
            eprintln!(
                "{:?}: continuous controller at 1 ms (ZOH) diverges: ρ = {rho:.4}",
                c.design
            );
        } else {
            assert!(g < 1.0, "{:?}: ρ = {rho} but log10 growth {g}", c.design);
            eprintln!(
                "{:?}: continuous controller at 1 ms (ZOH) is stable: ρ = {rho:.6}",
                c.design
            );
        }
        assert!((rho - c.cosim_spectral_radius_1ms).abs() < 1e-9 * rho.max(1.0));
        let ld = SampledLoop::new(&eval, &s.controller, DT).unwrap();
        assert!(spectral_radius(&ld.a).unwrap() < 1.0);
        // bounded and decaying: the loop matrix is far from normal (the Passenger loop's
        // transient from this start reaches 10^1.7 after 20 s), so judge it over 60 s
        let gd = log_growth(&ld, 60_000);
        eprintln!(
            "{:?}: discrete loop, log10 growth over 60 s {gd:.3}",
            s.design
        );
        assert!(
            gd < 0.0,
            "{:?}: the discrete controller's loop decays (log10 growth over 60 s {gd})",
            s.design
        );
    }
}

#[test]
fn robust_to_loop_delay_sensor_bias_and_the_car() {
    let w = Weights::default();
    let eval = evaluation_system(&PlantParams::default(), &w, Some(&wk().unwrap())).unwrap();
    for (_, s) in designs() {
        let delays = s.loop_delays.as_ref().unwrap();
        assert_eq!(delays.iter().map(|d| d.delay).collect::<Vec<_>>(), DELAYS);
        for d in delays {
            assert!(
                d.spectral_radius < 1.0,
                "{:?}: unstable with a loop delay of {} samples (ρ = {})",
                s.design,
                d.delay,
                d.spectral_radius
            );
            // the loop at another delay uses the same controller: the force stays near 1000 N
            let f = d.rms_force_n.unwrap();
            assert!(
                (f - 1000.0).abs() < 100.0,
                "{:?} delay {}: {f} N",
                s.design,
                d.delay
            );
        }
        // the nominal delay is the loop the design was tuned on
        let nominal = &delays[1];
        assert!((nominal.rms_force_n.unwrap() - s.stats.rms_force_n).abs() < 1e-9 * 1000.0);
        let lp = SampledLoop::with_delay(&eval, &s.controller, DT, 1).unwrap();
        assert_eq!(lp.a, SampledLoop::new(&eval, &s.controller, DT).unwrap().a);
        // zero at DC: a sensor bias commands no steady force
        let dc = max_abs(&dc_gain(&s.controller).unwrap());
        assert!(
            dc < DC_GAIN_BOUND,
            "{:?}: DC gain {dc} N per m/s² (bound {DC_GAIN_BOUND})",
            s.design
        );
        // the car: stable over the grid for the masters users run (Jacobi and sequential)
        for g in s.car_grid.as_ref().unwrap() {
            eprintln!(
                "{:?}: car grid at delay {}: worst ρ {:.6} ({}), {} unstable",
                s.design,
                g.delay,
                g.worst_spectral_radius,
                g.worst_car,
                g.unstable.len()
            );
            if g.delay <= 1 {
                assert!(
                    g.unstable.is_empty(),
                    "{:?} delay {}: unstable for {:?}",
                    s.design,
                    g.delay,
                    g.unstable
                );
            }
        }
        let corners = s.car_corners.as_ref().unwrap();
        assert_eq!(corners.len(), 16);
        assert!(corners
            .iter()
            .all(|c| c.spectral_radius < 1.0 && c.head1_weighted_rms.is_some()));
    }
}

/// The Occupants design weighs both front heads (z1 has two rows: the generalized plant has
/// one output more than the Passenger design's), and at equal force it lowers the larger of
/// the two heads below what the Passenger design (head 1 only) and the Vehicle CoG design
/// (both heads through the body) leave, each head well below the passive car.
#[test]
fn occupants_design_lowers_both_front_heads() {
    let ds = designs();
    let get = |d: Design| ds.iter().find(|(c, _)| c.design == d).unwrap();
    let (_, occ) = get(Design::Occupants);
    let (_, pas) = get(Design::Passenger);
    let (_, cog) = get(Design::VehicleCoG);
    assert_eq!(occ.plant.c.nrows(), pas.plant.c.nrows() + 1);
    let heads = |r: &DesignRecord| (r.stats.weighted_rms[3], r.stats.weighted_rms[6]);
    let larger = |r: &DesignRecord| heads(r).0.max(heads(r).1);
    let (h1, h2) = heads(occ);
    let w = Weights::default();
    let (passive, _, _) = suspension_designs::design::passive(&w, DT).unwrap();
    assert!(h1 < 0.4 * passive.weighted_rms[3] && h2 < 0.4 * passive.weighted_rms[6]);
    assert!(
        (h1 / h2 - 1.0).abs() < 0.01,
        "symmetric car, equal weights: {h1} {h2}"
    );
    assert!(
        larger(occ) < 0.5 * larger(pas),
        "{} vs {}",
        larger(occ),
        larger(pas)
    );
    assert!(
        larger(occ) < 0.5 * larger(cog),
        "{} vs {}",
        larger(occ),
        larger(cog)
    );
}

/// Any occupancy in the design options: a positive weight on a rear head seats a passenger
/// there in the Occupants design's plant and adds that head to z1; the synthesis (fixed K_w1)
/// then weighs three heads and its sampled loop is stable.
#[test]
fn occupants_design_takes_any_occupancy() {
    use suspension_designs::design::design_at;
    use suspension_designs::plant::design_plant_params;
    let w = Weights {
        occupants_head3: 1.0,
        ..Weights::default()
    };
    assert_eq!(
        Design::Occupants.z1_outputs(&w),
        vec![("head1.az", 1.0), ("head2.az", 1.0), ("head3.az", 1.0)]
    );
    let seats = design_plant_params(Design::Occupants, &w).seats;
    assert_eq!(
        seats.iter().map(|s| s.occupied).collect::<Vec<_>>(),
        vec![true, true, true, false]
    );
    let r = design_at(
        Design::Occupants,
        suspension_designs::design::Kind::Sampled { dt: DT },
        &w,
        2e4,
    )
    .unwrap();
    assert_eq!(r.plant.c.nrows(), 3 + 5 + 8);
    assert!(r.cosim_spectral_radius_1ms < 1.0);
    let bad = Weights {
        occupants_head1: 0.0,
        occupants_head2: 0.0,
        ..Weights::default()
    };
    assert!(bad.validate().is_err());
}
