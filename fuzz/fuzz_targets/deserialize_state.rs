#![no_main]
//! cargo-fuzz target: see ../../fmu-plant/tests/common/fuzz_driver.rs (the driver is
//! shared with the replay test fmu-plant/tests/fuzz_replay.rs).

#[path = "../../fmu-plant/tests/common/fuzz_driver.rs"]
mod driver;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    driver::deserialize_state(data);
});
