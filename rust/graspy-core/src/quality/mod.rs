//! The grasp quality engine: contacts -> primitive wrenches -> grasp wrench space -> metrics.

pub mod closing;
pub mod contact;
pub mod convention;
pub mod criteria;
pub mod grasp;
pub mod hull;
pub mod metrics;
pub mod ows;
pub mod robust;
pub mod robustness;

pub use contact::{Contact, WrenchModel};
pub use metrics::{epsilon_linf, ows_fit, wrench_space_quality, WrenchSpaceQuality};

use rayon::prelude::*;

use crate::error::{Error, Result};
use contact::{normalize3, V3};

/// GraspIt!'s torque radius (`DynamicBody::computeDefaultMaxRadius`): the largest distance from
/// the torque origin to a mesh vertex, so that torques divided by it are comparable to forces
/// and epsilon does not change with units.
pub fn default_torque_radius(vertices: &[crate::mesh::Vector], center: V3) -> f64 {
    let c = crate::mesh::Vector::from_array(center);
    vertices.iter().map(|v| (*v - c).length()).fold(0.0, f64::max)
}

/// Quality of many grasps with the same number of contacts, in parallel.
#[derive(Debug, Clone)]
pub struct BatchInput<'a> {
    /// Contact points, `grasps x contacts` rows.
    pub points: &'a [V3],
    /// Inward normals, same layout (normalised here).
    pub normals: &'a [V3],
    /// Optional tangents u, same layout.
    pub tangents: Option<&'a [V3]>,
    /// Friction: one value, or one per contact (same layout).
    pub mu: &'a [f64],
    /// Soft-finger torsion per contact, m (same layout), overriding the model's; None: the
    /// model's for every contact.
    pub torsion: Option<&'a [f64]>,
    pub contacts_per_grasp: usize,
}

#[derive(Debug, Clone, Copy)]
pub struct BatchOptions {
    pub model: WrenchModel,
    /// Compute the 6-D volume, which needs the whole hull. Without it, epsilon and force closure
    /// come from an expanding polytope that only refines the hull near the origin (about three
    /// times faster); the volume is then NaN.
    pub volume: bool,
    /// Also compute the L-infinity epsilon (slower).
    pub linf: bool,
}

#[derive(Debug, Clone, Default)]
pub struct BatchOutput {
    pub rank: Vec<u8>,
    pub force_closure: Vec<bool>,
    pub epsilon: Vec<f64>,
    pub volume: Vec<f64>,
    /// NaN when not requested.
    pub epsilon_linf: Vec<f64>,
    /// Seed 004's OWS-in-GWS factor; NaN when no object wrench space was given.
    pub simox_quality: Vec<f64>,
}

fn finite3(v: &V3) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Checks a batch and builds its contacts (normals normalised, tangents and friction attached).
pub fn batch_contacts(input: &BatchInput<'_>) -> Result<Vec<Contact>> {
    let c = input.contacts_per_grasp;
    let n = input.points.len();
    if c == 0 {
        return Err(Error::InvalidArgument("a grasp needs at least one contact".into()));
    }
    if !n.is_multiple_of(c) || input.normals.len() != n {
        return Err(Error::InvalidArgument(format!(
            "contacts and normals must have the same shape (grasps, contacts, 3); got {} and {} rows",
            n,
            input.normals.len()
        )));
    }
    if let Some(t) = input.tangents {
        if t.len() != n {
            return Err(Error::InvalidArgument("tangents must have the shape of the contacts".into()));
        }
    }
    if let Some(t) = input.torsion {
        if t.len() != n {
            return Err(Error::InvalidArgument("torsion must have one value per contact".into()));
        }
        if let Some(bad) = t.iter().find(|g| !(g.is_finite() && **g >= 0.0)) {
            return Err(Error::InvalidArgument(format!("torsion must be a length >= 0, got {bad}")));
        }
    }
    if input.mu.len() != 1 && input.mu.len() != n {
        return Err(Error::InvalidArgument("mu must be one value or one per contact".into()));
    }
    if let Some(bad) = input.mu.iter().find(|m| !(m.is_finite() && **m >= 0.0)) {
        return Err(Error::InvalidArgument(format!("friction coefficients must be finite and >= 0, got {bad}")));
    }
    let mut contacts = Vec::with_capacity(n);
    for i in 0..n {
        let (grasp, k) = (i / c, i % c);
        if !finite3(&input.points[i]) {
            return Err(Error::InvalidArgument(format!("grasp {grasp} contact {k}: the point is not finite")));
        }
        let normal = normalize3(input.normals[i])
            .filter(finite3)
            .ok_or_else(|| Error::InvalidArgument(format!("grasp {grasp} contact {k}: the normal is zero or not finite")))?;
        let tangent = match input.tangents {
            Some(t) => {
                if !finite3(&t[i]) {
                    return Err(Error::InvalidArgument(format!("grasp {grasp} contact {k}: the tangent is not finite")));
                }
                Some(t[i])
            }
            None => None,
        };
        contacts.push(Contact {
            point: input.points[i],
            normal,
            tangent,
            mu: if input.mu.len() == 1 { input.mu[0] } else { input.mu[i] },
            torsion: input.torsion.map(|t| t[i]),
        });
    }
    Ok(contacts)
}

/// Checks the wrench model's parameters.
pub fn validate_model(model: &WrenchModel) -> Result<()> {
    if model.edges < 3 {
        return Err(Error::InvalidArgument(format!("the friction pyramid needs at least 3 edges, got {}", model.edges)));
    }
    if !(model.torque_radius.is_finite() && model.torque_radius > 0.0) {
        return Err(Error::InvalidArgument(format!("the torque radius must be a positive length, got {}", model.torque_radius)));
    }
    if !(model.torsion.is_finite() && model.torsion >= 0.0) {
        return Err(Error::InvalidArgument(format!("torsion must be a length >= 0, got {}", model.torsion)));
    }
    if !finite3(&model.center) {
        return Err(Error::InvalidArgument("the torque origin is not finite".into()));
    }
    Ok(())
}

/// Metrics of every grasp of `input`; `ows` (an object wrench space, see [`ows`]) adds
/// `simox_quality`.
pub fn evaluate_batch(input: &BatchInput<'_>, options: &BatchOptions, ows: Option<&[contact::Wrench]>) -> Result<BatchOutput> {
    validate_model(&options.model)?;
    let contacts = batch_contacts(input)?;
    // Checked per grasp: with many cone edges one grasp's hulls take milliseconds.
    let per_grasp: Vec<(u8, bool, f64, f64, f64, f64)> = contacts
        .par_chunks(input.contacts_per_grasp)
        .map(|grasp| {
            crate::cancel::check()?;
            let wrenches = contact::primitive_wrenches(grasp, &options.model);
            let simox = match ows {
                Some(ows) => match metrics::grasp_wrench_space(&wrenches) {
                    Some(hull) if hull.distance_to_boundary(&[0.0; 6]) > 0.0 => metrics::ows_fit(&hull, ows),
                    _ => 0.0,
                },
                None => f64::NAN,
            };
            let q = if options.volume {
                wrench_space_quality(&wrenches)
            } else {
                let (rank, epsilon) = metrics::epsilon_l1(&wrenches);
                WrenchSpaceQuality { rank, force_closure: epsilon > 0.0, epsilon, volume: f64::NAN }
            };
            let linf = if options.linf {
                if q.force_closure {
                    epsilon_linf(&contact::wrenches_per_contact(grasp, &options.model))
                } else {
                    0.0
                }
            } else {
                f64::NAN
            };
            let simox = if simox.is_nan() || q.force_closure { simox } else { 0.0 };
            // Again after the hulls, which stop short (as if degenerate) when cancelled.
            crate::cancel::check()?;
            Ok((q.rank as u8, q.force_closure, q.epsilon, q.volume, linf, simox))
        })
        .collect::<Result<_>>()?;
    let mut out = BatchOutput::default();
    for (rank, fc, eps, vol, linf, simox) in per_grasp {
        out.rank.push(rank);
        out.force_closure.push(fc);
        out.epsilon.push(eps);
        out.volume.push(vol);
        out.epsilon_linf.push(linf);
        out.simox_quality.push(simox);
    }
    Ok(out)
}

/// [`convention::convention_quality`] for every grasp of `input`, in parallel.
pub fn evaluate_convention_batch(
    input: &BatchInput<'_>,
    model: &WrenchModel,
    convention: convention::Convention,
    simox_ows_min_offset: f64,
) -> Result<Vec<convention::ConventionQuality>> {
    validate_model(model)?;
    let contacts = batch_contacts(input)?;
    contacts
        .par_chunks(input.contacts_per_grasp)
        .map(|grasp| {
            crate::cancel::check()?;
            Ok(convention::convention_quality(grasp, convention, model.center, model.torque_radius, model.edges, simox_ows_min_offset))
        })
        .collect()
}
