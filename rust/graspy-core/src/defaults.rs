//! The core's defaults that Python and the command line show or use, in one table: Python reads
//! them from here (`graspy._core.core_defaults()`), and where a Python module keeps a copy for
//! the command line's start-up (which must not load the extension to print its help),
//! `tests/test_defaults.py` checks the copy against this table.

/// Every numeric default by name. Counts are given as numbers too (exact in f64).
pub fn numbers() -> Vec<(String, f64)> {
    use crate::cops;
    let mut out: Vec<(String, f64)> = [
        ("mu", crate::quality::contact::DEFAULT_MU),
        ("cone_edges", crate::quality::contact::DEFAULT_CONE_EDGES as f64),
        ("density", crate::mass::DEFAULT_DENSITY),
        ("diverse", crate::plan::DEFAULT_DIVERSE),
        ("min_hold", crate::plan::DEFAULT_MIN_HOLD),
        ("hold_intercept", crate::plan::DEFAULT_HOLD_INTERCEPT),
        ("relative_weld_tolerance", crate::mesh::clean::DEFAULT_RELATIVE_WELD_TOLERANCE),
        ("non_convexity_threshold", crate::support::DEFAULT_NON_CONVEXITY_THRESHOLD),
        ("sos_ks", crate::cip::DEFAULT_SOS_KS),
        ("ows_samples", crate::quality::ows::DEFAULT_OWS_SAMPLES as f64),
        ("max_vertices", crate::mesh::io::DEFAULT_MAX_VERTICES as f64),
        ("max_faces", crate::mesh::io::DEFAULT_MAX_FACES as f64),
        ("max_file_bytes", crate::mesh::io::DEFAULT_MAX_FILE_BYTES as f64),
        ("stereo.crease_deg", crate::stereo::camera::DEFAULT_CREASE_DEG),
        ("stereo.clipped_weight", crate::stereo::response::CLIPPED_WEIGHT),
        ("stereo.spacing", crate::stereo::search::Params::default().spacing),
        ("stereo.iterations", crate::stereo::search::Params::default().iterations as f64),
    ]
    .into_iter()
    .map(|(name, value)| (name.to_string(), value))
    .collect();
    // Seed 001's penalty laws, weight then exponent: "cops.gamma.weight", "cops.gamma.exponent".
    for (name, l) in [
        ("gamma", cops::GAMMA),
        ("alpha_cw", cops::ALPHA_CLOCKWISE),
        ("alpha_ccw", cops::ALPHA_COUNTER_CLOCKWISE),
        ("alpha_symmetric", cops::ALPHA_SYMMETRIC),
        ("tau", cops::TAU),
        ("lambda", cops::LAMBDA),
    ] {
        out.push((format!("cops.{name}.weight"), l.weight));
        out.push((format!("cops.{name}.exponent"), l.exponent));
    }
    out
}

/// The hand a command uses when none is named.
pub const HAND: &str = crate::hand::DEFAULT_HAND;

#[cfg(test)]
mod tests {
    #[test]
    fn names_are_unique_and_values_finite() {
        let table = super::numbers();
        let mut names: Vec<&str> = table.iter().map(|(n, _)| n.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), table.len());
        assert!(table.iter().all(|(_, v)| v.is_finite()));
        let get = |name: &str| table.iter().find(|(n, _)| n == name).map(|(_, v)| *v);
        assert_eq!((get("cops.tau.weight"), get("mu"), get("cone_edges")), (Some(5.52e3), Some(0.5), Some(8.0)));
    }
}
