//! The state saved for a restart, derived from the stores with serde: each store marks what
//! its construction from the scene gives back (layouts, radii, masses, rules, what is derived
//! from the rest) `#[serde(skip)]`, and [`FloeSim::restore_state`] keeps those of the freshly
//! built simulation and refreshes the derived sets.

use serde::{Deserialize, Serialize};

use super::FloeSim;
use super::activity::Activity;
use super::contacts::FloeContacts;
use super::held::HeldForces;
use super::hull::HullContacts;
use super::pose::FloeSpheres;
use crate::dem::bodies::BodySet;
use crate::dem::counters::StageSeconds;
use crate::dem::energy::EnergyTally;
use crate::math::Real;

/// Everything of a [`FloeSim`] that changes as it steps (what its construction from the
/// scene does not give back): enough to continue bit for bit after a restart.
#[derive(Serialize, Deserialize)]
pub struct FloeSimState {
    bodies: BodySet,
    spheres: FloeSpheres,
    contacts: FloeContacts,
    hull: HullContacts,
    activity: Activity,
    held: HeldForces,
    external_every: usize,
    dt: Real,
    time: Real,
    steps: usize,
    seconds: StageSeconds,
    energy: EnergyTally,
}

impl Clone for FloeSimState {
    fn clone(&self) -> Self {
        // Through serde: the stores' flags are atomics, and only the saved parts matter.
        postcard::from_bytes(&postcard::to_stdvec(self).expect("a state encodes"))
            .expect("a state decodes")
    }
}

impl std::fmt::Debug for FloeSimState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FloeSimState")
            .field("floes", &self.bodies.len())
            .field("spheres", &self.spheres.len())
            .field("time", &self.time)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

impl FloeSim {
    /// The state to save for a restart (see [`FloeSimState`]).
    pub fn save_state(&self) -> FloeSimState {
        // Through serde, so that exactly the saved parts are taken.
        let bytes = postcard::to_stdvec(&StateRef {
            bodies: &self.bodies,
            spheres: &self.spheres,
            contacts: &self.contacts,
            hull: &self.hull_contacts,
            activity: &self.activity,
            held: &self.held,
            external_every: self.external_every,
            dt: self.dt,
            time: self.time,
            steps: self.steps,
            seconds: self.seconds,
            energy: self.energy,
        })
        .expect("a state encodes");
        postcard::from_bytes(&bytes).expect("a state decodes")
    }

    /// Continues from `state`, saved from a simulation built the same way (same floes, same
    /// model); refused when the counts do not match.
    pub fn restore_state(&mut self, state: FloeSimState) -> Result<(), String> {
        let (nb, ns) = (self.bodies.len(), self.spheres.len());
        if state.bodies.x.len() != nb || state.spheres.set.x.len() != ns {
            return Err(format!(
                "the saved state has {} floes and {} spheres, this field {nb} and {ns}",
                state.bodies.x.len(),
                state.spheres.set.x.len()
            ));
        }
        if state.contacts.model() != self.contacts.model() {
            return Err("the saved state is of the other floe model".into());
        }
        let b = &mut self.bodies;
        let saved = state.bodies;
        (b.x, b.q, b.v, b.l, b.w, b.f, b.t) = (
            saved.x, saved.q, saved.v, saved.l, saved.w, saved.f, saved.t,
        );
        self.spheres.restore(state.spheres);
        self.activity.restore(state.activity);
        self.contacts
            .restore(state.contacts, &self.spheres, &mut self.activity)?;
        self.hull_contacts = state.hull;
        self.held = state.held;
        self.external_every = state.external_every;
        self.dt = state.dt;
        self.time = state.time;
        self.steps = state.steps;
        self.seconds = state.seconds;
        self.energy = state.energy;
        self.last_good = None;
        self.refresh_activity();
        Ok(())
    }
}

/// [`FloeSimState`] borrowed from the stores, for writing.
#[derive(Serialize)]
struct StateRef<'a> {
    bodies: &'a BodySet,
    spheres: &'a FloeSpheres,
    contacts: &'a FloeContacts,
    hull: &'a HullContacts,
    activity: &'a Activity,
    held: &'a HeldForces,
    external_every: usize,
    dt: Real,
    time: Real,
    steps: usize,
    seconds: StageSeconds,
    energy: EnergyTally,
}
