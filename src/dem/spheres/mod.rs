//! Free spheres: the store (struct of arrays), the force stage (sphere-sphere and sphere-wall
//! contacts through the one contact law, plus gravity) and the velocity-Verlet integration.
//!
//! This file holds the store, the walls within reach and the interactions; `contact.rs` one
//! sphere contact, `tally.rs` the force stage's counts, `forces.rs` the force stage over a
//! half list, `leapfrog.rs` the integration.

mod contact;
mod forces;
mod leapfrog;
mod tally;

pub use contact::{PairContact, SphereState, SphereView, sphere_pair_force, sphere_wall_force};
pub(crate) use forces::compute_forces;
pub use leapfrog::{BadState, half_kick, kick_drift};
pub use tally::{ClumpContacts, ForceStats, SleepMask, tally_pair};

use rayon::prelude::*;

use super::contact_law::MaterialPair;
use super::walls::Wall;
use crate::math::{Real, Vector3};

/// Spheres handled per parallel task.
const CHUNK: usize = 512;

/// The spheres' state (serialized without the radii, which do not change).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct SphereSet {
    /// Centre, m.
    pub x: Vec<Vector3>,
    /// Velocity, m/s.
    pub v: Vec<Vector3>,
    /// Angular velocity, rad/s.
    pub w: Vec<Vector3>,
    /// Force of the last force stage, N.
    pub f: Vec<Vector3>,
    /// Torque of the last force stage, N m.
    pub t: Vec<Vector3>,
    /// Radius, m.
    #[serde(skip)]
    pub radius: Vec<Real>,
    /// Mass, kg.
    pub mass: Vec<Real>,
}

impl SphereSet {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds a sphere of radius `r` (m) and density `rho` (kg/m^3) at rest at `x`.
    pub fn push(&mut self, x: Vector3, v: Vector3, w: Vector3, r: Real, rho: Real) {
        self.x.push(x);
        self.v.push(v);
        self.w.push(w);
        self.f.push(Vector3::zeros());
        self.t.push(Vector3::zeros());
        self.radius.push(r);
        self.mass
            .push(rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r);
    }

    /// Moment of inertia of sphere `i` about its centre, 2/5 m r^2.
    #[inline]
    pub fn inertia(&self, i: usize) -> Real {
        0.4 * self.mass[i] * self.radius[i] * self.radius[i]
    }

    /// Translational kinetic energy, J.
    pub fn translational_energy(&self) -> Real {
        (0..self.len())
            .map(|i| 0.5 * self.mass[i] * self.v[i].norm_squared())
            .sum()
    }

    /// Rotational kinetic energy, J.
    pub fn rotational_energy(&self) -> Real {
        (0..self.len())
            .map(|i| 0.5 * self.inertia(i) * self.w[i].norm_squared())
            .sum()
    }
}

/// Walls within reach of each sphere until the next neighbour build: bit k of entry i is set
/// when wall k is closer than r_i + skin to sphere i.
pub fn walls_within_reach(s: &SphereSet, walls: &[Wall], skin: Real) -> Vec<u8> {
    s.x.par_iter()
        .zip(s.radius.par_iter())
        .map(|(x, r)| walls_within(walls, x, r + skin))
        .collect()
}

/// The walls closer than `reach` to `x`, as a bit mask (bit k for wall k).
pub fn walls_within(walls: &[Wall], x: &Vector3, reach: Real) -> u8 {
    walls
        .iter()
        .enumerate()
        .filter(|(_, w)| w.distance(x) < reach)
        .fold(0u8, |m, (k, _)| m | (1 << k))
}

/// Contact materials and walls of a sphere system.
#[derive(Clone, Debug)]
pub struct SphereInteractions {
    /// Sphere against sphere.
    pub sphere_sphere: MaterialPair,
    /// Sphere against wall.
    pub sphere_wall: MaterialPair,
    /// The walls (at most [`MAX_WALLS`](super::walls::MAX_WALLS)).
    pub walls: Vec<Wall>,
    /// Gravitational acceleration, m/s^2.
    pub gravity: Vector3,
}
