//! Mass properties of a solid bounded by a triangle surface.
//!
//! The per-tetrahedron formulas are parry's (`trimesh_signed_volume_and_center_of_mass`'s
//! decomposition and `tetrahedron_unit_inertia_tensor_wrt_point`); this module sums them in
//! parallel with rayon and decides *which* surface to integrate: the mesh itself when it is
//! closed, or its convex hull as a documented stand-in when it is open (an open surface encloses
//! no volume, and integrating it anyway gives a number that depends on where the origin is).

use parry3d_f64::math::{Matrix, Vector};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::hull::{convex_hull, HullFailure};
use crate::mesh::{Mesh, Warning};

/// Default density: water, kg/m^3.
pub const DEFAULT_DENSITY: f64 = 1000.0;

/// Triangles per partial sum (see `integrate_solid`).
const SUM_CHUNK: usize = 4096;

/// Volumes below this fraction of the bounding-box diagonal cubed count as zero.
const RELATIVE_ZERO_VOLUME: f64 = 1e-10;

/// Which surface the mass properties were integrated over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MassSource {
    /// The mesh itself (it is closed).
    Mesh,
    /// The mesh's convex hull, because the mesh is open.
    ConvexHull,
}

/// Volume, mass, centre of mass and inertia about the centre of mass, in SI units.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MassProperties {
    /// m^3
    pub volume: f64,
    /// kg/m^3
    pub density: f64,
    /// kg
    pub mass: f64,
    /// m
    pub center_of_mass: [f64; 3],
    /// kg m^2, about the centre of mass, row-major, symmetric.
    pub inertia: [[f64; 3]; 3],
    pub source: MassSource,
}

/// Volume, centre and inertia (density 1, about the centre) of the solid bounded by an outward
/// triangle surface, in one parallel pass.
///
/// Each triangle (a, b, c), taken relative to a reference point o near the surface's centre,
/// closes a signed tetrahedron (o, a, b, c) of volume V = det[a b c] / 6, first moment
/// V (a + b + c) / 4 and second moment V / 20 (a a^T + b b^T + c c^T + s s^T), s = a + b + c (the
/// closed form for a tetrahedron with one vertex at the origin; Tonon, J. Math. Stat. 2004). The
/// sums give the covariance about o; the inertia is tr(C) I - C, shifted to the centre of mass by
/// the parallel-axis theorem. One pass of 10 sums replaces parry's two passes of full
/// per-tetrahedron tensors (`MassProperties::from_trimesh`); the tests check both against
/// closed forms and trimesh.
pub fn integrate_solid(vertices: &[Vector], triangles: &[[u32; 3]]) -> (f64, Vector, Matrix) {
    let reference = vertices.iter().copied().sum::<Vector>() / vertices.len().max(1) as f64;
    #[derive(Clone, Copy, Default)]
    struct Sums {
        volume: f64,
        moment: [f64; 3],
        // xx, yy, zz, xy, xz, yz
        second: [f64; 6],
    }
    let add = |mut acc: Sums, t: &[u32; 3]| {
        let a = vertices[t[0] as usize] - reference;
        let b = vertices[t[1] as usize] - reference;
        let c = vertices[t[2] as usize] - reference;
        let v = a.dot(b.cross(c)) / 6.0;
        let s = a + b + c;
        acc.volume += v;
        for k in 0..3 {
            acc.moment[k] += v * s[k] / 4.0;
        }
        let w = v / 20.0;
        let pair = |i: usize, j: usize| a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j];
        acc.second[0] += w * pair(0, 0);
        acc.second[1] += w * pair(1, 1);
        acc.second[2] += w * pair(2, 2);
        acc.second[3] += w * pair(0, 1);
        acc.second[4] += w * pair(0, 2);
        acc.second[5] += w * pair(1, 2);
        acc
    };
    // Fixed-size chunks summed in order: the result does not depend on how rayon splits the
    // work, so analyses are bit-for-bit reproducible on any number of threads.
    let total = triangles.par_chunks(SUM_CHUNK).map(|chunk| chunk.iter().fold(Sums::default(), add)).collect::<Vec<_>>().into_iter().fold(
        Sums::default(),
        |x, y| Sums {
            volume: x.volume + y.volume,
            moment: [x.moment[0] + y.moment[0], x.moment[1] + y.moment[1], x.moment[2] + y.moment[2]],
            second: std::array::from_fn(|k| x.second[k] + y.second[k]),
        },
    );
    if total.volume == 0.0 {
        return (0.0, reference, Matrix::ZERO);
    }
    let v = total.volume;
    let d = Vector::from_array(total.moment) / v; // centre relative to the reference
    let [xx, yy, zz, xy, xz, yz] = total.second;
    // Covariance about the centre: C - V d d^T.
    let c = |i: usize, j: usize, raw: f64| raw - v * d[i] * d[j];
    let (cxx, cyy, czz) = (c(0, 0, xx), c(1, 1, yy), c(2, 2, zz));
    let (cxy, cxz, cyz) = (c(0, 1, xy), c(0, 2, xz), c(1, 2, yz));
    let trace = cxx + cyy + czz;
    let inertia = Matrix::from_cols_array(&[trace - cxx, -cxy, -cxz, -cxy, trace - cyy, -cyz, -cxz, -cyz, trace - czz]);
    (v, reference + d, inertia)
}

/// Mass properties of `mesh` at `density`, with any warnings about how they were obtained.
pub fn mass_properties(mesh: &Mesh, density: f64) -> Result<(MassProperties, Vec<Warning>)> {
    crate::error::require_positive("density", density)?;
    let (lo, hi) = mesh.bounds();
    let scale = (hi - lo).length();
    let zero = RELATIVE_ZERO_VOLUME * scale * scale * scale;
    let mut warnings = Vec::new();

    let (volume, com, inertia, source) = if mesh.report.closed {
        let (volume, com, inertia) = integrate_solid(mesh.vertices(), mesh.triangles());
        if volume.abs() <= zero {
            return Err(Error::ZeroVolume { path: mesh.source.clone(), reason: "the closed surface encloses no volume".into() });
        }
        (volume, com, inertia, MassSource::Mesh)
    } else {
        let hull = convex_hull(mesh.vertices()).map_err(|failure| Error::ZeroVolume {
            path: mesh.source.clone(),
            reason: match failure {
                HullFailure::Degenerate => "the mesh is open and all its points are coplanar".into(),
                HullFailure::Internal(why) => format!("the mesh is open and its convex hull failed: {why}"),
            },
        })?;
        let (mut volume, com, mut inertia) = integrate_solid(&hull.vertices, &hull.triangles);
        if volume < 0.0 {
            // Hull winding is parry's; our integral needs outward faces.
            volume = -volume;
            inertia = -inertia;
        }
        if volume <= zero {
            return Err(Error::ZeroVolume { path: mesh.source.clone(), reason: "the mesh is open and its convex hull is flat".into() });
        }
        warnings.push(Warning::new(
            "mass_from_convex_hull",
            "the mesh is open, so its volume, mass, centre of mass and inertia are those of its convex hull (an upper bound on the volume)",
        ));
        (volume, com, inertia, MassSource::ConvexHull)
    };
    let rows = [
        [inertia.x_axis.x, inertia.y_axis.x, inertia.z_axis.x],
        [inertia.x_axis.y, inertia.y_axis.y, inertia.z_axis.y],
        [inertia.x_axis.z, inertia.y_axis.z, inertia.z_axis.z],
    ];
    let mut symmetric = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            symmetric[i][j] = 0.5 * (rows[i][j] + rows[j][i]) * density;
        }
    }
    Ok((MassProperties { volume, density, mass: volume * density, center_of_mass: com.to_array(), inertia: symmetric, source }, warnings))
}
