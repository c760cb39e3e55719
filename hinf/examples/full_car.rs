//! Print the 29-state full-car generalized plant (`hinf::test_plants::full_car_plant`, the
//! plant of `tests/full_car.rs`) as JSON
//! (`{"A","B","C","D","nmeas","ncon"}`), e.g. for the slycot cross-check:
//! `cargo run -p hinf --release --example full_car -- 0.3 [29|51] > full_car.json`
//! (29-state plant by default, the 51-state variant with `51`).

use hinf::test_plants::{full_car_plant, full_car_plant_51};

fn main() {
    let beta: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.3);
    let big = std::env::args().nth(2).as_deref() == Some("51");
    let p = if big {
        full_car_plant_51(beta)
    } else {
        full_car_plant(beta)
    }
    .unwrap_or_else(|e| panic!("{e}"));
    let mut v = hinf::io::ss_to_json(&p);
    v["nmeas"] = serde_json::json!(7);
    v["ncon"] = serde_json::json!(4);
    println!("{v}");
}
