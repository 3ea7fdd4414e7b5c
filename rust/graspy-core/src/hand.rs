//! Hand descriptions: one schema for every command, read from a preset name, a TOML file or a
//! JSON file. Validation lives here only; Python passes the text through.

use serde::{Deserialize, Serialize};

use crate::error::{one_line, Error, Result};

/// Built-in hands, embedded from `rust/graspy-core/hands/*.toml`.
pub const PRESETS: &[(&str, &str)] = &[
    ("generic", include_str!("../hands/generic.toml")),
    ("panda", include_str!("../hands/panda.toml")),
    ("barrett", include_str!("../hands/barrett.toml")),
    ("ramcip", include_str!("../hands/ramcip.toml")),
];

/// The hand used when none is named.
pub const DEFAULT_HAND: &str = "generic";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandKind {
    /// Two opposing parallel fingers.
    ParallelJaw,
    /// A thumb opposing two fingers that can spread (Barrett-like, RAMCIP v1).
    ThreeFinger,
    /// Three fingers spread around the object.
    Tripod,
}

/// Palm as a box in the gripper frame (x: approach, y: closing, z: the third axis), m.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Palm {
    pub size: [f64; 3],
}

/// A gripper, in metres.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hand {
    pub name: String,
    pub kind: HandKind,
    #[serde(default)]
    pub description: String,
    /// Largest distance between two opposing fingers: the stroke, and seed 004's s_hand.
    pub max_opening: f64,
    #[serde(default)]
    pub min_opening: f64,
    pub finger_length: f64,
    pub finger_width: f64,
    pub finger_thickness: f64,
    /// Seed 000's comfortable hand opening H (eqs. 6.3, 6.8).
    #[serde(default = "default_hand_size")]
    pub hand_size: f64,
    /// Distance i between the two parallel fingers (seed 000 eqs. 6.11-6.12); 0 for a jaw.
    #[serde(default)]
    pub inter_finger_distance: f64,
    /// Seed 004 eps1: below this height an object is two-dimensional for this hand.
    pub flat_height_min: f64,
    /// Seed 004 eps2: below this height an object is flat for this hand.
    pub flat_height_max: f64,
    /// Seed 000 section 6.2.4.1: margin added to the object's size for the via-posture.
    #[serde(default = "default_safety_margin")]
    pub safety_margin: f64,
    /// Soft-finger torsion gamma of the pads, m (largest torsional moment per unit normal
    /// force; 0 for hard point contacts). `plan` scores with it.
    #[serde(default)]
    pub contact_torsion: f64,
    /// The force each finger presses on the object with when closed, N (a squeeze force:
    /// the Franka hand's "grasping force" of 70 N continuous). `simulate` drives the fingers
    /// with it.
    #[serde(default = "default_grip_force")]
    pub grip_force: f64,
    #[serde(default)]
    pub palm: Option<Palm>,
    /// `plan`'s ranking weights for this hand (any subset; the rest keep their defaults).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<crate::plan::Weights>,
    /// The planar three-finger model of seed 002 (section 2.1, Fig. 4), for `three_finger`
    /// hands grasping extrusions from above.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planar: Option<PlanarHand>,
}

/// Seed 002's planar three-finger hand, seen from above, in the hand frame: x across the two
/// spreading fingers, y the closing direction from the thumb towards them, origin the palm
/// centre. The thumb pushes along +y; the finger based at `finger_base` (x > 0) pushes along
/// (-sin theta, -cos theta) and its mirror image along (sin theta, -cos theta), so theta = 0 is
/// a pinch straight against the thumb and theta = pi/2 the two fingers facing each other.
/// A fingertip at extension e sits at base - e F: e is how far out from its base the finger
/// reaches, measured against its force direction F.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanarHand {
    pub thumb_base: [f64; 2],
    pub finger_base: [f64; 2],
    /// Largest spread theta, rad (below pi/2, where q4 diverges).
    #[serde(default = "default_spread_max")]
    pub spread_max: f64,
    /// Reach of the fingertips: smallest and largest extension e, m.
    #[serde(default)]
    pub min_extension: f64,
    pub max_extension: f64,
    /// eta: the largest extension that still gives a fingertip grip (seed 002 feature 6), m.
    pub optimal_extension: f64,
    /// lambda: the positioning error threshold (seed 002 section 2.1: 2 cm), m.
    #[serde(default = "default_positioning_error")]
    pub positioning_error: f64,
    /// mu: the lowest friction expected (seed 002 section 2.1: 0.4).
    #[serde(default = "default_planar_friction")]
    pub friction: f64,
    /// psi: the most concave contact curvature allowed (seed 002 feature 9), as the weighted
    /// turning of the contour within lambda of the contact, rad.
    #[serde(default = "default_curvature_threshold")]
    pub curvature_threshold: f64,
    /// Length of a grasp region, the contour chord under a fingertip whose inward normal is
    /// the ideal force direction N_i, m.
    #[serde(default = "default_region_length")]
    pub region_length: f64,
}

fn default_spread_max() -> f64 {
    75f64.to_radians()
}

fn default_positioning_error() -> f64 {
    0.02
}

fn default_planar_friction() -> f64 {
    0.4
}

fn default_curvature_threshold() -> f64 {
    1.0 / 3.0
}

fn default_region_length() -> f64 {
    0.01
}

impl PlanarHand {
    fn validate(&self) -> std::result::Result<(), String> {
        let finite = self.thumb_base.iter().chain(&self.finger_base).all(|v| v.is_finite());
        if !finite {
            return Err("'planar.thumb_base' and 'planar.finger_base' must be finite [x, y] in metres".into());
        }
        if self.finger_base[0] <= 0.0 {
            return Err("'planar.finger_base' must have x > 0 (the other finger is its mirror image)".into());
        }
        if self.finger_base[1] <= self.thumb_base[1] {
            return Err("'planar.finger_base' must lie beyond 'planar.thumb_base' along the closing direction y".into());
        }
        if !(self.spread_max.is_finite() && self.spread_max >= 0.0 && self.spread_max < std::f64::consts::FRAC_PI_2) {
            return Err(format!("'planar.spread_max' must be an angle in [0, pi/2) rad, got {}", self.spread_max));
        }
        for (key, value) in [
            ("max_extension", self.max_extension),
            ("optimal_extension", self.optimal_extension),
            ("positioning_error", self.positioning_error),
            ("friction", self.friction),
            ("region_length", self.region_length),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("'planar.{key}' must be positive, got {value}"));
            }
        }
        if !(self.min_extension.is_finite() && self.min_extension < self.max_extension) {
            return Err("'planar.min_extension' must be smaller than 'planar.max_extension'".into());
        }
        if !self.curvature_threshold.is_finite() {
            return Err("'planar.curvature_threshold' must be a finite angle in rad".into());
        }
        Ok(())
    }
}

fn default_hand_size() -> f64 {
    crate::cip::DEFAULT_HAND_SIZE_M
}

fn default_safety_margin() -> f64 {
    0.02
}

/// A hand file without `grip_force`: 20 N, a light gripper's squeeze (graspy's choice, the low
/// end of common parallel grippers, e.g. the Robotiq 2F-85's 20-235 N).
fn default_grip_force() -> f64 {
    20.0
}

impl Hand {
    /// A built-in hand by name.
    pub fn preset(name: &str) -> Result<Hand> {
        let text = PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| Error::Hand {
            source_name: name.to_string(),
            reason: format!("no such preset (presets: {})", PRESETS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")),
        })?;
        Hand::from_toml(name, text)
    }

    pub fn from_toml(source_name: &str, text: &str) -> Result<Hand> {
        let hand: Hand =
            toml::from_str(text).map_err(|e| Error::Hand { source_name: source_name.to_string(), reason: one_line(&e.to_string()) })?;
        hand.validated(source_name)
    }

    pub fn from_json(source_name: &str, text: &str) -> Result<Hand> {
        let hand: Hand = serde_json::from_str(text)
            .map_err(|e| Error::Hand { source_name: source_name.to_string(), reason: one_line(&e.to_string()) })?;
        hand.validated(source_name)
    }

    /// A hand from an already parsed description (a Python dict, a benchmark run's copy of a
    /// hand file), checked as a file is.
    pub fn from_value(source_name: &str, value: serde_json::Value) -> Result<Hand> {
        let hand: Hand = serde_json::from_value(value)
            .map_err(|e| Error::Hand { source_name: source_name.to_string(), reason: one_line(&e.to_string()) })?;
        hand.validated(source_name)
    }

    fn validated(self, source_name: &str) -> Result<Hand> {
        let bad = |reason: String| Error::Hand { source_name: source_name.to_string(), reason };
        let positive = [
            ("max_opening", self.max_opening),
            ("finger_length", self.finger_length),
            ("finger_width", self.finger_width),
            ("finger_thickness", self.finger_thickness),
            ("hand_size", self.hand_size),
            ("flat_height_max", self.flat_height_max),
        ];
        for (key, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(bad(format!("'{key}' must be a positive length in metres, got {value}")));
            }
        }
        let non_negative = [
            ("min_opening", self.min_opening),
            ("inter_finger_distance", self.inter_finger_distance),
            ("flat_height_min", self.flat_height_min),
            ("safety_margin", self.safety_margin),
            ("contact_torsion", self.contact_torsion),
        ];
        for (key, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(format!("'{key}' must be a length >= 0 in metres, got {value}")));
            }
        }
        if !(self.grip_force.is_finite() && self.grip_force > 0.0 && self.grip_force <= 10_000.0) {
            return Err(bad(format!("'grip_force' must be a force in (0, 10000] N, got {}", self.grip_force)));
        }
        if self.min_opening >= self.max_opening {
            return Err(bad("'min_opening' must be smaller than 'max_opening'".into()));
        }
        if self.flat_height_min >= self.flat_height_max {
            return Err(bad("'flat_height_min' (eps1) must be smaller than 'flat_height_max' (eps2)".into()));
        }
        let largest = [self.max_opening, self.finger_length, self.hand_size].into_iter().fold(0.0, f64::max);
        if largest > 5.0 {
            return Err(bad(format!("a length of {largest} m is not plausible for a hand; hand files are in metres")));
        }
        if let Some(w) = &self.weights {
            if w.as_pairs().iter().any(|(_, v)| !v.is_finite()) {
                return Err(bad("'weights' must be finite numbers".into()));
            }
        }
        if let Some(planar) = &self.planar {
            if self.kind != HandKind::ThreeFinger {
                return Err(bad("a 'planar' section needs kind = \"three_finger\"".into()));
            }
            planar.validate().map_err(bad)?;
        }
        if let Some(palm) = &self.palm {
            if palm.size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                return Err(bad("'palm.size' must be three positive lengths".into()));
            }
        }
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses() {
        for (name, _) in PRESETS {
            let hand = Hand::preset(name).unwrap();
            assert_eq!(&hand.name, name);
        }
    }

    #[test]
    fn unknown_keys_are_rejected() {
        let text = include_str!("../hands/generic.toml").replace("max_opening", "max_openin");
        assert!(Hand::from_toml("x.toml", &text).is_err());
    }

    #[test]
    fn a_hand_round_trips_through_its_value() {
        for (name, _) in PRESETS {
            let hand = Hand::preset(name).unwrap();
            let value = serde_json::to_value(&hand).unwrap();
            let again = Hand::from_value(name, value.clone()).unwrap();
            assert_eq!(serde_json::to_value(&again).unwrap(), value);
        }
    }

    #[test]
    fn a_value_is_checked_as_a_file_is() {
        let mut value = serde_json::to_value(Hand::preset("generic").unwrap()).unwrap();
        value["max_openin"] = serde_json::json!(0.1);
        let err = Hand::from_value("dict", value).unwrap_err().to_string();
        assert!(err.contains("max_openin"), "{err}");
        let mut value = serde_json::to_value(Hand::preset("generic").unwrap()).unwrap();
        value["max_opening"] = serde_json::json!(-1.0);
        let err = Hand::from_value("dict", value).unwrap_err().to_string();
        assert!(err.contains("max_opening"), "{err}");
    }

    #[test]
    fn millimetre_hands_are_rejected() {
        let text = include_str!("../hands/generic.toml").replace("max_opening = 0.10", "max_opening = 100");
        let err = Hand::from_toml("x.toml", &text).unwrap_err().to_string();
        assert!(err.contains("metres"), "{err}");
    }
}
