//! Seed 004 section 2.1.2's object wrench space: the wrenches that unit disturbance forces
//! applied anywhere on the object's surface can create, from a seeded sample of surface points
//! ("the surface of the object is sampled once to generate a set of m possible contact points
//! and unit forces are applied on these points").
//!
//! graspy applies at each sample point the same friction pyramid (mu, k, torque radius) as at a
//! grasp contact, pushing inward, so that the OWS and the grasp wrench space are measured in the
//! same units; `simox_quality` is then the largest factor by which the OWS fits inside the GWS
//! ([`super::metrics::ows_fit`]).

use super::contact::{primitive_wrenches, Contact, Wrench, WrenchModel};
use crate::mesh::Mesh;

/// Simox's default number of surface samples (`calculateOWS(300)`).
pub const DEFAULT_OWS_SAMPLES: usize = 300;

pub fn object_wrench_space(mesh: &Mesh, model: &WrenchModel, mu: f64, samples: usize, seed: u64) -> Vec<Wrench> {
    let contacts: Vec<Contact> = mesh
        .sample_surface(samples, seed)
        .into_iter()
        .map(|(point, normal)| Contact { point, normal, tangent: None, mu, torsion: None })
        .collect();
    primitive_wrenches(&contacts, model)
}
