//! The paper's composite particle (its Fig. 2): floes meet each other and the walls through
//! their spheres, with no contacts inside a clump; the N sphere contacts of a floe pair (or of
//! a floe and a wall) each damp with m*/N.
//!
//! The broad phase is a Verlet list of the spheres, rebuilt when a sphere may have moved half
//! the skin; with sleeping on, rows are built for the awake floes near another floe or a wall
//! only (a composite broad phase: floe footprints first, then their spheres).

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::activity::Activity;
use super::pose::{FloeSpheres, union};
use crate::dem::bodies::BodySet;
use crate::dem::footprints::{FloeGrid, Footprint};
use crate::dem::hull_contact::SphereLoad;
use crate::dem::neighbours::{NeighbourList, Part};
use crate::dem::slices::disjoint_mut;
use crate::dem::spheres::{
    ClumpContacts, ForceStats, SleepMask, SphereInteractions, SphereState, SphereView,
    sphere_pair_force, sphere_wall_force, tally_pair, walls_within, walls_within_reach,
};
use crate::dem::walls::{MAX_WALLS, Wall};
use crate::math::{Real, Rotation, Vector3};

/// The composite model's store.
#[derive(Serialize, Deserialize)]
pub struct CompositeContacts {
    /// Broad phase and sphere-sphere history.
    pub(super) list: NeighbourList,
    /// Per sphere: its tangential history against each wall.
    pub(super) wall_history: Vec<[Vector3; MAX_WALLS]>,
    /// Per sphere: the walls within reach until the next build (bit k for wall k).
    pub(super) near_walls: Vec<u8>,
    /// Per floe: its pose at the last neighbour build, asleep or awake (the list holds while
    /// no sphere has moved half the skin from it; a floe woken since has not moved from it).
    pub(super) built_pose: Vec<(Vector3, Rotation)>,
    /// Per floe: its live spheres, ascending: those with a neighbour or a wall in the list
    /// built last. The list is symmetric, so a sphere that is not live is in no live sphere's
    /// row either: until the next build it can touch nothing but the hull. A floe with a live
    /// sphere is listed ([`Self::listed`]); the others cannot touch another floe or a wall
    /// before the next build, so their spheres are posed only for a build or for the hull.
    #[serde(skip)]
    live: Vec<Vec<u32>>,
    /// The spheres this step's contacts read, floe by floe (the touching floes' live spheres
    /// and those near the hull, ascending): the only ones posed, computed and summed in it.
    #[serde(skip)]
    computed: Vec<u32>,
    /// Per touching floe (in the order of `touching`), where its spheres start in
    /// `computed` (one more entry than touching floes).
    #[serde(skip)]
    computed_at: Vec<usize>,
    /// Compute every sphere of the touching floes, live or not (a test knob: the steps are
    /// the same bit for bit, only slower).
    #[serde(skip)]
    pub(super) every_sphere: bool,
    /// Sphere-steps computed so far (the sum over the steps of [`Self::computed`]'s length).
    #[serde(skip)]
    pub(super) sphere_steps: usize,
    /// The spheres of the active floes, with the woken flags (with sleeping or coasting on).
    #[serde(skip)]
    mask: Option<SleepMask>,
    /// The floes whose spheres take part in this step's contacts (listed, or near the hull),
    /// ascending; the others feel no contact force in it.
    #[serde(skip)]
    touching: Vec<u32>,
    /// Woken floes given their rows without a build, so far.
    #[serde(skip)]
    pub(super) rows_added: usize,
}

impl CompositeContacts {
    /// An empty list with `skin`, for the floes of `bodies` and their `spheres`.
    pub(super) fn new(bodies: &BodySet, spheres: &FloeSpheres, skin: Real) -> Self {
        let nb = bodies.len();
        CompositeContacts {
            list: NeighbourList::new(skin),
            wall_history: vec![[Vector3::zeros(); MAX_WALLS]; spheres.len()],
            near_walls: Vec::new(),
            built_pose: (0..nb).map(|k| (bodies.x[k], bodies.q[k])).collect(),
            live: vec![Vec::new(); nb],
            computed: Vec::new(),
            computed_at: vec![0],
            every_sphere: false,
            sphere_steps: 0,
            mask: None,
            touching: Vec::new(),
            rows_added: 0,
        }
    }

    /// Whether the list must be rebuilt: some sphere of the floes `moved` may have moved half
    /// the skin since the last build (the floe's displacement plus the chord its farthest
    /// sphere swept in turning).
    pub(super) fn stale(&self, b: &BodySet, spheres: &FloeSpheres, moved: &[u32]) -> bool {
        if self.list.built_at.len() != spheres.len() {
            return true;
        }
        let half = 0.5 * self.list.skin;
        moved.iter().any(|&k| {
            let k = k as usize;
            let (x0, q0) = &self.built_pose[k];
            let turn = q0.angle_to(&b.q[k]);
            (b.x[k] - x0).norm() + 2.0 * (0.5 * turn).sin() * spheres.reach[k] > half
        })
    }

    /// The broad phase after the check: the list rebuilt if `stale`, else the rows of the
    /// floes `joined` (ascending, woken since the last build) added; the spheres posed
    /// (those of every moving floe for a build, else those of the floes touching something)
    /// with the pending ones, and the floes touching something in this step found.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn broad_phase(
        &mut self,
        stale: bool,
        joined: &[u32],
        b: &BodySet,
        size: &[Vector3],
        spheres: &mut FloeSpheres,
        walls: &[Wall],
        activity: &mut Activity,
        hull_candidates: Option<&[u32]>,
    ) {
        let pending = spheres.take_pending();
        if !stale {
            if !joined.is_empty() {
                self.add_rows(spheres, walls, joined);
            }
            self.touching = self.touching_floes(spheres, activity, hull_candidates);
            self.select_computed(spheres, hull_candidates);
            spheres.pose_floes(b, &pending);
            spheres.pose_selected(b, &self.touching, &self.computed, &self.computed_at);
            return;
        }
        // With sleeping on, the rows of the awake floes only (a sleeping floe takes no part
        // in a step until it is woken, which marks the list stale).
        let awake = activity.sleep.is_some().then(|| activity.awake_list());
        let moving = awake
            .clone()
            .unwrap_or_else(|| (0..b.len() as u32).collect());
        // Every moving floe's spheres where it is, and every floe's pose kept: for the next
        // check, and for the rows of a floe that wakes before the next build.
        let posed = union(&moving, &pending);
        spheres.pose_floes(b, &posed);
        for (k, pose) in self.built_pose.iter_mut().enumerate() {
            *pose = (b.x[k], b.q[k]);
        }
        self.rebuild(b, size, spheres, walls, awake.as_deref());
        self.touching = self.touching_floes(spheres, activity, hull_candidates);
        self.select_computed(spheres, hull_candidates);
        // The floes touching something are moving ones: posed above.
        debug_assert!(self.touching.iter().all(|k| posed.binary_search(k).is_ok()));
    }

    /// Finds [`Self::computed`]: the spheres of the touching floes that are live or among the
    /// hull's candidates (`hull_candidates`, ascending sphere indices).
    fn select_computed(&mut self, spheres: &FloeSpheres, hull_candidates: Option<&[u32]>) {
        let near_hull = hull_candidates.unwrap_or(&[]);
        let mut hull = near_hull.iter().copied().peekable();
        self.computed.clear();
        self.computed_at.clear();
        self.computed_at.push(0);
        for &k in &self.touching {
            let r = spheres.of(k as usize);
            let (start, end) = (r.start as u32, r.end as u32);
            while hull.next_if(|&c| c < start).is_some() {}
            let from = self.computed.len();
            if self.every_sphere {
                self.computed.extend(start..end);
            } else {
                self.computed.extend_from_slice(&self.live[k as usize]);
            }
            if hull.peek().is_some_and(|&c| c < end) {
                // The floe's live spheres and its spheres near the hull, in order, once.
                let mut own = self.computed.split_off(from);
                while let Some(c) = hull.next_if(|&c| c < end) {
                    own.push(c);
                }
                own.sort_unstable();
                own.dedup();
                self.computed.append(&mut own);
            }
            self.computed_at.push(self.computed.len());
        }
        self.sphere_steps += self.computed.len();
    }

    /// The spheres of touching floe number `t` (in `touching`) that this step computes.
    fn computed_of(&self, t: usize) -> &[u32] {
        &self.computed[self.computed_at[t]..self.computed_at[t + 1]]
    }

    /// The floes whose spheres take part in contacts in this step, ascending: the active
    /// floes listed, and those near the hull.
    fn touching_floes(
        &self,
        spheres: &FloeSpheres,
        activity: &Activity,
        hull_candidates: Option<&[u32]>,
    ) -> Vec<u32> {
        let mut touching: Vec<u32> = activity
            .active_list
            .iter()
            .copied()
            .filter(|&k| self.listed(k as usize))
            .collect();
        if let Some(c) = hull_candidates {
            let mut near = spheres.floes_of(c);
            near.retain(|&k| !self.listed(k as usize));
            touching.extend(near);
            touching.sort_unstable();
        }
        touching
    }

    /// Rebuilds the list: with `awake`, the rows of those floes only.
    fn rebuild(
        &mut self,
        b: &BodySet,
        size: &[Vector3],
        spheres: &FloeSpheres,
        walls: &[Wall],
        awake: Option<&[u32]>,
    ) {
        let sphere_body = &spheres.sphere_body;
        let s = &spheres.set;
        let Some(awake) = awake else {
            self.list
                .rebuild(&s.x, &s.radius, |i, j| sphere_body[i] == sphere_body[j]);
            self.near_walls = walls_within_reach(s, walls, self.list.skin);
            self.refresh_listed(spheres);
            return;
        };
        // Rows for the awake floes near another floe or a wall, from the spheres of the floes
        // they are near.
        let (close, entries) = self.close_floes(b, size, walls, awake);
        let (rows, entries) = (spheres.ranges(&close), spheres.ranges(&entries));
        self.list.rebuild_rows(
            &s.x,
            &s.radius,
            |i, j| sphere_body[i] == sphere_body[j],
            Some(Part {
                rows: &rows,
                entries: &entries,
            }),
        );
        // The walls near the awake spheres (the others' are read after they wake, and a
        // rebuild).
        let reach = self.list.skin;
        if self.near_walls.len() != s.len() {
            self.near_walls = vec![0; s.len()];
        }
        for r in spheres.ranges(awake) {
            self.near_walls[r].fill(0);
        }
        for r in rows {
            for i in r {
                self.near_walls[i] = walls_within(walls, &s.x[i], s.radius[i] + reach);
            }
        }
        self.refresh_listed(spheres);
    }

    /// Whether some sphere of floe `k` has a neighbour or a wall in the list built last.
    fn listed(&self, k: usize) -> bool {
        !self.live[k].is_empty()
    }

    /// Recomputes [`Self::live`] from the neighbour list.
    pub(super) fn refresh_listed(&mut self, spheres: &FloeSpheres) {
        let floes = self.built_pose.len();
        self.live.resize(floes, Vec::new());
        if self.list.offsets.len() != spheres.len() + 1 || self.near_walls.len() != spheres.len() {
            // No list yet: every sphere may touch.
            for (k, live) in self.live.iter_mut().enumerate() {
                *live = spheres.of(k).map(|i| i as u32).collect();
            }
            return;
        }
        for k in 0..floes {
            self.refresh_live(spheres, k);
        }
    }

    /// Recomputes floe `k`'s live spheres: those with a neighbour or a wall in the list.
    fn refresh_live(&mut self, spheres: &FloeSpheres, k: usize) {
        let (offsets, near_walls) = (&self.list.offsets, &self.near_walls);
        let live = &mut self.live[k];
        live.clear();
        live.extend(
            spheres
                .of(k)
                .filter(|&i| offsets[i + 1] > offsets[i] || near_walls[i] != 0)
                .map(|i| i as u32),
        );
    }

    /// Gives the floes `woken` (ascending; asleep or awake at the last build, asleep since,
    /// and woken) the rows that build would have given them, when they have none. Every floe
    /// is where that build saw it (its pose kept then): it is the same build for the new
    /// rows and for the others, which already hold the woken floes' spheres among their
    /// entries, and the list holds as long as no sphere has moved half the skin from it.
    /// The walls near the woken spheres are found afresh as well.
    fn add_rows(&mut self, spheres: &FloeSpheres, walls: &[Wall], woken: &[u32]) {
        let sphere_ranges = spheres.ranges(woken);
        let need: Vec<usize> = (0..woken.len())
            .filter(|&w| {
                let r = &sphere_ranges[w];
                self.list.offsets[r.end] == self.list.offsets[r.start]
            })
            .collect();
        if need.is_empty() {
            return;
        }
        let (skin, built_pose) = (self.list.skin, &self.built_pose);
        let (offset, radius) = (&spheres.sphere_offset, &spheres.set.radius);
        // Where each sphere was at the last build: as `pose_floes` put it there.
        let built_at = |i: usize| {
            let (x, q) = &built_pose[spheres.sphere_body[i] as usize];
            x + q * offset[i]
        };
        let bound = |k: usize| spheres.reach[k] + spheres.of(k).next().map_or(0.0, |i| radius[i]);
        let per_floe: Vec<(Vec<Vec<u32>>, Vec<Vector3>)> = need
            .par_iter()
            .map(|&w| {
                let kw = woken[w] as usize;
                let cw = built_pose[kw].0;
                // The floes whose spheres may be within reach of this one's.
                let near: Vec<usize> = (0..built_pose.len())
                    .filter(|&k| {
                        let reach = bound(kw) + bound(k) + skin;
                        k != kw && (built_pose[k].0 - cw).norm_squared() < reach * reach
                    })
                    .collect();
                let at: Vec<Vector3> = sphere_ranges[w].clone().map(built_at).collect();
                let rows = sphere_ranges[w]
                    .clone()
                    .zip(&at)
                    .map(|(i, xi)| {
                        let mut row = Vec::new();
                        for &k in &near {
                            for j in spheres.of(k) {
                                let cut = radius[i] + radius[j] + skin;
                                if (xi - built_at(j)).norm_squared() < cut * cut {
                                    row.push(j as u32);
                                }
                            }
                        }
                        row
                    })
                    .collect();
                (rows, at)
            })
            .collect();
        let ranges: Vec<_> = need.iter().map(|&w| sphere_ranges[w].clone()).collect();
        let (rows, at): (Vec<_>, Vec<_>) = per_floe.into_iter().unzip();
        let (rows, at) = (rows.concat(), at.concat());
        for (i, x) in ranges.iter().flat_map(|r| r.clone()).zip(&at) {
            self.near_walls[i] = walls_within(walls, x, radius[i] + skin);
        }
        self.list.replace_rows(&ranges, &rows, &at);
        for &w in &need {
            let k = woken[w] as usize;
            self.refresh_live(spheres, k);
        }
        self.rows_added += need.len();
    }

    /// The awake floes `awake` (ascending) that may touch another floe or a wall before the
    /// next build, and those together with every floe (awake or asleep) they may touch, both
    /// ascending: pairs whose footprints are closer than the skin (see [`Footprint::gap`]; a
    /// composite floe's spheres stay inside its footprint), floes closer to a wall than their
    /// reach plus the skin.
    fn close_floes(
        &self,
        b: &BodySet,
        size: &[Vector3],
        walls: &[Wall],
        awake: &[u32],
    ) -> (Vec<u32>, Vec<u32>) {
        let skin = self.list.skin;
        let reach_max = size.iter().map(|s| 0.5 * s.norm()).fold(0.0, Real::max);
        let cell = 2.0 * reach_max + skin;
        // The floes in the region the awake ones can reach.
        let (mut lo, mut hi) = (
            Vector3::repeat(Real::INFINITY),
            Vector3::repeat(-Real::INFINITY),
        );
        for &k in awake {
            lo = lo.inf(&b.x[k as usize]);
            hi = hi.sup(&b.x[k as usize]);
        }
        let (lo, hi) = (lo.xy().add_scalar(-cell), hi.xy().add_scalar(cell));
        let region: Vec<u32> = (0..b.len() as u32)
            .filter(|&k| {
                let p = b.x[k as usize].xy();
                p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y
            })
            .collect();
        let prints: Vec<Footprint> = region
            .iter()
            .map(|&k| Footprint::of(&b.x[k as usize], &b.q[k as usize], &size[k as usize]))
            .collect();
        let grid = FloeGrid::new(
            0..region.len() as u32,
            |r| b.x[region[r as usize] as usize],
            cell,
        );
        let found: Vec<(bool, Vec<u32>)> = awake
            .par_iter()
            .with_min_len(64)
            .map(|&a| {
                let at = region
                    .binary_search(&a)
                    .expect("an awake floe is in its region");
                let mut partners = Vec::new();
                grid.for_each_near(&b.x[a as usize], |r| {
                    if r as usize != at && prints[at].gap(&prints[r as usize]) < skin {
                        partners.push(region[r as usize]);
                    }
                });
                let reach = prints[at].reach + skin;
                let near_wall = walls.iter().any(|w| w.distance(&b.x[a as usize]) < reach);
                (near_wall || !partners.is_empty(), partners)
            })
            .collect();
        let mut close = Vec::new();
        let mut entries = Vec::new();
        for (&a, (is_close, partners)) in awake.iter().zip(found) {
            if is_close {
                close.push(a);
                entries.push(a);
                entries.extend(partners);
            }
        }
        entries.sort_unstable();
        entries.dedup();
        (close, entries)
    }

    /// The force stage: the sphere contacts of the touching floes, one task per floe. The
    /// narrow phase runs once: a first pass over the floe's spheres finds its touching sphere
    /// pairs and walls and counts them per partner floe and per wall (for the m*/N shares:
    /// both counts of a pair are the same seen from either floe, so the pair forces stay
    /// exactly opposite); the second puts them through the contact law, sphere by sphere,
    /// each sphere's pairs in its row's order and then its walls, and resets the histories of
    /// the broken contacts.
    pub(super) fn forces(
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
                    for slot in row {
                        let history = &mut h[slot - h_base];
                        let Some(&(_, d, dist2)) = hit.next_if(|c| c.0 == slot) else {
                            // Reset a broken contact's history (read first: most slots are
                            // never in contact, and writing them would double the traffic).
                            if *history != Vector3::zeros() {
                                *history = Vector3::zeros();
                            }
                            continue;
                        };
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

    /// Adds the hull's loads to their spheres.
    pub(super) fn add_hull_loads(&mut self, loads: &[SphereLoad], spheres: &mut FloeSpheres) {
        for l in loads {
            let i = l.sphere as usize;
            spheres.set.f[i] += l.force;
            spheres.set.t[i] += l.torque;
        }
    }

    /// Floe `k`'s contact force and torque (about its centre) of this step: its computed
    /// spheres' summed, in order (none for a floe touching nothing; the others' forces are
    /// zero, and leaving out a zero leaves the sum the same to the bit).
    pub(super) fn floe_force(
        &self,
        b: &BodySet,
        spheres: &FloeSpheres,
        k: usize,
    ) -> (Vector3, Vector3) {
        let Ok(t) = self.touching.binary_search(&(k as u32)) else {
            return (Vector3::zeros(), Vector3::zeros());
        };
        let s = &spheres.set;
        let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
        for i in self.computed_of(t).iter().map(|&i| i as usize) {
            force += s.f[i];
            torque += s.t[i] + (s.x[i] - b.x[k]).cross(&s.f[i]);
        }
        (force, torque)
    }

    /// Brings the spheres' active mask up to date with `activity` (`changed`: the floes whose
    /// active flag changed).
    pub(super) fn activity_changed(
        &mut self,
        activity: &Activity,
        spheres: &FloeSpheres,
        changed: &[usize],
    ) {
        if !activity.partial() {
            self.mask = None;
            return;
        }
        let Some(mask) = &mut self.mask else {
            self.mask = Some(SleepMask {
                active: spheres
                    .sphere_body
                    .iter()
                    .map(|&b| activity.active[b as usize])
                    .collect(),
                woken: (0..spheres.len()).map(|_| AtomicBool::new(false)).collect(),
                any_woken: AtomicBool::new(false),
            });
            return;
        };
        for &k in changed {
            mask.active[spheres.of(k)].fill(activity.active[k]);
        }
    }

    /// The floes an active one touched in this step while they were not active, in
    /// ascending sphere order (a floe once per sphere touched); the flags are cleared.
    pub(super) fn take_woken(&self, spheres: &FloeSpheres) -> Vec<usize> {
        let mut woken = Vec::new();
        if let Some(mask) = &self.mask
            && mask.any_woken.swap(false, Ordering::Relaxed)
        {
            for (i, flag) in mask.woken.iter().enumerate() {
                if flag.load(Ordering::Relaxed) {
                    flag.store(false, Ordering::Relaxed);
                    woken.push(spheres.sphere_body[i] as usize);
                }
            }
        }
        woken
    }

    /// Restores the state of `saved`, keeping the derived parts, which are refreshed.
    pub(super) fn restore(&mut self, saved: CompositeContacts, spheres: &FloeSpheres) {
        self.list = saved.list;
        self.wall_history = saved.wall_history;
        self.near_walls = saved.near_walls;
        self.built_pose = saved.built_pose;
        self.refresh_listed(spheres);
    }
}
