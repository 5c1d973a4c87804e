//! The floe contact models behind one enum, dispatched once per stage: each model owns its
//! broad phase, its histories and its force stage (floe-floe and floe-wall), and takes the
//! hull's loads on the floes' spheres. A third floe shape is one more module and one more
//! variant here.

use serde::{Deserialize, Serialize};

use super::activity::Activity;
use super::composite::CompositeContacts;
use super::plates::PlateContacts;
use super::pose::FloeSpheres;
use crate::dem::bodies::BodySet;
use crate::dem::hull_contact::SphereLoad;
use crate::dem::spheres::{ForceStats, SphereInteractions};
use crate::dem::walls::Wall;
use crate::math::{Real, Vector3};

/// How floes touch each other and the walls (the hull always meets the composite spheres).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FloeModel {
    /// The paper's composite particle: sphere-sphere contacts (`floes/composite/`).
    #[default]
    Composite,
    /// One core rectangle swept by a sphere of radius h/2 per floe (`floes/plates.rs`, with
    /// [`crate::dem::plate_contact`]).
    RoundedPlate,
}

/// The store of the floe contact model in use.
#[derive(Serialize, Deserialize)]
pub enum FloeContacts {
    /// Composite floes.
    Composite(CompositeContacts),
    /// Rounded plates.
    RoundedPlate(PlateContacts),
}

impl FloeContacts {
    /// The store of `model` for the floes of `bodies`, with a neighbour-list skin `skin`.
    pub(super) fn new(
        model: FloeModel,
        bodies: &BodySet,
        size: &[Vector3],
        spheres: &FloeSpheres,
        skin: Real,
    ) -> Self {
        match model {
            FloeModel::Composite => {
                FloeContacts::Composite(CompositeContacts::new(bodies, spheres, skin))
            }
            FloeModel::RoundedPlate => FloeContacts::RoundedPlate(PlateContacts::new(size, skin)),
        }
    }

    /// The model.
    pub(super) fn model(&self) -> FloeModel {
        match self {
            FloeContacts::Composite(_) => FloeModel::Composite,
            FloeContacts::RoundedPlate(_) => FloeModel::RoundedPlate,
        }
    }

    /// Neighbour-list builds so far.
    pub(super) fn builds(&self) -> usize {
        match self {
            FloeContacts::Composite(c) => c.list.builds,
            FloeContacts::RoundedPlate(p) => p.list.builds,
        }
    }

    /// Woken floes given their rows without a build, so far (composite floes only).
    pub(super) fn rows_added(&self) -> usize {
        match self {
            FloeContacts::Composite(c) => c.rows_added,
            FloeContacts::RoundedPlate(_) => 0,
        }
    }

    /// Composite sphere-steps computed so far (see [`CompositeContacts`]; 0 for plates).
    pub(super) fn sphere_steps(&self) -> usize {
        match self {
            FloeContacts::Composite(c) => c.sphere_steps,
            FloeContacts::RoundedPlate(_) => 0,
        }
    }

    /// Composite sphere rows built so far by the partial builds (see [`CompositeContacts`]; 0
    /// for plates).
    pub(super) fn sphere_rows_built(&self) -> usize {
        match self {
            FloeContacts::Composite(c) => c.rows_built,
            FloeContacts::RoundedPlate(_) => 0,
        }
    }

    /// Whether the composite force stage computes every sphere of the touching floes, and
    /// its builds every sphere's row of the floes near another (a test knob; no effect on
    /// plates).
    pub(super) fn set_every_sphere(&mut self, on: bool) {
        if let FloeContacts::Composite(c) = self {
            c.every_sphere = on;
        }
    }

    /// The broad phase: the neighbour-list check and, if it is stale (or `rebuild`), a
    /// rebuild, else the rows of the floes `joined` (ascending: woken since the last build);
    /// the spheres the step's contacts read posed, with the pending ones; `hull`: the spheres
    /// that may touch the hull in this step.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn broad_phase(
        &mut self,
        rebuild: bool,
        joined: &[u32],
        b: &BodySet,
        size: &[Vector3],
        spheres: &mut FloeSpheres,
        walls: &[Wall],
        activity: &mut Activity,
        hull: Option<&[u32]>,
    ) {
        match self {
            FloeContacts::Composite(c) => {
                let stale = rebuild || c.stale(b, spheres, &activity.moved());
                c.broad_phase(stale, joined, b, size, spheres, walls, activity, hull);
            }
            FloeContacts::RoundedPlate(p) => {
                // The plates' list is rebuilt when a floe wakes.
                let woke = !joined.is_empty();
                if rebuild || woke || p.stale(b, activity, &activity.moved()) {
                    p.rebuild(b, walls, activity);
                }
                // Plates meet only the hull through their spheres.
                spheres.take_pending();
                if let Some(hull) = hull {
                    spheres.pose_spheres(b, hull);
                }
            }
        }
    }

    /// The force stage of the floes among themselves and with the walls.
    pub(super) fn forces(
        &mut self,
        b: &BodySet,
        size: &[Vector3],
        spheres: &mut FloeSpheres,
        inter: &SphereInteractions,
        activity: &mut Activity,
        dt: Real,
    ) -> ForceStats {
        match self {
            FloeContacts::Composite(c) => c.forces(spheres, inter, activity, dt),
            FloeContacts::RoundedPlate(p) => p.forces(b, size, inter, activity, dt),
        }
    }

    /// Adds the hull's loads on the spheres to the floes.
    pub(super) fn add_hull_loads(
        &mut self,
        loads: &[SphereLoad],
        b: &BodySet,
        spheres: &mut FloeSpheres,
    ) {
        match self {
            FloeContacts::Composite(c) => c.add_hull_loads(loads, spheres),
            FloeContacts::RoundedPlate(p) => p.add_hull_loads(loads, b, spheres),
        }
    }

    /// Floe `k`'s contact force and torque (about its centre) of this step, the hull's
    /// included.
    pub(super) fn floe_force(
        &self,
        b: &BodySet,
        spheres: &FloeSpheres,
        k: usize,
    ) -> (Vector3, Vector3) {
        match self {
            FloeContacts::Composite(c) => c.floe_force(b, spheres, k),
            FloeContacts::RoundedPlate(p) => p.floe_force(k),
        }
    }

    /// The activity changed (`changed`: the floes whose active flag did).
    pub(super) fn activity_changed(
        &mut self,
        activity: &Activity,
        spheres: &FloeSpheres,
        changed: &[usize],
    ) {
        match self {
            FloeContacts::Composite(c) => c.activity_changed(activity, spheres, changed),
            FloeContacts::RoundedPlate(p) => p.activity_changed(activity, changed),
        }
    }

    /// The inactive floes touched in this step (see the models' `take_woken`).
    pub(super) fn take_woken(&self, spheres: &FloeSpheres) -> Vec<usize> {
        match self {
            FloeContacts::Composite(c) => c.take_woken(spheres),
            FloeContacts::RoundedPlate(p) => p.take_woken(),
        }
    }

    /// Floe `k` moved outside a step (a catch-up).
    pub(super) fn floe_moved(&mut self, b: &BodySet, size: &[Vector3], k: usize) {
        if let FloeContacts::RoundedPlate(p) = self {
            p.floe_moved(b, size, k);
        }
    }

    /// Restores the state of `saved` (of the same model), keeping and refreshing the derived
    /// parts.
    pub(super) fn restore(
        &mut self,
        saved: FloeContacts,
        spheres: &FloeSpheres,
        activity: &mut Activity,
    ) -> Result<(), String> {
        match (self, saved) {
            (FloeContacts::Composite(c), FloeContacts::Composite(s)) => {
                c.restore(s, spheres);
                // Who woke since the last build is not saved, nor (by older versions) where
                // the floes asleep then were: the list is built afresh at the next step,
                // which changes no contact (a build finds every pair that can touch).
                activity.list_stale = true;
                Ok(())
            }
            (FloeContacts::RoundedPlate(p), FloeContacts::RoundedPlate(s)) => {
                p.restore(s);
                Ok(())
            }
            _ => Err("the saved state is of the other floe model".into()),
        }
    }
}
