//! The evaluation of a sampled design with the shared evaluation plants
//! ([`EvaluationPlants`], each car sampled once, every loop once) gives what the functions
//! that close one loop at a time give.

use suspension_designs::analysis::{evaluation_system, SampledLoop, SampledPlant, SIGNALS};
use suspension_designs::design::{
    evaluate, evaluate_with, synthesize_design, wk, EvaluationPlants, Kind,
};
use suspension_designs::robustness::{corner_stats, delay_stats, grid_stability, DELAYS};
use suspension_designs::{Design, Weights};
use vehicle_model::{PlantParams, Subject};

const DT: f64 = 1e-3;

fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * a.abs().max(b.abs()),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn shared_plants_give_the_per_loop_results() {
    let w = Weights::default();
    // the shipped Seat design's K_w1
    let s = synthesize_design(
        Design::SeatPosition,
        Kind::Sampled { dt: DT },
        &w,
        31879.8,
        None,
    )
    .unwrap();
    let k = s.implemented.clone();
    let plants = EvaluationPlants::new(&w, DT, 2).unwrap();
    let r = evaluate_with(s.clone(), &plants, 2).unwrap();
    let wk = wk().unwrap();
    let eval = evaluation_system(&PlantParams::default(), &w, Some(&wk)).unwrap();

    // the nominal loop
    let lp = SampledLoop::new(&eval, &k, DT).unwrap();
    let st = lp.stats(true).unwrap();
    close(r.stats.rms_force_n, st.rms_force_n, 1e-12, "RMS force");
    for (a, b) in r.stats.weighted_rms.iter().zip(&st.weighted_rms) {
        close(*a, *b, 1e-12, "weighted RMS");
    }
    // two eigenvalue routines (the Schur form of the balanced loop, the Hessenberg QR of the
    // loop as it is): 1.5e-12 apart here
    close(
        r.cosim_spectral_radius_1ms,
        lp.spectral_radius().unwrap(),
        1e-10,
        "spectral radius",
    );
    // the loop closed on a plant sampled once is the loop sampled for it
    let sp = SampledPlant::new(&eval, DT).unwrap();
    for d in DELAYS {
        let a = SampledLoop::close(&sp, &k, d).unwrap();
        let b = SampledLoop::with_delay(&eval, &k, DT, d).unwrap();
        assert_eq!(
            (a.a, a.q, a.c_f, a.c_s),
            (b.a, b.q, b.c_f, b.c_s),
            "delay {d}"
        );
    }

    // the subjects in either seat
    let head = |name: &str| SIGNALS.iter().position(|s| *s == name).unwrap();
    let rows = [head("head1.az"), head("head2.az")];
    let recorded = [
        r.robustness_head1_weighted_rms.unwrap(),
        r.robustness_head2_weighted_rms.unwrap(),
    ];
    for seat in 0..2 {
        for (i, subj) in Subject::ALL.into_iter().enumerate() {
            let mut p = PlantParams::default();
            p.seats[seat].passenger = subj.passenger();
            let ev = evaluation_system(&p, &w, Some(&wk)).unwrap();
            let direct = SampledLoop::new(&ev, &k, DT).unwrap().stats(true).unwrap();
            close(
                recorded[seat][i],
                direct.weighted_rms[rows[seat]],
                1e-12,
                &format!("{subj:?} in seat {}", seat + 1),
            );
        }
    }

    // the delays, the grid and the corners: the same numbers as their own functions
    assert_eq!(
        r.loop_delays.as_ref().unwrap(),
        &delay_stats(&eval, &k, DT, &DELAYS).unwrap()
    );
    // the grid: at the design delay a car's radius comes from its statistics loop (with the
    // Wk filters, whose poles lie further in), i.e. the same eigenvalues from another
    // matrix's Schur form: equal to a few ulps (3e-15 relative measured), the rest exact
    let own = grid_stability(&w, &k, DT, &DELAYS).unwrap();
    let grid = r.car_grid.as_ref().unwrap();
    assert_eq!(grid.len(), own.len());
    for (g, o) in grid.iter().zip(&own) {
        assert_eq!(
            (g.delay, &g.worst_car, &g.unstable),
            (o.delay, &o.worst_car, &o.unstable)
        );
        close(
            g.worst_spectral_radius,
            o.worst_spectral_radius,
            1e-12,
            &format!("grid radius at delay {}", g.delay),
        );
    }
    assert_eq!(
        r.car_corners.as_ref().unwrap(),
        &corner_stats(&w, &wk, &k, DT).unwrap()
    );

    // on one thread, and with plants sampled for this evaluation alone: the same record
    let one = evaluate_with(s.clone(), &EvaluationPlants::new(&w, DT, 1).unwrap(), 1).unwrap();
    let alone = evaluate(s.clone(), &w).unwrap();
    for x in [&one, &alone] {
        assert_eq!(x.stats, r.stats);
        assert_eq!(x.car_grid, r.car_grid);
        assert_eq!(x.car_corners, r.car_corners);
        assert_eq!(x.loop_delays, r.loop_delays);
        assert_eq!(x.psd_head1_4_7hz, r.psd_head1_4_7hz);
    }

    // plants sampled at another period are refused
    let other = EvaluationPlants::new(&w, 2e-3, 2).unwrap();
    let e = evaluate_with(s, &other, 2).unwrap_err().to_string();
    assert!(e.contains("0.002"), "{e}");
}
