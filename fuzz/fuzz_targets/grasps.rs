//! Grasps files (graspy_core::fuzzing::grasps_text).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| graspy_core::fuzzing::grasps_text(data));
