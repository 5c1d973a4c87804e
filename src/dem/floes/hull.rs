//! The hull against the floes: its broad phase (the spheres that may touch it in a step,
//! found in the broad-phase stage) and its contacts (in the force stage), through the floes'
//! spheres under both floe models.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::FloeSim;
use crate::dem::contact_law::ContactEnergy;
use crate::dem::hull_contact::add_mesh_forces;
use crate::math::{Real, Vector3};

/// The hull contact store.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HullContacts {
    /// Per sphere: its tangential history against the hull.
    pub(super) history: Vec<Vector3>,
    /// Spheres that touched the hull in the last step.
    pub(super) touched: Vec<u32>,
    /// Spheres near the hull at the last search, ascending (see
    /// [`FloeSim::hull_broad_phase`]); `None` before the first.
    pub(super) near: Option<Vec<u32>>,
    /// The spheres that may touch the hull in this step, ascending (`None`: no hull).
    #[serde(skip)]
    pub(super) candidates: Option<Vec<u32>>,
}

impl HullContacts {
    /// No contact yet, for `spheres` spheres.
    pub(super) fn new(spheres: usize) -> Self {
        HullContacts {
            history: vec![Vector3::zeros(); spheres],
            touched: Vec::new(),
            near: None,
            candidates: None,
        }
    }
}

impl FloeSim {
    /// The floes touching the hull in the last step, ascending.
    pub(super) fn floes_on_hull(&self) -> Vec<u32> {
        self.spheres.floes_of(&self.hull_contacts.touched)
    }

    /// The hull's broad phase: the spheres that may touch the hull in this step, ascending:
    /// those of the active floes near it, and those that touched it in the last step (so that
    /// a floe pushed deep in is still seen). The spheres near the hull are found when the
    /// external forces are evaluated: first the floes whose centre is within their bounding
    /// radius of the hull's surface plus the distance they and the hull can close before the
    /// next search (taken as twice the fastest hull point's and the fastest floe's speeds over
    /// that interval), then those floes' spheres within their radius plus that distance.
    /// Frozen floes among them are counted in [`Activity::frozen_near_hull`]: the region of
    /// influence promises there are none (its margin exceeds that distance).
    ///
    /// [`Activity::frozen_near_hull`]: super::activity::Activity::frozen_near_hull
    pub(super) fn hull_broad_phase(&mut self) {
        let Some(hull) = self.hull.as_ref() else {
            self.hull_contacts.candidates = None;
            return;
        };
        let b = &self.bodies;
        let every = self.external_every.max(1);
        let active = &self.activity.active;
        if self.at_coupling_step() || self.hull_contacts.near.is_none() {
            let fastest = self
                .activity
                .active_list
                .iter()
                .map(|&k| k as usize)
                .map(|k| b.v[k].norm() + b.w[k].norm() * 0.5 * self.size[k].norm())
                .fold(0.0, Real::max);
            let slack = 2.0 * (hull.max_point_speed() + fastest) * every as Real * self.dt;
            let (size, body_spheres) = (&self.size, &self.spheres.body_spheres);
            let (offset, radius) = (&self.spheres.sphere_offset, &self.spheres.set.radius);
            self.hull_contacts.near = Some(
                (0..b.len())
                    .into_par_iter()
                    .with_min_len(256)
                    .filter(|&k| hull.within(&b.x[k], 0.5 * size[k].norm() + slack))
                    .flat_map_iter(|k| {
                        (body_spheres[k]..body_spheres[k + 1])
                            .filter(move |&i| {
                                let p = b.x[k] + b.q[k] * offset[i];
                                hull.within(&p, radius[i] + slack)
                            })
                            .map(|i| i as u32)
                    })
                    .collect(),
            );
            if self.activity.region_margin_m.is_some() {
                let near = self.hull_contacts.near.as_deref().unwrap_or(&[]);
                let frozen = &self.activity.frozen;
                let mut floes = self.spheres.floes_of(near);
                floes.retain(|&k| frozen[k as usize]);
                self.activity.frozen_near_hull += floes.len();
            }
        }
        let sphere_body = &self.spheres.sphere_body;
        let h = &self.hull_contacts;
        let mut near: Vec<u32> = h
            .near
            .iter()
            .flatten()
            .copied()
            .filter(|&i| active[sphere_body[i as usize] as usize])
            .collect();
        if !h.touched.is_empty() {
            near.extend_from_slice(&h.touched);
            near.sort_unstable();
            near.dedup();
        }
        self.hull_contacts.candidates = Some(near);
    }

    /// The hull's contacts with the candidate spheres (posed in the broad phase): their loads
    /// go to the floes through the contact model, the hull's share to [`Self::hull_forces`];
    /// returns the contacts' energy split and the power the ship puts in, W.
    pub(super) fn hull_stage(&mut self, dt: Real) -> Option<(ContactEnergy, Real)> {
        let candidates = self.hull_contacts.candidates.take()?;
        let hull = self.hull.as_ref().expect("a hull");
        let h = &mut self.hull_contacts;
        let (forces, loads) = add_mesh_forces(
            &self.spheres.set,
            &mut h.history,
            hull,
            dt,
            &candidates,
            &h.touched,
            Some((&self.spheres.sphere_body, &self.spheres.body_spheres)),
        );
        let out = (forces.energy, forces.ship_power_w);
        self.hull_forces = forces;
        h.touched = loads.iter().map(|l| l.sphere).collect();
        h.candidates = Some(candidates);
        self.contacts
            .add_hull_loads(&loads, &self.bodies, &mut self.spheres);
        Some(out)
    }
}
