//! Times `graspy analyze`'s two phases on one mesh file, for profiling:
//! `cargo run --release --example phases -- MESH`.

use std::path::Path;
use std::time::Instant;

use graspy_core::analyze::{analyze, AnalyzeOptions};
use graspy_core::hand::Hand;
use graspy_core::mesh::{LoadOptions, Mesh};

fn main() {
    let path = std::env::args().nth(1).expect("usage: phases MESH");
    let t = Instant::now();
    let mesh = Mesh::load(Path::new(&path), &LoadOptions::default()).expect("load");
    let load = t.elapsed();
    let t = Instant::now();
    let options = AnalyzeOptions::new(Hand::preset("generic").expect("preset"));
    let a = analyze(&mesh, None, &options).expect("analyze");
    let analysis = t.elapsed();
    println!(
        "load {:.3}s  analyze {:.3}s  volume {}",
        load.as_secs_f64(),
        analysis.as_secs_f64(),
        a.volume
    );
}
