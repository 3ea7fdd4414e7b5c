//! Seed 000 section 6.2.2.1's visual criteria for a grasp: how far its opposition axis passes
//! from the centre of mass, and how well it aligns with the object's principal axes.
//!
//! The grasp axis: for two contacts, the line through them; for more, the line from the first
//! contact (the thumb) to the centroid of the others (the virtual finger opposing it, seed 000
//! section 6.2.3).

use super::contact::{cross3, dot3, norm3, normalize3, sub3, V3};

/// The grasp axis as (a point on it, unit direction), or None for fewer than two distinct points.
pub fn grasp_axis(contacts: &[V3]) -> Option<(V3, V3)> {
    if contacts.len() < 2 {
        return None;
    }
    let thumb = contacts[0];
    let rest = &contacts[1..];
    let mut centroid = [0.0; 3];
    for c in rest {
        for k in 0..3 {
            centroid[k] += c[k] / rest.len() as f64;
        }
    }
    let direction = normalize3(sub3(centroid, thumb))?;
    Some((thumb, direction))
}

/// Distance from the centre of mass to the grasp axis, m (seed 000: "the opposition axis of the
/// grip should always pass close to the object center of mass"). NaN without an axis.
pub fn com_distance(contacts: &[V3], com: V3) -> f64 {
    match grasp_axis(contacts) {
        Some((origin, direction)) => norm3(cross3(sub3(com, origin), direction)),
        None => f64::NAN,
    }
}

/// Angle between the grasp axis and the nearest principal axis, radians in [0, pi/2] (seed 000:
/// "grasping along the main inertia axes is preferred"). NaN without an axis.
pub fn axis_alignment(contacts: &[V3], principal_axes: &[V3; 3]) -> f64 {
    match grasp_axis(contacts) {
        Some((_, direction)) => principal_axes.iter().map(|a| dot3(*a, direction).abs().min(1.0).acos()).fold(f64::INFINITY, f64::min),
        None => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_through_the_centre() {
        let c = [[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]];
        assert_eq!(com_distance(&c, [0.0, 0.0, 0.0]), 0.0);
        assert!((com_distance(&c, [0.0, 0.02, 0.0]) - 0.02).abs() < 1e-15);
        let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(axis_alignment(&c, &axes), 0.0);
        let diagonal = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
        assert!((axis_alignment(&diagonal, &axes) - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    }

    #[test]
    fn thumb_against_two_fingers() {
        let c = [[0.0, -0.05, 0.0], [0.02, 0.05, 0.0], [-0.02, 0.05, 0.0]];
        assert!(com_distance(&c, [0.0, 0.0, 0.0]).abs() < 1e-15);
    }
}
