//! K_w1 of the shipped designs (dist/designs/*.json, tuned to 1000 N RMS force at 1 ms and the
//! Jacobi delay), for the examples that synthesize variants of them.
use suspension_designs::Design;

pub const KW1: [(Design, f64); 4] = [
    (Design::Passenger, 133373.7),
    (Design::SeatPosition, 31879.8),
    (Design::VehicleCoG, 43657.4),
    (Design::Occupants, 17283.2),
];
