//! Vertex and face arrays through the mesh cleaner (graspy_core::fuzzing::clean_arrays).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| graspy_core::fuzzing::clean_arrays(data));
