//! Writes generalized plants as hinfsyn JSON: dump DIR KW1
use suspension_designs::*;
fn main() {
    let dir = std::env::args().nth(1).unwrap();
    let kw1: f64 = std::env::args().nth(2).unwrap().parse().unwrap();
    let w = Weights::default();
    for d in Design::ALL {
        let p = generalized_continuous(d, &w, kw1).unwrap();
        std::fs::write(
            format!("{dir}/{}_cont_kw1_{kw1}.json", d.key()),
            hinf::io::ss_to_json(&p).to_string(),
        )
        .unwrap();
        let p = generalized_discrete(d, &w, kw1, 1e-3).unwrap();
        std::fs::write(
            format!("{dir}/{}_disc_kw1_{kw1}.json", d.key()),
            hinf::io::ss_to_json(&p).to_string(),
        )
        .unwrap();
    }
}
