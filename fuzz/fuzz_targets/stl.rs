//! STL files through graspy's reader, cleaner and analysis (graspy_core::fuzzing::mesh_file).
#![no_main]

use graspy_core::mesh::MeshFormat;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| graspy_core::fuzzing::mesh_file(MeshFormat::Stl, data));
