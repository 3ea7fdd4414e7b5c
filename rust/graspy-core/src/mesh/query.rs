//! Point and ray queries against a mesh (parry's BVH), batched with rayon: nearest surface
//! points with their inward normals, and rays that find where a closing finger meets the surface.

use parry3d_f64::query::Ray;
use parry3d_f64::shape::FeatureId;
use rayon::prelude::*;

use super::{Mesh, Vector};

/// A point on the surface with the inward unit normal there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    pub point: [f64; 3],
    /// Inward (into the object) unit normal: its triangle's, or for the closest point to a query
    /// on an edge or a corner, the distance's gradient (see [`Mesh::closest_surface_points`]).
    pub inward_normal: [f64; 3],
    pub triangle: u32,
    /// Distance from the query point (closest-point queries) or along the ray (ray casts), m.
    pub distance: f64,
}

impl Mesh {
    /// Inward unit normal of triangle `t` (faces are oriented outward by cleaning).
    pub fn inward_normal(&self, t: u32) -> [f64; 3] {
        let tri = self.triangles()[t as usize];
        let v = self.vertices();
        let (a, b, c) = (v[tri[0] as usize], v[tri[1] as usize], v[tri[2] as usize]);
        let n = (b - a).cross(c - a);
        let len = n.length();
        if len > 0.0 {
            // + 0.0 turns -0.0 into 0.0 so that JSON output has no "-0.0".
            (-n / len).to_array().map(|x| x + 0.0)
        } else {
            [0.0, 0.0, 0.0]
        }
    }

    /// The closest surface point to each query point, with the normal there: its triangle's
    /// when the point lies inside a triangle; on an edge or a corner, which several triangles
    /// share, the direction between the query point and the surface (the gradient of the
    /// distance, turned inward), so that the normal does not depend on which of the triangles
    /// the search reports: beyond a box's edge, the side's normal for a point level with the top.
    /// A query point on the surface itself (within 1e-9 of the mesh's size) takes the
    /// triangle's normal.
    pub fn closest_surface_points(&self, points: &[[f64; 3]]) -> Vec<Option<SurfacePoint>> {
        let Some(index) = self.index() else {
            return vec![None; points.len()];
        };
        let on_surface = 1e-9 * index.size();
        points
            .par_iter()
            .map(|p| {
                let q = Vector::from_array(*p);
                if !q.is_finite() {
                    return None;
                }
                let (point, triangle, inside) = index.project_point(q);
                let away = q - point;
                let distance = away.length();
                let face = self.inward_normal(triangle);
                let inward_normal = if inside || distance <= on_surface {
                    face
                } else {
                    // Outside the surface (the query on the side the face's outward normal points
                    // to) the inward normal points from the query to the surface; inside, away.
                    let outside = away.dot(Vector::from_array(face)) <= 0.0;
                    let n = if outside { -away / distance } else { away / distance };
                    n.to_array().map(|x| x + 0.0)
                };
                Some(SurfacePoint { point: point.to_array(), inward_normal, triangle, distance })
            })
            .collect()
    }

    /// How far a grasp's contacts may lie from the surface before they are not on it, m: 1 mm or
    /// 1 % of the bounding box's diagonal, whichever is larger. 1 mm absorbs exporters' rounding
    /// and a dataset's contacts computed on a simplified or watertight copy of the mesh (a few
    /// tenths of a mm on YCB-sized objects); the diagonal's share scales it for large objects,
    /// whose remeshed copies differ by more. A contact 10 m or 45 km off is off either way.
    pub fn contact_tolerance(&self) -> f64 {
        let size = self.index().map_or(0.0, |index| index.size());
        (0.01 * size).max(1e-3)
    }

    /// For every grasp (`contacts_per_grasp` consecutive rows of `points`), the largest distance
    /// from one of its contacts to the surface (parry's point projection), m; a grasp is on the
    /// surface when that is at most [`Mesh::contact_tolerance`]. A point that is not finite is
    /// infinitely far.
    pub fn contact_distances(&self, points: &[[f64; 3]], contacts_per_grasp: usize) -> crate::Result<Vec<f64>> {
        if contacts_per_grasp == 0 || !points.len().is_multiple_of(contacts_per_grasp) {
            return Err(crate::Error::InvalidArgument(format!(
                "{} contact rows do not split into grasps of {contacts_per_grasp} contacts",
                points.len()
            )));
        }
        let hits = self.closest_surface_points(points);
        Ok(hits
            .chunks(contacts_per_grasp)
            .map(|grasp| grasp.iter().map(|h| h.map_or(f64::INFINITY, |h| h.distance)).fold(0.0, f64::max))
            .collect())
    }

    /// The first front-facing surface hit by each ray (origin, unit direction) within
    /// `max_distance`; None for a miss, or when the first surface met is a back face (the ray
    /// starts inside the object).
    pub fn cast_rays(&self, rays: &[([f64; 3], [f64; 3])], max_distance: f64) -> Vec<Option<SurfacePoint>> {
        rays.par_iter().map(|(origin, dir)| self.cast_ray(*origin, *dir, max_distance)).collect()
    }

    /// Whether `point` is inside the closed mesh: the first surface a ray from it meets is a
    /// back face (the ray's direction is skewed off the axes, away from edges of axis-aligned
    /// meshes).
    pub fn contains(&self, point: [f64; 3]) -> bool {
        let Some(index) = self.index() else { return false };
        let dir = Vector::new(0.812_403_840_463_596, 0.487_442_304_278_157_6, 0.319_755_150_818_451_2).normalize();
        let ray = Ray::new(Vector::from_array(point), dir);
        match index.cast_ray(&ray, f64::MAX) {
            Some(hit) => hit.feature != FeatureId::Face(0),
            None => false,
        }
    }

    /// How far along the ray the first surface lies, whichever side it faces (from inside the
    /// object: where the ray leaves it); None when it meets nothing within `max_distance`.
    pub fn first_surface_distance(&self, origin: [f64; 3], dir: [f64; 3], max_distance: f64) -> Option<f64> {
        let index = self.index()?;
        let ray = Ray::new(Vector::from_array(origin), Vector::from_array(dir));
        index.cast_ray(&ray, max_distance).map(|hit| hit.time_of_impact)
    }

    /// One ray of [`Mesh::cast_rays`].
    pub fn cast_ray(&self, origin: [f64; 3], dir: [f64; 3], max_distance: f64) -> Option<SurfacePoint> {
        let index = self.index()?;
        let ray = Ray::new(Vector::from_array(origin), Vector::from_array(dir));
        let hit = index.cast_ray(&ray, max_distance)?;
        // parry reports the triangle in `subshape` and, in `feature`, which side was hit:
        // Face(0) is the side its counter-clockwise normal faces, i.e. outside.
        let triangle = hit.subshape;
        if hit.feature != FeatureId::Face(0) || triangle >= self.triangles().len() as u32 {
            return None;
        }
        Some(SurfacePoint {
            point: ray.point_at(hit.time_of_impact).to_array(),
            inward_normal: self.inward_normal(triangle),
            triangle,
            distance: hit.time_of_impact,
        })
    }
}
