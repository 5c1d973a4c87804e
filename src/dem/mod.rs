//! The discrete element engine: contact law (paper Eq. 5-7), broad phase, force stage,
//! integration and time-step limits. Each step runs, in order: neighbour-list check (broad
//! phase) -> contact forces (narrow phase and contact law, one pass) -> integration.

pub mod bodies;
pub mod coasting;
pub mod contact_law;
pub mod counters;
pub mod energy;
pub mod floes;
pub mod footprints;
pub mod hull_contact;
pub mod influence;
pub mod neighbours;
pub mod plate_contact;
pub mod slices;
pub mod sphere_sim;
pub mod spheres;
pub mod timestep;
pub mod walls;
