//! graspy's core: mesh loading and cleaning, mass properties, the seeds' shape and grasp
//! models. Pure Rust with no Python in it; the `graspy-py` crate exposes it to Python.
//!
//! Models and their sources (the seed documents in `shared/seeds/`):
//! - [`cip`]: SOS/AOS responses, seed 000 eqs. (6.1)-(6.10).
//! - [`grip`]: grip recommendation, seed 000 section 6.2.3, eq. (6.11), via-posture 6.2.4.1.
//! - [`approach`]: reachability maps, A*, Bezier fits (seed 003 section 5.1), tactile corrections (seed 000 eqs. 6.12, 6.13).
//! - [`cops`]: contour penalty maps, seed 001 eqs. (1), (11), (12).
//! - [`reliability`]: three-finger planar features and KNN reliability, seed 002 sections 2 and 4.
//! - [`stereo`]: stereo contour-based pose detection, seed 003 section 4.1.
//! - [`support`]: flat-object properties and strategy taxonomy, seed 004 sections 4.1 and 4.3.

// `!(x > 0.0)` is how this crate rejects NaN along with the out-of-range values: the negation
// is the point, and `partial_cmp` would hide it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops over small fixed matrices and coordinate triples read as the formulas are written.
#![allow(clippy::needless_range_loop)]

pub mod analyze;
pub mod approach;
pub mod cancel;
pub mod cip;
pub mod cops;
pub mod defaults;
pub mod error;
#[doc(hidden)]
pub mod fuzzing;
pub mod grasps_file;
pub mod grip;
pub mod hand;
pub mod hull;
pub mod mass;
pub mod mesh;
pub mod plan;
pub mod principal;
pub mod quality;
pub mod reliability;
mod simd;
pub mod stereo;
pub mod support;

pub use error::{Error, ErrorKind, IoCause, Result};
pub use mesh::{LoadOptions, Mesh, Units, Warning};
pub use simd::{kernel_width, KernelWidth};
