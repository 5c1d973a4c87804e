//! The external (fluid) forces on the floes, evaluated every [`FloeSim::external_every`]
//! steps (and for floes just woken) and held in between, and the stage that sums each floe's
//! force and torque: contacts, gravity and the external part.

use std::borrow::Cow;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::FloeSim;
use crate::dem::bodies::BodySet;
use crate::dem::energy::ExternalParts;
use crate::math::{Real, Vector3};

/// External forces on the bodies (the fluid), added in the force stage.
pub trait ExternalForces: Sync {
    /// Adds force and torque (about the centre of mass) on body `i` at time `t`.
    fn add(&self, bodies: &BodySet, i: usize, t: Real, force: &mut Vector3, torque: &mut Vector3);

    /// As [`Self::add`], and adds the same force and torque split into buoyancy and the rest
    /// (drag and damping) to `parts`, for the energy audit. The default counts it all as
    /// the rest.
    fn add_parts(
        &self,
        bodies: &BodySet,
        i: usize,
        t: Real,
        force: &mut Vector3,
        torque: &mut Vector3,
        parts: &mut ExternalParts,
    ) {
        let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
        self.add(bodies, i, t, &mut f, &mut m);
        *force += f;
        *torque += m;
        parts.drag_force += f;
        parts.drag_torque += m;
    }

    /// Whether the forcing near sleeping body `i` has changed enough to wake it (a flow that
    /// starts moving around it). The default never wakes.
    fn wakes(&self, _bodies: &BodySet, _i: usize, _t: Real) -> bool {
        false
    }

    /// A bound on the speed the forcing alone can give body `i` near where it is (the
    /// water's speed there), m/s, for the region of influence. The default: none.
    fn drift_speed(&self, _bodies: &BodySet, _i: usize, _t: Real) -> Real {
        0.0
    }
}

/// No external forces (dry DEM).
impl ExternalForces for () {
    fn add(&self, _: &BodySet, _: usize, _: Real, _: &mut Vector3, _: &mut Vector3) {}
}

/// The held external forces.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HeldForces {
    /// Per floe: its external force and torque at the last evaluation.
    pub(super) force: Vec<(Vector3, Vector3)>,
    /// Per floe: woken since the last evaluation, so evaluated at the next step.
    pub(super) stale: Vec<bool>,
    /// Per floe: its external force of `force` split into buoyancy and drag (for the energy
    /// audit).
    pub(super) parts: Vec<ExternalParts>,
}

impl HeldForces {
    /// `nb` floes, each to be evaluated at the first step.
    pub(super) fn new(nb: usize) -> Self {
        HeldForces {
            force: vec![(Vector3::zeros(), Vector3::zeros()); nb],
            stale: vec![true; nb],
            parts: vec![ExternalParts::default(); nb],
        }
    }
}

impl FloeSim {
    /// Each stepped floe's total force and torque: its contacts (from the contact model),
    /// gravity, and the external part, evaluated afresh every [`Self::external_every`] steps
    /// (and for floes just woken) and held in between. At an evaluation the coasting floes get
    /// their force for the next interval: gravity and the fluid, no contact.
    pub(super) fn sum_forces(&mut self, external: &dyn ExternalForces) {
        let (gravity, time) = (self.gravity, self.time);
        let bodies = &self.bodies;
        let evaluate = self.at_coupling_step();
        let (held, stale) = (&self.held.force, &self.held.stale);
        let a = &self.activity;
        let coasting = &a.coasting;
        let contacts = &self.contacts;
        let spheres = &self.spheres;
        // Floe k's contact force and torque with its weight, and its external parts afresh.
        let contacts_and_weight = |k: usize| {
            let (force, torque) = contacts.floe_force(bodies, spheres, k);
            (force + gravity * bodies.mass[k], torque)
        };
        let fresh_external = |k: usize| {
            let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
            let mut parts = ExternalParts::default();
            external.add_parts(bodies, k, time, &mut f, &mut t, &mut parts);
            (f, t, parts)
        };
        let which: Cow<'_, [u32]> = if evaluate && a.coasting_n > 0 {
            Cow::Owned(
                (0..bodies.len() as u32)
                    .filter(|&k| a.active[k as usize] || coasting[k as usize])
                    .collect(),
            )
        } else {
            Cow::Borrowed(&a.active_list)
        };
        // At a step that holds the water's forces, with every floe's held force fresh and
        // none coasting (the common case), only each floe's total is made: a slimmer
        // collection than the one that carries the fresh parts (a few hundred bytes a floe,
        // copied every step).
        if !evaluate
            && which
                .iter()
                .all(|&k| !stale[k as usize] && !coasting[k as usize])
        {
            let totals: Vec<(Vector3, Vector3)> = which
                .par_iter()
                .with_min_len(16)
                .map(|&k| {
                    let k = k as usize;
                    let (force, torque) = contacts_and_weight(k);
                    (force + held[k].0, torque + held[k].1)
                })
                .collect();
            for (&k, (f, t)) in which.iter().zip(totals) {
                self.bodies.f[k as usize] = f;
                self.bodies.t[k as usize] = t;
            }
            return;
        }
        type Sum = (Vector3, Vector3, Option<(Vector3, Vector3, ExternalParts)>);
        let sums: Vec<Sum> = which
            .par_iter()
            .with_min_len(16)
            .map(|&k| {
                let k = k as usize;
                if coasting[k] {
                    let (f, t, parts) = fresh_external(k);
                    return (f + gravity * bodies.mass[k], t, Some((f, t, parts)));
                }
                let (force, torque) = contacts_and_weight(k);
                let fresh = (evaluate || stale[k]).then(|| fresh_external(k));
                let (fe, te) = fresh.map_or(held[k], |(f, t, _)| (f, t));
                (force + fe, torque + te, fresh)
            })
            .collect();
        for (&k, (f, t, fresh)) in which.iter().zip(sums) {
            let k = k as usize;
            self.bodies.f[k] = f;
            self.bodies.t[k] = t;
            if let Some((f, t, parts)) = fresh {
                self.held.force[k] = (f, t);
                self.held.parts[k] = parts;
                self.held.stale[k] = false;
            }
        }
    }
}

/// Read-only views of the floes' state for the frames packice writes (see
/// [`crate::output::vtk`]).
impl FloeSim {
    /// Whether floe `k` is awake (stepped or coasting), not asleep.
    pub fn is_awake(&self, k: usize) -> bool {
        self.activity.awake.get(k).copied().unwrap_or(false)
    }

    /// Whether floe `k` is coasting through the current coupling interval (a coasting floe
    /// is awake, and moved by its held force alone).
    pub fn is_coasting(&self, k: usize) -> bool {
        self.activity.coasting.get(k).copied().unwrap_or(false)
    }

    /// The contact force on floe `k` in the last force stage, N: the sum of its contacts with
    /// other floes, the walls and the hull (its total force less gravity and the held
    /// external force). Zero for a floe the stage did not step (asleep, coasting, or woken
    /// after it).
    pub fn contact_force(&self, k: usize) -> Vector3 {
        if !self.stepped_last(k) {
            return Vector3::zeros();
        }
        self.bodies.f[k] - self.gravity * self.bodies.mass[k] - self.held.force[k].0
    }

    /// Whether the last force stage stepped floe `k`: awake, not coasting, and not woken
    /// after it.
    fn stepped_last(&self, k: usize) -> bool {
        let a = &self.activity;
        a.active.get(k).copied().unwrap_or(false) && !a.coasting[k] && !self.held.stale[k]
    }

    /// The external (fluid) force on floe `k` in the last force stage, N: the force the
    /// stage held or evaluated for it. Zero for a floe the stage did not step, as in
    /// [`Self::contact_force`].
    pub fn fluid_force(&self, k: usize) -> Vector3 {
        if !self.stepped_last(k) {
            return Vector3::zeros();
        }
        self.held.force[k].0
    }
}
