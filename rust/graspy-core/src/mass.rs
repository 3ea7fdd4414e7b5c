//! Mass properties of a solid bounded by a triangle surface.
//!
//! The per-tetrahedron formulas are parry's (`trimesh_signed_volume_and_center_of_mass`'s
//! decomposition and `tetrahedron_unit_inertia_tensor_wrt_point`); this module sums them in
//! parallel with rayon and decides *which* surface to integrate: the mesh itself when it is
//! closed, or its convex hull as a documented stand-in when it is open (an open surface encloses
//! no volume, and integrating it anyway gives a number that depends on where the origin is).

use parry3d_f64::mass_properties::details::tetrahedron_unit_inertia_tensor_wrt_point;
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

/// Volume, centre and inertia (density 1) of the solid bounded by an outward triangle surface.
pub fn integrate_solid(vertices: &[Vector], triangles: &[[u32; 3]]) -> (f64, Vector, Matrix) {
    // A reference point near the surface keeps the tetrahedra well conditioned.
    let reference = vertices.iter().copied().sum::<Vector>() / vertices.len().max(1) as f64;
    let tet = |t: &[u32; 3]| {
        let (a, b, c) = (
            vertices[t[0] as usize],
            vertices[t[1] as usize],
            vertices[t[2] as usize],
        );
        ((a - reference).dot((b - reference).cross(c - reference)) / 6.0, a, b, c)
    };
    // Fixed-size chunks summed in order: the result does not depend on how rayon splits the
    // work, so analyses are bit-for-bit reproducible on any number of threads.
    let (volume, moment) = triangles
        .par_chunks(SUM_CHUNK)
        .map(|chunk| {
            chunk.iter().fold((0.0, Vector::ZERO), |(v, m), t| {
                let (dv, a, b, c) = tet(t);
                (v + dv, m + (reference + a + b + c) * (dv / 4.0))
            })
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold((0.0, Vector::ZERO), |x, y| (x.0 + y.0, x.1 + y.1));
    if volume == 0.0 {
        return (0.0, reference, Matrix::ZERO);
    }
    let com = moment / volume;
    let inertia = triangles
        .par_chunks(SUM_CHUNK)
        .map(|chunk| {
            chunk.iter().fold(Matrix::ZERO, |acc, t| {
                let (a, b, c) = (
                    vertices[t[0] as usize],
                    vertices[t[1] as usize],
                    vertices[t[2] as usize],
                );
                let v = (a - com).dot((b - com).cross(c - com)) / 6.0;
                acc + tetrahedron_unit_inertia_tensor_wrt_point(com, com, a, b, c) * v
            })
        })
        .collect::<Vec<_>>()
        .into_iter()
        .fold(Matrix::ZERO, |x, y| x + y);
    (volume, com, inertia)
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
            return Err(Error::ZeroVolume {
                path: mesh.source.clone(),
                reason: "the closed surface encloses no volume".into(),
            });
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
            return Err(Error::ZeroVolume {
                path: mesh.source.clone(),
                reason: "the mesh is open and its convex hull is flat".into(),
            });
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
    Ok((
        MassProperties {
            volume,
            density,
            mass: volume * density,
            center_of_mass: com.to_array(),
            inertia: symmetric,
            source,
        },
        warnings,
    ))
}
