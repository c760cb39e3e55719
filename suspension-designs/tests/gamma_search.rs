//! The γ search does not depend on rounding-level changes of its inputs: two K_w1 of the
//! Occupants design 2e-10 apart (two builds' tunings), synthesized for the controller FMU's
//! 2 ms sample period with the shipped γ_opt as the hint, take the same single γ test just
//! above the frequency-wise Parrott bound, which is the lower end of the bracket. The two
//! candidate frequencies of a nearly undamped pole (1e-14 apart) are taken as one; without
//! that, the bracket of the bound's peak misses the peak for one of the two K_w1 (the bound
//! comes out 0.13 % low, the test above it is infeasible) and its synthesis takes 6 γ tests.
//!
//! Without the verification (`hinf::Options::verify = false`, as the controller FMU's
//! candidates are synthesized) that test is left to `hinf::confirm_gamma_opt` and the
//! controller computed straight away; on the paper's plant it is the controller of the
//! verified synthesis.

use suspension_designs::design::{synthesize_loop, Kind};
use suspension_designs::{Design, Weights};

#[test]
fn nearby_kw1_take_the_same_gamma_tests() {
    let w = Weights::default();
    let runs: Vec<(usize, f64)> = [
        (17287.540158812273, 1708.1890885424807),
        (17287.540162829573, 1708.189088939324),
    ]
    .iter()
    .map(|&(kw1, hint)| {
        let opts = hinf::Options {
            gamma_hint: Some(hint),
            verify: false,
            ..hinf::Options::default()
        };
        let s = synthesize_loop(
            Design::Occupants,
            Kind::Sampled { dt: 0.002 },
            1,
            &w,
            kw1,
            &opts,
        )
        .unwrap();
        let mut sol = s.solution.clone();
        // the search: the controller's γ, margin·γ_P(1 + tol/2), the test at γ_P(1 + tol/2)
        // left; made, it is feasible and the controller stands
        assert!(!sol.gamma_opt_tested);
        assert_eq!(sol.iterations.len(), 1);
        assert_eq!(sol.gamma, 1.01 * sol.gamma_opt);
        let replaced =
            hinf::confirm_gamma_opt(&s.plant, &mut sol, 4, 4, &hinf::Options::default()).unwrap();
        assert!(!replaced && sol.gamma_opt_tested, "{:?}", sol.iterations);
        assert_eq!(sol.controller.a, s.solution.controller.a);
        // the bracket (γ_P, γ_P(1 + tol/2)] of the default tol = 1e-4
        let width = sol.gamma_opt / sol.gamma_lower - 1.0;
        assert!(width > 0.0 && width <= 0.5e-4 * (1.0 + 1e-9), "{width}");
        (sol.iterations.len(), sol.gamma_opt)
    })
    .collect();
    assert_eq!(runs[0].0, 2, "{runs:?}");
    assert_eq!(runs[1].0, 2, "{runs:?}");
    assert!((runs[0].1 / runs[1].1 - 1.0).abs() < 1e-6, "{runs:?}");
}

/// The deferred test on the paper's plants: the candidate (`verify: false`) has the γ_opt and
/// γ of the verified synthesis, and its controller differs from that one's no more than a
/// rounding-level change of the problem changes it (K_w1 × (1 + 1e-13): 7e-6 of the largest
/// gain for Passenger at 0.5 rad/s, where the controller is that sensitive; the deferred
/// controller's Riccati solutions start from other Cayley parameters), for the Passenger
/// and Occupants designs at the controller FMU's 5 ms.
#[test]
fn deferred_test_gives_the_verified_controller() {
    let w = Weights::default();
    // the largest entry of the difference of two controllers' frequency responses over
    // 0.1..316 rad/s, and the largest entry of the first's
    let differ = |a: &hinf::StateSpace, b: &hinf::StateSpace| -> (f64, f64) {
        let (ra, rb) = (
            hinf::FreqResponse::new(a).unwrap(),
            hinf::FreqResponse::new(b).unwrap(),
        );
        let (mut diff, mut peak) = (0.0f64, 0.0f64);
        for i in 0..=40 {
            let omega = 10f64.powf(-1.0 + 3.5 * i as f64 / 40.0);
            let (ga, gb) = (ra.freqresp(omega).unwrap(), rb.freqresp(omega).unwrap());
            peak = peak.max(ga.iter().map(|z| z.norm()).fold(0.0, f64::max));
            diff = diff.max((&ga - &gb).iter().map(|z| z.norm()).fold(0.0, f64::max));
        }
        (diff, peak)
    };
    for (d, kw1) in [(Design::Passenger, 133373.7), (Design::Occupants, 17283.2)] {
        let kind = Kind::Sampled { dt: 0.005 };
        let lazy_opts = hinf::Options {
            verify: false,
            ..hinf::Options::default()
        };
        let opts = hinf::Options::default();
        let full = synthesize_loop(d, kind, 1, &w, kw1, &opts).unwrap();
        let nudged = synthesize_loop(d, kind, 1, &w, kw1 * (1.0 + 1e-13), &opts).unwrap();
        let mut lazy = synthesize_loop(d, kind, 1, &w, kw1, &lazy_opts).unwrap();
        assert!(full.solution.gamma_opt_tested && !lazy.solution.gamma_opt_tested);
        assert_eq!(full.solution.iterations.len(), 1);
        assert!(!suspension_designs::design::verify_design(&mut lazy, &w, false).unwrap());
        let (f, l) = (&full.solution, &lazy.solution);
        assert!(l.gamma_opt_tested);
        assert_eq!(
            (l.gamma_opt, l.gamma_lower, l.gamma),
            (f.gamma_opt, f.gamma_lower, f.gamma)
        );
        let (diff, peak) = differ(&f.controller, &l.controller);
        let (rounding, _) = differ(&f.controller, &nudged.solution.controller);
        assert!(
            diff <= 10.0 * rounding.max(1e-12 * peak),
            "{d:?}: {diff:e} against {rounding:e} of {peak:e}"
        );
    }
}
