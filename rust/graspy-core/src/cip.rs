//! The CIP model of seed 000 section 6.1: SOS and AOS neuron responses from an object's
//! dimensions, and the shape class graspy derives from them.
//!
//! Sizes enter these formulas in **millimetres** (the sigmoid constant k_g = 0.04 is per mm; see
//! the seeds' README). Dimensions follow the seed's naming (Fig. 6.2): for SOS, a >= b are the two
//! similar major dimensions and c the minor one; for AOS, c is the long dimension and a >= b the
//! two similar minor ones. With extents e1 >= e2 >= e3 that is SOS (a, b, c) = (e1, e2, e3) and
//! AOS (c, a, b) = (e1, e2, e3).

/// Seed 000 eq. (6.3)/(6.8) sigmoid slope k_g, per millimetre.
pub const K_G_PER_MM: f64 = 0.04;
/// Seed 000 eq. (6.5) weight of the graspability term w_g.
pub const W_G: f64 = 0.5;
/// Seed 000 eq. (6.5) weight of the flatness term w_f.
pub const W_F: f64 = 0.03;
/// Seed 000 eq. (6.10) weight of the length term w_l (0.374 rounded to 0.37 in the equation).
pub const W_L: f64 = 0.37;
/// Seed 000 section 6.1.4: k_s = 1 in (6.5) for robotic use (the neural fit gives k_s = 2).
pub const DEFAULT_SOS_KS: f64 = 1.0;
/// Seed 000 section 6.1.2: comfortable hand opening H = 150 mm.
pub const DEFAULT_HAND_SIZE_M: f64 = 0.15;

/// The inhibition terms of one response, so users can see why it is what it is.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Inhibition {
    /// I_s, eq. (6.1)/(6.6).
    pub symmetry: f64,
    /// I_f = c/(a+b), eq. (6.2), for SOS; I_l = a/c, eq. (6.7), for AOS.
    pub proportion: f64,
    /// I_g, the sigmoid of eq. (6.3)/(6.8).
    pub graspability: f64,
}

/// Seed 000 eq. (6.3)/(6.8): sigma(x, H) = 1 / (1 + exp(-k_g (x - H))), sizes in mm.
pub fn graspability_sigmoid(x_mm: f64, hand_mm: f64) -> f64 {
    1.0 / (1.0 + (-K_G_PER_MM * (x_mm - hand_mm)).exp())
}

/// Seed 000 eq. (6.4) with the constants of (6.5): R_SOS = 1 - I_s - 0.03 c/(a+b) - 0.5 sigma(c, H),
/// I_s = ((a-b)/(a+b))^k_s. Values exactly as the formula gives them, not clamped.
pub fn sos_response(a_mm: f64, b_mm: f64, c_mm: f64, hand_mm: f64, k_s: f64) -> (f64, Inhibition) {
    let symmetry = ((a_mm - b_mm) / (a_mm + b_mm)).powf(k_s);
    let flatness = c_mm / (a_mm + b_mm);
    let graspability = graspability_sigmoid(c_mm, hand_mm);
    let r = 1.0 - symmetry - W_F * flatness - W_G * graspability;
    (r, Inhibition { symmetry, proportion: flatness, graspability })
}

/// Seed 000 eq. (6.10): R_AOS = 1 - (a-b)/(a+b) - 0.37 a/c - 0.5 sigma(a, H), with c the long
/// dimension and a >= b the other two.
pub fn aos_response(a_mm: f64, b_mm: f64, c_mm: f64, hand_mm: f64) -> (f64, Inhibition) {
    let symmetry = (a_mm - b_mm) / (a_mm + b_mm);
    let length = a_mm / c_mm;
    let graspability = graspability_sigmoid(a_mm, hand_mm);
    let r = 1.0 - symmetry - W_L * length - W_G * graspability;
    (r, Inhibition { symmetry, proportion: length, graspability })
}

/// SOS and AOS responses for extents in metres (descending).
pub fn cip_responses(extents_m: [f64; 3], hand_size_m: f64, sos_ks: f64) -> CipResponses {
    let [e1, e2, e3] = extents_m.map(|e| e * 1000.0);
    let hand = hand_size_m * 1000.0;
    let (sos, sos_terms) = sos_response(e1, e2, e3, hand, sos_ks);
    let (aos, aos_terms) = aos_response(e2, e3, e1, hand);
    CipResponses { sos, aos, sos_terms, aos_terms, hand_size: hand_size_m, sos_ks }
}

#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct CipResponses {
    pub sos: f64,
    pub aos: f64,
    pub sos_terms: Inhibition,
    pub aos_terms: Inhibition,
    /// H used, m.
    pub hand_size: f64,
    pub sos_ks: f64,
}

/// Shape classes of seed 000's Fig. 6.9 clusters, plus round objects (section 6.2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeClass {
    Flat,
    Elongated,
    Neutral,
    Round,
}

/// Thresholds of the shape classification (documented in `docs/analyze.md`).
#[derive(Debug, Clone, Copy)]
pub struct ShapeThresholds {
    /// R_SOS - R_AOS at or above this: SOS dominant (flat); at or below its negative: AOS
    /// dominant (elongated); between: neutral. Seed 000 suggests activation thresholds without
    /// giving one; 0.375 makes graspy's Fig. 6.8-like set cluster as Fig. 6.9 describes: boxes
    /// 20x20x2, 15x12x3 and 12x8x4 cm flat (+1.62, +0.89, +0.40), 10x8x6 cm and a cube neutral
    /// (+0.33, +0.36), the 25x5x4 cm bar and long cylinders elongated (-0.48 and below).
    pub dominance_margin: f64,
    /// Extents are near-equal when c/a is at least this.
    pub round_extent_ratio: f64,
    /// The CIP model cannot tell a cube from a sphere (seed 000 section 6.2.1); near-equal
    /// extents make an object round only if its convex hull fills less than this fraction of its
    /// a x b x c box: 0.57, against 0.52 for a ball, 0.79 for a cylinder, 1 for a box (a cup
    /// with its handle fills 0.61).
    pub round_max_box_fill: f64,
}

impl Default for ShapeThresholds {
    fn default() -> Self {
        ShapeThresholds { dominance_margin: 0.375, round_extent_ratio: 0.8, round_max_box_fill: 0.57 }
    }
}

/// The shape class from the responses, the hull's box fill and the extents.
pub fn shape_class(cip: &CipResponses, box_fill: f64, extents: [f64; 3], t: &ShapeThresholds) -> ShapeClass {
    if extents[2] >= t.round_extent_ratio * extents[0] && box_fill < t.round_max_box_fill {
        return ShapeClass::Round;
    }
    let d = cip.sos - cip.aos;
    if d >= t.dominance_margin {
        ShapeClass::Flat
    } else if d <= -t.dominance_margin {
        ShapeClass::Elongated
    } else {
        ShapeClass::Neutral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sos_of_a_square_plate_is_nearly_one() {
        // a = b = 200 mm, c = 20 mm (Fig. 6.6b's left end): I_s = 0.
        let (r, t) = sos_response(200.0, 200.0, 20.0, 150.0, 2.0);
        assert_eq!(t.symmetry, 0.0);
        let expected = 1.0 - 0.03 * 20.0 / 400.0 - 0.5 / (1.0 + (-0.04f64 * (20.0 - 150.0)).exp());
        assert!((r - expected).abs() < 1e-15);
    }

    #[test]
    fn graspability_is_one_half_at_the_hand_size() {
        assert!((graspability_sigmoid(150.0, 150.0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn aos_length_term_uses_the_long_dimension() {
        let (_, t) = aos_response(80.0, 80.0, 300.0, 150.0);
        assert!((t.proportion - 80.0 / 300.0).abs() < 1e-15);
        assert_eq!(t.symmetry, 0.0);
    }
}
