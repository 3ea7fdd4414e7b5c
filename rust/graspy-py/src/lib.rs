//! `graspy._core`: the Python face of `graspy-core`.
//!
//! This crate holds no logic. Each function converts its arguments (numpy arrays and the typed
//! values below in, numpy arrays and dicts out), releases the GIL around the core call, and maps
//! core errors and panics to the exception hierarchy `GraspyError` > `MeshError` | `HandError` |
//! `InputError`. Hands, arms, CoPS rules and the analysis and plan options are classes backed by
//! the core's structs (`Hand`, `Arm`, `CopsRules`, `AnalysisOptions`, `PlanOptions`), read and
//! checked once from a preset, a file's text, a dict or keyword arguments (an unknown or
//! mistyped key is an error naming it) and passed as they are.
//!
//! Not typed yet (issue 21 item 1): the stereo cameras still cross as JSON text
//! (`cameras_json` of the `stereo_*` functions, left until the stereo rework lands), and
//! `validate_grasps` checks a grasps file's text, which Python also writes out with
//! `json.dumps` for a document it built itself (`grasps._validate`, the `.npy` reader).
//!
//! One file per core domain holds its functions, `convert` the array conversions they share and
//! `errors` the exceptions and the GIL release; this file only registers them.

// Stereo's calls still take many positional arguments and return tuples (the stereo rework of
// issue 21 item 1 comes later); the few pairs left elsewhere are a curve's two halves
// (bezier_split), a correction's (alpha, z) and a path's (points, directions).
#![allow(clippy::type_complexity, clippy::too_many_arguments)]

mod analysis;
mod approach;
mod convert;
mod cops;
mod defaults;
mod errors;
mod grasps;
mod hands;
mod mesh;
mod plan;
mod quality;
mod reliability;
mod robustness;
mod stereo;

use pyo3::prelude::*;

// mimalloc instead of glibc's malloc: the core's parallel loops allocate per candidate and per
// grasp from several threads at once (benches/README.md, bench_plan: the allocator's share).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("GraspyError", py.get_type::<errors::GraspyError>())?;
    m.add("MeshError", py.get_type::<errors::MeshError>())?;
    let (not_found, denied) = errors::mesh_file_errors(py)?;
    m.add("MeshFileNotFoundError", not_found.bind(py))?;
    m.add("MeshPermissionError", denied.bind(py))?;
    m.add("HandError", py.get_type::<errors::HandError>())?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<mesh::PyMesh>()?;
    m.add_class::<hands::PyHand>()?;
    m.add_class::<analysis::PyAnalysisOptions>()?;
    m.add_class::<plan::PyPlanOptions>()?;
    m.add_function(wrap_pyfunction!(defaults::core_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(grasps::validate_grasps, m)?)?;
    m.add_function(wrap_pyfunction!(hands::hand_presets, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::mass_properties, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::analyze_record, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::cip_responses, m)?)?;
    m.add_function(wrap_pyfunction!(quality::quality_batch, m)?)?;
    m.add_function(wrap_pyfunction!(quality::torque_radius, m)?)?;
    m.add_function(wrap_pyfunction!(quality::object_wrench_space, m)?)?;
    m.add_function(wrap_pyfunction!(quality::score_poses, m)?)?;
    m.add_function(wrap_pyfunction!(quality::default_weights, m)?)?;
    m.add_function(wrap_pyfunction!(quality::robust_quality, m)?)?;
    m.add_function(wrap_pyfunction!(quality::robust_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(robustness::sample_perturbations, m)?)?;
    m.add_function(wrap_pyfunction!(robustness::perturbations_from_pairs, m)?)?;
    m.add_function(wrap_pyfunction!(robustness::compose_poses, m)?)?;
    m.add_function(wrap_pyfunction!(quality::convention_torque_radius, m)?)?;
    m.add_function(wrap_pyfunction!(quality::simox_ows_min_offset, m)?)?;
    m.add_function(wrap_pyfunction!(quality::convention_batch, m)?)?;
    m.add_function(wrap_pyfunction!(quality::dexnet_tangents, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan_record, m)?)?;
    m.add_function(wrap_pyfunction!(quality::visual_criteria, m)?)?;
    m.add_function(wrap_pyfunction!(quality::primitive_wrenches, m)?)?;
    m.add_class::<cops::PyCopsRules>()?;
    m.add_function(wrap_pyfunction!(cops::cops_section, m)?)?;
    m.add_function(wrap_pyfunction!(cops::cops_prepare, m)?)?;
    m.add_function(wrap_pyfunction!(cops::cops_map, m)?)?;
    m.add_function(wrap_pyfunction!(cops::cops_kernel_width, m)?)?;
    m.add_function(wrap_pyfunction!(cops::cops_terms, m)?)?;
    m.add_function(wrap_pyfunction!(cops::cops_local_minima, m)?)?;
    m.add_function(wrap_pyfunction!(cops::cops_quality_index, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::planar_outline, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::planar_candidates, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::planar_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::error_table, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::knn_posteriors, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::knn_decide, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::knn_choose, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::knn_size_sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(reliability::knn_summary, m)?)?;
    m.add_class::<approach::PyReachMap>()?;
    m.add_class::<approach::PyArm>()?;
    m.add_function(wrap_pyfunction!(approach::bezier_fit, m)?)?;
    m.add_function(wrap_pyfunction!(approach::bezier_fit_fixed, m)?)?;
    m.add_function(wrap_pyfunction!(approach::bezier_eval, m)?)?;
    m.add_function(wrap_pyfunction!(approach::bezier_split, m)?)?;
    m.add_function(wrap_pyfunction!(approach::bezier_length, m)?)?;
    m.add_function(wrap_pyfunction!(approach::bezier_duration, m)?)?;
    m.add_function(wrap_pyfunction!(approach::bezier_parameters_at, m)?)?;
    m.add_function(wrap_pyfunction!(approach::tactile_correction, m)?)?;
    m.add_function(wrap_pyfunction!(approach::tactile_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(approach::reach_build, m)?)?;
    m.add_function(wrap_pyfunction!(approach::arm_presets, m)?)?;
    m.add_function(wrap_pyfunction!(stereo::stereo_cns, m)?)?;
    m.add_function(wrap_pyfunction!(stereo::stereo_check_cameras, m)?)?;
    m.add_function(wrap_pyfunction!(stereo::stereo_contours, m)?)?;
    m.add_function(wrap_pyfunction!(stereo::stereo_render, m)?)?;
    m.add_function(wrap_pyfunction!(stereo::stereo_render_styled, m)?)?;
    m.add_function(wrap_pyfunction!(stereo::stereo_detect, m)?)?;
    m.add_function(wrap_pyfunction!(stereo::stereo_response, m)?)?;
    m.add_function(wrap_pyfunction!(stereo::stereo_profile, m)?)?;
    m.add_function(wrap_pyfunction!(errors::interrupt, m)?)?;
    Ok(())
}
