//! The paper's composite particle (its Fig. 2): floes meet each other and the walls through
//! their spheres, with no contacts inside a clump; the N sphere contacts of a floe pair (or of
//! a floe and a wall) each damp with m*/N.
//!
//! The broad phase is a Verlet list of the spheres, rebuilt when a sphere may have moved half
//! the skin; with sleeping on, rows are built for the awake floes near another floe or a wall
//! only (a composite broad phase: floe footprints first, then their spheres).
//!
//! This file holds the store, the broad phase's steps and what the rest of the engine reads;
//! `list.rs` the neighbour list's upkeep, `forces.rs` the force stage.

mod forces;
mod list;

use std::sync::atomic::{AtomicBool, Ordering};

use serde::{Deserialize, Serialize};

use super::activity::Activity;
use super::pose::{FloeSpheres, union};
use crate::dem::bodies::BodySet;
use crate::dem::hull_contact::SphereLoad;
use crate::dem::neighbours::NeighbourList;
use crate::dem::spheres::SleepMask;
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
    /// Compute every sphere of the touching floes, live or not, and build the rows of every
    /// sphere of the floes near another (a test knob: the steps are the same bit for bit,
    /// only slower).
    #[serde(skip)]
    pub(super) every_sphere: bool,
    /// Sphere rows built so far, over the partial builds (those of the awake floes).
    #[serde(skip)]
    pub(super) rows_built: usize,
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
            rows_built: 0,
            sphere_steps: 0,
            mask: None,
            touching: Vec::new(),
            rows_added: 0,
        }
    }

    /// Whether the list must be rebuilt: some sphere of the floes `moved` may have moved half
    /// the skin since the last build (the floe's displacement plus the chord its farthest
    /// sphere swept in turning: 2 sin(angle / 2) times its reach, where sin(angle / 2) is the
    /// length of the vector part of the turn's unit quaternion, so no trigonometry).
    pub(super) fn stale(&self, b: &BodySet, spheres: &FloeSpheres, moved: &[u32]) -> bool {
        if self.list.built_at.len() != spheres.len() {
            return true;
        }
        let half = 0.5 * self.list.skin;
        moved.iter().any(|&k| {
            let k = k as usize;
            let (x0, q0) = &self.built_pose[k];
            let half_turn_sin = (q0.inverse() * b.q[k]).imag().norm();
            (b.x[k] - x0).norm() + 2.0 * half_turn_sin * spheres.reach[k] > half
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
