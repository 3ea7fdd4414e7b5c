//! Issue 22 item 3: the depths the global search covers when the user gives none. Seed 003
//! searches a given workspace (notes/stereo-cns.md section 4: `positionSpace`, a cylinder ring
//! in front of the robot); graspy derives one from the calibration and the object's size:
//!
//! * **near**: the smallest depth at which the object's bounding sphere (the seed's radius r
//!   about the vertex mean) on the reference camera's axis lies inside every camera's image,
//!   i.e. where all cameras see the whole object;
//! * **far**: the depth at which its image radius r f / z falls to [`MIN_SEARCH_RADIUS_PX`] at
//!   the search's pyramid level: a smaller contour has too few samples to tell the object from
//!   clutter (notes 6.4's false alarms were small far contours).
//!
//! With a support plane (a table, `n . x = d` in the world, n pointing to the cameras' side)
//! the range is narrowed to the depths at which an object resting on the plane (its centre 0 to
//! r above it) is seen in the first camera's image.

use nalgebra::{Point3, Vector3};

use super::camera::Camera;

/// The smallest image radius searched by default, px at the search's pyramid level (the notes'
/// 320 x 240 design, where a 6 px depth step is the search's grid).
pub const MIN_SEARCH_RADIUS_PX: f64 = 12.0;

/// Whether a sphere of `radius` at `centre` (world) lies inside `camera`'s image: on the inner
/// side of each of the four planes through the camera centre and an image border, by at least
/// the radius.
pub fn sphere_in_view(camera: &Camera, centre: &Point3<f64>, radius: f64) -> bool {
    let p = camera.world_camera.inverse() * centre;
    if p.z <= radius {
        return false;
    }
    let (w, h) = (camera.width as f64 - 0.5, camera.height as f64 - 0.5);
    let rays = [(-0.5, -0.5), (w, -0.5), (w, h), (-0.5, h)].map(|(u, v)| camera.ray(u, v));
    (0..4).all(|k| {
        let n = rays[k].cross(&rays[(k + 1) % 4]).normalize();
        // Oriented to the optical axis's side.
        let n = if n.z < 0.0 { -n } else { n };
        n.dot(&p.coords) >= radius
    })
}

/// The calibration's depth range (m along `reference`'s axis) for an object of bounding radius
/// `radius`, searched at focal length `search_focal` px: (near, far) as the module says, or
/// None when no depth up to `far` shows the whole object in every camera.
pub fn calibrated_depths(cameras: &[Camera], reference: &Camera, radius: f64, search_focal: f64) -> Option<(f64, f64)> {
    let radius = radius.max(1e-6);
    let far = radius * search_focal / MIN_SEARCH_RADIUS_PX;
    let mut z = radius;
    while z < far {
        let centre = reference.world_camera * Point3::new(0.0, 0.0, z);
        if cameras.iter().all(|c| sphere_in_view(c, &centre, radius)) {
            return Some((z, far));
        }
        z *= 1.01;
    }
    None
}

/// [`calibrated_depths`] narrowed to an object resting on the plane `normal . x = offset`
/// (world; `normal` towards the cameras): the depths along `reference`'s axis of the points
/// where the first camera's pixel rays (a 33 x 25 grid over the image) meet the plane raised by
/// 0 and by `radius` (the object's centre lies between), clipped to the calibrated range. None
/// when the plane is not in view within that range.
pub fn support_plane_depths(
    cameras: &[Camera],
    reference: &Camera,
    normal: &Vector3<f64>,
    offset: f64,
    radius: f64,
    search_focal: f64,
) -> Option<(f64, f64)> {
    let (near, far) = calibrated_depths(cameras, reference, radius, search_focal)?;
    let n = normal.try_normalize(1e-12)?;
    let offset = offset / normal.norm();
    let camera = &cameras[0];
    let origin = camera.world_camera.translation.vector;
    let axis = reference.world_camera.rotation * Vector3::z();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..=32 {
        for j in 0..=24 {
            let (u, v) = (i as f64 / 32.0 * (camera.width as f64 - 1.0), j as f64 / 24.0 * (camera.height as f64 - 1.0));
            let dir = camera.world_camera.rotation * camera.ray(u, v);
            let denom = n.dot(&dir);
            if denom.abs() < 1e-12 {
                continue;
            }
            for lift in [0.0, radius] {
                let t = (offset + lift - n.dot(&origin)) / denom;
                if t > 0.0 {
                    let depth = (origin + dir * t - reference.world_camera.translation.vector).dot(&axis);
                    lo = lo.min(depth);
                    hi = hi.max(depth);
                }
            }
        }
    }
    let (lo, hi) = (lo.max(near), hi.min(far));
    (lo <= hi).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    fn camera(x: f64) -> Camera {
        Camera {
            width: 320,
            height: 240,
            fx: 272.0,
            fy: 272.0,
            cx: 159.5,
            cy: 119.5,
            world_camera: Isometry3::from_parts(Translation3::new(x, 0.0, 0.0), UnitQuaternion::identity()),
        }
    }

    #[test]
    fn the_near_end_is_where_both_cameras_see_the_whole_sphere() {
        // Parallel cameras 6 cm apart, a sphere of 5 cm on the middle axis: the left camera's
        // right border plane is x = -0.03 + z 160 / 272 (the border at u = 319.5); its distance
        // to the sphere's centre (0, 0, z) reaches 0.05 when (160 z / 272 - 0.03) / sqrt(1 +
        // (160 / 272)^2) = 0.05; the vertical border needs 120 z / 272 / sqrt(1 + (120/272)^2)
        // = 0.05 (z = 0.1240), the smaller one.
        let cams = [camera(-0.03), camera(0.03)];
        let reference = camera(0.0);
        let (near, far) = calibrated_depths(&cams, &reference, 0.05, 272.0).unwrap();
        let s = (1.0f64 + (160.0f64 / 272.0).powi(2)).sqrt();
        let horizontal = (0.05 * s + 0.03) * 272.0 / 160.0;
        let vertical = 0.05 * (1.0f64 + (120.0f64 / 272.0).powi(2)).sqrt() * 272.0 / 120.0;
        let want = horizontal.max(vertical);
        assert!((near - want).abs() < 0.011 * want, "{near} vs {want}");
        assert!((far - 0.05 * 272.0 / MIN_SEARCH_RADIUS_PX).abs() < 1e-12);
    }

    #[test]
    fn a_table_below_the_cameras_bounds_the_depths() {
        // Cameras looking along +z with y down; a table 0.3 m below (y = 0.3, normal -y): the
        // lowest image row's ray (v = 239) meets the table raised by r (where a resting
        // object's centre can be at most) at z = 0.25 272 / 119.5, the nearest depth; the far
        // end is the size limit (the rays above the horizon never meet the table).
        let cams = [camera(-0.03), camera(0.03)];
        let reference = camera(0.0);
        let (near, far) = support_plane_depths(&cams, &reference, &Vector3::new(0.0, -1.0, 0.0), -0.3, 0.05, 272.0).unwrap();
        let nearest = 0.25 * 272.0 / 119.5;
        assert!((near - nearest).abs() < 1e-9, "{near} vs {nearest}");
        assert!((far - 0.05 * 272.0 / MIN_SEARCH_RADIUS_PX).abs() < 1e-12);
        // A plane behind the cameras is never in view.
        assert!(support_plane_depths(&cams, &reference, &Vector3::new(0.0, 0.0, 1.0), -1.0, 0.05, 272.0).is_none());
    }
}
