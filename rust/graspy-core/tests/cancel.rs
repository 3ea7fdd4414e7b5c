//! Cancellation (`graspy_core::cancel`): a request stops each long entry point promptly with
//! `Error::Cancelled`, and never outlives the calls it was made for.
//!
//! The flag is process-wide, so these tests live in their own test binary (no other test's
//! call can be cancelled by them) and take turns through `SERIAL`.

use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use graspy_core::analyze::AnalyzeOptions;
use graspy_core::approach::reach;
use graspy_core::cancel::{self, Scope};
use graspy_core::cops::{Contour, Rules, Setup};
use graspy_core::hand::Hand;
use graspy_core::plan::antipodal::pose_from_axes;
use graspy_core::plan::record::{plan_record, PlanRequest};
use graspy_core::plan::Weights;
use graspy_core::quality::closing::GraspPose;
use graspy_core::quality::grasp::{ObjectFrame, Scorer};
use graspy_core::quality::{BatchInput, BatchOptions, WrenchModel};
use graspy_core::stereo::camera::{Camera, ContourMesh};
use graspy_core::stereo::search::{detect, Depths, Detection, Params};
use graspy_core::{Error, LoadOptions, Mesh, Result};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

static SERIAL: Mutex<()> = Mutex::new(());

/// An unoptimised build's serial preparations (a million samples, a batch's contacts) are ten
/// times slower than the release build's, whose latency tests/test_interrupts.py measures
/// through the command line.
const PROMPT: Duration = Duration::from_millis(if cfg!(debug_assertions) { 1500 } else { 300 });

/// Runs `work` in a scope, requests cancellation after `after`, and checks that it returns
/// `Cancelled` within [`PROMPT`] of the request (so the work must outlast `after`).
fn cancelled_promptly<T: Send>(after: Duration, work: impl FnOnce() -> Result<T> + Send) {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let scope = Scope::enter();
    let (outcome, latency) = std::thread::scope(|s| {
        let worker = s.spawn(work);
        std::thread::sleep(after);
        assert!(!worker.is_finished(), "the work ended before the request: make it larger");
        let asked = Instant::now();
        cancel::request();
        let outcome = worker.join().expect("no panic");
        (outcome, asked.elapsed())
    });
    assert!(matches!(outcome, Err(Error::Cancelled)), "not cancelled");
    assert!(latency < PROMPT, "cancelled after {latency:?}");
    drop(scope);
    assert!(!cancel::requested(), "the last scope's end clears the request");
}

fn cup() -> Mesh {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../objects/cup.obj");
    Mesh::load(&path, &LoadOptions::default()).expect("objects/cup.obj")
}

fn panda() -> Hand {
    Hand::preset("panda").unwrap()
}

#[test]
fn a_request_outside_any_scope_is_dropped_and_the_last_scope_clears_it() {
    let _turn = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    cancel::request();
    assert!(!cancel::requested() && cancel::check().is_ok());
    let outer = Scope::enter();
    let inner = Scope::enter();
    cancel::request();
    assert!(matches!(cancel::check(), Err(Error::Cancelled)));
    drop(inner);
    assert!(cancel::requested(), "still set while a call is stopping");
    drop(outer);
    assert!(!cancel::requested());
    let _next = Scope::enter();
    assert!(cancel::check().is_ok(), "a new call starts clean");
}

#[test]
fn planning_stops_in_the_ray_casting_and_in_the_candidates() {
    let mesh = cup();
    let options = AnalyzeOptions::new(panda());
    let request = PlanRequest {
        samples: 2_000_000,
        rotations: 4,
        mu: 0.5,
        cone_edges: 8,
        torsion: 0.0,
        seed: 0,
        top: 20,
        torque_radius: None,
        weights: Weights::default(),
        diverse: 0.001,
        min_hold: 0.0,
    };
    // Early: in the sampling or the rays; later: in the candidates' closings.
    for after in [50, 1500] {
        cancelled_promptly(Duration::from_millis(after), || plan_record(&mesh, None, &options, &request, None));
    }
}

#[test]
fn scoring_poses_and_robust_quality_stop() {
    let mesh = cup();
    let hand = panda();
    let (lo, hi) = mesh.bounds();
    let c = (lo + hi) * 0.5;
    let scorer = Scorer {
        mesh: &mesh,
        hand: &hand,
        frame: ObjectFrame {
            center_of_mass: c.to_array(),
            principal_axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            diagonal: (hi - lo).length(),
            mass: 0.1,
        },
        model: WrenchModel { center: c.to_array(), torque_radius: 0.05, edges: 8, torsion: 0.0 },
        mu: 0.5,
        weights: Weights::default(),
    };
    let grasps: Vec<GraspPose> = (0..400_000)
        .map(|k| {
            let z = lo.z + (hi.z - lo.z) * (k % 97) as f64 / 97.0;
            let pose = pose_from_axes([c.x, c.y, z], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
            GraspPose { pose, opening: hand.max_opening, spread: 0.0, press: false }
        })
        .collect();
    cancelled_promptly(Duration::from_millis(200), || scorer.score_poses(&grasps));
    let noise = graspy_core::quality::robust::RobustNoise::default();
    cancelled_promptly(Duration::from_millis(200), || graspy_core::quality::robust::robust_many(&scorer, &grasps, &noise));
}

#[test]
fn a_wrench_space_batch_stops() {
    // Three contacts around a sphere's equator, many grasps, many cone edges.
    let grasps = 200_000;
    let mut points = Vec::with_capacity(3 * grasps);
    let mut normals = Vec::with_capacity(3 * grasps);
    for g in 0..grasps {
        for k in 0..3 {
            let t = 2.0 * std::f64::consts::PI * (k as f64 / 3.0 + g as f64 * 1e-5);
            points.push([0.05 * t.cos(), 0.05 * t.sin(), 0.0]);
            normals.push([-t.cos(), -t.sin(), 0.0]);
        }
    }
    let mu = [0.5];
    let input = BatchInput { points: &points, normals: &normals, tangents: None, mu: &mu, torsion: None, contacts_per_grasp: 3 };
    let options =
        BatchOptions { model: WrenchModel { center: [0.0; 3], torque_radius: 0.05, edges: 32, torsion: 0.0 }, volume: true, linf: false };
    cancelled_promptly(Duration::from_millis(200), || graspy_core::quality::evaluate_batch(&input, &options, None));
}

#[test]
fn a_cops_map_stops() {
    let n = 30_000;
    let points: Vec<[f64; 2]> =
        (0..n).map(|k| 2.0 * std::f64::consts::PI * k as f64 / n as f64).map(|t| [0.05 * t.cos(), 0.03 * t.sin()]).collect();
    let normals: Vec<[f64; 2]> = (0..n)
        .map(|k| 2.0 * std::f64::consts::PI * k as f64 / n as f64)
        .map(|t| [-0.03 * t.cos(), -0.05 * t.sin()])
        .map(|v| {
            let l = (v[0] * v[0] + v[1] * v[1]).sqrt();
            [v[0] / l, v[1] / l]
        })
        .collect();
    let contour = Contour::new(points, normals);
    let setup = Setup { nga: std::f64::consts::FRAC_PI_2, mass: 0.1, barycenter: [0.0, 0.0], start: [0.36, 0.0] };
    cancelled_promptly(Duration::from_millis(200), || graspy_core::cops::try_penalty_map(&contour, &setup, &Rules::default()));
}

#[test]
fn a_reachability_map_stops() {
    let arm: reach::Arm = serde_json::from_str(reach::PRESETS.iter().find(|p| p.0 == "ur5").unwrap().1).unwrap();
    cancelled_promptly(Duration::from_millis(200), || reach::build(&arm, 50, arm.reach(), 128, 200_000_000, 0, &|_| {}));
}

#[test]
fn the_stereo_search_stops() {
    let mut v = Vec::new();
    let mut tris = Vec::new();
    let segments = 32u32;
    for k in 0..segments {
        let t = 2.0 * std::f64::consts::PI * k as f64 / segments as f64;
        v.push([0.04 * t.cos(), 0.04 * t.sin(), 0.0]);
        v.push([0.04 * t.cos(), 0.04 * t.sin(), 0.1]);
        let (a0, a1, b0, b1) = (2 * k, 2 * k + 1, 2 * ((k + 1) % segments), 2 * ((k + 1) % segments) + 1);
        tris.push([a0, b0, b1]);
        tris.push([a0, b1, a1]);
    }
    let mesh = ContourMesh::new(v, tris, None);
    let pitch = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2 - 25f64.to_radians());
    let camera = Camera {
        width: 640,
        height: 480,
        fx: 544.0,
        fy: 544.0,
        cx: 319.5,
        cy: 239.5,
        world_camera: Isometry3::from_parts(Translation3::new(0.0, -0.45, 0.25), pitch),
    };
    let grey: Vec<f32> = (0..640u64 * 480).map(|i| ((i * 7919) % 251) as f32).collect();
    // Many orientations: a search far longer than the request's delay.
    let orientations: Vec<UnitQuaternion<f64>> =
        (0..512).map(|k| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), k as f64 * 0.0123)).collect();
    let how = Detection::Search { orientations: &orientations, depth: Depths::Given(0.25, 1.0), top: 3, level: Some(0) };
    let cameras = [camera];
    let greys = [grey];
    cancelled_promptly(Duration::from_millis(300), || detect(&cameras, &greys, 10.0, &mesh, &how, &Params::default()));
}
