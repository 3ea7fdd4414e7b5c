//! Replays every input the fuzz targets found a bug with (`fuzz/regressions/TARGET/`, kept
//! once fixed) and every committed seed (`fuzz/seeds/TARGET/`) through the targets' own checks
//! (`graspy_core::fuzzing`), so a fixed finding stays fixed without a fuzzer or nightly
//! features.

use std::path::{Path, PathBuf};

use graspy_core::fuzzing;
use graspy_core::mesh::MeshFormat;

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

fn target(name: &str) -> fn(&[u8]) {
    match name {
        "obj" => |d| fuzzing::mesh_file(MeshFormat::Obj, d),
        "stl" => |d| fuzzing::mesh_file(MeshFormat::Stl, d),
        "ply" => |d| fuzzing::mesh_file(MeshFormat::Ply, d),
        "clean" => fuzzing::clean_arrays,
        "hand" => fuzzing::hand_text,
        "calibration" => fuzzing::calibration_text,
        "grasps" => fuzzing::grasps_text,
        other => panic!("fuzz/{other}: no such fuzz target"),
    }
}

/// Runs every file of `fuzz/KIND/TARGET/`; returns how many ran.
fn replay(kind: &str) -> usize {
    let mut count = 0;
    let root = fuzz_dir().join(kind);
    let Ok(targets) = std::fs::read_dir(&root) else { return 0 };
    for entry in targets {
        let dir = entry.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        let run = target(dir.file_name().unwrap().to_str().unwrap());
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_file()).collect();
        files.sort();
        for file in files {
            if file.file_name().is_some_and(|n| n == "README.md") {
                continue;
            }
            let data = std::fs::read(&file).unwrap();
            if let Err(panic) = std::panic::catch_unwind(|| run(&data)) {
                let message = panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()));
                panic!("{}: {}", file.display(), message.unwrap_or_default());
            }
            count += 1;
        }
    }
    count
}

#[test]
fn kept_findings_stay_fixed() {
    replay("regressions");
}

#[test]
fn seeds_run_clean() {
    assert!(replay("seeds") >= 30, "the committed seeds are missing");
}
