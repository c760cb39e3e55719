//! Tests of the `hinfsyn` binary.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hinfsyn"))
}

fn tmp(name: &str, content: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hinf-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

#[test]
fn help_and_errors() {
    let o = bin().arg("--help").output().unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("--nmeas"));
    let o = bin().output().unwrap();
    assert!(!o.status.success());
    let o = bin()
        .args(["/nonexistent.json", "--nmeas", "1", "--ncon", "1"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read"));
    let p = tmp(
        "bad.json",
        r#"{"A": [[1, 2]], "B": [[1]], "C": [[1]], "D": [[0]]}"#,
    );
    let o = bin()
        .arg(&p)
        .args(["--nmeas", "1", "--ncon", "1"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    eprintln!("{}", String::from_utf8_lossy(&o.stderr));
    // assumption violation is reported on stderr
    let p = tmp(
        "d12.json",
        r#"{"A": [[-1]], "B": [[1, 1]], "C": [[1], [1]], "D": [[0, 0], [1, 0]]}"#,
    );
    let o = bin()
        .arg(&p)
        .args(["--nmeas", "1", "--ncon", "1"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("D12"));
}

#[test]
fn scalar_plant_and_static_plant() {
    // DGKF scalar plant of tests/synthesis.rs: gamma_opt = 1 + sqrt(3)
    let p = tmp(
        "scalar.json",
        r#"{"A": [[1]], "B": [[1, 0, 1]], "C": [[1], [0], [1]],
            "D": [[0, 0, 0], [0, 0, 1], [0, 1, 0]]}"#,
    );
    let out = p.with_file_name("scalar_out.json");
    let o = bin()
        .arg(&p)
        .args(["--nmeas", "1", "--ncon", "1", "--tol", "1e-6", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let g = v["gamma_opt"].as_f64().unwrap();
    assert!((g - (1.0 + 3f64.sqrt())).abs() < 1e-5, "{g}");
    assert!(v["controller"]["A"].is_array());
    assert!(v["iterations"].as_array().unwrap().len() > 5);
    assert!(v["elapsed_s"].as_f64().unwrap() >= 0.0);
    let tests = v["iterations"].as_array().unwrap().len();
    // the same with a gamma hint near the optimum: same gamma_opt, fewer tests
    let o = bin()
        .arg(&p)
        .args([
            "--nmeas",
            "1",
            "--ncon",
            "1",
            "--tol",
            "1e-6",
            "--gamma-hint",
            "2.75",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let h: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((h["gamma_opt"].as_f64().unwrap() - g).abs() < 1e-5);
    assert!(h["iterations"].as_array().unwrap().len() < tests);
    for bad in ["0", "-1", "nan", "x"] {
        let o = bin()
            .arg(&p)
            .args(["--nmeas", "1", "--ncon", "1", "--gamma-hint", bad])
            .output()
            .unwrap();
        assert!(!o.status.success());
        assert!(String::from_utf8_lossy(&o.stderr).contains("--gamma-hint"));
    }
    // --riccati schur: the ordered Schur method for every equation, same gamma_opt;
    // a bad method is a named error
    let o = bin()
        .arg(&p)
        .args([
            "--nmeas",
            "1",
            "--ncon",
            "1",
            "--tol",
            "1e-6",
            "--riccati",
            "schur",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((s["gamma_opt"].as_f64().unwrap() - g).abs() < 1e-5);
    let reasons: Vec<&str> = s["iterations"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|r| r["reason"].as_str())
        .filter(|r| r.starts_with("ok"))
        .collect();
    assert!(!reasons.is_empty() && reasons.iter().all(|r| r.contains("X by schur")));
    let o = bin()
        .arg(&p)
        .args(["--nmeas", "1", "--ncon", "1", "--riccati", "qz"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--riccati must be auto or schur"));
    // static plant (no states, empty matrices): z = 0.5 w + u, y = w + 0.3 u
    let p = tmp(
        "static.json",
        r#"{"A": [], "B": [], "C": [], "D": [[0.5, 1], [1, 0.3]]}"#,
    );
    let o = bin()
        .arg(&p)
        .args(["--nmeas", "1", "--ncon", "1"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // u = -0.5/(1 - 0.15)... the static problem can reach 0: u = -0.5 w exactly via K
    assert!(v["closed_loop_norm"].as_f64().unwrap() <= v["gamma"].as_f64().unwrap() * (1.0 + 1e-6));
}
