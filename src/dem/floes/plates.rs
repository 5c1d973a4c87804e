//! The rounded-plate model: one core rectangle swept by a sphere of radius h/2 per floe (see
//! [`crate::dem::plate_contact`]); floes meet each other plate to plate and the walls at
//! their corners, with a Verlet list of the floes. The hull still meets the floes' spheres.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::activity::Activity;
use crate::dem::bodies::BodySet;
use crate::dem::contact_law::{ContactGeometry, contact_force, mass_share, pair_mass};
use crate::dem::hull_contact::SphereLoad;
use crate::dem::neighbours::{NO_MIRROR, NeighbourList, Part};
use crate::dem::plate_contact::{
    MAX_PLATE_CONTACTS, Plate, PlateContact, PlateHistory, plate_plate,
};
use crate::dem::slices::disjoint_mut;
use crate::dem::spheres::{ForceStats, SphereInteractions, walls_within};
use crate::dem::walls::{MAX_WALLS, Wall};
use crate::math::{Real, Vector3};

use super::pose::FloeSpheres;

/// Broad phase and histories of the rounded-plate model.
#[derive(Serialize, Deserialize)]
pub struct PlateContacts {
    /// Broad phase and plate-plate history.
    pub(super) list: NeighbourList<PlateHistory>,
    /// Bounding radius of each floe's rounded plate about its centre, m.
    #[serde(skip)]
    reach: Vec<Real>,
    /// Per floe: the tangential history of each corner against each wall.
    pub(super) wall_history: Vec<[[Vector3; 4]; MAX_WALLS]>,
    /// Per floe: the walls within reach until the next build (bit k for wall k).
    pub(super) near_walls: Vec<u8>,
    /// Per floe: a sleeping floe touched by an awake one.
    #[serde(skip)]
    woken: Vec<AtomicBool>,
    /// Whether any `woken` flag is set.
    #[serde(skip)]
    any_woken: AtomicBool,
    /// Per floe: its core and the bounding box of its rounded plate, kept from the step in
    /// which it last moved (a sleeping floe's does not change). Empty until the first force
    /// stage (and after a restore): then computed for every floe.
    #[serde(skip)]
    shapes: Vec<(Plate, Vector3, Vector3)>,
    /// Per floe: its contact force and torque of this step (zero for a floe not stepped).
    #[serde(skip)]
    forces: Vec<(Vector3, Vector3)>,
    /// Per list entry (i, j): where j's row lists i, or [`NO_MIRROR`]. Made at each build and
    /// restore.
    #[serde(skip)]
    mirror: Vec<u32>,
    /// Per list entry whose pair its row's floe evaluates for both (see [`PlateContacts::
    /// forces`]): what the pair did to the other floe in this step.
    #[serde(skip)]
    reactions: Vec<Reaction>,
}

/// What a floe pair's contact did to the floe that did not evaluate it, in one step.
#[derive(Clone, Copy, Default)]
struct Reaction {
    /// Force, N, and torque about the floe's centre, N m.
    force: Vector3,
    torque: Vector3,
    /// Whether the pair touched.
    touching: bool,
}

/// Floe `k`'s core plate and the bounding box of its rounded plate.
fn plate_shape(b: &BodySet, size: &[Vector3], k: usize) -> (Plate, Vector3, Vector3) {
    let q = b.q[k];
    let p = Plate::new(
        b.x[k],
        [q * Vector3::x(), q * Vector3::y(), q * Vector3::z()],
        size[k],
    );
    let r = Vector3::repeat(0.5 * size[k].z);
    let (mut lo, mut hi) = (p.c, p.c);
    for c in p.corners() {
        lo = lo.inf(&c);
        hi = hi.sup(&c);
    }
    (p, lo - r, hi + r)
}

impl PlateContacts {
    /// An empty list with `skin` for floes of sizes `size`.
    pub(super) fn new(size: &[Vector3], skin: Real) -> Self {
        let nb = size.len();
        PlateContacts {
            list: NeighbourList::new(skin),
            reach: size
                .iter()
                .map(|s| 0.5 * (s.x - s.z).max(0.0).hypot((s.y - s.z).max(0.0)) + 0.5 * s.z)
                .collect(),
            wall_history: vec![[[Vector3::zeros(); 4]; MAX_WALLS]; nb],
            near_walls: Vec::new(),
            woken: (0..nb).map(|_| AtomicBool::new(false)).collect(),
            any_woken: AtomicBool::new(false),
            shapes: Vec::new(),
            forces: Vec::new(),
            mirror: Vec::new(),
            reactions: Vec::new(),
        }
    }

    /// Whether the list must be rebuilt: some floe of `moved` (or any, when every floe
    /// moves) moved half the skin since the last build.
    pub(super) fn stale(&self, b: &BodySet, activity: &Activity, moved: &[u32]) -> bool {
        if activity.mask().is_some() {
            let moved: Vec<_> = moved.iter().map(|&k| k as usize..k as usize + 1).collect();
            self.list.needs_rebuild_of(&b.x, &moved)
        } else {
            self.list.needs_rebuild(&b.x)
        }
    }

    /// Rebuilds the list: with sleeping on, the rows of the awake floes only.
    pub(super) fn rebuild(&mut self, b: &BodySet, walls: &[Wall], activity: &Activity) {
        let awake = activity.sleep.is_some().then(|| activity.awake_list());
        let rows: Option<Vec<_>> = awake
            .as_ref()
            .map(|a| a.iter().map(|&k| k as usize..k as usize + 1).collect());
        let all = std::iter::once(0..b.len()).collect::<Vec<_>>();
        self.list.rebuild_rows(
            &b.x,
            &self.reach,
            |_, _| false,
            rows.as_deref().map(|rows| Part {
                rows,
                entries: &all,
            }),
        );
        self.mirror = self.list.mirrors();
        let skin = self.list.skin;
        self.near_walls =
            b.x.iter()
                .zip(&self.reach)
                .map(|(x, r)| walls_within(walls, x, r + skin))
                .collect();
    }

    /// The force stage: contact forces and torques (about the centre) of the rounded plates
    /// on each active floe: plate pairs and plate corners against the walls.
    ///
    /// Each pair is evaluated once: by the lower-numbered floe where both are active and list
    /// each other, else by the active one (a sleeping or coasting floe feels nothing, as it
    /// is not stepped). The evaluating floe keeps the pair's tangential history and leaves
    /// the other its force and torque, the same force reversed. Each floe sums first the
    /// pairs it evaluates and its walls, then the pairs it is left, each over its own
    /// neighbour row in order, so the result does not depend on the thread count.
    pub(super) fn forces(
        &mut self,
        b: &BodySet,
        size: &[Vector3],
        inter: &SphereInteractions,
        activity: &mut Activity,
        dt: Real,
    ) -> ForceStats {
        let awake = activity.mask();
        let active = &activity.active_list;
        // Each moving floe's core and the bounding box of its rounded plate, once per step.
        let shape = |k: usize| plate_shape(b, size, k);
        if self.shapes.len() != b.len() {
            self.shapes = (0..b.len()).into_par_iter().map(shape).collect();
        } else {
            let moved: Vec<_> = active
                .par_iter()
                .with_min_len(64)
                .map(|&k| shape(k as usize))
                .collect();
            for (&k, shape) in active.iter().zip(moved) {
                self.shapes[k as usize] = shape;
            }
        }
        let plates = &self.shapes;
        let plate = |k: usize| plates[k].0;
        let boxes_meet = |i: usize, j: usize| {
            let (a, b) = (&plates[i], &plates[j]);
            (0..3).all(|d| a.1[d] <= b.2[d] && b.1[d] <= a.2[d])
        };
        if self.mirror.len() != self.list.index.len() {
            self.mirror = self.list.mirrors();
        }
        debug_assert!(
            self.mirror.iter().enumerate().all(|(e, &m)| m == NO_MIRROR
                || self.list.index[m as usize] as usize
                    == self.list.offsets.partition_point(|&o| o <= e) - 1),
            "each mirror entry lists its entry's floe"
        );
        self.reactions
            .resize(self.list.index.len(), Reaction::default());
        let (offsets, index) = (&self.list.offsets, &self.list.index);
        let mirror = &self.mirror;
        let (woken, any_woken) = (&self.woken, &self.any_woken);
        let near_walls = &self.near_walls;
        let is_active = |j: usize| awake.is_none_or(|a| a[j]);
        // Whether floe i evaluates the pair of its entry e, with floe j.
        let evaluates =
            |i: usize, e: usize, j: usize| i < j || mirror[e] == NO_MIRROR || !is_active(j);
        // The active floes' history and reaction rows.
        let active_rows = || {
            active
                .iter()
                .map(|&k| offsets[k as usize]..offsets[k as usize + 1])
        };
        let rows = disjoint_mut(&mut self.list.history, active_rows());
        let reaction_rows = disjoint_mut(&mut self.reactions, active_rows());
        let wall_rows = disjoint_mut(
            &mut self.wall_history,
            active.iter().map(|&k| k as usize..k as usize + 1),
        );
        let per_floe: Vec<((Vector3, Vector3), ForceStats, bool)> = active
            .iter()
            .zip(rows)
            .zip(reaction_rows)
            .zip(wall_rows)
            .collect::<Vec<_>>()
            .into_par_iter()
            .with_min_len(8)
            .map(|(((&i, row), reactions), wall_hist)| {
                let (i, wall_hist) = (i as usize, &mut wall_hist[0]);
                let mut stats = ForceStats::default();
                let mut touching = false;
                let pi = plate(i);
                let r = 0.5 * size[i].z;
                let (xi, vi, wi, mi) = (b.x[i], b.v[i], b.w[i], b.mass[i]);
                let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
                let mut contacts = [PlateContact::default(); MAX_PLATE_CONTACTS];
                let entries = offsets[i]..offsets[i + 1];
                for ((slot, reaction), e) in row.iter_mut().zip(reactions).zip(entries) {
                    let j = index[e] as usize;
                    if !evaluates(i, e, j) {
                        // Floe j evaluates it and keeps its history.
                        if !slot.is_empty() {
                            *slot = PlateHistory::default();
                        }
                        continue;
                    }
                    // Whether floe j reads this pair's reaction back in this step.
                    let tells = is_active(j) && mirror[e] != NO_MIRROR;
                    let n = if boxes_meet(i, j) {
                        plate_plate(&pi, &plate(j), r.max(0.5 * size[j].z), &mut contacts)
                    } else {
                        0
                    };
                    if n == 0 {
                        if !slot.is_empty() {
                            *slot = PlateHistory::default();
                        }
                        if tells {
                            *reaction = Reaction::default();
                        }
                        continue;
                    }
                    touching = true;
                    if !is_active(j) {
                        woken[j].store(true, Ordering::Relaxed);
                        any_woken.store(true, Ordering::Relaxed);
                    }
                    let (mut force_j, mut torque_j) = (Vector3::zeros(), Vector3::zeros());
                    let mj = b.mass[j];
                    let mut kept = [(0u8, Vector3::zeros()); MAX_PLATE_CONTACTS];
                    for (k, c) in contacts[..n].iter().enumerate() {
                        let arm_i = c.point - xi;
                        let arm_j = c.point - b.x[j];
                        let v_rel = (vi + wi.cross(&arm_i)) - (b.v[j] + b.w[j].cross(&arm_j));
                        // The n contacts of one pair act in parallel: m*/n each.
                        let g = ContactGeometry {
                            normal: c.normal,
                            overlap: c.overlap,
                            r_star: c.r_star,
                            m_star: mass_share(pair_mass(mi, mj), n),
                        };
                        let mut h = slot.get(c.id);
                        let cf = contact_force(&inter.sphere_sphere, &g, v_rel, &mut h, dt);
                        kept[k] = (c.id, h);
                        force += cf.force;
                        torque += arm_i.cross(&cf.force);
                        force_j -= cf.force;
                        torque_j -= arm_j.cross(&cf.force);
                        stats.energy.add(&cf.energy, 1.0);
                        stats.max_overlap_m = stats.max_overlap_m.max(c.overlap);
                        stats.sphere_contacts += 1;
                    }
                    slot.set(&kept[..n]);
                    if tells {
                        *reaction = Reaction {
                            force: force_j,
                            torque: torque_j,
                            touching: true,
                        };
                    }
                }
                let corners = pi.corners();
                let mut mask = near_walls[i];
                while mask != 0 {
                    let k_wall = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let wall = &inter.walls[k_wall];
                    let touching = corners.iter().filter(|c| wall.distance(c) < r).count();
                    for (c, corner) in corners.iter().enumerate() {
                        let h = &mut wall_hist[k_wall][c];
                        let dist = wall.distance(corner);
                        if dist >= r {
                            *h = Vector3::zeros();
                            continue;
                        }
                        let point = corner - wall.normal * dist;
                        let arm = point - xi;
                        let v_rel = vi + wi.cross(&arm);
                        let g = ContactGeometry {
                            normal: wall.normal,
                            overlap: r - dist,
                            r_star: r,
                            m_star: mass_share(mi, touching),
                        };
                        let cf = contact_force(&inter.sphere_wall, &g, v_rel, h, dt);
                        force += cf.force;
                        torque += arm.cross(&cf.force);
                        stats.energy.add(&cf.energy, 1.0);
                        stats.max_overlap_m = stats.max_overlap_m.max(r - dist);
                        stats.wall_contacts += 1;
                    }
                }
                touching |= stats.wall_contacts > 0;
                ((force, torque), stats, touching)
            })
            .collect();
        // The pairs each floe was left by the floe that evaluated them.
        let reactions = &self.reactions;
        let per_floe: Vec<((Vector3, Vector3), ForceStats, bool)> = per_floe
            .into_par_iter()
            .zip(active.par_iter())
            .with_min_len(8)
            .map(|(((mut force, mut torque), stats, mut touching), &j)| {
                let j = j as usize;
                for e in offsets[j]..offsets[j + 1] {
                    if evaluates(j, e, index[e] as usize) {
                        continue;
                    }
                    let r = &reactions[mirror[e] as usize];
                    if r.touching {
                        force += r.force;
                        torque += r.torque;
                        touching = true;
                    }
                }
                ((force, torque), stats, touching)
            })
            .collect();
        let mut stats = ForceStats::default();
        self.forces.clear();
        self.forces
            .resize(b.len(), (Vector3::zeros(), Vector3::zeros()));
        for (&k, (f, s, touching)) in activity.active_list.iter().zip(per_floe) {
            let k = k as usize;
            activity.in_contact[k] = touching;
            self.forces[k] = f;
            stats = ForceStats::merged(stats, s);
        }
        stats
    }

    /// Adds the hull's loads on the floes' spheres to their plates.
    pub(super) fn add_hull_loads(
        &mut self,
        loads: &[SphereLoad],
        b: &BodySet,
        spheres: &FloeSpheres,
    ) {
        for l in loads {
            let i = l.sphere as usize;
            let k = spheres.sphere_body[i] as usize;
            let arm = spheres.set.x[i] - b.x[k];
            let pf = &mut self.forces[k];
            pf.0 += l.force;
            pf.1 += l.torque + arm.cross(&l.force);
        }
    }

    /// Floe `k`'s contact force and torque of this step.
    pub(super) fn floe_force(&self, k: usize) -> (Vector3, Vector3) {
        self.forces[k]
    }

    /// Floe `k` moved outside a step (a catch-up): its shape where it now is.
    pub(super) fn floe_moved(&mut self, b: &BodySet, size: &[Vector3], k: usize) {
        if self.shapes.len() == b.len() {
            self.shapes[k] = plate_shape(b, size, k);
        }
    }

    /// The floes an active one touched in this step while they were not active, ascending;
    /// the flags are cleared.
    pub(super) fn take_woken(&self) -> Vec<usize> {
        let mut woken = Vec::new();
        if self.any_woken.swap(false, Ordering::Relaxed) {
            for (k, flag) in self.woken.iter().enumerate() {
                if flag.load(Ordering::Relaxed) {
                    flag.store(false, Ordering::Relaxed);
                    woken.push(k);
                }
            }
        }
        woken
    }

    /// Restores the state of `saved`; the shapes are recomputed from the poses at the next
    /// step, as they were made.
    pub(super) fn restore(&mut self, saved: PlateContacts) {
        self.list = saved.list;
        self.mirror = self.list.mirrors();
        self.wall_history = saved.wall_history;
        self.near_walls = saved.near_walls;
        self.shapes = Vec::new();
    }

    /// The floes `changed` changed their activity: those no longer active forget their pairs'
    /// histories. A pair whose lower-numbered floe stops being active is evaluated by the
    /// other floe from then on, from its own (empty) history; when the floe is active again it
    /// evaluates the pair afresh, not from the history it left.
    pub(super) fn activity_changed(&mut self, activity: &Activity, changed: &[usize]) {
        let offsets = &self.list.offsets;
        for &k in changed {
            if !activity.active[k] && k + 1 < offsets.len() {
                self.list.history[offsets[k]..offsets[k + 1]].fill(PlateHistory::default());
            }
        }
    }
}
