//! Free spheres: the store (struct of arrays), the force stage (sphere-sphere and sphere-wall
//! contacts through the one contact law, plus gravity) and the velocity-Verlet integration.
//!
//! Forces are computed per sphere over its full neighbour list, each sphere writing only its
//! own force, torque and history: no two threads ever add into the same sum, and every sum is
//! taken in the same order whatever the thread count, so a run is bit-identical on 1 or N
//! threads. Each pair is evaluated from both sides; the expressions are antisymmetric
//! operation by operation, so the two sides give exactly opposite forces.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::contact_law::{
    ContactEnergy, ContactForce, ContactGeometry, MaterialPair, contact_force_with, mass_share,
    pair_mass,
};
use super::neighbours::NeighbourList;
use super::slices::disjoint_mut;
use super::walls::{MAX_WALLS, Wall};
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
    /// The walls (at most [`MAX_WALLS`]).
    pub walls: Vec<Wall>,
    /// Gravitational acceleration, m/s^2.
    pub gravity: Vector3,
}

/// Optional parts of a force stage.
#[derive(Clone, Copy, Default)]
pub struct ForceOptions<'a> {
    /// Spheres of sleeping bodies to skip, and the woken flags.
    pub sleeping: Option<&'a SleepMask>,
    /// Contact counts between rigid clumps.
    pub shares: Option<ContactShares<'a>>,
    /// The spheres to compute (sorted, disjoint ranges: the active clumps'); all if `None`.
    /// The others are left as they were, as inactive ones are.
    pub ranges: Option<&'a [Range<usize>]>,
    /// Leave out the contacts' energy split ([`ForceStats::energy`] stays zero; the forces
    /// are the same to the bit): for a system whose energy nobody audits.
    pub without_energy: bool,
}

/// How many sphere contacts one rigid clump shares with another, and how many of its spheres
/// touch each wall: per clump, its touching neighbours `(clump, count)` and its wall counts.
pub type ClumpContacts = (Vec<(u32, u16)>, [u16; MAX_WALLS]);

/// How many contacts two rigid clumps share and how many spheres of a clump touch each wall:
/// each of the N contacts damps with m*/N (see [`mass_share`]). Only the entries
/// of the clumps computed in the step are read.
#[derive(Clone, Copy, Debug)]
pub struct ContactShares<'a> {
    /// Owning clump of each sphere.
    pub sphere_body: &'a [u32],
    /// Per clump: its contacts.
    pub per_body: &'a [ClumpContacts],
}

impl ContactShares<'_> {
    /// Contacts between the clumps of spheres `i` and `j` (at least 1).
    pub fn pair(&self, i: usize, j: usize) -> u16 {
        let b = self.sphere_body[j];
        self.per_body[self.sphere_body[i] as usize]
            .0
            .iter()
            .find(|p| p.0 == b)
            .map_or(1, |p| p.1.max(1))
    }

    /// Spheres of sphere `i`'s clump touching wall `k` (at least 1).
    pub fn wall(&self, i: usize, k: usize) -> u16 {
        self.per_body[self.sphere_body[i] as usize].1[k].max(1)
    }
}

/// Counts sphere `i`'s contact with sphere `j` in `stats` from `i`'s side: a sleeping `j` is
/// woken (through `sleeping`) and, only this side being evaluated, the contact counts once
/// with its whole energy; between two active spheres each side adds half the energy and the
/// pair is counted by its lower index.
pub fn tally_pair(
    stats: &mut ForceStats,
    sleeping: Option<&SleepMask>,
    i: usize,
    j: usize,
    energy: &ContactEnergy,
) {
    match sleeping {
        Some(mask) if !mask.active[j] => {
            mask.woken[j].store(true, Ordering::Relaxed);
            mask.any_woken.store(true, Ordering::Relaxed);
            stats.sphere_contacts += 1;
            stats.energy.add(energy, 1.0);
        }
        _ => {
            if i < j {
                stats.sphere_contacts += 1;
            }
            stats.energy.add(energy, 0.5);
        }
    }
}

/// Which spheres take part in a step (those of awake bodies), and the inactive spheres that
/// an active one touched (to be woken).
pub struct SleepMask {
    /// Per sphere: part of the step.
    pub active: Vec<bool>,
    /// Per sphere: an inactive sphere that was touched.
    pub woken: Vec<AtomicBool>,
    /// Whether any `woken` flag is set.
    pub any_woken: AtomicBool,
}

impl Clone for SleepMask {
    fn clone(&self) -> Self {
        let flag = |f: &AtomicBool| AtomicBool::new(f.load(Ordering::Relaxed));
        SleepMask {
            active: self.active.clone(),
            woken: self.woken.iter().map(flag).collect(),
            any_woken: flag(&self.any_woken),
        }
    }
}

/// Counts from one force stage.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForceStats {
    /// Sphere-sphere contacts (each pair once).
    pub sphere_contacts: usize,
    /// Sphere-wall contacts.
    pub wall_contacts: usize,
    /// Largest overlap of any contact, m.
    pub max_overlap_m: Real,
    /// The contacts' energy split, each contact counted once (a pair of moving spheres half
    /// from each side).
    pub energy: ContactEnergy,
}

impl ForceStats {
    /// The stats of `a` and `b` together.
    pub fn merged(a: ForceStats, b: ForceStats) -> ForceStats {
        let mut energy = a.energy;
        energy.add(&b.energy, 1.0);
        ForceStats {
            sphere_contacts: a.sphere_contacts + b.sphere_contacts,
            wall_contacts: a.wall_contacts + b.wall_contacts,
            max_overlap_m: a.max_overlap_m.max(b.max_overlap_m),
            energy,
        }
    }
}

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

/// The read-only columns of a [`SphereSet`] a contact reads (borrowed beside its mutable
/// force columns).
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

/// The contact of touching spheres `a` and `b` on `a` (`d` = a.x - b.x, `dist2` = |d|^2 <
/// (r_a + r_b)^2), the pair's effective mass shared among `contacts` (see [`mass_share`]):
/// the contact force (with its energy split when `ENERGY`), its torque on `a` about a's
/// centre, and the overlap.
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
) -> (ContactForce, Vector3, Real) {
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
    let c = contact_force_with::<ENERGY>(law, &g, v_rel, history, dt);
    let torque = (-normal * li).cross(&c.force);
    (c, torque, overlap)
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

/// Computes every sphere's force and torque, updating the tangential histories.
/// `near_walls[i]` has bit k set when wall k may touch sphere i before the next neighbour
/// build; other walls are skipped. With `options.sleeping`, spheres marked inactive (of
/// sleeping bodies) are skipped (their force and torque are left as they were), and an active sphere touching an inactive one
/// marks it in `sleeping.woken`. With `options.shares` (spheres of rigid clumps), the
/// effective mass of each contact is divided among the contacts its two bodies share.
pub fn compute_forces(
    s: &mut SphereSet,
    list: &mut NeighbourList,
    wall_history: &mut [[Vector3; MAX_WALLS]],
    near_walls: &[u8],
    inter: &SphereInteractions,
    dt: Real,
    options: ForceOptions<'_>,
) -> ForceStats {
    if options.without_energy {
        forces_of::<false>(s, list, wall_history, near_walls, inter, dt, options)
    } else {
        forces_of::<true>(s, list, wall_history, near_walls, inter, dt, options)
    }
}

/// [`compute_forces`], with the energy split when `ENERGY`.
fn forces_of<const ENERGY: bool>(
    s: &mut SphereSet,
    list: &mut NeighbourList,
    wall_history: &mut [[Vector3; MAX_WALLS]],
    near_walls: &[u8],
    inter: &SphereInteractions,
    dt: Real,
    options: ForceOptions<'_>,
) -> ForceStats {
    let sleeping = options.sleeping;
    let shares = options.shares;
    let n = s.len();
    let (x, v, w, radius, mass) = (&s.x, &s.v, &s.w, &s.radius, &s.mass);
    let s_in = SphereView {
        x,
        v,
        w,
        radius,
        mass,
    };
    let offsets = &list.offsets;
    let index = &list.index;
    // The spheres computed, in chunks, and their mutable outputs as disjoint slices.
    let chunks: Vec<Range<usize>> = match options.ranges {
        Some(ranges) => ranges.to_vec(),
        None => (0..n)
            .step_by(CHUNK)
            .map(|i0| i0..(i0 + CHUNK).min(n))
            .collect(),
    };
    let slots = chunks.iter().map(|r| offsets[r.start]..offsets[r.end]);
    let tasks: Vec<_> = chunks
        .iter()
        .map(|r| r.start)
        .zip(disjoint_mut(&mut s.f, chunks.iter().cloned()))
        .zip(disjoint_mut(&mut s.t, chunks.iter().cloned()))
        .zip(disjoint_mut(&mut list.history, slots))
        .zip(disjoint_mut(wall_history, chunks.iter().cloned()))
        .map(|((((i0, f), t), h), wh)| (i0, f, t, h, wh))
        .collect();
    tasks
        .into_par_iter()
        .with_min_len(8)
        .map(|(i0, f, t, h, wh)| {
            let mut stats = ForceStats::default();
            let h_base = offsets[i0];
            for k in 0..f.len() {
                let i = i0 + k;
                if let Some(mask) = sleeping
                    && !mask.active[i]
                {
                    // Left as it was: nothing reads an inactive sphere's force.
                    continue;
                }
                let (xi, ri, mi) = (x[i], radius[i], mass[i]);
                let mut fi = inter.gravity * mi;
                let mut ti = Vector3::zeros();
                let (o0, o1) = (offsets[i], offsets[i + 1]);
                let rows = index[o0..o1]
                    .iter()
                    .zip(h[o0 - h_base..o1 - h_base].iter_mut());
                for (&j, history) in rows {
                    let j = j as usize;
                    let d = xi - x[j];
                    let dist2 = d.norm_squared();
                    let reach = ri + radius[j];
                    if dist2 >= reach * reach {
                        // Reset a broken contact's history (read first: most slots are
                        // never in contact, and writing them would double the traffic).
                        if *history != Vector3::zeros() {
                            *history = Vector3::zeros();
                        }
                        continue;
                    }
                    let (c, torque, overlap) = sphere_pair_force::<ENERGY>(
                        &inter.sphere_sphere,
                        &SphereState::of(s_in, i),
                        &SphereState::of(s_in, j),
                        d,
                        dist2,
                        shares.map_or(1, |c| c.pair(i, j).into()),
                        history,
                        dt,
                    );
                    stats.max_overlap_m = stats.max_overlap_m.max(overlap);
                    fi += c.force;
                    ti += torque;
                    tally_pair(&mut stats, sleeping, i, j, &c.energy);
                }
                // Only the walls within reach: the set bits of the mask.
                let mut mask = near_walls[i];
                while mask != 0 {
                    let k_wall = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let wall = &inter.walls[k_wall];
                    let history = &mut wh[k][k_wall];
                    let dist = wall.distance(&xi);
                    if dist >= ri {
                        if *history != Vector3::zeros() {
                            *history = Vector3::zeros();
                        }
                        continue;
                    }
                    let (c, torque, overlap) = sphere_wall_force::<ENERGY>(
                        &inter.sphere_wall,
                        &SphereState::of(s_in, i),
                        wall.normal,
                        dist,
                        shares.map_or(1, |c| c.wall(i, k_wall).into()),
                        history,
                        dt,
                    );
                    stats.max_overlap_m = stats.max_overlap_m.max(overlap);
                    fi += c.force;
                    ti += torque;
                    stats.wall_contacts += 1;
                    stats.energy.add(&c.energy, 1.0);
                }
                f[k] = fi;
                t[k] = ti;
            }
            stats
        })
        // Collected and summed in order, so that the energy sums do not depend on threads.
        .collect::<Vec<_>>()
        .into_iter()
        .fold(ForceStats::default(), ForceStats::merged)
}

/// The kick-drift pass of a leapfrog step: v += c dt a, w += c dt alpha (c = 1/2 on a first
/// step from full-step velocities, 1 afterwards: the second half kick of the previous step
/// fused with the first half kick of this one), then x += dt v. Returns whether some sphere is
/// now more than `skin`/2 from where the neighbour list was built (`built_at`; an empty slice
/// means "rebuild"), and the spheres found in a bad state.
pub fn kick_drift(
    s: &mut SphereSet,
    dt: Real,
    kick_fraction: Real,
    built_at: &[Vector3],
    skin: Real,
    speed_limit: Real,
) -> (bool, BadState) {
    let kick = kick_fraction * dt;
    let limit = 0.25 * skin * skin;
    let speed2_limit = speed_limit * speed_limit;
    let have_list = built_at.len() == s.len();
    let (f, t, mass, radius) = (&s.f, &s.t, &s.mass, &s.radius);
    let (moved_far, bad) =
        s.x.par_chunks_mut(CHUNK)
            .zip(s.v.par_chunks_mut(CHUNK))
            .zip(s.w.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, ((x, v), w))| {
                let mut far = false;
                let mut bad = BadState::default();
                for k in 0..x.len() {
                    let i = c * CHUNK + k;
                    let inv_m = 1.0 / mass[i];
                    v[k] += f[i] * (kick * inv_m);
                    w[k] += t[i] * (kick * inv_m / (0.4 * radius[i] * radius[i]));
                    x[k] += v[k] * dt;
                    far |= have_list && (x[k] - built_at[i]).norm_squared() > limit;
                    if bad.position.is_none() && !x[k].sum().is_finite() {
                        bad.position = Some(i);
                    }
                    // NaN fails every comparison: `!(a <= b)` catches it with the overflow.
                    if bad.velocity.is_none()
                        && !(v[k].norm_squared() <= speed2_limit && w[k].sum().is_finite())
                    {
                        bad.velocity = Some(i);
                    }
                }
                (far, bad)
            })
            .reduce(
                || (false, BadState::default()),
                |a, b| (a.0 || b.0, a.1.merge(b.1)),
            );
    (moved_far || !have_list, bad)
}

/// Half a kick, v += dt/2 a and w += dt/2 alpha: turns the leapfrog's half-step velocities
/// into full-step ones (for output).
pub fn half_kick(s: &mut SphereSet, dt: Real) {
    let half = 0.5 * dt;
    let (f, t, mass, radius) = (&s.f, &s.t, &s.mass, &s.radius);
    s.v.par_iter_mut()
        .zip(s.w.par_iter_mut())
        .enumerate()
        .for_each(|(i, (v, w))| {
            let inv_m = 1.0 / mass[i];
            *v += f[i] * (half * inv_m);
            *w += t[i] * (half * inv_m / (0.4 * radius[i] * radius[i]));
        });
}

/// Spheres found in a bad state by [`kick_drift`]: the lowest index with a non-finite
/// position (where a NaN starts: its neighbours' forces turn NaN one stage later), and the
/// lowest index with a non-finite or runaway velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BadState {
    /// Lowest index with a non-finite position.
    pub position: Option<usize>,
    /// Lowest index with a non-finite velocity or angular velocity, or a speed over the limit.
    pub velocity: Option<usize>,
}

impl BadState {
    fn merge(self, other: BadState) -> BadState {
        let min = |a: Option<usize>, b: Option<usize>| match (a, b) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, None) => a,
            (None, b) => b,
        };
        BadState {
            position: min(self.position, other.position),
            velocity: min(self.velocity, other.velocity),
        }
    }

    /// Whether nothing was found.
    pub fn is_ok(&self) -> bool {
        self.position.is_none() && self.velocity.is_none()
    }
}
