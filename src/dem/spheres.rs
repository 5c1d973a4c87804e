//! Free spheres: the store (struct of arrays), the force stage (sphere-sphere and sphere-wall
//! contacts through the one contact law, plus gravity) and the velocity-Verlet integration.
//!
//! The force stage walks a half neighbour list (each pair once, in its lower sphere's row):
//! in parallel, each sphere sums gravity, its contacts with higher spheres and its walls,
//! writing only its own force, torque and histories, and keeps each contact's reaction on the
//! higher sphere; the reactions are then added in one pass in a fixed order (by lower sphere,
//! then higher). Every sum is taken in the same order whatever the thread count, so a run is
//! bit-identical on 1 or N threads. The law is antisymmetric operation by operation, so the
//! reaction is what the higher sphere's own evaluation of the pair would give, bit for bit.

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

/// How many sphere contacts one rigid clump shares with another, and how many of its spheres
/// touch each wall: per clump, its touching neighbours `(clump, count)` and its wall counts.
pub type ClumpContacts = (Vec<(u32, u16)>, [u16; MAX_WALLS]);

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
    /// The contacts' energy split, each contact counted once (from a full list, a pair of
    /// moving spheres half from each side).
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

/// A contact's force and torque on the higher sphere of its pair, added after the parallel
/// pass.
#[derive(Clone, Copy, Debug)]
struct Reaction {
    sphere: u32,
    force: Vector3,
    torque: Vector3,
}

/// Computes every sphere's force and torque over the half neighbour list `list` (see
/// [`NeighbourList::rebuild_half`]), updating the tangential histories. `touching[slot]` is
/// set while the pair of a slot is in contact (a slot not set has a zero history, so a pair
/// out of contact reads one byte, not its history). `near_walls[i]` has bit k set when wall k
/// may touch sphere i before the next neighbour build; other walls are skipped;
/// `wall_history[k][i]` is sphere i's tangential history against wall k. With
/// `energy`, the contacts' energy split is summed in [`ForceStats::energy`] (the forces are
/// the same to the bit without it).
#[allow(clippy::too_many_arguments)]
pub(crate) fn compute_forces(
    s: &mut SphereSet,
    list: &mut NeighbourList,
    touching: &mut [bool],
    wall_history: &mut [Vec<Vector3>],
    near_walls: &[u8],
    inter: &SphereInteractions,
    dt: Real,
    energy: bool,
) -> ForceStats {
    if energy {
        forces_of::<true>(s, list, touching, wall_history, near_walls, inter, dt)
    } else {
        forces_of::<false>(s, list, touching, wall_history, near_walls, inter, dt)
    }
}

/// [`compute_forces`], with the energy split when `ENERGY`.
fn forces_of<const ENERGY: bool>(
    s: &mut SphereSet,
    list: &mut NeighbourList,
    touching: &mut [bool],
    wall_history: &mut [Vec<Vector3>],
    near_walls: &[u8],
    inter: &SphereInteractions,
    dt: Real,
) -> ForceStats {
    let n = s.len();
    let (x, radius) = (&s.x, &s.radius);
    let view = SphereView {
        x,
        v: &s.v,
        w: &s.w,
        radius,
        mass: &s.mass,
    };
    let offsets = &list.offsets;
    let index = &list.index;
    // The spheres in chunks, and their mutable outputs as disjoint slices.
    let chunks: Vec<Range<usize>> = (0..n)
        .step_by(CHUNK)
        .map(|i0| i0..(i0 + CHUNK).min(n))
        .collect();
    let slots = || chunks.iter().map(|r| offsets[r.start]..offsets[r.end]);
    // Per chunk, its part of each wall's histories.
    let mut wall_parts: Vec<Vec<&mut [Vector3]>> = chunks.iter().map(|_| Vec::new()).collect();
    for per_wall in wall_history.iter_mut() {
        for (part, slice) in wall_parts
            .iter_mut()
            .zip(disjoint_mut(per_wall, chunks.iter().cloned()))
        {
            part.push(slice);
        }
    }
    let tasks: Vec<_> = chunks
        .iter()
        .map(|r| r.start)
        .zip(disjoint_mut(&mut s.f, chunks.iter().cloned()))
        .zip(disjoint_mut(&mut s.t, chunks.iter().cloned()))
        .zip(disjoint_mut(&mut list.history, slots()))
        .zip(disjoint_mut(touching, slots()))
        .zip(wall_parts)
        .map(|(((((i0, f), t), h), on), wh)| (i0, f, t, h, on, wh))
        .collect();
    let done: Vec<(ForceStats, Vec<Reaction>)> = tasks
        .into_par_iter()
        .with_min_len(8)
        .map(|(i0, f, t, h, on, mut wh)| {
            let mut stats = ForceStats::default();
            let mut reactions = Vec::new();
            let base = offsets[i0];
            for k in 0..f.len() {
                let i = i0 + k;
                // Its velocities are read only for a contact: most slots are not one.
                let (xi, ri) = (x[i], radius[i]);
                let mut fi = inter.gravity * view.mass[i];
                let mut ti = Vector3::zeros();
                for slot in offsets[i] - base..offsets[i + 1] - base {
                    let j = index[base + slot] as usize;
                    let d = xi - x[j];
                    let dist2 = d.norm_squared();
                    let reach = ri + radius[j];
                    if dist2 >= reach * reach {
                        // A broken contact's history is reset.
                        if on[slot] {
                            on[slot] = false;
                            h[slot] = Vector3::zeros();
                        }
                        continue;
                    }
                    on[slot] = true;
                    let c = sphere_pair_force::<ENERGY>(
                        &inter.sphere_sphere,
                        &SphereState::of(view, i),
                        &SphereState::of(view, j),
                        d,
                        dist2,
                        1,
                        &mut h[slot],
                        dt,
                    );
                    stats.max_overlap_m = stats.max_overlap_m.max(c.overlap);
                    stats.sphere_contacts += 1;
                    stats.energy.add(&c.contact.energy, 1.0);
                    fi += c.contact.force;
                    ti += c.torque_a;
                    reactions.push(Reaction {
                        sphere: j as u32,
                        force: -c.contact.force,
                        torque: c.torque_b,
                    });
                }
                // Only the walls within reach: the set bits of the mask.
                let mut mask = near_walls[i];
                while mask != 0 {
                    let k_wall = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let wall = &inter.walls[k_wall];
                    let history = &mut wh[k_wall][k];
                    let dist = wall.distance(&xi);
                    if dist >= ri {
                        if *history != Vector3::zeros() {
                            *history = Vector3::zeros();
                        }
                        continue;
                    }
                    let (c, torque, overlap) = sphere_wall_force::<ENERGY>(
                        &inter.sphere_wall,
                        &SphereState::of(view, i),
                        wall.normal,
                        dist,
                        1,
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
            (stats, reactions)
        })
        .collect();
    // The reactions, and the stats, added in chunk order: the same sums on any thread count.
    let mut stats = ForceStats::default();
    for (chunk_stats, reactions) in done {
        stats = ForceStats::merged(stats, chunk_stats);
        for r in reactions {
            let j = r.sphere as usize;
            s.f[j] += r.force;
            s.t[j] += r.torque;
        }
    }
    stats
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
