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

#[derive(Debug, Clone)]
pub struct AnalyzeOptions {
    pub density: f64,
    pub hand: Hand,
    /// Overrides the hand's H (seed 000).
    pub hand_size: Option<f64>,
    /// Overrides the hand's spread s_hand (seed 004).
    pub hand_spread: Option<f64>,
    pub sos_ks: f64,
    pub support_normal: [f64; 3],
    pub top_reachable: bool,
    pub deformable: bool,
    pub deformation_allowed: bool,
    pub non_convexity_threshold: f64,
    pub shape_thresholds: ShapeThresholds,
}

impl AnalyzeOptions {
    pub fn new(hand: Hand) -> Self {
        AnalyzeOptions {
            density: crate::mass::DEFAULT_DENSITY,
            hand,
            hand_size: None,
            hand_spread: None,
            sos_ks: crate::cip::DEFAULT_SOS_KS,
            support_normal: [0.0, 0.0, 1.0],
            top_reachable: true,
            deformable: false,
            deformation_allowed: false,
            non_convexity_threshold: crate::support::DEFAULT_NON_CONVEXITY_THRESHOLD,
            shape_thresholds: ShapeThresholds::default(),
        }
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
    require_positive("density", options.density)?;
    let hand_size = require_positive("hand size", options.hand_size.unwrap_or(options.hand.hand_size))?;
    let hand_spread = require_positive("hand spread", options.hand_spread.unwrap_or(options.hand.max_opening))?;
    if !options.sos_ks.is_finite() || options.sos_ks <= 0.0 {
        return Err(Error::InvalidArgument(format!("sos k_s must be positive, got {}", options.sos_ks)));
    }
    if !(0.0..1.0).contains(&options.non_convexity_threshold) {
        return Err(Error::InvalidArgument(format!(
            "the non-convexity threshold must be in [0, 1), got {}",
            options.non_convexity_threshold
        )));
    }
    let up = unit_normal(options.support_normal)?;

    let (mass, mass_warnings) = mass_properties(mesh, options.density)?;
    let mut warnings = mesh.warnings.clone();
    warnings.extend(mass_warnings);

    let points = mesh.vertices();
    let frame = principal_frame(points, &mass.inertia);
    let cip = cip_responses(frame.extents, hand_size, options.sos_ks);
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
            top_reachable: options.top_reachable,
            deformable: options.deformable,
            deformation_allowed: options.deformation_allowed,
            non_convexity_threshold: options.non_convexity_threshold,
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
