//! Reaching a grasp: seed 003 section 5.1's reachability map, A* approach paths and least-squares
//! Bezier trajectories ([`reach`], [`bezier`]), and seed 000 section 6.2.4.2's tactile
//! corrections ([`tactile`]).

pub mod bezier;
pub mod reach;
pub mod tactile;
