//! `graspy analyze`: everything the foundation computes about one mesh, in one record.

use parry3d_f64::math::Vector;

use crate::cip::{cip_responses, shape_class, CipResponses, ShapeClass, ShapeThresholds};
use crate::error::{require_positive, Error, Result};
use crate::grip::{recommend_grip, Grip};
use crate::hand::Hand;
use crate::hull::{convex_hull_sampled, enclosed_volume, HULL_SAMPLE_POINTS};
use crate::mass::{mass_properties, MassSource};
use crate::mesh::{Mesh, TopologyReport, Units, Warning};
use crate::principal::principal_frame;
use crate::support::{support_properties, unit_normal, SupportInput, SupportProperties};

/// Name and version of the analysis record; bump the version on any breaking change.
pub const ANALYSIS_SCHEMA: &str = "graspy.analysis";
pub const ANALYSIS_SCHEMA_VERSION: u32 = 1;

/// The options of one analysis: what a caller sets ([`AnalysisSettings`]), the hand, and the
/// shape-class thresholds.
#[derive(Debug, Clone)]
pub struct AnalyzeOptions {
    pub settings: AnalysisSettings,
    pub hand: Hand,
    pub shape_thresholds: ShapeThresholds,
}

impl AnalyzeOptions {
    /// The default options ([`AnalysisSettings::default`]) for `hand`.
    pub fn new(hand: Hand) -> Self {
        AnalysisSettings::default().for_hand(hand)
    }

    /// The options a caller sets ([`AnalysisSettings`]), without the hand.
    pub fn settings(&self) -> AnalysisSettings {
        self.settings.clone()
    }
}

/// The analysis options a caller sets (`graspy analyze`'s flags, `graspy plan`'s analysis
/// options, the Python `AnalysisOptions`): every key optional ([`Default`] is
/// [`AnalyzeOptions::new`]'s), unknown keys refused. [`AnalysisSettings::from_value`] reads and
/// checks them once; [`AnalysisSettings::for_hand`] gives the options of one analysis.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AnalysisSettings {
    /// kg/m^3.
    pub density: f64,
    /// Overrides the hand's H (seed 000), m.
    pub hand_size: Option<f64>,
    /// Overrides the hand's spread s_hand (seed 004), m.
    pub hand_spread: Option<f64>,
    pub sos_ks: f64,
    pub support_normal: [f64; 3],
    pub top_reachable: bool,
    pub deformable: bool,
    pub deformation_allowed: bool,
    pub non_convexity_threshold: f64,
}

impl Default for AnalysisSettings {
    fn default() -> Self {
        AnalysisSettings {
            density: crate::mass::DEFAULT_DENSITY,
            hand_size: None,
            hand_spread: None,
            sos_ks: crate::cip::DEFAULT_SOS_KS,
            support_normal: [0.0, 0.0, 1.0],
            top_reachable: true,
            deformable: false,
            deformation_allowed: false,
            non_convexity_threshold: crate::support::DEFAULT_NON_CONVEXITY_THRESHOLD,
        }
    }
}

impl AnalysisSettings {
    /// Settings from an object of some of their keys ([`crate::error::options_from_value`]:
    /// an unknown key or a value of the wrong type is an error naming it), checked
    /// ([`AnalysisSettings::validate`]).
    ///
    /// ```
    /// use graspy_core::analyze::AnalysisSettings;
    /// let s = AnalysisSettings::from_value(serde_json::json!({"density": 800.0, "top_reachable": false}))?;
    /// assert_eq!((s.density, s.top_reachable, s.deformable), (800.0, false, false));
    /// let e = AnalysisSettings::from_value(serde_json::json!({"densty": 800.0})).unwrap_err();
    /// assert!(e.to_string().contains("'densty'"));
    /// # Ok::<(), graspy_core::Error>(())
    /// ```
    pub fn from_value(value: serde_json::Value) -> Result<AnalysisSettings> {
        let settings: AnalysisSettings = crate::error::options_from_value("analysis options", value)?;
        settings.validate()?;
        Ok(settings)
    }

    /// The checks [`analyze`] makes of its options: density, hand size and spread (when set)
    /// and k_s positive, the non-convexity threshold in [0, 1), the support normal non-zero.
    pub fn validate(&self) -> Result<()> {
        require_positive("density", self.density)?;
        if let Some(h) = self.hand_size {
            require_positive("hand size", h)?;
        }
        if let Some(s) = self.hand_spread {
            require_positive("hand spread", s)?;
        }
        if !self.sos_ks.is_finite() || self.sos_ks <= 0.0 {
            return Err(Error::InvalidArgument(format!("sos k_s must be positive, got {}", self.sos_ks)));
        }
        if !(0.0..1.0).contains(&self.non_convexity_threshold) {
            return Err(Error::InvalidArgument(format!(
                "the non-convexity threshold must be in [0, 1), got {}",
                self.non_convexity_threshold
            )));
        }
        unit_normal(self.support_normal)?;
        Ok(())
    }

    /// The options of an analysis for `hand` with these settings.
    pub fn for_hand(&self, hand: Hand) -> AnalyzeOptions {
        AnalyzeOptions { settings: self.clone(), hand, shape_thresholds: ShapeThresholds::default() }
    }
}

/// The analysis record; serialised as `graspy analyze --json`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Analysis {
    pub schema: &'static str,
    pub schema_version: u32,
    pub source: String,
    /// Units the file was read in (`null`: metres assumed).
    pub units: Option<Units>,
    pub hand: String,
    pub volume: f64,
    pub mass: f64,
    pub density: f64,
    pub center_of_mass: [f64; 3],
    pub inertia: [[f64; 3]; 3],
    pub principal_axes: [[f64; 3]; 3],
    pub principal_moments: [f64; 3],
    pub extents: [f64; 3],
    pub box_center: [f64; 3],
    pub watertight: bool,
    pub mass_source: MassSource,
    pub sos: f64,
    pub aos: f64,
    pub cip: CipResponses,
    /// V(convex hull) / (a b c): how much of its principal box the object's hull fills (0.52 for
    /// a ball, 0.79 for a cylinder, 1 for a box); the shape class's curvature proxy.
    pub box_fill: f64,
    pub shape_class: ShapeClass,
    pub grip: Grip,
    pub support: SupportProperties,
    pub mesh: TopologyReport,
    pub warnings: Vec<Warning>,
    /// The vertices of the convex hull computed above (of the sampled vertices, as
    /// `hull::convex_hull_sampled` gives it; empty when it failed): the planner's via-posture
    /// needs the object's extreme points, and recomputing the hull cost it milliseconds. Not in
    /// the JSON record.
    #[serde(skip)]
    pub hull_vertices: Vec<[f64; 3]>,
}

/// Everything `graspy analyze` reports: mass properties at the options' density, principal axes
/// and extents, the CIP shape code (seed 000), the grip recommendation and the support-surface
/// properties and strategy (seed 004).
///
/// ```
/// use graspy_core::analyze::{analyze, AnalyzeOptions};
/// use graspy_core::hand::Hand;
/// use graspy_core::{LoadOptions, Mesh};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../objects/box_c.obj");
/// let mesh = Mesh::load(std::path::Path::new(path), &LoadOptions::default())?;
/// let a = analyze(&mesh, None, &AnalyzeOptions::new(Hand::preset("generic")?))?;
/// // Water's density over 12 x 8 x 4 cm: 0.384 kg, the centre of mass at the box's centre.
/// assert!((a.mass - 1000.0 * 0.12 * 0.08 * 0.04).abs() < 1e-12);
/// // The principal axes run along the box's edges, the longest first.
/// assert!(a.principal_axes[0][0].abs() > 1.0 - 1e-9);
/// # Ok::<(), graspy_core::Error>(())
/// ```
pub fn analyze(mesh: &Mesh, units: Option<Units>, options: &AnalyzeOptions) -> Result<Analysis> {
    require_positive("density", options.settings.density)?;
    let hand_size = require_positive("hand size", options.settings.hand_size.unwrap_or(options.hand.hand_size))?;
    let hand_spread = require_positive("hand spread", options.settings.hand_spread.unwrap_or(options.hand.max_opening))?;
    options.settings.validate()?;
    let up = unit_normal(options.settings.support_normal)?;

    let (mass, mass_warnings) = mass_properties(mesh, options.settings.density)?;
    let mut warnings = mesh.warnings.clone();
    warnings.extend(mass_warnings);

    let points = mesh.vertices();
    let frame = principal_frame(points, &mass.inertia);
    let cip = cip_responses(frame.extents, hand_size, options.settings.sos_ks);
    // One hull serves the shape class (curvature proxy) and the support test.
    let hull = convex_hull_sampled(points, HULL_SAMPLE_POINTS).ok();
    let hull_volume = hull.as_ref().map(|h| enclosed_volume(&h.vertices, &h.triangles).abs()).unwrap_or(mass.volume);
    let box_volume = frame.extents.iter().product::<f64>();
    let box_fill = if box_volume > 0.0 { hull_volume / box_volume } else { 0.0 };
    let class = shape_class(&cip, box_fill, frame.extents, &options.shape_thresholds);
    let com = Vector::from_array(mass.center_of_mass);
    let grip = recommend_grip(points, &frame, com, class, up, &options.hand);
    let support = support_properties(
        points,
        hull.as_ref(),
        mass.volume,
        &SupportInput {
            normal: up,
            eps1: options.hand.flat_height_min,
            eps2: options.hand.flat_height_max,
            hand_spread,
            top_reachable: options.settings.top_reachable,
            deformable: options.settings.deformable,
            deformation_allowed: options.settings.deformation_allowed,
            non_convexity_threshold: options.settings.non_convexity_threshold,
        },
    );
    Ok(Analysis {
        schema: ANALYSIS_SCHEMA,
        schema_version: ANALYSIS_SCHEMA_VERSION,
        source: mesh.source.display().to_string(),
        units,
        hand: options.hand.name.clone(),
        volume: mass.volume,
        mass: mass.mass,
        density: mass.density,
        center_of_mass: mass.center_of_mass,
        inertia: mass.inertia,
        principal_axes: frame.axes,
        principal_moments: frame.moments,
        extents: frame.extents,
        box_center: frame.box_center,
        watertight: mesh.report.watertight,
        mass_source: mass.source,
        sos: cip.sos,
        aos: cip.aos,
        cip,
        box_fill,
        shape_class: class,
        grip,
        support,
        mesh: mesh.report.clone(),
        warnings,
        hull_vertices: hull.map(|h| h.vertices.iter().map(|v| v.to_array()).collect()).unwrap_or_default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn settings_default_to_the_options_of_new() {
        let hand = Hand::preset("generic").unwrap();
        assert_eq!(AnalyzeOptions::new(hand.clone()).settings(), AnalysisSettings::default());
        assert_eq!(AnalysisSettings::from_value(json!({})).unwrap(), AnalysisSettings::default());
    }

    #[test]
    fn settings_round_trip_through_their_value() {
        let s = AnalysisSettings {
            density: 750.0,
            hand_size: Some(0.12),
            support_normal: [0.0, 1.0, 0.0],
            top_reachable: false,
            non_convexity_threshold: 0.2,
            ..AnalysisSettings::default()
        };
        let again = AnalysisSettings::from_value(serde_json::to_value(&s).unwrap()).unwrap();
        assert_eq!(again, s);
        let options = again.for_hand(Hand::preset("panda").unwrap());
        assert_eq!(options.settings(), s);
        assert_eq!(options.hand.name, "panda");
    }

    #[test]
    fn unknown_keys_and_wrong_types_are_errors_naming_the_key() {
        let e = AnalysisSettings::from_value(json!({"densty": 800.0})).unwrap_err().to_string();
        assert!(e.contains("'densty'") && e.contains("unknown field"), "{e}");
        let e = AnalysisSettings::from_value(json!({"density": 800.0, "top_reachable": "no"})).unwrap_err().to_string();
        assert!(e.starts_with("analysis options: 'top_reachable': invalid type"), "{e}");
        let e = AnalysisSettings::from_value(json!({"support_normal": [0.0, 1.0]})).unwrap_err().to_string();
        assert!(e.contains("'support_normal'"), "{e}");
        let e = AnalysisSettings::from_value(json!([1, 2])).unwrap_err().to_string();
        assert!(e.contains("mapping"), "{e}");
        // null leaves an optional length unset.
        assert_eq!(AnalysisSettings::from_value(json!({"hand_size": null})).unwrap().hand_size, None);
    }

    #[test]
    fn settings_are_checked_as_analyze_checks_them() {
        for bad in [
            json!({"density": -1.0}),
            json!({"hand_size": 0.0}),
            json!({"sos_ks": 0.0}),
            json!({"non_convexity_threshold": 1.0}),
            json!({"support_normal": [0.0, 0.0, 0.0]}),
        ] {
            assert!(matches!(AnalysisSettings::from_value(bad.clone()), Err(Error::InvalidArgument(_))), "{bad}");
        }
    }
}
