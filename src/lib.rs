//! # packice
//!
//! Resistance of a ship sailing through pack ice, and the motion of the ice around it, after
//! Zou et al., "Numerical Modeling of Ship-Ice-Water Interaction for Free-running Ships in Pack
//! Ice". The crate owns the scene description ([`scene`]), the pack-ice field generator
//! ([`ice_field`], paper §3.2) and the output writers ([`output`]).
//!
//! Conventions: SI units everywhere; the tank frame has x along the tank (the ship sails towards
//! +x), y to port with y = 0 on the tank centreline, z up with z = 0 on the calm free surface.
#![warn(missing_docs)]

pub mod bench;
pub mod check;
pub mod coupling;
pub mod dem;
pub mod digest;
pub mod error;
pub mod fluid;
pub mod geometry;
pub mod hull;
pub mod hydrostatics;
pub mod ice_field;
pub mod math;
pub mod open_water;
pub mod output;
pub mod resistance;
pub mod rng;
pub mod run;
pub mod scene;
pub mod ship;
pub mod stats;
pub mod study;

pub use error::{Error, Result};
