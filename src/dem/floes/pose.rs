//! The sphere store: the spheres of every floe (the composite particle's, which the hull meets
//! under both floe models), their layout in the floes, and their posing from the floes'
//! poses. The spheres are posed once per step, in the broad phase (the contact model's
//! `broad_phase`): those that a contact of the step reads (every moving floe's for a
//! neighbour build, else those of the touching floes with a neighbour or a wall in the list
//! and those near the hull; the hull's candidates for rounded plates), and
//! those of the floes whose state changed outside a step (fallen asleep, or brought back from
//! coasting), which are marked pending until then: their bodies do not move before it.

use std::ops::Range;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::dem::bodies::BodySet;
use crate::dem::slices::disjoint_mut;
use crate::dem::spheres::SphereSet;
use crate::math::{Real, Vector3};

/// The spheres of the floes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FloeSpheres {
    /// World state of the spheres (mass: the owning body's, for the effective mass). Only
    /// the spheres that a contact may read in a step are posed in it; the others are where
    /// their floe was when they were last posed, and their force and torque are those of the
    /// last step that computed them (a floe's force sums only the spheres computed in the
    /// step).
    pub set: SphereSet,
    /// First sphere of each body (one more entry than bodies).
    #[serde(skip)]
    pub body_spheres: Vec<usize>,
    /// Owning body of each sphere.
    #[serde(skip)]
    pub sphere_body: Vec<u32>,
    /// Body-frame centre of each sphere.
    #[serde(skip)]
    pub sphere_offset: Vec<Vector3>,
    /// Per floe: the largest distance of a sphere centre from the floe's centre, m.
    #[serde(skip)]
    pub(super) reach: Vec<Real>,
    /// Floes whose spheres are to be posed at the next pose stage (their floe fell asleep or
    /// was brought back from coasting since), ascending once taken.
    pub(super) pending: Vec<u32>,
}

impl FloeSpheres {
    /// The spheres of floes with body-frame centres `offsets` and sizes `size` (radius h/2),
    /// not yet posed.
    pub(super) fn new(offsets: &[Vec<Vector3>], size: &[Vector3]) -> Self {
        let mut body_spheres = vec![0];
        let mut sphere_body = Vec::new();
        let mut sphere_offset = Vec::new();
        let mut set = SphereSet::default();
        for (b, offs) in offsets.iter().enumerate() {
            let r = 0.5 * size[b].z;
            for o in offs {
                sphere_body.push(b as u32);
                sphere_offset.push(*o);
                set.push(Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), r, 1.0);
            }
            body_spheres.push(sphere_offset.len());
        }
        let reach = (0..offsets.len())
            .map(|k| {
                sphere_offset[body_spheres[k]..body_spheres[k + 1]]
                    .iter()
                    .map(|o| o.norm())
                    .fold(0.0, Real::max)
            })
            .collect();
        FloeSpheres {
            set,
            body_spheres,
            sphere_body,
            sphere_offset,
            reach,
            pending: Vec::new(),
        }
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.set.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.set.is_empty()
    }

    /// The spheres of floe `k`.
    pub fn of(&self, k: usize) -> Range<usize> {
        self.body_spheres[k]..self.body_spheres[k + 1]
    }

    /// The sphere ranges of the floes in `list`.
    pub(super) fn ranges(&self, list: &[u32]) -> Vec<Range<usize>> {
        list.iter().map(|&k| self.of(k as usize)).collect()
    }

    /// The floes owning the spheres `spheres` (ascending), ascending.
    pub(super) fn floes_of(&self, spheres: &[u32]) -> Vec<u32> {
        let mut floes: Vec<u32> = spheres
            .iter()
            .map(|&i| self.sphere_body[i as usize])
            .collect();
        floes.dedup();
        floes
    }

    /// Marks floe `k`'s spheres to be posed at the next pose stage.
    pub(super) fn mark_pending(&mut self, k: usize) {
        self.pending.push(k as u32);
    }

    /// The pending floes, ascending, and none left pending.
    pub(super) fn take_pending(&mut self) -> Vec<u32> {
        let mut pending = std::mem::take(&mut self.pending);
        pending.sort_unstable();
        pending.dedup();
        pending
    }

    /// Puts the spheres of the floes `floes` (ascending) where their floes are.
    pub(super) fn pose_floes(&mut self, b: &BodySet, floes: &[u32]) {
        self.pose_in_floes(b, floes, |_, r| r);
    }

    /// Puts the spheres `selected` of the floes `floes` (ascending) where their floes are:
    /// floe `floes[t]`'s are `selected[at[t]..at[t + 1]]`, ascending.
    pub(super) fn pose_selected(
        &mut self,
        b: &BodySet,
        floes: &[u32],
        selected: &[u32],
        at: &[usize],
    ) {
        self.pose_in_floes(b, floes, |t, _| {
            selected[at[t]..at[t + 1]].iter().map(|&i| i as usize)
        });
    }

    /// Puts spheres of the floes `floes` (ascending) where their floes are, in parallel over
    /// the floes: those `which(t, spheres of floe t)` gives for `floes[t]`.
    fn pose_in_floes<I>(
        &mut self,
        b: &BodySet,
        floes: &[u32],
        which: impl Fn(usize, Range<usize>) -> I + Sync,
    ) where
        I: Iterator<Item = usize>,
    {
        let sphere_offset = &self.sphere_offset;
        let ranges = self.ranges(floes);
        let s = &mut self.set;
        // Each floe's spheres, as disjoint slices.
        let parts: Vec<_> = floes
            .iter()
            .enumerate()
            .zip(&ranges)
            .zip(disjoint_mut(&mut s.x, ranges.iter().cloned()))
            .zip(disjoint_mut(&mut s.v, ranges.iter().cloned()))
            .zip(disjoint_mut(&mut s.w, ranges.iter().cloned()))
            .zip(disjoint_mut(&mut s.mass, ranges.iter().cloned()))
            .map(|(((((t, r), xk), vk), wk), mk)| (t, r.clone(), xk, vk, wk, mk))
            .collect();
        parts
            .into_par_iter()
            .with_min_len(16)
            .for_each(|((t, &k), r, xk, vk, wk, mk)| {
                let (k, i0) = (k as usize, r.start);
                for i in which(t, r) {
                    let l = i - i0;
                    (xk[l], vk[l], wk[l], mk[l]) = sphere_pose(b, k, &sphere_offset[i]);
                }
            });
    }

    /// Puts the spheres `which` where their floes are.
    pub(super) fn pose_spheres(&mut self, b: &BodySet, which: &[u32]) {
        let s = &mut self.set;
        for &i in which {
            let i = i as usize;
            let k = self.sphere_body[i] as usize;
            (s.x[i], s.v[i], s.w[i], s.mass[i]) = sphere_pose(b, k, &self.sphere_offset[i]);
        }
    }

    /// Restores the state of `saved`, keeping this store's layout.
    pub(super) fn restore(&mut self, saved: FloeSpheres) {
        let radius = std::mem::take(&mut self.set.radius);
        self.set = saved.set;
        self.set.radius = radius;
        self.pending = saved.pending;
    }
}

/// The world state of a sphere of floe `k` at body-frame `offset`: its centre, velocity,
/// angular velocity (the floe's) and mass (the floe's, for the effective mass).
#[inline(always)]
fn sphere_pose(b: &BodySet, k: usize, offset: &Vector3) -> (Vector3, Vector3, Vector3, Real) {
    let arm = b.q[k] * offset;
    (b.x[k] + arm, b.v[k] + b.w[k].cross(&arm), b.w[k], b.mass[k])
}

/// Sorted union of two ascending lists.
pub(super) fn union(a: &[u32], b: &[u32]) -> Vec<u32> {
    if b.is_empty() {
        return a.to_vec();
    }
    let mut u = Vec::with_capacity(a.len() + b.len());
    u.extend_from_slice(a);
    u.extend_from_slice(b);
    u.sort_unstable();
    u.dedup();
    u
}
