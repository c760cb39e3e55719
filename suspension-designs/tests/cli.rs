//! The `suspension-designs` command line: weights from a file, argument errors.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_suspension-designs"))
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sd-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn weights_file_is_applied_and_recorded() {
    let d = tmp("ok");
    let wf = d.join("w.json");
    std::fs::write(&wf, r#"{"w1_zeta": 1.0}"#).unwrap();
    let o = bin()
        .args([
            "--only",
            "seat",
            "--fixed-kw1",
            "300",
            "--threads",
            "1",
            "--weights",
        ])
        .arg(&wf)
        .arg("--designs")
        .arg(d.join("designs"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("designs/seat.json")).unwrap())
            .unwrap();
    let w = &v["discrete"]["record"]["weights"];
    assert_eq!(w["w1_zeta"], 1.0);
    assert_eq!(w["w1_hz"], 6.4);
}

#[test]
fn bad_arguments_are_named() {
    let d = tmp("bad");
    let wf = d.join("w.json");
    for (content, needle) in [
        (r#"{"w1_zta": 1.0}"#, "unknown field 'w1_zta'"),
        (r#"{"kw2": -400}"#, "kw2 must be a positive"),
        ("not json", "weights:"),
    ] {
        std::fs::write(&wf, content).unwrap();
        let o = bin().arg("--weights").arg(&wf).output().unwrap();
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(needle), "{content}: {e}");
    }
    for (args, needle) in [
        (
            vec!["--weights", "/nonexistent/w.json"],
            "--weights /nonexistent/w.json",
        ),
        (vec!["--threads", "0"], "--threads must be at least 1"),
        (vec!["--only", "bus"], "unknown design 'bus'"),
        (vec!["--dt", "-1"], "--dt must be positive"),
        (vec!["--frobnicate"], "unknown argument"),
    ] {
        let o = bin().args(&args).output().unwrap();
        assert!(!o.status.success(), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(needle), "{args:?}: {e}");
    }
}
