//! The files the designs are shipped in: the controller FMU's resource file and the
//! per-design records of `dist/designs/`.

use crate::design::DesignRecord;
use crate::weights::Design;
use hinf::io::ss_to_json;
use hinf::realization::schur_coordinates;
use serde_json::{json, Value};

/// Format tag of the controller FMU's resource file.
pub const RESOURCE_FORMAT: &str = "hinf-suspension-controllers/1";

/// The record of one design without matrices.
pub fn record_json(r: &DesignRecord) -> Value {
    serde_json::to_value(r).unwrap_or(Value::Null)
}

/// `dist/designs/<design>.json`: both generalized plants (in the `hinfsyn` input format,
/// nmeas = ncon = 4), both controllers and both records.
pub fn design_file(cont: &DesignRecord, disc: &DesignRecord) -> Value {
    json!({
        "design": cont.design.fmu_name(),
        "nmeas": 4,
        "ncon": 4,
        "continuous": {
            "generalized_plant": ss_to_json(&cont.plant),
            "controller": ss_to_json(&cont.controller),
            "record": record_json(cont),
        },
        "discrete": {
            "generalized_plant": ss_to_json(&disc.plant),
            "controller": ss_to_json(&disc.controller),
            "record": record_json(disc),
        },
    })
}

/// `coordinates` of a controller of the resource file written in its balanced real Schur
/// coordinates ([`hinf::realization::schur_coordinates`]; quasi-upper-triangular A).
pub const SCHUR: &str = "schur";
/// `coordinates` of a controller of the resource file written as synthesized (its Schur form
/// was refused).
pub const AS_SYNTHESIZED: &str = "as_synthesized";

/// The controller FMU's resource file: the discrete controllers of the designs at one sample
/// period, with their K_w1 and γ, each in the coordinates the FMU runs it in (`coordinates`):
/// its balanced real Schur coordinates ([`SCHUR`]; one sample then touches about half the
/// entries of the dense form) where [`schur_coordinates`] accepts them, as synthesized
/// ([`AS_SYNTHESIZED`]) where it refuses them. The design files keep the synthesized
/// realization.
pub fn resource_file(dt: f64, discs: &[&DesignRecord]) -> Value {
    let mut designs = serde_json::Map::new();
    for r in discs {
        let (controller, coordinates) = match schur_coordinates(&r.controller) {
            Some(m) => (m, SCHUR),
            None => (r.controller.clone(), AS_SYNTHESIZED),
        };
        designs.insert(
            r.design.fmu_name().to_string(),
            json!({
                "kw1": r.kw1,
                "gamma": r.gamma,
                "gamma_opt": r.gamma_opt,
                "rms_force_n": r.stats.rms_force_n,
                "controller": ss_to_json(&controller),
                "coordinates": coordinates,
            }),
        );
    }
    json!({
        "format": RESOURCE_FORMAT,
        "sample_period": dt,
        "weights": serde_json::to_value(discs.first().map(|r| r.weights)).unwrap_or(Value::Null),
        "designs": designs,
    })
}

/// Parses a design name as used by the FMU (`Passenger`, `SeatPosition`, `VehicleCoG`) or by
/// the files (`passenger`, `seat`, `cog`).
pub fn parse_design(s: &str) -> Option<Design> {
    Design::ALL
        .into_iter()
        .find(|d| d.fmu_name() == s || d.key() == s)
}
