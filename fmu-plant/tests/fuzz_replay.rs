//! Replays the fuzz corpora (`fuzz/corpus/<target>/*`) through the same drivers the cargo-fuzz
//! targets use (`fmu_plant::fuzz_driver`, feature `fuzzing`, which the package's dev-dependency
//! on itself enables for its tests), so every input the fuzzer kept is a regression test case of
//! the normal suite. Fuzzing itself: see `fuzz/README.md`.

use fmu_plant::fuzz_driver as driver;

use std::path::PathBuf;

fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect()
}

fn replay(target: &str, f: fn(&[u8])) {
    let inputs = corpus(target);
    assert!(!inputs.is_empty(), "the corpus of {target} is empty");
    for (p, data) in &inputs {
        let r = std::panic::catch_unwind(|| f(data));
        assert!(r.is_ok(), "{target}: {} fails", p.display());
    }
    eprintln!("{target}: {} corpus inputs replayed", inputs.len());
}

#[test]
fn replay_deserialize_state_corpus() {
    replay("deserialize_state", driver::deserialize_state);
}

#[test]
fn replay_call_sequence_corpus() {
    replay("call_sequence", driver::call_sequence);
}

#[test]
fn drivers_accept_trivial_inputs() {
    for d in [&[][..], &[0], &[1, 2, 3], &[0xff; 64]] {
        driver::deserialize_state(d);
        driver::call_sequence(d);
    }
}
