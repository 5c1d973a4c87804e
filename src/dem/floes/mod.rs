//! Ice floes as rigid bodies: the paper's composite particle (its Fig. 2, a clump of spheres
//! of diameter h filling the a x b x h plate, with no contacts inside a clump) or a rounded
//! plate. The plate's true mass and inertia are used, not the spheres' (which overlap).
//!
//! As rapier's pipeline over its sets, a step is a short run of stages over separate stores:
//!
//! | store | module | what it holds |
//! |---|---|---|
//! | the builder | `builder.rs` | [`FloeSimBuilder`]: bodies, spheres, the model's store |
//! | bodies | [`crate::dem::bodies`] | the floes' poses, momenta and forces |
//! | spheres | `pose.rs` | the floes' spheres, posed once per step |
//! | activity | `activity.rs` | the awake, coasting and sleeping sets |
//! | contacts | `contacts.rs` (`composite/`, `plates.rs`) | the contact model's lists, histories |
//! | hull | `hull.rs` | the hull's broad phase and histories |
//! | held forces | `held.rs` | the external (fluid) forces between evaluations |
//!
//! One step, as data flowing one way (each stage with its own counter):
//! 1. integrate: half kick and drift of the active floes (velocity Verlet, principal-axis
//!    rotation splitting);
//! 2. broad phase: the neighbour-list check and rebuild of the floe contact model, the hull's
//!    broad phase, and the spheres posed that the step's contacts read;
//! 3. forces: the contact model's narrow phase and contact law, the hull's contacts, then per
//!    floe its contacts, gravity and the held external forces summed;
//! 4. integrate: second half kick;
//! 5. checks: NaN and runaway;
//! 6. sleep: the activity (wake-ups, sleeping, the coasting set).
//!
//! The state saved for a restart is derived from the stores (see `checkpoint.rs` and
//! [`FloeSimState`]).

mod activity;
mod builder;
mod checkpoint;
mod composite;
mod contacts;
mod held;
mod hull;
mod plates;
mod pose;
mod region;

pub use activity::{Activity, SleepRule};
pub use builder::{FloeSimBuilder, composite_offsets};
pub use checkpoint::FloeSimState;
pub use contacts::FloeModel;
pub use held::ExternalForces;
pub use pose::FloeSpheres;

use std::time::Instant;

use rayon::prelude::*;

use self::contacts::FloeContacts;
use self::held::HeldForces;
use self::hull::HullContacts;
use super::bodies::{BodySet, drift};
use super::counters::{Stage, StageSeconds};
use super::energy::{EnergySnapshot, EnergyTally, StageRates, body_kinetic_energy};
use super::hull_contact::{MeshCollider, MeshForces};
use super::sphere_sim::{Blowup, RUNAWAY_SPEED_MPS, SNAPSHOT_EVERY};
use super::spheres::{ForceStats, SphereInteractions};
use super::timestep::{StepLimits, rayleigh_time};
use crate::math::{Real, Rotation, Vector3};

/// A floe field, walls and optionally a hull.
pub struct FloeSim {
    /// The floes.
    pub bodies: BodySet,
    /// Floe size (a, b, h) of each body, m.
    pub size: Vec<Vector3>,
    /// The floes' spheres.
    pub spheres: FloeSpheres,
    /// Materials and walls (gravity acts on the bodies, not here).
    pub interactions: SphereInteractions,
    /// Gravity, m/s^2.
    pub gravity: Vector3,
    /// The hull, if any.
    pub hull: Option<MeshCollider>,
    /// The hull's broad phase and contact histories.
    hull_contacts: HullContacts,
    /// What the floes did to the hull in the last step.
    pub hull_forces: MeshForces,
    /// Counts of the last force stage.
    pub stats: ForceStats,
    /// Time step, s.
    pub dt: Real,
    /// Simulated time, s.
    pub time: Real,
    /// Steps taken.
    pub steps: usize,
    /// Wall time per stage.
    pub seconds: StageSeconds,
    /// Floe-floe and floe-wall contact model.
    pub model: FloeModel,
    /// The contact model's store.
    contacts: FloeContacts,
    /// Awake, coasting and sleeping floes (sleeping and coasting are off by default).
    pub activity: Activity,
    /// The external forces between evaluations.
    held: HeldForces,
    /// Steps between evaluations of the external (fluid) forces, which are held in between
    /// (1: every step).
    pub external_every: usize,
    last_good: Option<FloeSnapshot>,
    /// The lightest contact mass (kg) and the smallest sphere radius (m) of the field.
    contact_scales: (Real, Real),
    /// The energy audit's running sums (see [`super::energy`]).
    pub energy: EnergyTally,
}

/// A checked state of the floes, taken every [`SNAPSHOT_EVERY`] steps: what is left to write
/// out when a later step blows up.
#[derive(Clone, Debug)]
pub struct FloeSnapshot {
    /// Step number.
    pub step: usize,
    /// Simulated time, s.
    pub time_s: Real,
    /// Centres, m.
    pub x: Vec<Vector3>,
    /// Orientations.
    pub q: Vec<Rotation>,
    /// Velocities, m/s.
    pub v: Vec<Vector3>,
    /// Angular momenta, kg m^2/s.
    pub l: Vec<Vector3>,
}

impl FloeSim {
    /// One step with external forces `external`.
    pub fn step_with(&mut self, external: &dyn ExternalForces) -> Result<(), Blowup> {
        let dt = self.dt;
        let mut seconds = self.seconds;
        seconds.time(Stage::Integrate, || self.kick_drift());
        seconds.time(Stage::BroadPhase, || self.broad_phase());
        self.time += dt;
        seconds.time(Stage::Forces, || self.forces(external, dt));
        seconds.time(Stage::Integrate, || self.kick_second_half());
        self.steps += 1;
        self.activity.coast_steps += 1;
        self.activity.awake_body_steps += self.activity.awake_n as u64;
        let result = seconds.time(Stage::Checks, || self.check());
        seconds.time(Stage::Sleep, || self.activity_stage(external));
        // (The stages' parts were added to `self.seconds` as they ran.)
        seconds.parts = self.seconds.parts;
        self.seconds = seconds;
        result
    }

    /// One step without external forces.
    pub fn step(&mut self) -> Result<(), Blowup> {
        self.step_with(&())
    }

    /// Runs `n` steps without external forces.
    pub fn run(&mut self, n: usize) -> Result<(), Blowup> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Whether the step count is at a coupling boundary: the external forces are evaluated
    /// afresh every [`Self::external_every`] steps (held in between), and what changes with
    /// them (the hull's near spheres, the flow's and the hull's wake-ups, the coasting set) is
    /// looked at then.
    fn at_coupling_step(&self) -> bool {
        self.steps.is_multiple_of(self.external_every.max(1))
    }

    /// Stage 1: the first half kick and the drift of the active floes.
    fn kick_drift(&mut self) {
        self.half_kick();
        drift(&mut self.bodies, self.dt, self.activity.only());
    }

    /// Stage 2: the contact model's neighbour-list check (only the floes that moved since the
    /// last one: the active ones and those just brought back from coasting) and rebuild, or
    /// the rows of the floes woken since, the hull's broad phase, and the sphere poses.
    fn broad_phase(&mut self) {
        let start = Instant::now();
        self.hull_broad_phase();
        self.seconds.parts.hull_broad_phase += start.elapsed().as_secs_f64();
        let woke = std::mem::take(&mut self.activity.list_stale);
        let mut joined = std::mem::take(&mut self.activity.joined);
        // Who woke is not known after a restart (nor before the first build): a whole build.
        let rebuild = woke && (joined.is_empty() || self.activity.rebuild_on_wake);
        if rebuild {
            joined.clear();
        }
        joined.sort_unstable();
        joined.dedup();
        self.contacts.broad_phase(
            rebuild,
            &joined,
            &self.bodies,
            &self.size,
            &mut self.spheres,
            &self.interactions.walls,
            &mut self.activity,
            self.hull_contacts.candidates.as_deref(),
        );
        self.activity.moved_since_check.clear();
    }

    /// Stage 3: the contact forces of the floes among themselves, with the walls and with the
    /// hull, then each floe's force and torque with gravity and the external forces.
    fn forces(&mut self, external: &dyn ExternalForces, dt: Real) {
        let start = Instant::now();
        self.stats = self.contacts.forces(
            &self.bodies,
            &self.size,
            &mut self.spheres,
            &self.interactions,
            &mut self.activity,
            dt,
        );
        let floes_done = Instant::now();
        let mut contact_energy = self.stats.energy;
        let mut ship_w = 0.0;
        if let Some((energy, w)) = self.hull_stage(dt) {
            contact_energy.add(&energy, 1.0);
            ship_w = w;
        }
        self.energy.rates = StageRates::of(&contact_energy, ship_w);
        self.energy.stored_j = contact_energy.stored_j;
        let hull_done = Instant::now();
        self.sum_forces(external);
        let evaluated = self.at_coupling_step();
        let parts = &mut self.seconds.parts;
        parts.floe_contacts += (floes_done - start).as_secs_f64();
        parts.hull_contacts += (hull_done - floes_done).as_secs_f64();
        let water = hull_done.elapsed().as_secs_f64();
        if evaluated {
            parts.water_evaluated += water;
        } else {
            parts.water_held += water;
        }
    }

    /// Stage 4: the second half kick.
    fn kick_second_half(&mut self) {
        self.half_kick();
    }

    /// A half kick of the active floes, with the energy audit's count of its work and of the
    /// last force stage's contact rates over it.
    fn half_kick(&mut self) {
        let half = 0.5 * self.dt;
        self.energy.add_rates(half);
        self.energy.kick(
            &mut self.bodies,
            half,
            self.activity.only(),
            self.gravity,
            &self.held.parts,
        );
    }

    /// Neighbour-list builds so far.
    pub fn neighbour_builds(&self) -> usize {
        self.contacts.builds()
    }

    /// Woken floes given their neighbour rows without a build, so far.
    pub fn woken_rows_added(&self) -> usize {
        self.contacts.rows_added()
    }

    /// Sphere-steps the composite force stage computed so far: in each step the spheres of
    /// the floes touching something that have a neighbour or a wall in the list, or are near
    /// the hull (0 for rounded plates).
    pub fn sphere_steps(&self) -> usize {
        self.contacts.sphere_steps()
    }

    /// Sphere rows the composite neighbour builds of the awake floes made so far: the
    /// spheres of the floes near another that may come within the skin of it (0 for rounded
    /// plates).
    pub fn sphere_rows_built(&self) -> usize {
        self.contacts.sphere_rows_built()
    }

    /// Computes every sphere of the floes touching something, not only those with a
    /// neighbour, a wall or the hull near, and builds the rows of every sphere of the floes
    /// near another, not only of those that may come within the skin of it (off by default;
    /// the steps are the same bit for bit, only slower).
    pub fn compute_every_sphere(&mut self, on: bool) {
        self.contacts.set_every_sphere(on);
    }

    /// The last snapshot that passed the checks.
    pub fn last_good_state(&self) -> Option<&FloeSnapshot> {
        self.last_good.as_ref()
    }

    /// Stage 5: the NaN and runaway checks of the floes that moved.
    fn check(&mut self) -> Result<(), Blowup> {
        let b = &self.bodies;
        let limit2 = RUNAWAY_SPEED_MPS * RUNAWAY_SPEED_MPS;
        let bad = self
            .activity
            .active_list
            .par_iter()
            .with_min_len(256)
            .map(|&i| i as usize)
            .find_first(|&i| {
                !(b.x[i].sum().is_finite()
                    && b.l[i].sum().is_finite()
                    && b.v[i].norm_squared() <= limit2)
            });
        let Some(index) = bad else {
            if self.steps.is_multiple_of(SNAPSHOT_EVERY) {
                self.last_good = Some(FloeSnapshot {
                    step: self.steps,
                    time_s: self.time,
                    x: b.x.clone(),
                    q: b.q.clone(),
                    v: b.v.clone(),
                    l: b.l.clone(),
                });
            }
            return Ok(());
        };
        Err(Blowup::of(
            "floe",
            index,
            &[
                ("floe position", b.x[index]),
                ("floe angular momentum", b.l[index]),
                ("floe velocity", b.v[index]),
            ],
            b.v[index].norm(),
            self.time,
            self.steps,
        ))
    }

    /// The time scales that bound the step for impacts up to `impact_speed_mps`, given the
    /// floes' Young's modulus and Poisson's ratio (for the Rayleigh time of their spheres).
    pub fn step_limits(
        &self,
        youngs_pa: Real,
        poisson: Real,
        impact_speed_mps: Real,
    ) -> StepLimits {
        let b = &self.bodies;
        let (lightest, r_min) = self.contact_scales;
        let mut rayleigh = Real::INFINITY;
        for k in 0..b.len() {
            let s = self.size[k];
            let rho = b.mass[k] / (s.x * s.y * s.z);
            rayleigh = rayleigh.min(rayleigh_time(0.5 * s.z, rho, youngs_pa, poisson));
        }
        let v = impact_speed_mps.max(1e-3);
        let inter = &self.interactions;
        let mut contact = inter
            .sphere_sphere
            .contact_time(0.5 * lightest, 0.5 * r_min, v)
            .min(inter.sphere_wall.contact_time(lightest, r_min, v));
        if let Some(hull) = &self.hull {
            contact = contact.min(hull.pair.contact_time(lightest, r_min, v));
        }
        StepLimits::new(rayleigh, contact)
    }

    /// Total kinetic energy of the floes, J.
    pub fn kinetic_energy(&self) -> Real {
        self.bodies.translational_energy() + self.bodies.rotational_energy()
    }

    /// The energy audit's state now (see [`super::energy`]): its running sums and the floes'
    /// kinetic energy, with the rotation's from the angular momentum at the current
    /// orientation (the `w` kept beside it lags half a kick).
    pub fn energy_snapshot(&self) -> EnergySnapshot {
        EnergySnapshot {
            t_s: self.time,
            tally: self.energy,
            kinetic_j: (0..self.bodies.len())
                .map(|k| body_kinetic_energy(&self.bodies, k))
                .sum(),
        }
    }
}
