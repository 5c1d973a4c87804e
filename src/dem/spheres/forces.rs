//! The force stage walks a half neighbour list (each pair once, in its lower sphere's row):
//! in parallel, each sphere sums gravity, its contacts with higher spheres and its walls,
//! writing only its own force, torque and histories, and keeps each contact's reaction on the
//! higher sphere; the reactions are then added in one pass in a fixed order (by lower sphere,
//! then higher). Every sum is taken in the same order whatever the thread count, so a run is
//! bit-identical on 1 or N threads. The law is antisymmetric operation by operation, so the
//! reaction is what the higher sphere's own evaluation of the pair would give, bit for bit.

use std::ops::Range;

use rayon::prelude::*;

use super::contact::{SphereState, SphereView, sphere_pair_force, sphere_wall_force};
use super::tally::ForceStats;
use super::{CHUNK, SphereInteractions, SphereSet};
use crate::dem::neighbours::NeighbourList;
use crate::dem::slices::disjoint_mut;
use crate::math::{Real, Vector3};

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
