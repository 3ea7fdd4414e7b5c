//! Seed 000 section 6.2.4.2 ("A Helping Tactile Hand"): hand corrections from the extensions at
//! which the fingers stopped on the object, and a planar simulator that applies them.
//!
//! - eq. (6.12): alpha = arctan((e3 - e2) / i), the rotation that gives the two parallel fingers
//!   equal extensions (i the inter-finger distance); executed only if |alpha| > 2 deg.
//! - eq. (6.13): z = ((e2 + e3) / 2 - e1) / 2, the translation along the grasping axis that
//!   carries the hand to the object's axis; executed only if |z| > 5 mm.
//!
//! The simulator's hand, seen from above in its frame: the thumb (finger 1) at x = 0 closes along
//! +y, fingers 2 and 3 at x = -i/2 and +i/2 close along -y; a finger's extension is how far from
//! the hand's centre line (y = 0) it stopped, outward positive (e1 = -y of the thumb's contact,
//! e2, e3 = y of the fingers'). A positive alpha turns the hand counter-clockwise; a positive z
//! moves it along +y (towards the fingers).

pub type P2 = [f64; 2];

/// The seed's thresholds: 2 deg and 5 mm.
pub const ALPHA_THRESHOLD: f64 = 2.0 * std::f64::consts::PI / 180.0;
pub const Z_THRESHOLD: f64 = 0.005;

/// eqs. (6.12) and (6.13): (alpha, z) from the extensions e1 (thumb), e2, e3.
pub fn correction(e: [f64; 3], inter_finger: f64) -> (f64, f64) {
    let alpha = ((e[2] - e[1]) / inter_finger).atan();
    let z = 0.5 * (0.5 * (e[1] + e[2]) - e[0]);
    (alpha, z)
}

/// A planar pose: position and heading (rad, counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Pose2 {
    pub x: f64,
    pub y: f64,
    pub angle: f64,
}

impl Pose2 {
    fn apply(&self, p: P2) -> P2 {
        let (s, c) = self.angle.sin_cos();
        [self.x + c * p[0] - s * p[1], self.y + s * p[0] + c * p[1]]
    }

    fn inverse_apply(&self, p: P2) -> P2 {
        let (s, c) = self.angle.sin_cos();
        let (dx, dy) = (p[0] - self.x, p[1] - self.y);
        [c * dx + s * dy, -s * dx + c * dy]
    }

    /// This pose seen from `frame`.
    pub fn relative_to(&self, frame: &Pose2) -> Pose2 {
        let p = frame.inverse_apply([self.x, self.y]);
        Pose2 { x: p[0], y: p[1], angle: wrap(self.angle - frame.angle) }
    }
}

fn wrap(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let r = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    if r == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        r
    }
}

/// One closing of the fingers in the simulator.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Step {
    /// The hand's pose when the fingers closed.
    pub hand: Pose2,
    /// e1 (thumb), e2, e3, m.
    pub extensions: [f64; 3],
    pub alpha: f64,
    pub z: f64,
    /// Whether a correction was executed after this closing.
    pub corrected: bool,
    /// The object's pose in the hand frame at this closing (the error the hand cannot see off
    /// the grasping axis is its x).
    pub object_in_hand: Pose2,
}

/// How a simulation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Both corrections below their thresholds: the fingers close firmly.
    Converged,
    /// The iteration limit was reached with a correction still above threshold.
    NotConverged,
    /// The fingers balance (both corrections below their thresholds, the seed's stop test) but
    /// the object's true error in the hand, which only the simulation knows, is beyond the
    /// thresholds: the loop settled on another pose (a corner between two fingers). Its angle
    /// is compared with the intended pose, so an object turned by one of its symmetries counts
    /// here too.
    Diverged,
    /// A finger closed without touching the object (finger index 0..2).
    Missed(usize),
}

/// Where the vertical line x = `x` (hand frame) enters the polygon `points` (hand frame) from
/// below (`from_below`) or from above: the lowest, resp. highest, crossing y.
fn contact_on_line(points: &[P2], x: f64, from_below: bool) -> Option<f64> {
    let n = points.len();
    let mut best: Option<f64> = None;
    for k in 0..n {
        let a = points[k];
        let b = points[(k + 1) % n];
        if (a[0] - x) * (b[0] - x) > 0.0 || a[0] == b[0] {
            continue;
        }
        let t = (x - a[0]) / (b[0] - a[0]);
        if !(0.0..=1.0).contains(&t) {
            continue;
        }
        let y = a[1] + t * (b[1] - a[1]);
        best = Some(match best {
            None => y,
            Some(v) if from_below => v.min(y),
            Some(v) => v.max(y),
        });
    }
    best
}

/// The extensions at which the three fingers of a hand at `hand` stop on the object `polygon`
/// (object frame) at `object` (world), or the first finger that misses.
pub fn close_fingers(polygon: &[P2], object: &Pose2, hand: &Pose2, inter_finger: f64) -> Result<[f64; 3], usize> {
    let local: Vec<P2> = polygon.iter().map(|&p| hand.inverse_apply(object.apply(p))).collect();
    let thumb = contact_on_line(&local, 0.0, true).ok_or(0usize)?;
    let f2 = contact_on_line(&local, -0.5 * inter_finger, false).ok_or(1usize)?;
    let f3 = contact_on_line(&local, 0.5 * inter_finger, false).ok_or(2usize)?;
    Ok([-thumb, f2, f3])
}

/// Closes the hand, corrects it by eqs. (6.12)-(6.13) while either exceeds its threshold, and
/// closes again, at most `max_corrections` times (the seed's loop).
pub fn simulate(
    polygon: &[P2],
    object: &Pose2,
    start: &Pose2,
    inter_finger: f64,
    thresholds: (f64, f64),
    max_corrections: usize,
) -> (Vec<Step>, Outcome) {
    let mut hand = *start;
    let mut steps = Vec::new();
    for iteration in 0..=max_corrections {
        let e = match close_fingers(polygon, object, &hand, inter_finger) {
            Ok(e) => e,
            Err(finger) => return (steps, Outcome::Missed(finger)),
        };
        let (alpha, z) = correction(e, inter_finger);
        let needed = alpha.abs() > thresholds.0 || z.abs() > thresholds.1;
        let corrected = needed && iteration < max_corrections;
        steps.push(Step { hand, extensions: e, alpha, z, corrected, object_in_hand: object.relative_to(&hand) });
        if !needed {
            let left = object.relative_to(&hand);
            let settled = left.angle.abs() <= thresholds.0 && left.y.abs() <= thresholds.1;
            return (steps, if settled { Outcome::Converged } else { Outcome::Diverged });
        }
        if !corrected {
            break;
        }
        // Rotate about the hand's centre, then move along its new closing axis.
        let angle = hand.angle + alpha;
        let (s, c) = angle.sin_cos();
        hand = Pose2 { x: hand.x - s * z, y: hand.y + c * z, angle };
    }
    (steps, Outcome::NotConverged)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rectangle(w: f64, h: f64) -> Vec<P2> {
        vec![[-w / 2.0, -h / 2.0], [w / 2.0, -h / 2.0], [w / 2.0, h / 2.0], [-w / 2.0, h / 2.0]]
    }

    #[test]
    fn worked_example() {
        // e3 - e2 = 5 mm over i = 5 cm: alpha = atan(0.1); thumb 2 cm short of the fingers' mean.
        let (alpha, z) = correction([0.03, 0.0475, 0.0525], 0.05);
        assert!((alpha - 0.1f64.atan()).abs() < 1e-15);
        assert!((z - 0.01).abs() < 1e-15);
    }

    #[test]
    fn a_displaced_rectangle_is_corrected_but_not_off_axis() {
        let poly = rectangle(0.06, 0.04);
        let object = Pose2 { x: 0.012, y: 0.015, angle: 0.15 };
        let (steps, outcome) = simulate(&poly, &object, &Pose2 { x: 0.0, y: 0.0, angle: 0.0 }, 0.03, (ALPHA_THRESHOLD, Z_THRESHOLD), 10);
        assert_eq!(outcome, Outcome::Converged, "{steps:?}");
        let last = steps.last().unwrap();
        assert!(last.object_in_hand.angle.abs() <= ALPHA_THRESHOLD);
        assert!(last.object_in_hand.y.abs() <= Z_THRESHOLD);
        // The offset along the hand's x (off the grasping axis) is never seen.
        assert!(last.object_in_hand.x.abs() > 0.008);
    }

    #[test]
    fn fingers_balanced_on_a_corner_are_a_divergence() {
        // A square turned 45 degrees: its corner sits between the two fingers, which stop at
        // equal extensions (alpha 0); once the hand is centred on the thumb's corner (z 0) the
        // fingers balance, yet the object is 45 degrees off the intended pose.
        let poly = rectangle(0.04, 0.04);
        let object = Pose2 { x: 0.0, y: 0.0, angle: std::f64::consts::FRAC_PI_4 };
        let (steps, outcome) = simulate(&poly, &object, &Pose2 { x: 0.0, y: 0.0, angle: 0.0 }, 0.03, (ALPHA_THRESHOLD, Z_THRESHOLD), 10);
        assert_eq!(outcome, Outcome::Diverged, "{steps:?}");
        let last = steps.last().unwrap();
        assert!(last.alpha.abs() <= ALPHA_THRESHOLD && last.z.abs() <= Z_THRESHOLD);
        assert!((last.object_in_hand.angle.abs() - std::f64::consts::FRAC_PI_4).abs() < 1e-9, "{last:?}");
    }
}
