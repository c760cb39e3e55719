#![no_main]
//! cargo-fuzz target: the driver is `fmu_plant::fuzz_driver` (fmu-plant/src/fuzz_driver.rs,
//! feature `fuzzing`), shared with the replay test fmu-plant/tests/fuzz_replay.rs.

use fmu_plant::fuzz_driver as driver;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    driver::deserialize_state(data);
});
