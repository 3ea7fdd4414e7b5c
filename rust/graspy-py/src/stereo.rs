//! Seed 003 section 4.1: stereo contour-based pose detection.

use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use graspy_core::stereo::camera::{
    cameras_from_json, isometry_from_rows, quaternions_xyzw, rasterize as stereo_rasterize_core, rows_of, Camera as StereoCamera,
    ContourMesh,
};
use graspy_core::stereo::profile::profile;
use graspy_core::stereo::render::{render_scene, render_scene_styled, Solid, Style};
use graspy_core::stereo::search::{detect, Depths, Detection, Params as StereoParams, Scene, Symmetry};

use crate::convert::array2;
use crate::errors::{detached, interruptible, InputError};
use crate::mesh::PyMesh;

fn cameras_of(json: &str) -> PyResult<Vec<StereoCamera>> {
    cameras_from_json(json).map_err(InputError::new_err)
}

/// [`contour_mesh`] with the occlusion test on or off and the crease angle (degrees) checked.
fn contour_mesh_with(mesh: &PyMesh, labels: Option<Vec<u32>>, occlusion: bool, crease_deg: f64) -> PyResult<ContourMesh> {
    if !(crease_deg.is_finite() && crease_deg >= 0.0) {
        return Err(InputError::new_err(format!("the crease angle must be >= 0 degrees, got {crease_deg}")));
    }
    let mut m = contour_mesh(mesh, labels)?;
    m.hide_occluded = occlusion;
    m.set_crease(crease_deg);
    Ok(m)
}

/// The contour mesh of `mesh` with the given face labels, or the mesh's own (from its OBJ
/// groups and materials) when none are given, so edges between labels are contours.
fn contour_mesh(mesh: &PyMesh, labels: Option<Vec<u32>>) -> PyResult<ContourMesh> {
    let m = &mesh.inner;
    let vertices: Vec<[f64; 3]> = m.vertices().iter().map(|v| [v.x, v.y, v.z]).collect();
    let triangles = m.triangles().to_vec();
    if let Some(l) = &labels {
        if l.len() != triangles.len() {
            return Err(InputError::new_err(format!("{} face labels for {} triangles", l.len(), triangles.len())));
        }
    }
    let labels = labels.unwrap_or_else(|| m.face_labels().to_vec());
    Ok(ContourMesh::new(vertices, triangles, Some(labels)))
}

fn pose_of(pose: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<graspy_core::stereo::camera::Pose> {
    let a = pose.as_array();
    if a.shape() != [4, 4] {
        return Err(InputError::new_err(format!("{what} must be a 4x4 matrix")));
    }
    let m = [0, 1, 2, 3].map(|i| [0, 1, 2, 3].map(|j| a[[i, j]]));
    isometry_from_rows(&m, what).map_err(InputError::new_err)
}

fn grey_images(images: &[PyReadonlyArray2<'_, f32>], cams: &[StereoCamera]) -> PyResult<Vec<Vec<f32>>> {
    if images.len() != cams.len() {
        return Err(InputError::new_err(format!("{} images for {} cameras", images.len(), cams.len())));
    }
    images
        .iter()
        .zip(cams)
        .enumerate()
        .map(|(k, (img, c))| {
            let a = img.as_array();
            if a.shape() != [c.height, c.width] {
                return Err(InputError::new_err(format!(
                    "image {k} is {}x{} but its camera is {}x{}",
                    a.shape()[1],
                    a.shape()[0],
                    c.width,
                    c.height
                )));
            }
            Ok(a.iter().copied().collect())
        })
        .collect()
}

fn params_of(sigma_spacing_clip: [f64; 3], steps: [f64; 2], iterations: usize, symmetry: &str) -> PyResult<StereoParams> {
    let symmetry = match symmetry {
        "none" => Symmetry::None,
        "z" => Symmetry::AboutZ,
        "full" => Symmetry::Full,
        other => return Err(InputError::new_err(format!("symmetry must be none, z or full, got '{other}'"))),
    };
    let [_, spacing, clipped] = sigma_spacing_clip;
    if !(spacing > 0.0 && clipped >= 0.0 && steps[0] > 0.0 && steps[1] > 0.0) {
        return Err(InputError::new_err("the contour spacing and the steps must be positive"));
    }
    Ok(StereoParams {
        spacing,
        clipped_weight: clipped,
        global_step: steps[0],
        refine_step: steps[1],
        iterations,
        symmetry,
        ..StereoParams::default()
    })
}

/// Checks a camera list (JSON) and returns how many cameras it holds.
#[pyfunction]
pub fn stereo_check_cameras(cameras_json: &str) -> PyResult<usize> {
    Ok(cameras_of(cameras_json)?.len())
}

/// Seed 003's cns image of a grey image (h, w): (h, w, 2) float32, zero on the border; with
/// `fixed`, the detector's fixed-point image decoded ((byte - 128) / 128).
#[pyfunction]
#[pyo3(signature = (grey, sigma, fixed=false))]
pub fn stereo_cns<'py>(
    py: Python<'py>,
    grey: PyReadonlyArray2<'py, f32>,
    sigma: f32,
    fixed: bool,
) -> PyResult<Bound<'py, numpy::PyArray3<f32>>> {
    let a = grey.as_array();
    let (h, w) = (a.shape()[0], a.shape()[1]);
    let g: Vec<f32> = a.iter().copied().collect();
    let flat = detached(py, move || {
        Ok(if fixed {
            let c = graspy_core::stereo::cns::cns_bytes(&g, w, h, sigma);
            (0..h * w)
                .flat_map(|k| {
                    let (x, y) = c.at((k % w) as i64, (k / w) as i64);
                    [x, y]
                })
                .collect()
        } else {
            graspy_core::stereo::cns::cns_float(&g, w, h, sigma)
        })
    })?;
    Ok(numpy::ndarray::Array3::from_shape_vec((h, w, 2), flat).expect("shape").into_pyarray(py))
}

/// The mesh's contour at `pose` in each camera: per camera (points (k, 2) int32, normals (k, 2),
/// clipped count).
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, pose, spacing, labels=None, occlusion=true, crease_deg=40.0))]
#[allow(clippy::type_complexity)]
pub fn stereo_contours<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    pose: PyReadonlyArray2<'py, f64>,
    spacing: f64,
    labels: Option<Vec<u32>>,
    occlusion: bool,
    crease_deg: f64,
) -> PyResult<Vec<(Bound<'py, PyArray2<i32>>, Bound<'py, PyArray2<f32>>, usize)>> {
    let cams = cameras_of(cameras_json)?;
    let m = contour_mesh_with(mesh, labels, occlusion, crease_deg)?;
    let p = pose_of(&pose, "the pose")?;
    Ok(cams
        .iter()
        .map(|c| {
            let k = stereo_rasterize_core(&m, &p, c, spacing);
            let n = k.points.len();
            (
                array2(py, n, 2, k.points.iter().flatten().copied().collect()),
                array2(py, n, 2, k.normals.iter().flatten().copied().collect()),
                k.clipped,
            )
        })
        .collect())
}

/// A synthetic image per camera of the mesh at `pose` (or the background alone) over seeded
/// clutter (rectangles, lines, discs) on a plane `distance` m in front of the first camera.
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, pose, clutter, distance, noise, seed, with_object=true))]
#[allow(clippy::too_many_arguments)]
pub fn stereo_render<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    pose: PyReadonlyArray2<'py, f64>,
    clutter: [usize; 3],
    distance: f64,
    noise: f64,
    seed: u64,
    with_object: bool,
) -> PyResult<Vec<Bound<'py, PyArray2<u8>>>> {
    let cams = cameras_of(cameras_json)?;
    let m = contour_mesh(mesh, None)?;
    let p = pose_of(&pose, "the pose")?;
    if !(distance.is_finite() && distance > 0.0 && noise.is_finite() && noise >= 0.0) {
        return Err(InputError::new_err("the background distance must be positive and the noise >= 0"));
    }
    let c2 = cams.clone();
    let images = detached(py, move || {
        Ok(render_scene(&c2, with_object.then_some((&m, &p)), (clutter[0], clutter[1], clutter[2]), distance, noise, seed))
    })?;
    Ok(images.into_iter().zip(&cams).map(|(img, c)| array2(py, c.height, c.width, img)).collect())
}

/// [`stereo_render`] with solids (the mesh at `pose` first, then `extras`: (mesh, pose, albedo
/// factor) clutter objects and occluders) and a style: light direction (camera frame), ambient
/// share, gain, object and background texture amplitudes and cells, blur sigma (px, None: the
/// notes' [1 2 1]/4) and noise.
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, pose, extras, clutter, distance, seed, light, ambient, gain, object_texture, texture_cell, background_texture, background_cell, blur, noise))]
#[allow(clippy::too_many_arguments)]
pub fn stereo_render_styled<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    pose: PyReadonlyArray2<'py, f64>,
    extras: Vec<(PyRef<'py, PyMesh>, PyReadonlyArray2<'py, f64>, f64)>,
    clutter: [usize; 3],
    distance: f64,
    seed: u64,
    light: [f64; 3],
    ambient: f64,
    gain: f64,
    object_texture: f64,
    texture_cell: f64,
    background_texture: f64,
    background_cell: f64,
    blur: Option<f64>,
    noise: f64,
) -> PyResult<Vec<Bound<'py, PyArray2<u8>>>> {
    let cams = cameras_of(cameras_json)?;
    let finite = [distance, ambient, gain, object_texture, texture_cell, background_texture, background_cell, noise, blur.unwrap_or(1.0)];
    if !(finite.iter().all(|v| v.is_finite() && *v >= 0.0) && distance > 0.0 && light.iter().all(|v| v.is_finite())) {
        return Err(InputError::new_err("the render style's numbers must be finite and >= 0"));
    }
    let mut meshes = vec![(contour_mesh(mesh, None)?, pose_of(&pose, "the pose")?, 1.0)];
    for (m, p, a) in &extras {
        meshes.push((contour_mesh(m, None)?, pose_of(p, "an extra solid's pose")?, *a));
    }
    let style = Style { light, ambient, gain, object_texture, texture_cell, background_texture, background_cell, blur, noise };
    let c2 = cams.clone();
    let images = detached(py, move || {
        let solids: Vec<Solid<'_>> = meshes.iter().map(|(mesh, pose, albedo)| Solid { mesh, pose, albedo: *albedo }).collect();
        Ok(render_scene_styled(&c2, &solids, (clutter[0], clutter[1], clutter[2]), distance, &style, seed))
    })?;
    Ok(images.into_iter().zip(&cams).map(|(img, c)| array2(py, c.height, c.width, img)).collect())
}

type Detections<'py> = (Vec<(Bound<'py, PyArray2<f64>>, f64, f64, [f64; 2])>, f64);

/// Seed 003's detection: with `init_pose`, refinement from it only (tracking); otherwise the
/// global search over `orientations` (k, 4 quaternions x, y, z, w, object to world) and depths
/// `depth` (m along the reference camera's axis; None: from `support_plane` (a, b, c, d: the
/// plane a x + b y + c z = d, normal towards the cameras) or else from the calibration),
/// verified. Returns ([(T_world_object, response, score, [chance mean, chance sd])] best first,
/// confidence).
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, images, sigma, orientations, depth, top, spacing, clipped_weight, steps, iterations, symmetry, init_pose=None, labels=None, search_level=None, occlusion=true, crease_deg=40.0, support_plane=None))]
#[allow(clippy::too_many_arguments)]
pub fn stereo_detect<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    images: Vec<PyReadonlyArray2<'py, f32>>,
    sigma: f32,
    orientations: PyReadonlyArray2<'py, f64>,
    depth: Option<[f64; 2]>,
    top: usize,
    spacing: f64,
    clipped_weight: f64,
    steps: [f64; 2],
    iterations: usize,
    symmetry: &str,
    init_pose: Option<PyReadonlyArray2<'py, f64>>,
    labels: Option<Vec<u32>>,
    search_level: Option<usize>,
    occlusion: bool,
    crease_deg: f64,
    support_plane: Option<[f64; 4]>,
) -> PyResult<Detections<'py>> {
    let cams = cameras_of(cameras_json)?;
    let grey = grey_images(&images, &cams)?;
    let m = contour_mesh_with(mesh, labels, occlusion, crease_deg)?;
    let params = params_of([sigma as f64, spacing, clipped_weight], steps, iterations, symmetry)?;
    let init = init_pose.map(|p| pose_of(&p, "--init-pose")).transpose()?;
    let o = orientations.as_array();
    if o.ncols() != 4 || o.iter().any(|v| !v.is_finite()) {
        return Err(InputError::new_err("orientations must be (k, 4) finite quaternions x, y, z, w"));
    }
    let quats = quaternions_xyzw(&o.rows().into_iter().map(|r| [r[0], r[1], r[2], r[3]]).collect::<Vec<_>>());
    let depths = match (depth, support_plane) {
        (Some(d), _) => {
            if !(d[0] > 0.0 && d[1] >= d[0]) {
                return Err(InputError::new_err(format!("the depth range must be 0 < near <= far, got {d:?}")));
            }
            Depths::Given(d[0], d[1])
        }
        (None, Some(plane)) => {
            let normal = [plane[0], plane[1], plane[2]];
            if !(plane.iter().all(|v| v.is_finite()) && normal.iter().any(|v| *v != 0.0)) {
                return Err(InputError::new_err(format!(
                    "the support plane a,b,c,d needs finite numbers and (a, b, c) != 0, got {plane:?}"
                )));
            }
            Depths::Support { normal, offset: plane[3] }
        }
        (None, None) => Depths::Calibrated,
    };
    let (found, confidence) = interruptible(py, move || {
        let how = match init {
            Some(p) => Detection::Track(p),
            None => Detection::Search { orientations: &quats, depth: depths, top, level: search_level },
        };
        detect(&cams, &grey, sigma, &m, &how, &params)
    })?;
    let found = found
        .into_iter()
        .map(|h| (array2(py, 4, 4, rows_of(&h.pose).iter().flatten().copied().collect()), h.response, h.score, [h.chance.0, h.chance.1]))
        .collect();
    Ok((found, confidence))
}

/// Timings of the detector's steps for benches/bench_stereo.py, measured in the core (best of
/// `repeats`, seconds): (cns of image 0, rasterising `pose` in camera 0, one 16 x 16 block of
/// responses in camera 0, contour points, clipped points, rasterising without the occlusion
/// test (seed 003's contour), its points).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn stereo_profile<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    images: Vec<PyReadonlyArray2<'py, f32>>,
    sigma: f32,
    pose: PyReadonlyArray2<'py, f64>,
    spacing: f64,
    repeats: usize,
) -> PyResult<(f64, f64, f64, usize, usize, f64, usize)> {
    let cams = cameras_of(cameras_json)?;
    let grey = grey_images(&images, &cams)?;
    let m = contour_mesh(mesh, None)?;
    let p = pose_of(&pose, "the pose")?;
    let t = detached(py, move || Ok(profile(&cams, &grey, sigma, &m, &p, spacing, repeats)))?;
    Ok((t.cns, t.rasterize, t.block, t.points, t.clipped, t.rasterize_unoccluded, t.unoccluded_points))
}

/// The stereo response of one pose.
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, images, sigma, pose, spacing, clipped_weight, labels=None))]
#[allow(clippy::too_many_arguments)]
pub fn stereo_response<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    images: Vec<PyReadonlyArray2<'py, f32>>,
    sigma: f32,
    pose: PyReadonlyArray2<'py, f64>,
    spacing: f64,
    clipped_weight: f64,
    labels: Option<Vec<u32>>,
) -> PyResult<f64> {
    let cams = cameras_of(cameras_json)?;
    let grey = grey_images(&images, &cams)?;
    let m = contour_mesh(mesh, labels)?;
    let p = pose_of(&pose, "the pose")?;
    let params = StereoParams { spacing, clipped_weight, ..StereoParams::default() };
    detached(py, move || Ok(Scene::new(&cams, &grey, sigma, 0).response(&m, &p, &params)))
}
