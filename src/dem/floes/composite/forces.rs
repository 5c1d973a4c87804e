//! The composite model's force stage: the sphere contacts of the touching floes, one task per
//! floe, each contact's mass shared among the N sphere contacts of its floe pair or wall.

use rayon::prelude::*;

use super::CompositeContacts;
use crate::dem::floes::activity::Activity;
use crate::dem::floes::pose::FloeSpheres;
use crate::dem::slices::disjoint_mut;
use crate::dem::spheres::{
    ClumpContacts, ForceStats, SphereInteractions, SphereState, SphereView, sphere_pair_force,
    sphere_wall_force, tally_pair,
};
use crate::dem::walls::MAX_WALLS;
use crate::math::{Real, Vector3};

impl CompositeContacts {
    /// The force stage: the sphere contacts of the touching floes, one task per floe. The
    /// narrow phase runs once: a first pass over the floe's spheres finds its touching sphere
    /// pairs and walls and counts them per partner floe and per wall (for the m*/N shares:
    /// both counts of a pair are the same seen from either floe, so the pair forces stay
    /// exactly opposite); the second puts them through the contact law, sphere by sphere,
    /// each sphere's pairs in its row's order and then its walls (the first resets the histories
    /// of the broken contacts).
    pub(in crate::dem::floes) fn forces(
        &mut self,
        spheres: &mut FloeSpheres,
        inter: &SphereInteractions,
        activity: &mut Activity,
        dt: Real,
    ) -> ForceStats {
        let touching = std::mem::take(&mut self.touching);
        let ranges = spheres.ranges(&touching);
        let s = &mut spheres.set;
        let view = SphereView {
            x: &s.x,
            v: &s.v,
            w: &s.w,
            radius: &s.radius,
            mass: &s.mass,
        };
        let sphere_body = &spheres.sphere_body;
        let (offsets, index) = (&self.list.offsets, &self.list.index);
        let near_walls = &self.near_walls;
        let mask = self.mask.as_ref();
        let walls = &inter.walls;
        let slots = ranges.iter().map(|r| offsets[r.start]..offsets[r.end]);
        let (computed, computed_at) = (&self.computed, &self.computed_at);
        let tasks: Vec<_> = ranges
            .iter()
            .enumerate()
            .map(|(t, r)| (r.start, &computed[computed_at[t]..computed_at[t + 1]]))
            .zip(disjoint_mut(&mut s.f, ranges.iter().cloned()))
            .zip(disjoint_mut(&mut s.t, ranges.iter().cloned()))
            .zip(disjoint_mut(&mut self.list.history, slots))
            .zip(disjoint_mut(&mut self.wall_history, ranges.iter().cloned()))
            .map(|(((((i0, sel), f), t), h), wh)| (i0, sel, f, t, h, wh))
            .collect();
        let done: Vec<(ForceStats, ClumpContacts)> = tasks
            .into_par_iter()
            .with_min_len(8)
            .map(|(i0, sel, f, t, h, wh)| {
                let h_base = offsets[i0];
                // Only the floe's computed spheres: the others have no neighbour and no wall
                // in the list, and are not near the hull (their force is not read).
                let spheres = sel.iter().map(|&i| i as usize);
                // Pass 1, the narrow phase: the touching slots (with d = x_i - x_j and |d|^2)
                // and walls (with the distance), in order, and their counts.
                let mut pairs: Vec<(u32, u16)> = Vec::new();
                let mut on_walls = [0u16; MAX_WALLS];
                let mut hits: Vec<(usize, Vector3, Real)> = Vec::new();
                let mut wall_hits: Vec<(usize, usize, Real)> = Vec::new();
                for i in spheres.clone() {
                    let (xi, ri) = (view.x[i], view.radius[i]);
                    let row = offsets[i]..offsets[i + 1];
                    let active = mask.is_none_or(|m| m.active[i]);
                    for (slot, &j) in row.clone().zip(&index[row]) {
                        let j = j as usize;
                        let d = xi - view.x[j];
                        let dist2 = d.norm_squared();
                        let reach = ri + view.radius[j];
                        let touch = dist2 < reach * reach;
                        if touch {
                            let b = sphere_body[j];
                            match pairs.iter_mut().find(|p| p.0 == b) {
                                Some(p) => p.1 += 1,
                                None => pairs.push((b, 1)),
                            }
                        }
                        // A NaN distance is not counted but goes to the contact law (as in
                        // `compute_forces`), which passes it on to the checks.
                        if touch || dist2.is_nan() {
                            hits.push((slot, d, dist2));
                        } else if active {
                            // A broken contact's history is reset here, so that the contact
                            // law visits the touching slots only (read first: most slots are
                            // never in contact, and writing them would double the traffic).
                            let history = &mut h[slot - h_base];
                            if *history != Vector3::zeros() {
                                *history = Vector3::zeros();
                            }
                        }
                    }
                    let mut bits = near_walls[i];
                    while bits != 0 {
                        let k = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        let dist = walls[k].distance(&xi);
                        if dist < ri {
                            on_walls[k] += 1;
                        }
                        if dist < ri || dist.is_nan() {
                            wall_hits.push((i, k, dist));
                        }
                    }
                }
                let pair_share =
                    |b: u32| pairs.iter().find(|p| p.0 == b).map_or(1, |p| p.1.max(1)) as usize;
                // Pass 2: the contact law.
                let mut stats = ForceStats::default();
                let mut hit = hits.iter().peekable();
                let mut wall_hit = wall_hits.iter().peekable();
                for i in spheres {
                    let k = i - i0;
                    let row = offsets[i]..offsets[i + 1];
                    if let Some(mask) = mask
                        && !mask.active[i]
                    {
                        // Left as it was: nothing reads an inactive sphere's force.
                        while hit.next_if(|c| row.contains(&c.0)).is_some() {}
                        while wall_hit.next_if(|c| c.0 == i).is_some() {}
                        continue;
                    }
                    let si = SphereState::of(view, i);
                    let mut fi = inter.gravity * si.m;
                    let mut ti = Vector3::zeros();
                    while let Some(&(slot, d, dist2)) = hit.next_if(|c| row.contains(&c.0)) {
                        let history = &mut h[slot - h_base];
                        let j = index[slot] as usize;
                        let c = sphere_pair_force::<true>(
                            &inter.sphere_sphere,
                            &si,
                            &SphereState::of(view, j),
                            d,
                            dist2,
                            pair_share(sphere_body[j]),
                            history,
                            dt,
                        );
                        stats.max_overlap_m = stats.max_overlap_m.max(c.overlap);
                        fi += c.contact.force;
                        ti += c.torque_a;
                        tally_pair(&mut stats, mask, i, j, &c.contact.energy);
                    }
                    let mut bits = near_walls[i];
                    while bits != 0 {
                        let k_wall = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        let history = &mut wh[k][k_wall];
                        let Some(&(_, _, dist)) = wall_hit.next_if(|c| c.0 == i && c.1 == k_wall)
                        else {
                            if *history != Vector3::zeros() {
                                *history = Vector3::zeros();
                            }
                            continue;
                        };
                        let (c, torque, overlap) = sphere_wall_force::<true>(
                            &inter.sphere_wall,
                            &si,
                            walls[k_wall].normal,
                            dist,
                            on_walls[k_wall].max(1) as usize,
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
                (stats, (pairs, on_walls))
            })
            .collect();
        // Summed in order, so that the energy sums do not depend on the threads.
        let mut stats = ForceStats::default();
        let in_contact = &mut activity.in_contact;
        for (&a, (s, (pairs, on_walls))) in touching.iter().zip(done) {
            in_contact[a as usize] = !pairs.is_empty() || on_walls.iter().any(|&n| n > 0);
            stats = ForceStats::merged(stats, s);
        }
        // The active floes touching nothing within reach are in no contact.
        let mut listed = touching.iter().peekable();
        for &k in &activity.active_list {
            while listed.next_if(|&&j| j < k).is_some() {}
            if listed.peek() != Some(&&k) {
                in_contact[k as usize] = false;
            }
        }
        self.touching = touching;
        stats
    }
}
