//! The delay check of controllers the FMU synthesizes at initialization (here, not in the
//! unit tests: the syntheses take a second natively and a minute under qemu).

use fmu_controller::controller::checked_delays;
use suspension_designs::analysis::evaluation_system;
use suspension_designs::design::{synthesize_design_with_delay, Kind};
use suspension_designs::robustness::delay_radii;
use suspension_designs::{Design, Weights, DESIGN_DELAY};
use vehicle_model::PlantParams;

/// The Passenger design synthesized for 2 ms (K_w1 near the shipped 1 ms one's) is stable in
/// the Jacobi loop it is synthesized for (delay 1) but not under a sequential master (delay 0:
/// spectral radius 1.016): the case the FMU's warning at initialization is for. Synthesized
/// for that master (`loop_delay` = 0) it is stable there.
#[test]
fn resynthesized_controllers_are_checked_at_the_delays_beside_theirs() {
    let w = Weights::default();
    let dt = 2e-3;
    let eval = evaluation_system(&PlantParams::default(), &w, None).unwrap();
    let radii = |delay| {
        let s = synthesize_design_with_delay(
            Design::Passenger,
            Kind::Sampled { dt },
            delay,
            &w,
            1.3e5,
            None,
        )
        .unwrap();
        delay_radii(&eval, &s.implemented, dt, &checked_delays(delay)).unwrap()
    };
    let r = radii(DESIGN_DELAY);
    assert_eq!(r.iter().map(|x| x.0).collect::<Vec<_>>(), vec![0, 1, 2]);
    assert!(r[1].1 < 1.0, "the design loop: {r:?}");
    assert!(r[0].1 >= 1.0, "a sequential master at 2 ms: {r:?}");
    let r = radii(0);
    assert_eq!(r[0].0, 0);
    assert!(r[0].1 < 1.0, "synthesized for the sequential master: {r:?}");
}

/// What the FMU does for another sample period with the default loop delay: the first
/// sensor-noise weight whose loop is stable at delays 0, 1 and 2 (2x the Passenger design's at
/// 2 ms); with 1x only, the unstable controller comes back with radii that say so.
#[test]
fn another_sample_period_gets_the_first_noise_weight_stable_at_every_delay() {
    use suspension_designs::robustness::{synthesize_checked, NOISE_SCALES};
    let w = Weights::default();
    let dt = 2e-3;
    let check = checked_delays(DESIGN_DELAY);
    let with = |scales: &[f64]| {
        synthesize_checked(
            Design::Passenger,
            dt,
            DESIGN_DELAY,
            &w,
            1.3e5,
            None,
            &check,
            scales,
        )
        .unwrap()
    };
    let c = with(&NOISE_SCALES);
    assert_eq!(c.noise_scale, 2.0);
    assert!(c.stable(), "{:?}", c.radii);
    let c = with(&NOISE_SCALES[..1]);
    assert_eq!(c.noise_scale, 1.0);
    assert!(!c.stable() && c.radii[0].1 >= 1.0, "{:?}", c.radii);
}
