//! Times `graspy analyze`'s phases on one mesh file, for profiling:
//! `cargo run --release --example phases -- MESH`. "read" is the format crate's parse alone
//! (a second read of the file, through the page cache); "load" is the whole `Mesh::load`
//! (read + clean).

use std::path::Path;
use std::time::Instant;

use graspy_core::analyze::{analyze, AnalyzeOptions};
use graspy_core::hand::Hand;
use graspy_core::mesh::{io, LoadOptions, Mesh};

fn main() {
    let path = std::env::args().nth(1).expect("usage: phases MESH");
    let t = Instant::now();
    let raw = io::read_mesh_file(Path::new(&path)).expect("read");
    let read = t.elapsed();
    drop(raw);
    let t = Instant::now();
    let mesh = Mesh::load(Path::new(&path), &LoadOptions::default()).expect("load");
    let load = t.elapsed();
    let t = Instant::now();
    let options = AnalyzeOptions::new(Hand::preset("generic").expect("preset"));
    let a = analyze(&mesh, None, &options).expect("analyze");
    let analysis = t.elapsed();
    println!(
        "read {:.3}s  load {:.3}s  analyze {:.3}s  volume {}",
        read.as_secs_f64(),
        load.as_secs_f64(),
        analysis.as_secs_f64(),
        a.volume
    );
}
