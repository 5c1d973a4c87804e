//! One sphere contact: the sphere's state as a contact reads it, and the sphere-sphere and
//! sphere-wall forces through the contact law.

use crate::dem::contact_law::{
    ContactForce, ContactGeometry, MaterialPair, contact_force_with, mass_share, pair_mass,
};
use crate::math::{Real, Vector3};

/// A sphere's state, as a contact reads it.
#[derive(Clone, Copy, Debug)]
pub struct SphereState {
    /// Centre, m.
    pub x: Vector3,
    /// Velocity, m/s.
    pub v: Vector3,
    /// Angular velocity, rad/s.
    pub w: Vector3,
    /// Radius, m.
    pub r: Real,
    /// Mass, kg.
    pub m: Real,
}

impl SphereState {
    /// Sphere `i` of `s`.
    #[inline(always)]
    pub fn of(s: SphereView<'_>, i: usize) -> Self {
        SphereState {
            x: s.x[i],
            v: s.v[i],
            w: s.w[i],
            r: s.radius[i],
            m: s.mass[i],
        }
    }
}

/// The read-only columns of a [`SphereSet`](super::SphereSet) a contact reads (borrowed
/// beside its mutable force columns).
#[derive(Clone, Copy)]
pub struct SphereView<'a> {
    /// Centres.
    pub x: &'a [Vector3],
    /// Velocities.
    pub v: &'a [Vector3],
    /// Angular velocities.
    pub w: &'a [Vector3],
    /// Radii.
    pub radius: &'a [Real],
    /// Masses.
    pub mass: &'a [Real],
}

/// A sphere-sphere contact, from [`sphere_pair_force`].
#[derive(Clone, Copy, Debug)]
pub struct PairContact {
    /// The contact force on `a` (on `b` it is the opposite) and its energy split.
    pub contact: ContactForce,
    /// Its torque on `a` about a's centre.
    pub torque_a: Vector3,
    /// The opposite force's torque on `b` about b's centre.
    pub torque_b: Vector3,
    /// The overlap, m.
    pub overlap: Real,
}

/// The contact of touching spheres `a` and `b` (`d` = a.x - b.x, `dist2` = |d|^2 <
/// (r_a + r_b)^2), the pair's effective mass shared among `contacts` (see [`mass_share`]):
/// the contact force on `a` (with its energy split when `ENERGY`), the torques on both, and
/// the overlap.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn sphere_pair_force<const ENERGY: bool>(
    law: &MaterialPair,
    a: &SphereState,
    b: &SphereState,
    d: Vector3,
    dist2: Real,
    contacts: usize,
    history: &mut Vector3,
    dt: Real,
) -> PairContact {
    let reach = a.r + b.r;
    let dist = dist2.sqrt();
    let normal = d / dist;
    let overlap = reach - dist;
    // Lever arms from each centre to the contact point.
    let (li, lj) = (a.r - 0.5 * overlap, b.r - 0.5 * overlap);
    let v_rel = (a.v - b.v) - (a.w * li + b.w * lj).cross(&normal);
    let g = ContactGeometry {
        normal,
        overlap,
        r_star: a.r * b.r / reach,
        m_star: mass_share(pair_mass(a.m, b.m), contacts),
    };
    let contact = contact_force_with::<ENERGY>(law, &g, v_rel, history, dt);
    PairContact {
        contact,
        torque_a: (-normal * li).cross(&contact.force),
        // (normal lj) x (-force), written so that it is b's own evaluation bit for bit.
        torque_b: (-normal * lj).cross(&contact.force),
        overlap,
    }
}

/// The contact of sphere `a` with a wall of normal `normal` at `dist` < r_a from its centre,
/// its mass shared among `contacts`: the contact force (with its energy split when
/// `ENERGY`), its torque about a's centre, and the overlap.
#[inline(always)]
pub fn sphere_wall_force<const ENERGY: bool>(
    law: &MaterialPair,
    a: &SphereState,
    normal: Vector3,
    dist: Real,
    contacts: usize,
    history: &mut Vector3,
    dt: Real,
) -> (ContactForce, Vector3, Real) {
    let overlap = a.r - dist;
    let li = a.r - overlap;
    let v_rel = a.v - (a.w * li).cross(&normal);
    let g = ContactGeometry {
        normal,
        overlap,
        r_star: a.r,
        m_star: mass_share(a.m, contacts),
    };
    let c = contact_force_with::<ENERGY>(law, &g, v_rel, history, dt);
    let torque = (-normal * li).cross(&c.force);
    (c, torque, overlap)
}
