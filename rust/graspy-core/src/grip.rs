//! Seed 000 section 6.2.3's grip recommendation for an object as it rests, with the approach
//! direction, the tripod opening angle (eq. 6.11) and the via-posture (section 6.2.4.1).

use parry3d_f64::math::Vector;

use crate::cip::ShapeClass;
use crate::hand::{Hand, HandKind};
use crate::principal::{span, PrincipalFrame};

/// An axis within this angle of the support normal counts as vertical (45 degrees).
const VERTICAL_COSINE: f64 = std::f64::consts::FRAC_1_SQRT_2;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GripKind {
    /// Thumb against finger(s) along one opposition axis.
    Opposition,
    /// Thumb against two abducted fingers (seed 000 Fig. 6.13).
    Tripod,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ViaPosture {
    /// Distance from the centre of mass back along the approach to the palm, m.
    pub distance: f64,
    /// Palm position at the via-posture, m (object frame).
    pub position: [f64; 3],
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct Grip {
    pub kind: GripKind,
    /// Which rule of section 6.2.3 produced it.
    pub rule: &'static str,
    /// Unit opposition axis, through the centre of mass.
    pub opposition_axis: [f64; 3],
    /// Unit direction the hand moves in for the final approach.
    pub approach: [f64; 3],
    /// `above` (against the support normal) or `side`.
    pub approach_from: &'static str,
    /// The object's width along the opposition axis, m.
    pub width: f64,
    /// Whether `width` is within the hand's opening.
    pub fits_hand: bool,
    /// Seed 000 eq. (6.11) theta = (D - i)/D in radians for a tripod (0 for parallel fingers).
    pub opening_angle: f64,
    /// D of eq. (6.11): the mean of the three extents, m (tripod only, else 0).
    pub diameter: f64,
    /// Whether this hand can form the grip (a parallel jaw cannot abduct fingers for a tripod).
    pub hand_can_execute: bool,
    pub via_posture: ViaPosture,
}

/// The recommendation for an object with principal frame `frame` and centre of mass `com`
/// resting on a plane with unit normal `up`.
pub fn recommend_grip(points: &[Vector], frame: &PrincipalFrame, com: Vector, class: ShapeClass, up: Vector, hand: &Hand) -> Grip {
    let axes = frame.axes.map(Vector::from_array);
    let vertical = |v: Vector| v.dot(up).abs() > VERTICAL_COSINE;
    let horizontal = |v: Vector| {
        let h = v - up * v.dot(up);
        if h.length() > 1e-9 {
            h.normalize()
        } else {
            crate::support::plane_basis(up).0
        }
    };
    let above = -up;

    let (kind, rule, opposition, approach, from) = match class {
        ShapeClass::Flat => {
            if !vertical(axes[2]) {
                // The thin side is free: oppose across it, from above (section 6.2.3, Fig. 6.12a).
                (GripKind::Opposition, "flat: across the minor dimension", axes[2], above, "above")
            } else {
                // Lying on its graspable feature: the next dimension instead (Fig. 6.12b).
                (GripKind::Opposition, "flat, lying on its thin side: across the middle dimension", horizontal(axes[1]), above, "above")
            }
        }
        ShapeClass::Elongated => {
            if vertical(axes[0]) {
                // Standing: the opposition axis crosses the long axis; from the side (Fig. 6.11a).
                let opposition = horizontal(axes[1]);
                (
                    GripKind::Opposition,
                    "elongated, standing: about the long axis from the side",
                    opposition,
                    up.cross(opposition).normalize(),
                    "side",
                )
            } else {
                // Lying: only from above, toward the centre of mass (Fig. 6.11b).
                let opposition = up.cross(axes[0]).normalize();
                (GripKind::Opposition, "elongated, lying: about the long axis from above", opposition, above, "above")
            }
        }
        ShapeClass::Neutral => {
            // Either strategy works (section 6.2.3) and movement economy decides: a neutral
            // object standing on its long axis is taken from the side like a standing AOS object,
            // any other across its smallest free dimension from above like an SOS object.
            if vertical(axes[0]) {
                let opposition = horizontal(axes[2]);
                (
                    GripKind::Opposition,
                    "neutral, standing: across the smallest dimension from the side",
                    opposition,
                    up.cross(opposition).normalize(),
                    "side",
                )
            } else {
                let axis = if vertical(axes[2]) { horizontal(axes[1]) } else { axes[2] };
                (GripKind::Opposition, "neutral: across the smallest free dimension from above", axis, above, "above")
            }
        }
        ShapeClass::Round => (GripKind::Tripod, "round: tripod from above", horizontal(axes[0]), above, "above"),
    };

    let (lo, hi) = span(points, opposition);
    let width = hi - lo;
    let (diameter, opening_angle) = if kind == GripKind::Tripod {
        let d = (frame.extents[0] + frame.extents[1] + frame.extents[2]) / 3.0;
        (d, tripod_opening_angle(d, hand.inter_finger_distance))
    } else {
        (0.0, 0.0)
    };
    let hand_can_execute = match kind {
        GripKind::Tripod => hand.kind != HandKind::ParallelJaw,
        GripKind::Opposition => true,
    };
    let via_posture = via_posture(points, com, approach, hand);
    Grip {
        kind,
        rule,
        opposition_axis: without_negative_zero(opposition),
        approach: without_negative_zero(approach),
        approach_from: from,
        width,
        fits_hand: width <= hand.max_opening,
        opening_angle,
        diameter,
        hand_can_execute,
        via_posture,
    }
}

/// Components as an array, with -0.0 written as 0.0 (negating +z must not print "-0").
fn without_negative_zero(v: Vector) -> [f64; 3] {
    v.to_array().map(|x| x + 0.0)
}

/// Seed 000 eq. (6.11): theta = (D - i) / D, radians. For D <= i the fingers cannot spread, so
/// the angle is 0 (parallel fingers) rather than the formula's negative value.
pub fn tripod_opening_angle(diameter: f64, inter_finger_distance: f64) -> f64 {
    if diameter <= 0.0 {
        return 0.0;
    }
    ((diameter - inter_finger_distance) / diameter).max(0.0)
}

/// Seed 000 section 6.2.4.1: the hand waits in the grasping direction, far enough that the
/// fingertips clear the object by the hand's safety margin. The distance is measured from the
/// centre of mass to the palm: the object's extent toward the hand, plus the margin, plus the
/// finger length.
pub fn via_posture(points: &[Vector], com: Vector, approach: Vector, hand: &Hand) -> ViaPosture {
    let (lo, _) = span(points, approach);
    let near = com.dot(approach) - lo;
    let distance = near + hand.safety_margin + hand.finger_length;
    ViaPosture { distance, position: (com - approach * distance).to_array() }
}
