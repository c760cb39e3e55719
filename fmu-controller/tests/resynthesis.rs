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

/// What the FMU does for another sample period with the default loop delay: the smallest
/// sensor-noise weight whose loop is stable at delays 0, 1 and 2 (2x the Passenger design's at
/// 2 ms); with 1x only, the unstable controller comes back with radii that say so, and so it
/// does when the search starts above 1x and finds nothing stable.
#[test]
fn another_sample_period_gets_the_smallest_noise_weight_stable_at_every_delay() {
    use suspension_designs::checked::{synthesize_checked, CheckedRequest, NOISE_SCALES};
    let w = Weights::default();
    let dt = 2e-3;
    let with_from = |scales: &[f64], start: usize| {
        synthesize_checked(&CheckedRequest {
            check: checked_delays(DESIGN_DELAY),
            scales: scales.to_vec(),
            start,
            threads: 2,
            ..CheckedRequest::new(Design::Passenger, w, 1.3e5, dt, DESIGN_DELAY)
        })
        .unwrap()
    };
    let with = |scales: &[f64]| with_from(scales, 0);
    let c = with(&NOISE_SCALES);
    assert_eq!(c.noise_scale, 2.0);
    assert!(c.stable(), "{:?}", c.radii);
    let c = with(&NOISE_SCALES[..1]);
    assert_eq!(c.noise_scale, 1.0);
    assert!(!c.stable() && c.radii[0].1 >= 1.0, "{:?}", c.radii);
    // none stable from a later start up: the first scale is synthesized and returned
    let c = with_from(&[1.0, 1.01], 1);
    assert_eq!(c.noise_scale, 1.0);
    assert!(!c.stable(), "{:?}", c.radii);
}

/// The search that starts at a guess finds what the ascending search finds: SeatPosition at
/// 5 ms needs 10x its sensor-noise weight, from the first scale (rounds 1 | 2, 3 | 10, 30), from
/// the FMU's guess (10x, the smallest scale >= 5 ms / 1 ms: 1, 10 | 2, 3) and from the last
/// (1, 30 | 2, 3 | 10); on one thread the same rounds give the same controller to the last
/// bit; a start beyond the scales is an error, not a panic.
#[test]
fn the_noise_scale_search_does_not_depend_on_where_it_starts() {
    use suspension_designs::checked::{
        first_noise_scale, synthesize_checked, CheckedRequest, NOISE_SCALES,
    };
    let w = Weights::default();
    let dt = 5e-3;
    let from = |start: usize, threads: usize| {
        synthesize_checked(&CheckedRequest {
            check: checked_delays(DESIGN_DELAY),
            scales: NOISE_SCALES.to_vec(),
            start,
            threads,
            ..CheckedRequest::new(Design::SeatPosition, w, 31879.8, dt, DESIGN_DELAY)
        })
    };
    let guess = first_noise_scale(&NOISE_SCALES, dt, 1e-3);
    assert_eq!(NOISE_SCALES[guess], 10.0);
    let found: Vec<(f64, f64)> = [0, guess, NOISE_SCALES.len() - 1]
        .into_iter()
        .map(|start| {
            let c = from(start, 2).unwrap();
            assert!(c.stable(), "from {start}: {:?}", c.radii);
            (c.noise_scale, c.synthesized.solution.gamma)
        })
        .collect();
    assert!(found.iter().all(|f| f.0 == 10.0), "{found:?}");
    // the γ hints differ by start, the controllers' γ by no more than the search tolerance
    assert!(
        found.iter().all(|f| (f.1 / found[0].1 - 1.0).abs() <= 2e-4),
        "{found:?}"
    );
    let (one, two) = (from(guess, 1).unwrap(), from(guess, 2).unwrap());
    let (k1, k2) = (&one.synthesized.implemented, &two.synthesized.implemented);
    assert!(k1.a == k2.a && k1.b == k2.b && k1.c == k2.c && k1.d == k2.d);
    assert_eq!(one.rms_force_n.to_bits(), two.rms_force_n.to_bits());
    assert!(from(NOISE_SCALES.len(), 2).is_err());
}
