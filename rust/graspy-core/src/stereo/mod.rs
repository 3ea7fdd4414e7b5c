//! Seed 003 section 4.1: a known object's 6-D pose in a calibrated stereo pair, from how well
//! the mesh's rendered contour at a hypothetical pose is supported by the contrast-normalised
//! Sobel image of each camera (the formulas, constants and pitfalls are in
//! `shared/notes/stereo-cns.md`, which this follows): [`cns`], the contours ([`camera`]), the
//! response ([`response`]), the global search and the refinement ([`search`]), and synthetic
//! scenes to test it on ([`render`]); [`profile`] times the steps.

pub mod camera;
pub mod cns;
pub mod profile;
pub mod range;
pub mod render;
pub mod response;
pub mod search;
