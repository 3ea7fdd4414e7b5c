//! Hand files, as TOML and as JSON (graspy_core::fuzzing::hand_text).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| graspy_core::fuzzing::hand_text(data));
