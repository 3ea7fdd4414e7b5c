//! Times `graspy plan`'s core phases on one mesh file, for profiling:
//! `cargo run --release --example plan_phases -- MESH [SAMPLES] [ROTATIONS] [REPEATS] [serial]`.

use std::path::Path;
use std::time::Instant;

use graspy_core::analyze::{analyze, AnalyzeOptions};
use graspy_core::hand::Hand;
use graspy_core::mesh::{LoadOptions, Mesh};
use graspy_core::plan::{analyze_while_indexing, plan, PlanOptions, Weights};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: plan_phases MESH [SAMPLES] [ROTATIONS] [REPEATS]");
    let samples: usize = args.next().map_or(425, |s| s.parse().expect("samples"));
    let rotations: usize = args.next().map_or(4, |s| s.parse().expect("rotations"));
    let repeats: usize = args.next().map_or(5, |s| s.parse().expect("repeats"));
    // "serial": the BVH, then the analysis, timed apart (else both at once, as `graspy plan`).
    let serial = args.next().is_some_and(|s| s == "serial");
    let hand = Hand::preset("generic").expect("preset");
    for _ in 0..repeats {
        let t = Instant::now();
        let mesh = Mesh::load(Path::new(&path), &LoadOptions::default()).expect("load");
        let load = t.elapsed();
        let t = Instant::now();
        let a = if serial {
            let built = mesh.index().is_some();
            println!("  the BVH alone: {:.1} ms ({built})", t.elapsed().as_secs_f64() * 1e3);
            analyze(&mesh, None, &AnalyzeOptions::new(hand.clone())).expect("analyze")
        } else {
            analyze_while_indexing(&mesh, None, &AnalyzeOptions::new(hand.clone())).expect("analyze")
        };
        let analysis = t.elapsed();
        let options = PlanOptions {
            samples,
            rotations,
            mu: 0.5,
            cone_edges: 8,
            torsion: hand.contact_torsion,
            seed: 0,
            weights: Weights::default(),
            top: 0,
            torque_radius: graspy_core::quality::default_torque_radius(mesh.vertices(), a.center_of_mass),
            diverse: graspy_core::plan::DEFAULT_DIVERSE,
            min_hold: graspy_core::plan::DEFAULT_MIN_HOLD,
        };
        let t = Instant::now();
        let (grasps, stats) = plan(&mesh, &a, &hand, &options, None).expect("plan");
        let planning = t.elapsed();
        println!(
            "load {:.1} ms  analyze (and BVH) {:.1} ms  plan {:.1} ms  ({} feasible of {})",
            load.as_secs_f64() * 1e3,
            analysis.as_secs_f64() * 1e3,
            planning.as_secs_f64() * 1e3,
            grasps.len(),
            stats.candidates
        );
    }
}
