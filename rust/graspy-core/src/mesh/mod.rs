//! Meshes: reading, cleaning, and the surface every later computation uses.

pub mod clean;
mod hashing;
pub mod index;
pub mod io;
mod obj_plain;
pub mod query;
pub mod sample;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::error::{Error, Result};
pub use clean::TopologyReport;
pub use io::MeshFormat;
pub use parry3d_f64::glamx::DQuat as Quat;
pub use parry3d_f64::math::{Matrix, Vector};

/// A largest extent above this many units, loaded without explicit units, is probably not metres.
pub const NOT_METRES_EXTENT: f64 = 5.0;

/// A largest extent above this, in metres without explicit units, is large for an object a
/// hand grasps; graspy adds a units hint (warning `large_for_metres`).
pub const LARGE_FOR_METRES_EXTENT: f64 = 2.0;

/// A largest extent below this, in metres, is implausibly small for an object a hand grasps
/// (5 mm; warning `implausibly_small`, with a units hint).
pub const IMPLAUSIBLY_SMALL_EXTENT: f64 = 0.005;

/// The largest extent graspy computes with, in metres: beyond it the mass properties (which
/// grow with the fifth power of the size) and the weld grid leave the range of a double.
pub const MAX_EXTENT: f64 = 1e12;

/// A non-fatal finding about an input, shown to the user on stderr and kept in JSON output.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Warning {
    /// Stable machine-readable identifier (snake_case).
    pub code: &'static str,
    /// One sentence for a human.
    pub message: String,
}

impl Warning {
    pub fn new(code: &'static str, message: impl Into<String>) -> Self {
        Warning { code, message: message.into() }
    }
}

/// Length units a mesh file may be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    M,
    Cm,
    Mm,
}

impl Units {
    pub fn parse(name: &str) -> Result<Units> {
        match name {
            "m" => Ok(Units::M),
            "cm" => Ok(Units::Cm),
            "mm" => Ok(Units::Mm),
            other => Err(Error::InvalidArgument(format!("unknown units '{other}' (expected m, cm or mm)"))),
        }
    }

    /// Metres per unit.
    pub fn scale(self) -> f64 {
        match self {
            Units::M => 1.0,
            Units::Cm => 0.01,
            Units::Mm => 0.001,
        }
    }
}

/// How to read a mesh.
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Units of the file; `None` means metres, with a warning if the mesh looks too big for that.
    pub units: Option<Units>,
    /// Weld tolerance as a fraction of the bounding-box diagonal.
    pub relative_weld_tolerance: f64,
    /// Bounds on vertices, faces and file size (the defaults; the Python binding reads them
    /// from the environment).
    pub limits: io::Limits,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions { units: None, relative_weld_tolerance: clean::DEFAULT_RELATIVE_WELD_TOLERANCE, limits: io::Limits::default() }
    }
}

/// A cleaned, consistently oriented triangle surface in metres.
pub struct Mesh {
    /// Where it came from, for messages.
    pub source: PathBuf,
    vertices: Vec<Vector>,
    triangles: Vec<[u32; 3]>,
    face_labels: Vec<u32>,
    pub report: TopologyReport,
    pub warnings: Vec<Warning>,
    index: OnceLock<Option<index::SurfaceIndex>>,
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("source", &self.source)
            .field("vertices", &self.vertices.len())
            .field("triangles", &self.triangles.len())
            .finish()
    }
}

impl Mesh {
    /// Reads and cleans a mesh file.
    ///
    /// ```
    /// use graspy_core::{LoadOptions, Mesh};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../objects/box_c.obj");
    /// let mesh = Mesh::load(std::path::Path::new(path), &LoadOptions::default())?;
    /// // A 12 x 8 x 4 cm box: 8 corners, 12 triangles, closed.
    /// assert_eq!((mesh.vertices().len(), mesh.triangles().len()), (8, 12));
    /// let (lo, hi) = mesh.bounds();
    /// assert!(((hi[0] - lo[0]) - 0.12).abs() < 1e-9);
    /// # Ok::<(), graspy_core::Error>(())
    /// ```
    pub fn load(path: &Path, options: &LoadOptions) -> Result<Mesh> {
        let raw = io::read_mesh_file_within(path, &options.limits)?;
        Mesh::from_raw(path, raw, options)
    }

    /// Cleans vertex and index arrays given directly (e.g. from numpy).
    pub fn from_arrays(name: &str, positions: Vec<Vector>, triangles: Vec<[u32; 3]>, options: &LoadOptions) -> Result<Mesh> {
        let path = io::memory_path(name);
        let n = positions.len();
        if let Some(bad) = triangles.iter().flatten().find(|&&i| i as usize >= n) {
            return Err(Error::Parse {
                path,
                format: "array",
                reason: format!("a face refers to vertex {bad}, but there are only {n} vertices"),
            });
        }
        if triangles.is_empty() {
            return Err(Error::Empty { path, reason: "no faces given".into() });
        }
        options.limits.check(&path, positions.len(), triangles.len())?;
        let raw = io::RawMesh { positions, triangles, ..Default::default() };
        Mesh::from_raw(&path, raw, options)
    }

    /// Cleans a mesh as read from a file (the fuzz targets start here too).
    pub(crate) fn from_raw(path: &Path, mut raw: io::RawMesh, options: &LoadOptions) -> Result<Mesh> {
        let relative = options.relative_weld_tolerance;
        if !(relative.is_finite() && relative >= 0.0) {
            return Err(Error::InvalidArgument(format!("the weld tolerance must be a fraction >= 0 of the diagonal, got {relative}")));
        }
        let mut non_finite = 0;
        let mut first = usize::MAX;
        for (i, p) in raw.positions.iter().enumerate() {
            if !p.is_finite() {
                non_finite += 1;
                first = first.min(i);
            }
        }
        if non_finite > 0 {
            return Err(Error::NonFinite { path: path.to_path_buf(), count: non_finite, first });
        }
        let scale = options.units.map(Units::scale).unwrap_or(1.0);
        if scale != 1.0 {
            for p in raw.positions.iter_mut() {
                *p *= scale;
            }
        }
        check_extent(path, &raw)?;
        let labels = std::mem::take(&mut raw.labels);
        let cleaned = clean::clean(&raw.positions, &raw.triangles, labels, options.relative_weld_tolerance);
        let mut report = cleaned.report;
        report.polygons_triangulated = raw.polygons_triangulated;

        if cleaned.triangles.is_empty() {
            return Err(why_no_faces_survive(path, &raw, &report, options.relative_weld_tolerance));
        }
        let mut warnings = raw.warnings;
        let extent = bounding_extent(&cleaned.vertices);
        let largest = extent.max_element();
        warnings.extend(size_warnings(largest, options.units));
        warnings.extend(topology_warnings(&report));
        let face_labels = if cleaned.labels.is_empty() { vec![0; cleaned.triangles.len()] } else { cleaned.labels };
        Ok(Mesh {
            source: path.to_path_buf(),
            vertices: cleaned.vertices,
            triangles: cleaned.triangles,
            face_labels,
            report,
            warnings,
            index: OnceLock::new(),
        })
    }

    pub fn vertices(&self) -> &[Vector] {
        &self.vertices
    }

    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// One label per triangle (parallel to [`Mesh::triangles`]): for OBJ files the group or
    /// object and material the face came from, numbered 0, 1, ... in order of first appearance
    /// in the file (rule: `io::read_obj`); 0 for every face of STL, PLY and array meshes.
    /// Numbers are the file's, so a label whose faces were all dropped by cleaning leaves a gap.
    pub fn face_labels(&self) -> &[u32] {
        &self.face_labels
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vector, Vector) {
        bounds(&self.vertices)
    }

    /// The spatial index for queries (parry's meshes and BVHs), built on first use (analysis
    /// does not need it). None for a mesh without triangles.
    pub fn index(&self) -> Option<&index::SurfaceIndex> {
        self.index.get_or_init(|| index::SurfaceIndex::build(&self.vertices, &self.triangles)).as_ref()
    }
}

pub(crate) fn bounds(points: &[Vector]) -> (Vector, Vector) {
    points.iter().fold((Vector::splat(f64::INFINITY), Vector::splat(f64::NEG_INFINITY)), |(lo, hi), &p| (lo.min(p), hi.max(p)))
}

/// Refuses a mesh whose referenced vertices span more than [`MAX_EXTENT`] (or overflow).
fn check_extent(path: &Path, raw: &io::RawMesh) -> Result<()> {
    let within = |(lo, hi): (Vector, Vector)| (hi - lo).max_element() <= MAX_EXTENT;
    if within(bounds(&raw.positions)) {
        return Ok(());
    }
    // Only the vertices faces use count (a stray far point is dropped by cleaning).
    let (lo, hi) = raw.triangles.iter().flatten().fold((Vector::splat(f64::INFINITY), Vector::splat(f64::NEG_INFINITY)), |(lo, hi), &i| {
        let p = raw.positions[i as usize];
        (lo.min(p), hi.max(p))
    });
    if within((lo, hi)) {
        return Ok(());
    }
    Err(Error::TooLarge {
        path: path.to_path_buf(),
        reason: format!(
            "the mesh spans {:.3e} m, beyond the {MAX_EXTENT:.0e} m graspy computes with (wrong units, or corrupt coordinates)",
            (hi - lo).max_element()
        ),
    })
}

/// The error for a mesh cleaning left without faces, saying why: the faces had no area in the
/// file, cancelled in coincident pairs of opposite orientation, or collapsed when the weld
/// merged vertices closer than its tolerance (a mesh of small pieces far apart).
fn why_no_faces_survive(path: &Path, raw: &io::RawMesh, report: &TopologyReport, relative_tolerance: f64) -> Error {
    let n = report.input_faces;
    let zero_area = raw
        .triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| raw.positions[i as usize]);
            (b - a).cross(c - a) == Vector::ZERO
        })
        .count();
    let path = path.to_path_buf();
    if zero_area == n {
        return Error::ZeroVolume { path, reason: format!("all {n} faces are degenerate (zero area)") };
    }
    if report.cancelled_face_pairs > 0 && report.degenerate_faces <= zero_area {
        let pairs = report.cancelled_face_pairs;
        return Error::ZeroVolume {
            path,
            reason: format!("its faces cancel in {pairs} coincident pair(s) of opposite orientation: a zero-thickness sheet"),
        };
    }
    Error::Empty {
        path,
        reason: format!(
            "all {n} faces collapse when vertices closer than the weld tolerance of {:.3e} m ({relative_tolerance:e} of the bounding box's diagonal) are merged: the mesh is thinner than that, or made of small pieces far apart",
            report.weld_tolerance
        ),
    }
}

/// Units hints from the largest extent (in metres after `units`).
fn size_warnings(largest: f64, units: Option<Units>) -> Vec<Warning> {
    let mut w = Vec::new();
    if units.is_none() && largest > NOT_METRES_EXTENT {
        w.push(Warning::new(
            "probably_not_metres",
            format!(
                "the largest extent is {largest:.4} units; read as metres that is over {NOT_METRES_EXTENT} m, so the file is probably in mm or cm (pass --units mm or --units cm)"
            ),
        ));
    } else if units.is_none() && largest > LARGE_FOR_METRES_EXTENT {
        w.push(Warning::new(
            "large_for_metres",
            format!(
                "the largest extent is {largest:.4} units, read as metres: {largest:.2} m is large for an object a hand grasps; if the file is in other units, pass --units cm or --units mm"
            ),
        ));
    }
    if largest < IMPLAUSIBLY_SMALL_EXTENT {
        let hint = match units {
            Some(u @ (Units::Cm | Units::Mm)) => {
                let name = if u == Units::Cm { "cm" } else { "mm" };
                format!("is the file really in {name}? read as metres it would be {:.3} m (leave out --units {name})", largest / u.scale())
            }
            _ => "are the file's units right?".to_string(),
        };
        w.push(Warning::new(
            "implausibly_small",
            format!("the largest extent is {} mm, implausibly small for an object a hand grasps; {hint}", Millimetres(largest)),
        ));
    }
    w
}

/// A length in metres shown in mm, with significant digits however small it is.
struct Millimetres(f64);

impl std::fmt::Display for Millimetres {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mm = self.0 * 1000.0;
        if mm >= 0.01 {
            write!(f, "{mm:.3}")
        } else {
            write!(f, "{mm:.3e}")
        }
    }
}

fn bounding_extent(points: &[Vector]) -> Vector {
    let (lo, hi) = bounds(points);
    hi - lo
}

fn topology_warnings(r: &TopologyReport) -> Vec<Warning> {
    let mut w = Vec::new();
    if r.degenerate_faces > 0 {
        w.push(Warning::new("degenerate_faces", format!("dropped {} degenerate (zero-area) faces", r.degenerate_faces)));
    }
    if r.duplicate_faces > 0 {
        w.push(Warning::new(
            "duplicate_faces",
            if r.cancelled_face_pairs > 0 {
                format!(
                    "dropped {} duplicate faces ({} coincident pairs of opposite orientation cancelled)",
                    r.duplicate_faces, r.cancelled_face_pairs
                )
            } else {
                format!("dropped {} duplicate faces", r.duplicate_faces)
            },
        ));
    }
    if r.boundary_edges > 0 {
        w.push(Warning::new("open_mesh", format!("the mesh is open: {} edges belong to a single face (not watertight)", r.boundary_edges)));
    }
    if r.non_manifold_edges > 0 {
        w.push(Warning::new("non_manifold", format!("{} edges are shared by more than two faces (non-manifold)", r.non_manifold_edges)));
    }
    if !r.input_winding_consistent {
        w.push(Warning::new(
            "inconsistent_orientation",
            format!("face winding was inconsistent; {} faces were flipped to orient the surface consistently", r.flipped_faces),
        ));
    } else if r.flipped_faces > 0 && r.flipped_faces == r.faces {
        w.push(Warning::new("inverted", "the surface was inside out (normals pointing inward); it was flipped"));
    } else if r.flipped_faces > 0 {
        w.push(Warning::new("reoriented", format!("{} faces were flipped so that every piece faces outward", r.flipped_faces)));
    }
    if r.orientation_conflicts > 0 {
        w.push(Warning::new(
            "non_orientable",
            format!("{} edges could not be oriented consistently (non-orientable surface)", r.orientation_conflicts),
        ));
    }
    if r.overlapping_bodies && r.bodies == 1 {
        // Pieces joined at non-manifold edges make one body, which can still pass through itself.
        w.push(Warning::new(
            "overlapping_bodies",
            "the mesh's surface passes through itself, so volume, mass and inertia count the overlapping part twice (self-intersecting, or pieces joined at an edge that overlap)",
        ));
    } else if r.overlapping_bodies {
        w.push(Warning::new(
            "overlapping_bodies",
            format!(
                "the mesh's {} bodies overlap each other, so volume, mass and inertia count the overlap twice (a convex decomposition or a scene, not one solid?)",
                r.bodies
            ),
        ));
    } else if r.bodies > 1 {
        w.push(Warning::new(
            "multiple_bodies",
            format!("the mesh has {} separate bodies; mass properties treat them as one rigid object", r.bodies),
        ));
    }
    w
}
