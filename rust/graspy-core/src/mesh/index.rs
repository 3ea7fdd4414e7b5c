//! The surface's spatial index for queries: parry triangle meshes (each with its BVH) over
//! spatial parts of the mesh.
//!
//! parry builds a BVH on one thread (its binned builder recurses serially): ~50 ms for 100,000
//! triangles, the longest step of `graspy plan` on such a mesh. Split into parts by median cuts
//! of the triangles' centroids, the BVHs build in parallel; a query visits each part whose
//! bounds it reaches and keeps the best answer: the same distances, hits and overlaps as one
//! BVH of the whole surface (tested below).
//!
//! Where triangles tie exactly (a point nearest to an edge they share, a ray through an edge),
//! parry reports one of them, which one depending on the BVH's shape, and so the parts' choice
//! may differ from one BVH's; across parts the first part's triangle is kept. The answers that
//! graspy uses do not depend on that choice: the closest points' normals on edges and corners
//! are the distance's gradient (`Mesh::closest_surface_points`). The parts depend only on the
//! mesh, never on the thread count, so every machine gives the same answers.

use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::partitioning::BvhNode;
use parry3d_f64::query::{
    cast_shapes, intersection_test, PointQuery, PointQueryWithLocation, Ray, RayCast, RayIntersection, ShapeCastHit, ShapeCastOptions,
};
use parry3d_f64::shape::{Cuboid, TriMesh, Triangle, TrianglePointLocation};
use rayon::prelude::*;

/// Parts have at least this many triangles (a smaller mesh is one part): below it a BVH builds
/// in a few milliseconds and every extra part is one more root a query visits.
const PART_MIN_TRIANGLES: usize = 20_000;
/// At most 2^MAX_CUTS parts: four build in parallel on two cores beside the analysis (measured:
/// 38 ms against 55 ms for one part, 100,000 triangles); eight are no faster there.
const MAX_CUTS: u32 = 2;

struct Part {
    trimesh: TriMesh,
    /// The mesh's index of each of this part's triangles.
    triangles: Vec<u32>,
    bounds: Aabb,
}

/// parry triangle meshes over spatial parts of a surface; triangle ids in and out are the
/// whole mesh's.
pub struct SurfaceIndex {
    parts: Vec<Part>,
}

impl SurfaceIndex {
    /// None for a mesh without triangles.
    pub fn build(vertices: &[Vector], triangles: &[[u32; 3]]) -> Option<SurfaceIndex> {
        if triangles.is_empty() {
            return None;
        }
        let mut cuts = 0;
        while cuts < MAX_CUTS && triangles.len() >> (cuts + 1) >= PART_MIN_TRIANGLES {
            cuts += 1;
        }
        let centroid = |t: u32| {
            let [a, b, c] = triangles[t as usize];
            (vertices[a as usize] + vertices[b as usize] + vertices[c as usize]) / 3.0
        };
        let mut ids: Vec<u32> = (0..triangles.len() as u32).collect();
        let mut groups: Vec<&mut [u32]> = vec![&mut ids];
        for _ in 0..cuts {
            groups = groups
                .into_iter()
                .flat_map(|group| {
                    let (lo, hi) = group.iter().fold((Vector::splat(f64::INFINITY), Vector::splat(f64::NEG_INFINITY)), |(lo, hi), &t| {
                        let c = centroid(t);
                        (lo.min(c), hi.max(c))
                    });
                    let extent = hi - lo;
                    let axis = if extent.x >= extent.y && extent.x >= extent.z {
                        0
                    } else if extent.y >= extent.z {
                        1
                    } else {
                        2
                    };
                    let middle = group.len() / 2;
                    // Ties broken by id: the cut is a function of the mesh alone.
                    group.select_nth_unstable_by(middle, |&s, &t| centroid(s)[axis].total_cmp(&centroid(t)[axis]).then(s.cmp(&t)));
                    let (left, right) = group.split_at_mut(middle);
                    [left, right]
                })
                .collect();
        }
        let parts: Option<Vec<Part>> = groups
            .into_par_iter()
            .map(|group| {
                group.sort_unstable();
                let trimesh = if cuts == 0 {
                    TriMesh::new(vertices.to_vec(), triangles.to_vec()).ok()?
                } else {
                    // Each part keeps only its own vertices (in first-use order), not a copy of all.
                    let mut renumbered = vec![u32::MAX; vertices.len()];
                    let mut own_vertices = Vec::new();
                    let own: Vec<[u32; 3]> = group
                        .iter()
                        .map(|&t| {
                            triangles[t as usize].map(|v| {
                                if renumbered[v as usize] == u32::MAX {
                                    renumbered[v as usize] = own_vertices.len() as u32;
                                    own_vertices.push(vertices[v as usize]);
                                }
                                renumbered[v as usize]
                            })
                        })
                        .collect();
                    TriMesh::new(own_vertices, own).ok()?
                };
                let bounds = trimesh.local_aabb();
                Some(Part { trimesh, triangles: group.to_vec(), bounds })
            })
            .collect();
        Some(SurfaceIndex { parts: parts? })
    }

    /// The diagonal of the surface's bounding box.
    pub fn size(&self) -> f64 {
        let all = self.parts.iter().fold(self.parts[0].bounds, |b, p| b.merged(&p.bounds));
        (all.maxs - all.mins).length()
    }

    /// How many parts the surface is split into.
    pub fn parts(&self) -> usize {
        self.parts.len()
    }

    /// The closest surface point to `q`, its triangle, and whether the point lies inside that
    /// triangle (not on one of its edges or corners, which other triangles share).
    pub fn project_point(&self, q: Vector) -> (Vector, u32, bool) {
        let mut order: Vec<(f64, &Part)> = self.parts.iter().map(|p| (p.bounds.distance_to_local_point(q, true), p)).collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best: Option<(f64, Vector, u32, bool)> = None;
        for (reach, part) in order {
            if best.is_some_and(|(d, ..)| reach > d) {
                break;
            }
            let (projection, (t, location)) = part.trimesh.project_local_point_and_get_location(q, false);
            let d = (projection.point - q).length();
            if best.is_none_or(|(b, ..)| d < b) {
                let inside = matches!(location, TrianglePointLocation::OnFace(..) | TrianglePointLocation::OnSolid);
                best = Some((d, projection.point, part.triangles[t as usize], inside));
            }
        }
        let (_, point, triangle, inside) = best.expect("an index has at least one part");
        (point, triangle, inside)
    }

    /// The first surface (either side) the ray meets within `max_distance`, with the mesh's
    /// triangle in `subshape`.
    pub fn cast_ray(&self, ray: &Ray, max_distance: f64) -> Option<RayIntersection> {
        let mut best: Option<RayIntersection> = None;
        for part in &self.parts {
            let limit = best.map_or(max_distance, |b| b.time_of_impact);
            if let Some(mut hit) = part.trimesh.cast_local_ray_and_get_normal(ray, limit, false) {
                if best.is_none() || hit.time_of_impact < limit {
                    hit.subshape = part.triangles[hit.subshape as usize];
                    best = Some(hit);
                }
            }
        }
        best
    }

    /// Where a cuboid at `pose` moving at `velocity` first touches the surface (parry's shape
    /// cast, the mesh first), with the mesh's triangle in `subshape1`.
    pub fn cast_cuboid(&self, pose: &Pose, velocity: Vector, cuboid: &Cuboid, options: ShapeCastOptions) -> Option<ShapeCastHit> {
        let mut best: Option<ShapeCastHit> = None;
        for part in &self.parts {
            let limit = best.map_or(options.max_time_of_impact, |b| b.time_of_impact);
            let options = ShapeCastOptions { max_time_of_impact: limit, ..options };
            if let Ok(Some(mut hit)) = cast_shapes(&Pose::identity(), Vector::ZERO, &part.trimesh, pose, velocity, cuboid, options) {
                if best.is_none() || hit.time_of_impact < limit {
                    hit.subshape1 = part.triangles[hit.subshape1 as usize];
                    best = Some(hit);
                }
            }
        }
        best
    }

    /// Whether a cuboid at `pose` overlaps the surface (touching counts).
    pub fn intersects_cuboid(&self, pose: &Pose, cuboid: &Cuboid) -> bool {
        self.parts
            .iter()
            .any(|part| matches!(intersection_test(pose, cuboid, &Pose::identity(), &part.trimesh), Ok(hit) if hit.intersecting))
    }

    /// The triangles (the mesh's id and the triangle) in BVH leaves that `check` lets through;
    /// `check` sees every node on the way down and prunes the subtrees it refuses.
    pub fn leaves<'a, F: Fn(&BvhNode) -> bool>(&'a self, check: &'a F) -> impl Iterator<Item = (u32, Triangle)> + 'a {
        self.parts.iter().flat_map(move |part| {
            part.trimesh.bvh().leaves(check).map(move |leaf| (part.triangles[leaf as usize], part.trimesh.triangle(leaf)))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bumpy closed sphere of `bands` latitude bands (about 4 bands^2 triangles).
    fn sphere(bands: u32) -> (Vec<Vector>, Vec<[u32; 3]>) {
        let meridians = 2 * bands;
        let mut v = vec![Vector::new(0.0, 0.0, 1.0)];
        for i in 1..bands {
            let theta = std::f64::consts::PI * i as f64 / bands as f64;
            for j in 0..meridians {
                let phi = 2.0 * std::f64::consts::PI * j as f64 / meridians as f64;
                let r = 1.0 + 0.05 * (5.0 * theta).sin() * (3.0 * phi).cos();
                v.push(Vector::new(r * theta.sin() * phi.cos(), r * theta.sin() * phi.sin(), r * theta.cos()));
            }
        }
        v.push(Vector::new(0.0, 0.0, -1.0));
        let ring = |i: u32, j: u32| 1 + (i - 1) * meridians + j % meridians;
        let mut f = Vec::new();
        for j in 0..meridians {
            f.push([0, ring(1, j), ring(1, j + 1)]);
            f.push([v.len() as u32 - 1, ring(bands - 1, j + 1), ring(bands - 1, j)]);
        }
        for i in 1..bands - 1 {
            for j in 0..meridians {
                f.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
                f.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
            }
        }
        (v, f)
    }

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn unit(&mut self) -> Vector {
            loop {
                let v = Vector::new(2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0);
                if v.length() > 0.1 && v.length() < 1.0 {
                    return v.normalize();
                }
            }
        }
    }

    #[test]
    fn parts_are_a_partition_of_the_triangles() {
        let (v, f) = sphere(110);
        let index = SurfaceIndex::build(&v, &f).unwrap();
        assert_eq!(index.parts(), 2, "{} triangles", f.len());
        let mut seen: Vec<u32> = index.parts.iter().flat_map(|p| p.triangles.iter().copied()).collect();
        seen.sort_unstable();
        assert_eq!(seen, (0..f.len() as u32).collect::<Vec<_>>());
        for part in &index.parts {
            for (local, &t) in part.triangles.iter().enumerate() {
                let corners = part.trimesh.indices()[local].map(|i| part.trimesh.vertices()[i as usize]);
                assert_eq!(corners, f[t as usize].map(|i| v[i as usize]));
            }
        }
        let stored: usize = index.parts.iter().map(|p| p.trimesh.vertices().len()).sum();
        assert!(stored < v.len() + v.len() / 10, "{stored} vertices stored for {}", v.len());
        let (small_v, small_f) = sphere(20);
        assert_eq!(SurfaceIndex::build(&small_v, &small_f).unwrap().parts(), 1);
        assert!(SurfaceIndex::build(&v, &[]).is_none());
    }

    /// Every query over four parts against parry's one mesh of the whole surface.
    #[test]
    fn queries_over_parts_agree_with_one_mesh() {
        let (v, f) = sphere(150);
        let index = SurfaceIndex::build(&v, &f).unwrap();
        assert_eq!(index.parts(), 4, "{} triangles", f.len());
        let whole = TriMesh::new(v.clone(), f.clone()).unwrap();
        let mut rng = Lcg(3);
        let (mut hits, mut inside) = (0, 0);
        for _ in 0..2000 {
            let q = rng.unit() * (0.3 + 1.2 * rng.next());
            let (p, t, _) = index.project_point(q);
            let (reference, (rt, _)) = whole.project_local_point_and_get_location(q, false);
            assert!(((p - q).length() - (reference.point - q).length()).abs() < 1e-12);
            if (p - reference.point).length() < 1e-12 {
                assert!(t == rt || whole.triangle(t).distance_to_local_point(q, false) - (reference.point - q).length() < 1e-12);
            }
            let ray = Ray::new(q, rng.unit());
            let hit = index.cast_ray(&ray, 1.5);
            let reference = whole.cast_local_ray_and_get_normal(&ray, 1.5, false);
            assert_eq!(hit.is_some(), reference.is_some());
            if let (Some(h), Some(r)) = (hit, reference) {
                hits += 1;
                assert!((h.time_of_impact - r.time_of_impact).abs() < 1e-12);
                assert_eq!(h.feature == parry3d_f64::shape::FeatureId::Face(0), r.feature == parry3d_f64::shape::FeatureId::Face(0));
                let on = ray.point_at(h.time_of_impact);
                assert!(whole.triangle(h.subshape).distance_to_local_point(on, false) < 1e-12);
            }
            let pose = Pose::from_parts(q, parry3d_f64::math::Rotation::from_scaled_axis(rng.unit() * rng.next()));
            let cuboid = Cuboid::new(Vector::new(0.05, 0.1, 0.02) * (0.2 + rng.next()));
            let overlaps = index.intersects_cuboid(&pose, &cuboid);
            assert_eq!(overlaps, matches!(intersection_test(&pose, &cuboid, &Pose::identity(), &whole), Ok(hit) if hit.intersecting));
            inside += overlaps as usize;
            let velocity = rng.unit();
            let options = ShapeCastOptions { max_time_of_impact: 1.0, ..ShapeCastOptions::default() };
            let hit = index.cast_cuboid(&pose, velocity, &cuboid, options);
            let reference = cast_shapes(&Pose::identity(), Vector::ZERO, &whole, &pose, velocity, &cuboid, options).ok().flatten();
            assert_eq!(hit.is_some(), reference.is_some());
            if let (Some(h), Some(r)) = (hit, reference) {
                assert!((h.time_of_impact - r.time_of_impact).abs() < 1e-9, "{} vs {}", h.time_of_impact, r.time_of_impact);
                assert!(whole.triangle(h.subshape1).distance_to_local_point(h.witness1, false) < 1e-9);
            }
            let (lo, hi) = (q - Vector::splat(0.1), q + Vector::splat(0.1));
            let check = |node: &BvhNode| node.mins().cmple(hi).all() && node.maxs().cmpge(lo).all();
            let mut found: Vec<u32> = index
                .leaves(&check)
                .map(|(t, triangle)| {
                    assert_eq!(triangle.a, v[f[t as usize][0] as usize]);
                    t
                })
                .collect();
            let mut expected: Vec<u32> = whole.bvh().leaves(&check).collect();
            found.sort_unstable();
            expected.sort_unstable();
            assert_eq!(found, expected);
        }
        assert!(hits > 500 && inside > 200, "{hits} ray hits, {inside} overlapping boxes");
    }
}
