//! Seed 002 (Morales, Chinellato, Fagg, del Pobil, "Using experience for assessing grasp
//! reliability"): three-finger planar grasps on extrusions, their nine features
//! ([`features`]) and the reliability class A-E predicted from past grasps by a
//! distance-weighted k-nearest-neighbours rule with a risk function ([`knn`]).

pub mod features;
pub mod knn;
