//! The γ search does not depend on rounding-level changes of its inputs: two K_w1 of the
//! Occupants design 2e-10 apart (two builds' tunings), synthesized for the controller FMU's
//! 2 ms sample period with the shipped γ_opt as the hint, take the same single γ test just
//! above the frequency-wise Parrott bound, which is the lower end of the bracket. The two
//! candidate frequencies of a nearly undamped pole (1e-14 apart) are taken as one; without
//! that, the bracket of the bound's peak misses the peak for one of the two K_w1 (the bound
//! comes out 0.13 % low, the test above it is infeasible) and its synthesis takes 6 γ tests.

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
        let s = synthesize_loop(
            Design::Occupants,
            Kind::Sampled { dt: 0.002 },
            1,
            &w,
            kw1,
            Some(hint),
            None,
            false,
        )
        .unwrap();
        let sol = &s.solution;
        // the bracket (γ_P, γ_P(1 + tol/2)] of the default tol = 1e-4
        let width = sol.gamma_opt / sol.gamma_lower - 1.0;
        assert!(width > 0.0 && width <= 0.5e-4 * (1.0 + 1e-9), "{width}");
        (sol.iterations.len(), sol.gamma_opt)
    })
    .collect();
    assert_eq!(runs[0].0, 1, "{runs:?}");
    assert_eq!(runs[1].0, 1, "{runs:?}");
    assert!((runs[0].1 / runs[1].1 - 1.0).abs() < 1e-6, "{runs:?}");
}
