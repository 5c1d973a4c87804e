//! Ice floes as rigid bodies made of spheres (the paper's composite particle, its Fig. 2): a
//! clump of spheres of diameter h filling the a x b x h plate, with no contacts inside a
//! clump. The plate's true mass and inertia are used, not the spheres' (which overlap).
//!
//! One step, as data flowing one way:
//! 1. half kick and drift of the bodies (velocity Verlet, principal-axis rotation splitting);
//! 2. sphere states from the bodies' poses;
//! 3. broad phase: the Verlet list, rebuilt when a sphere moved half the skin;
//! 4. narrow phase and contact law: sphere-sphere, sphere-wall and sphere-hull contacts;
//! 5. the spheres' forces and torques summed per body, with gravity and the external
//!    (fluid) forces;
//! 6. second half kick, then the NaN and runaway checks.

use std::borrow::Cow;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::bodies::{BodySet, box_inertia, drift, free_rotation, kick};
use super::coasting::{CoastFloe, choose_coasting};
use super::contact_law::{ContactGeometry, MaterialPair, contact_force, mass_share, pair_mass};
use super::counters::{Stage, StageSeconds};
use super::energy::{
    EnergySnapshot, EnergyTally, ExternalParts, StageRates, body_kinetic_energy, kick_power,
};
use super::footprints::{FloeGrid, Footprint};
use super::hull_contact::{MeshCollider, MeshForces, add_mesh_forces};
use super::neighbours::{NeighbourList, Part};
use super::plate_contact::{MAX_PLATE_CONTACTS, Plate, PlateContact, PlateHistory, plate_plate};
use super::slices::disjoint_mut;
use super::sphere_sim::{Blowup, RUNAWAY_SPEED_MPS, SNAPSHOT_EVERY};
use super::spheres::{
    ClumpContacts, ContactShares, ForceOptions, ForceStats, SleepMask, SphereInteractions,
    SphereSet, compute_forces, walls_within, walls_within_reach,
};
use super::timestep::{StepLimits, floe_contact_mass, rayleigh_time};
use super::walls::MAX_WALLS;
use crate::math::{Real, Rotation, Vector3};

/// Body-frame centres of the spheres (diameter h) filling an a x b x h plate in one layer,
/// the outer ones touching the plate's edges, neighbours at most `spacing` h apart
/// (spacing 1: touching spheres, ceil(a/h) by ceil(b/h) of them; smaller spacings smooth the
/// scalloped rim with more spheres).
pub fn composite_offsets(a: Real, b: Real, h: Real, spacing: Real) -> Vec<Vector3> {
    let line = |side: Real| -> Vec<Real> {
        let n = (((side - h) / (spacing * h)) - 1e-9).ceil().max(0.0) as usize + 1;
        if n == 1 {
            return vec![0.0];
        }
        let span = side - h;
        (0..n)
            .map(|k| -0.5 * span + span * k as Real / (n - 1) as Real)
            .collect()
    };
    let (xs, ys) = (line(a), line(b));
    ys.iter()
        .flat_map(|&y| xs.iter().map(move |&x| Vector3::new(x, y, 0.0)))
        .collect()
}

/// External forces on the bodies (the fluid), added at step 5.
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
}

/// No external forces (dry DEM).
impl ExternalForces for () {
    fn add(&self, _: &BodySet, _: usize, _: Real, _: &mut Vector3, _: &mut Vector3) {}
}

/// When a floe is put to sleep: it has moved slower than `speed_mps` (its centre, and its
/// corners through its spin) for `duration_s`, and touches no hull. A sleeping floe is left
/// out of integration and force sums; it stays an obstacle in the broad phase, and wakes when
/// an awake floe touches it, when it comes within `hull_margin_m` of the hull's bounding box,
/// or when the external forcing says so.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SleepRule {
    /// Speed threshold, m/s.
    pub speed_mps: Real,
    /// Time below it before sleeping, s.
    pub duration_s: Real,
    /// Distance from the hull's bounding box that wakes a floe, m.
    pub hull_margin_m: Real,
}

impl Default for SleepRule {
    /// 1 mm/s for 0.2 s: a floe that slow moves less than its contact overlap scale in the
    /// time a ship at model speed needs to cover a floe length; 0.3 m of hull margin.
    fn default() -> Self {
        SleepRule {
            speed_mps: 1e-3,
            duration_s: 0.2,
            hull_margin_m: 0.3,
        }
    }
}

/// How floes touch each other and the walls (the hull always meets the composite spheres).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FloeModel {
    /// The paper's composite particle: sphere-sphere contacts.
    #[default]
    Composite,
    /// One core rectangle swept by a sphere of radius h/2 per floe (see
    /// [`super::plate_contact`]).
    RoundedPlate,
}

/// Broad phase and histories of the rounded-plate model.
struct PlateState {
    list: NeighbourList<PlateHistory>,
    /// Bounding radius of each floe's rounded plate about its centre, m.
    reach: Vec<Real>,
    wall_history: Vec<[[Vector3; 4]; MAX_WALLS]>,
    near_walls: Vec<u8>,
    /// Per floe: a sleeping floe touched by an awake one.
    woken: Vec<AtomicBool>,
    /// Whether any `woken` flag is set.
    any_woken: AtomicBool,
    /// Per floe: its core and the bounding box of its rounded plate, kept from the step in
    /// which it last moved (a sleeping floe's does not change).
    shapes: Vec<(Plate, Vector3, Vector3)>,
}

/// A floe field, walls and optionally a hull.
pub struct FloeSim {
    /// The floes.
    pub bodies: BodySet,
    /// Floe size (a, b, h) of each body, m.
    pub size: Vec<Vector3>,
    /// First sphere of each body (one more entry than bodies).
    pub body_spheres: Vec<usize>,
    /// Owning body of each sphere.
    pub sphere_body: Vec<u32>,
    /// Body-frame centre of each sphere.
    pub sphere_offset: Vec<Vector3>,
    /// World state of the spheres (mass: the owning body's, for the effective mass). Only
    /// the spheres of floes that may touch something are posed every step; the others are
    /// where their floe was when they were last posed.
    pub spheres: SphereSet,
    /// Materials and walls (gravity acts on the bodies, not here).
    pub interactions: SphereInteractions,
    /// Gravity, m/s^2.
    pub gravity: Vector3,
    /// The hull, if any.
    pub hull: Option<MeshCollider>,
    /// Broad phase and sphere-sphere history.
    pub list: NeighbourList,
    wall_history: Vec<[Vector3; MAX_WALLS]>,
    near_walls: Vec<u8>,
    hull_history: Vec<Vector3>,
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
    /// Sleeping, if enabled.
    pub sleep: Option<SleepRule>,
    /// Per body: awake (all true without sleeping).
    pub awake: Vec<bool>,
    calm_time: Vec<Real>,
    mask: Option<SleepMask>,
    /// Sum over steps of the awake floes (the work done).
    pub awake_body_steps: u64,
    /// Floe-floe and floe-wall contact model.
    pub model: FloeModel,
    plates: Option<PlateState>,
    last_good: Option<FloeSnapshot>,
    /// Steps between evaluations of the external (fluid) forces, which are held in between
    /// (1: every step).
    pub external_every: usize,
    /// Per floe: its external force and torque at the last evaluation.
    held: Vec<(Vector3, Vector3)>,
    /// Per floe: woken since the last evaluation, so evaluated at the next step.
    held_stale: Vec<bool>,
    /// Spheres that touched the hull in the last step.
    hull_touched: Vec<u32>,
    /// Spheres near the hull at the last search, ascending (see [`Self::hull_candidates`]);
    /// `None` before the first.
    hull_near: Option<Vec<u32>>,
    /// The lightest contact mass (kg) and the smallest sphere radius (m) of the field.
    contact_scales: (Real, Real),
    /// Coasting, if enabled: the margin, m (see [`super::coasting`]).
    pub coast_margin_m: Option<Real>,
    /// Per floe: coasting through the current coupling interval.
    coasting: Vec<bool>,
    /// Per floe: awake and not coasting (what the DEM steps work on).
    active: Vec<bool>,
    /// The active floes, ascending (the floes each step loops over).
    active_list: Vec<u32>,
    /// Floes awake, and of those coasting.
    awake_n: usize,
    coasting_n: usize,
    /// A floe woke since the last neighbour-list build (which built rows for the awake
    /// floes only): the list is rebuilt at the next step.
    list_stale: bool,
    /// Per floe: its contacts with other floes and the walls in the last step (see
    /// [`ContactShares`]; only the active floes' are current).
    contacts: Vec<ClumpContacts>,
    /// Per floe (composite model): some sphere of it has a neighbour or a wall in the list
    /// built last. The others cannot touch another floe or a wall before the next build, so
    /// their spheres are posed only for a build or for the hull.
    listed: Vec<bool>,
    /// Per floe: its pose at the last neighbour build (the list holds while no sphere has
    /// moved half the skin from it).
    built_pose: Vec<(Vector3, Rotation)>,
    /// Per floe: the largest distance of a sphere centre from the floe's centre, m.
    sphere_reach: Vec<Real>,
    /// Per floe: in any contact in the last step.
    in_contact: Vec<bool>,
    /// Steps since the coasting set was chosen.
    coast_steps: usize,
    /// Coasting floes touched before their interval ended (the choice's bound failed); they
    /// are brought to the current time and stepped on.
    pub coast_violations: usize,
    /// Sum over steps of the coasting floes.
    pub coasting_body_steps: u64,
    /// Floes moved by a catch-up since the last neighbour-list check, ascending.
    moved_since_check: Vec<u32>,
    /// Per floe: its external force of `held` split into buoyancy and drag (for the energy
    /// audit).
    held_parts: Vec<ExternalParts>,
    /// The energy audit's running sums (see [`super::energy`]).
    pub energy: EnergyTally,
}

/// Everything of a [`FloeSim`] that changes as it steps (what its construction from the
/// scene does not give back): enough to continue bit for bit after a restart.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct FloeSimState {
    x: Vec<Vector3>,
    q: Vec<Rotation>,
    v: Vec<Vector3>,
    l: Vec<Vector3>,
    w: Vec<Vector3>,
    f: Vec<Vector3>,
    t: Vec<Vector3>,
    sphere_x: Vec<Vector3>,
    sphere_v: Vec<Vector3>,
    sphere_w: Vec<Vector3>,
    sphere_f: Vec<Vector3>,
    sphere_t: Vec<Vector3>,
    sphere_mass: Vec<Real>,
    list: NeighbourList,
    wall_history: Vec<[Vector3; MAX_WALLS]>,
    near_walls: Vec<u8>,
    hull_history: Vec<Vector3>,
    plate_list: Option<NeighbourList<PlateHistory>>,
    plate_wall_history: Vec<[[Vector3; 4]; MAX_WALLS]>,
    plate_near_walls: Vec<u8>,
    dt: Real,
    time: Real,
    steps: usize,
    seconds: StageSeconds,
    awake: Vec<bool>,
    calm_time: Vec<Real>,
    awake_body_steps: u64,
    external_every: usize,
    held: Vec<(Vector3, Vector3)>,
    held_stale: Vec<bool>,
    hull_touched: Vec<u32>,
    hull_near: Option<Vec<u32>>,
    coasting: Vec<bool>,
    in_contact: Vec<bool>,
    coast_steps: usize,
    coast_violations: usize,
    coasting_body_steps: u64,
    moved_since_check: Vec<u32>,
    list_stale: bool,
    built_pose: Vec<(Vector3, Rotation)>,
    #[serde(default)]
    held_parts: Vec<ExternalParts>,
    #[serde(default)]
    energy: EnergyTally,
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

/// The active mask or list from the fields it is made of (so that it can be borrowed beside
/// others): `None` when every floe is active (neither sleeping nor coasting is on).
fn active_of<'a, T>(
    sleep: &Option<SleepRule>,
    coast: &Option<Real>,
    active: &'a [T],
) -> Option<&'a [T]> {
    (sleep.is_some() || coast.is_some()).then_some(active)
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

/// Builds a [`FloeSim`] floe by floe.
pub struct FloeSimBuilder {
    bodies: BodySet,
    size: Vec<Vector3>,
    offsets: Vec<Vec<Vector3>>,
    model: FloeModel,
    sphere_spacing: Real,
}

impl Default for FloeSimBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl FloeSimBuilder {
    /// No floes yet.
    pub fn new() -> Self {
        FloeSimBuilder {
            bodies: BodySet::default(),
            size: Vec::new(),
            offsets: Vec::new(),
            model: FloeModel::Composite,
            sphere_spacing: 1.0,
        }
    }

    /// Largest distance between neighbouring spheres of a composite floe, as a fraction of h
    /// (default 1: touching spheres). Applies to the floes added after it.
    pub fn sphere_spacing(mut self, spacing: Real) -> Self {
        self.sphere_spacing = spacing;
        self
    }

    /// Chooses the floe model (composite by default).
    pub fn model(mut self, model: FloeModel) -> Self {
        self.model = model;
        self
    }

    /// Adds an a x b x h floe of density rho (kg/m^3) at `x`, oriented by `q`, moving with
    /// `v` and spinning with `w`; returns its index.
    #[allow(clippy::too_many_arguments)]
    pub fn floe(
        &mut self,
        x: Vector3,
        q: Rotation,
        v: Vector3,
        w: Vector3,
        size: Vector3,
        rho: Real,
    ) -> usize {
        let mass = rho * size.x * size.y * size.z;
        let inertia = box_inertia(mass, size.x, size.y, size.z);
        self.size.push(size);
        self.offsets.push(composite_offsets(
            size.x,
            size.y,
            size.z,
            self.sphere_spacing,
        ));
        self.bodies.push(x, q, v, w, mass, inertia)
    }

    /// The system, with its first forces computed.
    pub fn build(
        self,
        interactions: SphereInteractions,
        gravity: Vector3,
        hull: Option<MeshCollider>,
        skin: Real,
        dt: Real,
    ) -> FloeSim {
        let mut body_spheres = vec![0];
        let mut sphere_body = Vec::new();
        let mut sphere_offset = Vec::new();
        let mut spheres = SphereSet::default();
        for (b, offs) in self.offsets.iter().enumerate() {
            let r = 0.5 * self.size[b].z;
            for o in offs {
                sphere_body.push(b as u32);
                sphere_offset.push(*o);
                spheres.push(Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), r, 1.0);
            }
            body_spheres.push(sphere_offset.len());
        }
        let n = spheres.len();
        let mut sim = FloeSim {
            bodies: self.bodies,
            size: self.size,
            body_spheres,
            sphere_body,
            sphere_offset,
            spheres,
            interactions: SphereInteractions {
                gravity: Vector3::zeros(),
                ..interactions
            },
            gravity,
            hull,
            list: NeighbourList::new(skin),
            wall_history: vec![[Vector3::zeros(); MAX_WALLS]; n],
            near_walls: Vec::new(),
            hull_history: vec![Vector3::zeros(); n],
            hull_forces: MeshForces::default(),
            stats: ForceStats::default(),
            dt,
            time: 0.0,
            steps: 0,
            seconds: StageSeconds::default(),
            sleep: None,
            awake: Vec::new(),
            calm_time: Vec::new(),
            mask: None,
            awake_body_steps: 0,
            model: self.model,
            plates: None,
            last_good: None,
            external_every: 1,
            held: Vec::new(),
            held_stale: Vec::new(),
            hull_touched: Vec::new(),
            hull_near: None,
            contact_scales: (Real::INFINITY, Real::INFINITY),
            coast_margin_m: None,
            coasting: Vec::new(),
            active: Vec::new(),
            active_list: Vec::new(),
            awake_n: 0,
            coasting_n: 0,
            list_stale: false,
            contacts: Vec::new(),
            listed: Vec::new(),
            built_pose: Vec::new(),
            sphere_reach: Vec::new(),
            in_contact: Vec::new(),
            coast_steps: 0,
            coast_violations: 0,
            coasting_body_steps: 0,
            moved_since_check: Vec::new(),
            held_parts: Vec::new(),
            energy: EnergyTally::default(),
        };
        if sim.model == FloeModel::RoundedPlate {
            let nb = sim.bodies.len();
            sim.plates = Some(PlateState {
                list: NeighbourList::new(skin),
                reach: sim
                    .size
                    .iter()
                    .map(|s| 0.5 * (s.x - s.z).max(0.0).hypot((s.y - s.z).max(0.0)) + 0.5 * s.z)
                    .collect(),
                wall_history: vec![[[Vector3::zeros(); 4]; MAX_WALLS]; nb],
                near_walls: Vec::new(),
                woken: (0..nb).map(|_| AtomicBool::new(false)).collect(),
                any_woken: AtomicBool::new(false),
                shapes: Vec::new(),
            });
        }
        let nb = sim.bodies.len();
        for k in 0..nb {
            let s = sim.size[k];
            let m = floe_contact_mass(sim.bodies.mass[k], s.x, s.y, s.z);
            sim.contact_scales.0 = sim.contact_scales.0.min(m);
            sim.contact_scales.1 = sim.contact_scales.1.min(0.5 * s.z);
        }
        sim.awake = vec![true; nb];
        sim.active = vec![true; nb];
        sim.active_list = (0..nb as u32).collect();
        sim.awake_n = nb;
        sim.coasting = vec![false; nb];
        sim.contacts = vec![Default::default(); nb];
        sim.listed = vec![false; nb];
        sim.built_pose = (0..nb)
            .map(|k| (sim.bodies.x[k], sim.bodies.q[k]))
            .collect();
        sim.sphere_reach = (0..nb)
            .map(|k| {
                sim.sphere_offset[sim.body_spheres[k]..sim.body_spheres[k + 1]]
                    .iter()
                    .map(|o| o.norm())
                    .fold(0.0, Real::max)
            })
            .collect();
        sim.in_contact = vec![false; nb];
        sim.calm_time = vec![0.0; nb];
        sim.held = vec![(Vector3::zeros(), Vector3::zeros()); nb];
        sim.held_stale = vec![true; nb];
        sim.held_parts = vec![ExternalParts::default(); nb];
        sim.rebuild();
        sim.forces(&(), 0.0);
        sim
    }
}

impl FloeSim {
    /// Turns sleeping on with `rule` (off by default: then no sleep bookkeeping is done).
    pub fn enable_sleeping(&mut self, rule: SleepRule) {
        self.sleep = Some(rule);
        self.refresh_mask();
    }

    /// Puts every floe to sleep (sleeping must be on): for a field that starts at rest at its
    /// floating equilibrium, which stays there until something wakes it.
    pub fn sleep_all(&mut self) {
        if self.sleep.is_none() {
            return;
        }
        for k in 0..self.bodies.len() {
            self.fall_asleep(k);
        }
        self.refresh_mask();
    }

    /// Whether floe `k` moves slower than the rule's speed (its centre, and its corners
    /// through its spin).
    fn is_calm(&self, k: usize, rule: &SleepRule) -> bool {
        let b = &self.bodies;
        let reach = 0.5 * self.size[k].xy().norm();
        b.v[k].norm() < rule.speed_mps && b.w[k].norm() * reach < rule.speed_mps
    }

    /// The floes touching the hull in the last step, ascending.
    fn floes_on_hull(&self) -> Vec<u32> {
        let mut on_hull: Vec<u32> = self
            .hull_touched
            .iter()
            .map(|&i| self.sphere_body[i as usize])
            .collect();
        on_hull.dedup();
        on_hull
    }

    /// Puts floe `k` to sleep: frozen where it is (the masks are refreshed by the caller).
    fn fall_asleep(&mut self, k: usize) {
        self.energy.slept_j += body_kinetic_energy(&self.bodies, k);
        self.awake[k] = false;
        self.calm_time[k] = 0.0;
        self.bodies.v[k] = Vector3::zeros();
        self.bodies.l[k] = Vector3::zeros();
        self.bodies.w[k] = Vector3::zeros();
        // Its spheres where it rests: an obstacle for the floes still moving.
        self.pose_floes(&[k as u32]);
        for i in self.body_spheres[k]..self.body_spheres[k + 1] {
            self.spheres.v[i] = Vector3::zeros();
            self.spheres.w[i] = Vector3::zeros();
        }
    }

    /// Wakes floe `k`; its external force is evaluated afresh at the next step.
    fn wake(&mut self, k: usize) -> bool {
        if self.awake[k] {
            return false;
        }
        self.awake[k] = true;
        self.list_stale = true;
        self.calm_time[k] = 0.0;
        self.held_stale[k] = true;
        true
    }

    /// Whether the step count is at a coupling boundary: the external forces are evaluated
    /// afresh every [`Self::external_every`] steps (held in between), and what changes with
    /// them (the hull's near spheres, the flow's and the hull's wake-ups, the coasting set) is
    /// looked at then.
    fn at_coupling_step(&self) -> bool {
        self.steps.is_multiple_of(self.external_every.max(1))
    }

    /// Number of floes awake.
    pub fn awake_count(&self) -> usize {
        self.awake_n
    }

    /// The floes the DEM steps work on (awake and not coasting), if any are left out.
    fn active_mask(&self) -> Option<&[bool]> {
        active_of(&self.sleep, &self.coast_margin_m, &self.active)
    }

    /// Neighbour-list builds so far.
    pub fn neighbour_builds(&self) -> usize {
        self.plates
            .as_ref()
            .map_or(self.list.builds, |p| p.list.builds)
    }

    /// Number of floes coasting.
    pub fn coasting_count(&self) -> usize {
        self.coasting_n
    }

    /// Brings the active flags, the active list, the counts and the spheres' mask up to date
    /// after floes woke, fell asleep or started or stopped coasting.
    fn refresh_mask(&mut self) {
        let mut changed = Vec::new();
        self.active_list.clear();
        (self.awake_n, self.coasting_n) = (0, 0);
        for k in 0..self.active.len() {
            let active = self.awake[k] && !self.coasting[k];
            self.awake_n += self.awake[k] as usize;
            self.coasting_n += self.coasting[k] as usize;
            if active {
                self.active_list.push(k as u32);
            }
            if active != self.active[k] {
                changed.push(k);
            }
            self.active[k] = active;
        }
        if self.active_mask().is_none() || self.plates.is_some() {
            // Rounded plates wake each other through their own flags.
            self.mask = None;
            return;
        }
        let Some(mask) = &mut self.mask else {
            self.mask = Some(SleepMask {
                active: self
                    .sphere_body
                    .iter()
                    .map(|&b| self.active[b as usize])
                    .collect(),
                woken: (0..self.sphere_body.len())
                    .map(|_| AtomicBool::new(false))
                    .collect(),
                any_woken: AtomicBool::new(false),
            });
            return;
        };
        for k in changed {
            mask.active[self.body_spheres[k]..self.body_spheres[k + 1]].fill(self.active[k]);
        }
    }

    /// The sphere ranges of the floes in `list`.
    fn sphere_ranges(&self, list: &[u32]) -> Vec<Range<usize>> {
        list.iter()
            .map(|&k| self.body_spheres[k as usize]..self.body_spheres[k as usize + 1])
            .collect()
    }

    /// The floes awake (active or coasting), ascending.
    fn awake_list(&self) -> Vec<u32> {
        (0..self.awake.len() as u32)
            .filter(|&k| self.awake[k as usize])
            .collect()
    }

    /// Puts the spheres of the floes `floes` (ascending) where their floes are.
    fn pose_floes(&mut self, floes: &[u32]) {
        if self.plates.is_some() {
            // Rounded plates meet only the hull through their spheres: those near it are
            // posed in the force stage (see [`Self::pose_spheres`]).
            return;
        }
        let b = &self.bodies;
        let sphere_offset = &self.sphere_offset;
        let ranges = self.sphere_ranges(floes);
        let s = &mut self.spheres;
        // Each floe's spheres, as disjoint slices.
        let parts: Vec<_> = floes
            .iter()
            .zip(&ranges)
            .zip(disjoint_mut(&mut s.x, ranges.iter().cloned()))
            .zip(disjoint_mut(&mut s.v, ranges.iter().cloned()))
            .zip(disjoint_mut(&mut s.w, ranges.iter().cloned()))
            .zip(disjoint_mut(&mut s.mass, ranges.iter().cloned()))
            .map(|(((((&k, r), xk), vk), wk), mk)| (k as usize, r, xk, vk, wk, mk))
            .collect();
        parts
            .into_par_iter()
            .with_min_len(16)
            .for_each(|(k, r, xk, vk, wk, mk)| {
                for (i, o) in sphere_offset[r.clone()].iter().enumerate() {
                    let arm = b.q[k] * o;
                    xk[i] = b.x[k] + arm;
                    vk[i] = b.v[k] + b.w[k].cross(&arm);
                    wk[i] = b.w[k];
                    mk[i] = b.mass[k];
                }
            });
    }

    /// The active floes whose spheres may touch another floe or a wall in this step.
    fn listed_active(&self) -> Vec<u32> {
        self.active_list
            .iter()
            .copied()
            .filter(|&k| self.listed[k as usize])
            .collect()
    }

    /// Recomputes [`Self::listed`] from the neighbour list.
    fn refresh_listed(&mut self) {
        if self.plates.is_some() {
            return;
        }
        let (offsets, near_walls) = (&self.list.offsets, &self.near_walls);
        if offsets.len() != self.spheres.len() + 1 || near_walls.len() != self.spheres.len() {
            self.listed.fill(true);
            return;
        }
        for k in 0..self.bodies.len() {
            let r = self.body_spheres[k]..self.body_spheres[k + 1];
            self.listed[k] =
                offsets[r.end] > offsets[r.start] || near_walls[r].iter().any(|&w| w != 0);
            if !self.listed[k] {
                // Nothing within reach: in no contact.
                self.in_contact[k] = false;
                self.contacts[k] = Default::default();
            }
        }
    }

    /// Whether some sphere of the floes `moved` may have moved half the skin since the last
    /// build: the floe's displacement plus the chord its farthest sphere swept in turning.
    fn moved_half_skin(&self, moved: &[u32]) -> bool {
        let b = &self.bodies;
        let half = 0.5 * self.list.skin;
        moved.iter().any(|&k| {
            let k = k as usize;
            let (x0, q0) = &self.built_pose[k];
            let turn = q0.angle_to(&b.q[k]);
            (b.x[k] - x0).norm() + 2.0 * (0.5 * turn).sin() * self.sphere_reach[k] > half
        })
    }

    /// Rebuilds the neighbour list: with sleeping on, the rows of the awake floes only (a
    /// sleeping floe takes no part in a step until it is woken, which marks the list stale).
    fn rebuild(&mut self) {
        let awake = self.sleep.is_some().then(|| self.awake_list());
        self.list_stale = false;
        if self.plates.is_none() {
            // Every moving floe's spheres where it is, and its pose kept for the next check.
            let moving = awake
                .clone()
                .unwrap_or_else(|| (0..self.bodies.len() as u32).collect());
            self.pose_floes(&moving);
            for &k in &moving {
                let k = k as usize;
                self.built_pose[k] = (self.bodies.x[k], self.bodies.q[k]);
            }
        }
        if let Some(p) = &mut self.plates {
            let rows: Option<Vec<Range<usize>>> = awake
                .as_ref()
                .map(|a| a.iter().map(|&k| k as usize..k as usize + 1).collect());
            let all = std::iter::once(0..self.bodies.len()).collect::<Vec<_>>();
            p.list.rebuild_rows(
                &self.bodies.x,
                &p.reach,
                |_, _| false,
                rows.as_deref().map(|rows| Part {
                    rows,
                    entries: &all,
                }),
            );
            let walls = &self.interactions.walls;
            let skin = p.list.skin;
            p.near_walls = self
                .bodies
                .x
                .iter()
                .zip(&p.reach)
                .map(|(x, r)| walls_within(walls, x, r + skin))
                .collect();
            return;
        }
        let Some(awake) = awake else {
            let sphere_body = &self.sphere_body;
            self.list
                .rebuild(&self.spheres.x, &self.spheres.radius, |i, j| {
                    sphere_body[i] == sphere_body[j]
                });
            self.near_walls =
                walls_within_reach(&self.spheres, &self.interactions.walls, self.list.skin);
            self.refresh_listed();
            return;
        };
        // Rows for the awake floes near another floe or a wall, from the spheres of the floes
        // they are near.
        let (close, entries) = self.close_floes(&awake);
        let (rows, entries) = (self.sphere_ranges(&close), self.sphere_ranges(&entries));
        let sphere_body = &self.sphere_body;
        self.list.rebuild_rows(
            &self.spheres.x,
            &self.spheres.radius,
            |i, j| sphere_body[i] == sphere_body[j],
            Some(Part {
                rows: &rows,
                entries: &entries,
            }),
        );
        // The walls near the awake spheres (the others' are read after they wake, and a
        // rebuild).
        let (walls, reach) = (&self.interactions.walls, self.list.skin);
        if self.near_walls.len() != self.spheres.len() {
            self.near_walls = vec![0; self.spheres.len()];
        }
        for r in self.sphere_ranges(&awake) {
            self.near_walls[r].fill(0);
        }
        let s = &self.spheres;
        for r in rows {
            for i in r {
                self.near_walls[i] = walls_within(walls, &s.x[i], s.radius[i] + reach);
            }
        }
        self.refresh_listed();
    }

    /// The awake floes `awake` (ascending) that may touch another floe or a wall before the
    /// next build, and those together with every floe (awake or asleep) they may touch, both
    /// ascending: pairs whose footprints are closer than the skin (see [`Footprint::gap`]; a
    /// composite floe's spheres stay inside its footprint), floes closer to a wall than their
    /// reach plus the skin.
    fn close_floes(&self, awake: &[u32]) -> (Vec<u32>, Vec<u32>) {
        let (b, size) = (&self.bodies, &self.size);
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
        let walls = &self.interactions.walls;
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

    /// Steps 4 and 5: contact forces on the spheres, summed per body with gravity and the
    /// external forces.
    fn forces(&mut self, external: &dyn ExternalForces, dt: Real) {
        let candidates = self.hull_candidates();
        // Composite floes: those whose spheres take part in contacts (listed, or near the
        // hull), ascending; the others feel no contact force in this step.
        let mut touching: Vec<u32> = Vec::new();
        let mut plate_forces = if self.plates.is_some() {
            let (forces, stats) = self.plate_forces(dt);
            self.stats = stats;
            Some(forces)
        } else {
            touching = self.listed_active();
            if let Some(c) = &candidates {
                let mut near: Vec<u32> = c.iter().map(|&i| self.sphere_body[i as usize]).collect();
                near.dedup();
                near.retain(|&k| !self.listed[k as usize]);
                self.pose_floes(&near);
                touching.extend(near);
                touching.sort_unstable();
            }
            self.count_contacts(&touching);
            let ranges = self.sphere_ranges(&touching);
            self.stats = compute_forces(
                &mut self.spheres,
                &mut self.list,
                &mut self.wall_history,
                &self.near_walls,
                &self.interactions,
                dt,
                ForceOptions {
                    sleeping: self.mask.as_ref(),
                    shares: Some(ContactShares {
                        sphere_body: &self.sphere_body,
                        per_body: &self.contacts,
                    }),
                    ranges: Some(&ranges),
                },
            );
            None
        };
        let mut contact_energy = self.stats.energy;
        let mut ship_w = 0.0;
        if let Some(candidates) = candidates {
            if self.plates.is_some() {
                self.pose_spheres(&candidates);
            }
            let hull = self.hull.as_ref().expect("a hull");
            let (forces, loads) = add_mesh_forces(
                &self.spheres,
                &mut self.hull_history,
                hull,
                dt,
                &candidates,
                &self.hull_touched,
                Some((&self.sphere_body, &self.body_spheres)),
            );
            contact_energy.add(&forces.energy, 1.0);
            ship_w = forces.ship_power_w;
            self.hull_forces = forces;
            self.hull_touched = loads.iter().map(|l| l.sphere).collect();
            for l in loads {
                let i = l.sphere as usize;
                match &mut plate_forces {
                    // Rounded plates meet the hull through their spheres; the plate sums.
                    Some(pf) => {
                        let k = self.sphere_body[i] as usize;
                        let arm = self.spheres.x[i] - self.bodies.x[k];
                        pf[k].0 += l.force;
                        pf[k].1 += l.torque + arm.cross(&l.force);
                    }
                    None => {
                        self.spheres.f[i] += l.force;
                        self.spheres.t[i] += l.torque;
                    }
                }
            }
        }
        self.energy.rates = StageRates::of(&contact_energy, ship_w);
        self.energy.stored_j = contact_energy.stored_j;
        let s = &self.spheres;
        let (body_spheres, gravity, time) = (&self.body_spheres, self.gravity, self.time);
        let bodies = &self.bodies;
        // The external forces are evaluated every `external_every` steps (and for floes just
        // woken), and held in between.
        let evaluate = self.at_coupling_step();
        let held = &self.held;
        let stale = &self.held_stale;
        let coasting = &self.coasting;
        // Per floe stepped: total force and torque, and the external part if evaluated
        // afresh. At an evaluation the coasting floes get their force for the next interval.
        let which: Cow<'_, [u32]> = if evaluate && self.coasting_n > 0 {
            Cow::Owned(
                (0..bodies.len() as u32)
                    .filter(|&k| self.active[k as usize] || coasting[k as usize])
                    .collect(),
            )
        } else {
            Cow::Borrowed(&self.active_list)
        };
        type Sum = (Vector3, Vector3, Option<(Vector3, Vector3, ExternalParts)>);
        let sums: Vec<Sum> = which
            .par_iter()
            .with_min_len(16)
            .map(|&k| {
                let k = k as usize;
                if coasting[k] {
                    // Its force over the interval: gravity and the fluid, no contact.
                    let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
                    let mut parts = ExternalParts::default();
                    external.add_parts(bodies, k, time, &mut f, &mut t, &mut parts);
                    return (f + gravity * bodies.mass[k], t, Some((f, t, parts)));
                }
                let (mut force, torque) = match &plate_forces {
                    Some(pf) => pf[k],
                    None if touching.binary_search(&(k as u32)).is_err() => {
                        (Vector3::zeros(), Vector3::zeros())
                    }
                    None => {
                        let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
                        for i in body_spheres[k]..body_spheres[k + 1] {
                            force += s.f[i];
                            torque += s.t[i] + (s.x[i] - bodies.x[k]).cross(&s.f[i]);
                        }
                        (force, torque)
                    }
                };
                force += gravity * bodies.mass[k];
                let fresh = (evaluate || stale[k]).then(|| {
                    let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
                    let mut parts = ExternalParts::default();
                    external.add_parts(bodies, k, time, &mut f, &mut t, &mut parts);
                    (f, t, parts)
                });
                let (fe, te) = fresh.map_or(held[k], |(f, t, _)| (f, t));
                (force + fe, torque + te, fresh)
            })
            .collect();
        for (&k, (f, t, fresh)) in which.iter().zip(sums) {
            let k = k as usize;
            self.bodies.f[k] = f;
            self.bodies.t[k] = t;
            if let Some((f, t, parts)) = fresh {
                self.held[k] = (f, t);
                self.held_parts[k] = parts;
                self.held_stale[k] = false;
            }
        }
    }

    /// Puts the spheres `which` where their floes are.
    fn pose_spheres(&mut self, which: &[u32]) {
        let b = &self.bodies;
        let s = &mut self.spheres;
        for &i in which {
            let i = i as usize;
            let k = self.sphere_body[i] as usize;
            let arm = b.q[k] * self.sphere_offset[i];
            s.x[i] = b.x[k] + arm;
            s.v[i] = b.v[k] + b.w[k].cross(&arm);
            s.w[i] = b.w[k];
            s.mass[i] = b.mass[k];
        }
    }

    /// Brings coasting floe `k` to the current time, moving it by the steps of its interval so
    /// far in one kick-drift-kick with its constant force, and makes it active.
    fn catch_up(&mut self, k: usize) {
        let dt = self.coast_steps as Real * self.dt;
        let b = &mut self.bodies;
        if dt > 0.0 {
            let (gravity, parts) = (self.gravity, self.held_parts[k]);
            let mut tally = |b: &BodySet| {
                let p = kick_power(b, k, 0.5 * dt, gravity, &parts);
                let e = &mut self.energy;
                e.kick_work_j += p[0] * (0.5 * dt);
                e.gravity_buoyancy_work_j += p[1] * (0.5 * dt);
                e.water_work_j += p[2] * (0.5 * dt);
            };
            tally(b);
            let a = b.f[k] / b.mass[k];
            b.v[k] += a * (0.5 * dt);
            b.l[k] += b.t[k] * (0.5 * dt);
            b.x[k] += b.v[k] * dt;
            let (q, w) = free_rotation(b.q[k], b.l[k], b.inertia[k], dt);
            b.q[k] = q;
            b.w[k] = w;
            tally(b);
            b.v[k] += a * (0.5 * dt);
            b.l[k] += b.t[k] * (0.5 * dt);
        }
        // Active again once the masks are refreshed (the caller's part).
        self.coasting[k] = false;
        self.moved_since_check.push(k as u32);
        // Its spheres and plate where it now is.
        let spheres: Vec<u32> =
            (self.body_spheres[k] as u32..self.body_spheres[k + 1] as u32).collect();
        self.pose_spheres(&spheres);
        if let Some(p) = &mut self.plates
            && p.shapes.len() == self.bodies.len()
        {
            p.shapes[k] = plate_shape(&self.bodies, &self.size, k);
        }
    }

    /// At the end of a coupling interval: brings the coasting floes to the current time (a
    /// calm one may fall asleep), then chooses the floes that coast through the next interval
    /// (see [`super::coasting`]).
    fn choose_coasting(&mut self) {
        let Some(margin) = self.coast_margin_m else {
            return;
        };
        let interval_s = self.coast_steps as Real * self.dt;
        for k in 0..self.bodies.len() {
            if self.coasting[k] {
                self.catch_up(k);
                if let Some(rule) = self.sleep {
                    self.calm_time[k] = if self.is_calm(k, &rule) {
                        self.calm_time[k] + interval_s
                    } else {
                        0.0
                    };
                    if self.calm_time[k] >= rule.duration_s {
                        self.fall_asleep(k);
                    }
                }
            }
        }
        self.coast_steps = 0;
        let tau = self.external_every.max(1) as Real * self.dt;
        let b = &self.bodies;
        let hull = self.hull.as_ref();
        let hull_speed = hull.map_or(0.0, |h| h.max_point_speed());
        let spin = |k: usize| b.w[k].norm() * 0.5 * self.size[k].norm();
        let fastest = (0..b.len())
            .filter(|&k| self.awake[k])
            .map(|k| b.v[k].norm() + spin(k))
            .fold(0.0, Real::max);
        let v_cap = 2.0 * (hull_speed + fastest);
        let on_hull = self.floes_on_hull();
        let walls = &self.interactions.walls;
        let floes: Vec<CoastFloe> = (0..b.len())
            .map(|k| {
                let reach = 0.5 * self.size[k].norm();
                let speed = b.v[k].norm() + spin(k) + (b.f[k] / b.mass[k]).norm() * tau;
                let closing = (speed + v_cap) * tau + margin;
                // A sleeping floe is farther from the hull than the margin that wakes one.
                let may_reach =
                    self.awake[k] || self.sleep.is_none_or(|r| closing >= r.hull_margin_m);
                let near_hull = on_hull.binary_search(&(k as u32)).is_ok()
                    || may_reach && hull.is_some_and(|h| h.within(&b.x[k], reach + closing));
                let eligible = self.awake[k]
                    && !self.in_contact[k]
                    && !near_hull
                    && walls.iter().all(|w| w.distance(&b.x[k]) > reach + closing);
                CoastFloe {
                    x: b.x[k],
                    q: b.q[k],
                    speed_mps: speed,
                    near_hull,
                    size: self.size[k],
                    eligible,
                }
            })
            .collect();
        self.coasting = choose_coasting(&floes, tau, v_cap, margin);
        self.refresh_mask();
    }

    /// The spheres that may touch the hull in this step, ascending: those of the awake floes
    /// near it, and those that touched it in the last step (so that a floe pushed deep in is
    /// still seen). The spheres near the hull are found when the external forces are
    /// evaluated: first the floes whose centre is within their bounding radius of the hull's
    /// surface plus the distance they and the hull can close before the next search (taken as
    /// twice the fastest hull point's and the fastest floe's speeds over that interval), then
    /// those floes' spheres within their radius plus that distance.
    fn hull_candidates(&mut self) -> Option<Vec<u32>> {
        let hull = self.hull.as_ref()?;
        let b = &self.bodies;
        let every = self.external_every.max(1);
        if self.at_coupling_step() || self.hull_near.is_none() {
            let fastest = self
                .active_list
                .iter()
                .map(|&k| k as usize)
                .map(|k| b.v[k].norm() + b.w[k].norm() * 0.5 * self.size[k].norm())
                .fold(0.0, Real::max);
            let slack = 2.0 * (hull.max_point_speed() + fastest) * every as Real * self.dt;
            let (size, body_spheres) = (&self.size, &self.body_spheres);
            let (offset, radius) = (&self.sphere_offset, &self.spheres.radius);
            self.hull_near = Some(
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
        }
        let sphere_body = &self.sphere_body;
        let mut near: Vec<u32> = self
            .hull_near
            .iter()
            .flatten()
            .copied()
            .filter(|&i| self.active[sphere_body[i as usize] as usize])
            .collect();
        if !self.hull_touched.is_empty() {
            near.extend_from_slice(&self.hull_touched);
            near.sort_unstable();
            near.dedup();
        }
        Some(near)
    }

    /// Counts, for each of the floes `floes` (ascending), the sphere contacts it shares with
    /// each other floe and its spheres touching each wall (see [`ContactShares`]), and whether
    /// it touches anything. Both counts of a pair are the same seen from either floe, so the pair
    /// forces stay exactly opposite.
    fn count_contacts(&mut self, floes: &[u32]) {
        let s = &self.spheres;
        let (offsets, index) = (&self.list.offsets, &self.list.index);
        let (sphere_body, body_spheres) = (&self.sphere_body, &self.body_spheres);
        let walls = &self.interactions.walls;
        let near_walls = &self.near_walls;
        let touching = |i: usize, j: usize| {
            let reach = s.radius[i] + s.radius[j];
            (s.x[i] - s.x[j]).norm_squared() < reach * reach
        };
        let counted: Vec<ClumpContacts> = floes
            .par_iter()
            .with_min_len(16)
            .map(|&a| {
                let a = a as usize;
                let mut pairs: Vec<(u32, u16)> = Vec::new();
                let mut on_walls = [0u16; MAX_WALLS];
                for i in body_spheres[a]..body_spheres[a + 1] {
                    for &j in &index[offsets[i]..offsets[i + 1]] {
                        if touching(i, j as usize) {
                            let b = sphere_body[j as usize];
                            match pairs.iter_mut().find(|p| p.0 == b) {
                                Some(p) => p.1 += 1,
                                None => pairs.push((b, 1)),
                            }
                        }
                    }
                    let mut mask = near_walls[i];
                    while mask != 0 {
                        let k = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        if walls[k].distance(&s.x[i]) < s.radius[i] {
                            on_walls[k] += 1;
                        }
                    }
                }
                (pairs, on_walls)
            })
            .collect();
        for (&a, c) in floes.iter().zip(counted) {
            let a = a as usize;
            self.in_contact[a] = !c.0.is_empty() || c.1.iter().any(|&n| n > 0);
            self.contacts[a] = c;
        }
    }

    /// Contact forces and torques (about the centre) of the rounded plates on each floe: plate
    /// pairs and plate corners against the walls. Each floe sums over its own neighbour row, in
    /// order, so the result does not depend on the thread count.
    fn plate_forces(&mut self, dt: Real) -> (Vec<(Vector3, Vector3)>, ForceStats) {
        let p = self.plates.as_mut().expect("plate model");
        let b = &self.bodies;
        let size = &self.size;
        let inter = &self.interactions;
        let awake = active_of(&self.sleep, &self.coast_margin_m, &self.active);
        // Each moving floe's core and the bounding box of its rounded plate, once per step.
        let shape = |k: usize| plate_shape(b, size, k);
        if p.shapes.len() != b.len() {
            p.shapes = (0..b.len()).into_par_iter().map(shape).collect();
        } else {
            let moved: Vec<_> = self
                .active_list
                .par_iter()
                .with_min_len(64)
                .map(|&k| shape(k as usize))
                .collect();
            for (&k, shape) in self.active_list.iter().zip(moved) {
                p.shapes[k as usize] = shape;
            }
        }
        let plates = &p.shapes;
        let plate = |k: usize| plates[k].0;
        let boxes_meet = |i: usize, j: usize| {
            let (a, b) = (&plates[i], &plates[j]);
            (0..3).all(|d| a.1[d] <= b.2[d] && b.1[d] <= a.2[d])
        };
        let (offsets, index) = (&p.list.offsets, &p.list.index);
        let (woken, any_woken) = (&p.woken, &p.any_woken);
        let near_walls = &p.near_walls;
        // The active floes' history rows.
        let active = &self.active_list;
        let rows = disjoint_mut(
            &mut p.list.history,
            active
                .iter()
                .map(|&k| offsets[k as usize]..offsets[k as usize + 1]),
        );
        let wall_rows = disjoint_mut(
            &mut p.wall_history,
            active.iter().map(|&k| k as usize..k as usize + 1),
        );
        let per_floe: Vec<((Vector3, Vector3), ForceStats, bool)> = active
            .iter()
            .zip(rows)
            .zip(wall_rows)
            .collect::<Vec<_>>()
            .into_par_iter()
            .with_min_len(8)
            .map(|((&i, row), wall_hist)| {
                let (i, wall_hist) = (i as usize, &mut wall_hist[0]);
                let mut stats = ForceStats::default();
                let mut touching = false;
                let pi = plate(i);
                let r = 0.5 * size[i].z;
                let (xi, vi, wi, mi) = (b.x[i], b.v[i], b.w[i], b.mass[i]);
                let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
                let mut contacts = [PlateContact::default(); MAX_PLATE_CONTACTS];
                for (slot, &j) in row.iter_mut().zip(&index[offsets[i]..offsets[i + 1]]) {
                    let j = j as usize;
                    let n = if boxes_meet(i, j) {
                        plate_plate(&pi, &plate(j), r.max(0.5 * size[j].z), &mut contacts)
                    } else {
                        0
                    };
                    if n == 0 {
                        if !slot.is_empty() {
                            *slot = PlateHistory::default();
                        }
                        continue;
                    }
                    touching = true;
                    // A pair of moving floes is evaluated from both sides.
                    let mut share = 0.5;
                    if awake.is_some_and(|a| !a[j]) {
                        woken[j].store(true, Ordering::Relaxed);
                        any_woken.store(true, Ordering::Relaxed);
                        share = 1.0;
                    }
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
                        stats.energy.add(&cf.energy, share);
                        stats.max_overlap_m = stats.max_overlap_m.max(c.overlap);
                        if i < j {
                            stats.sphere_contacts += 1;
                        }
                    }
                    slot.set(&kept[..n]);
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
        let mut stats = ForceStats::default();
        let mut forces = vec![(Vector3::zeros(), Vector3::zeros()); b.len()];
        for (&k, (f, s, touching)) in self.active_list.iter().zip(per_floe) {
            let k = k as usize;
            self.in_contact[k] = touching;
            forces[k] = f;
            stats = ForceStats::merged(stats, s);
        }
        (forces, stats)
    }

    /// One step with external forces `external`.
    pub fn step_with(&mut self, external: &dyn ExternalForces) -> Result<(), Blowup> {
        let dt = self.dt;
        let mut seconds = self.seconds;
        seconds.time(Stage::Integrate, || {
            let only = active_of(&self.sleep, &self.coast_margin_m, &self.active_list);
            self.energy.add_rates(0.5 * dt);
            self.energy
                .add_kick(&self.bodies, 0.5 * dt, only, self.gravity, &self.held_parts);
            kick(&mut self.bodies, 0.5 * dt, only);
            drift(&mut self.bodies, dt, only);
            let listed = self.listed_active();
            self.pose_floes(&listed);
        });
        seconds.time(Stage::BroadPhase, || {
            // Only the floes that moved since the last check: the active ones and those just
            // brought back from coasting.
            let moved = || -> Cow<'_, [u32]> {
                if self.moved_since_check.is_empty() {
                    return Cow::Borrowed(&self.active_list);
                }
                let mut moved = self.active_list.clone();
                moved.extend_from_slice(&self.moved_since_check);
                moved.sort_unstable();
                moved.dedup();
                Cow::Owned(moved)
            };
            let stale = self.list_stale
                || match &self.plates {
                    Some(p) if self.active_mask().is_some() => {
                        let moved: Vec<Range<usize>> = moved()
                            .iter()
                            .map(|&k| k as usize..k as usize + 1)
                            .collect();
                        p.list.needs_rebuild_of(&self.bodies.x, &moved)
                    }
                    Some(p) => p.list.needs_rebuild(&self.bodies.x),
                    None if self.list.built_at.len() != self.spheres.len() => true,
                    None => self.moved_half_skin(&moved()),
                };
            if stale {
                self.rebuild();
            }
            self.moved_since_check.clear();
        });
        self.time += dt;
        seconds.time(Stage::Forces, || self.forces(external, dt));
        seconds.time(Stage::Integrate, || {
            let only = active_of(&self.sleep, &self.coast_margin_m, &self.active_list);
            self.energy.add_rates(0.5 * dt);
            self.energy
                .add_kick(&self.bodies, 0.5 * dt, only, self.gravity, &self.held_parts);
            kick(&mut self.bodies, 0.5 * dt, only);
        });
        self.steps += 1;
        self.coast_steps += 1;
        self.awake_body_steps += self.awake_n as u64;
        let result = seconds.time(Stage::Checks, || self.check());
        if self.sleep.is_some() {
            seconds.time(Stage::Sleep, || self.update_sleep(external));
        }
        if self.coast_margin_m.is_some() {
            self.coasting_body_steps += self.coasting_n as u64;
            if self.at_coupling_step() {
                seconds.time(Stage::Sleep, || self.choose_coasting());
            }
        }
        self.seconds = seconds;
        result
    }

    /// Puts calm floes to sleep and wakes the ones touched or disturbed in this step.
    fn update_sleep(&mut self, external: &dyn ExternalForces) {
        let Some(rule) = self.sleep else { return };
        let mut changed = false;
        let mut woken = Vec::new();
        if let Some(mask) = &self.mask
            && mask.any_woken.swap(false, Ordering::Relaxed)
        {
            for (i, flag) in mask.woken.iter().enumerate() {
                if flag.load(Ordering::Relaxed) {
                    flag.store(false, Ordering::Relaxed);
                    woken.push(self.sphere_body[i] as usize);
                }
            }
        }
        if let Some(p) = &self.plates
            && p.any_woken.swap(false, Ordering::Relaxed)
        {
            for (k, flag) in p.woken.iter().enumerate() {
                if flag.load(Ordering::Relaxed) {
                    flag.store(false, Ordering::Relaxed);
                    woken.push(k);
                }
            }
        }
        // The floes that start taking part in the steps now.
        let mut joining = Vec::new();
        for k in woken {
            if self.coasting[k] {
                // Touched while coasting: the choice's bound failed. Bring it to now.
                self.catch_up(k);
                self.coast_violations += 1;
                joining.push(k);
            } else if self.wake(k) {
                joining.push(k);
            }
        }
        // The flow and the hull's approach wake floes; both change slowly, so they are looked
        // at when the external forces are evaluated.
        if self.at_coupling_step() {
            let b = &self.bodies;
            let hull = self.hull.as_ref();
            let disturbed: Vec<usize> = (0..b.len())
                .into_par_iter()
                .filter(|&k| {
                    !self.awake[k]
                        && (hull.is_some_and(|h| {
                            h.near_box(&b.x[k], 0.5 * self.size[k].norm() + rule.hull_margin_m)
                        }) || external.wakes(b, k, self.time))
                })
                .collect();
            for k in disturbed {
                if self.wake(k) {
                    joining.push(k);
                }
            }
        }
        changed |= !joining.is_empty();
        let on_hull = self.floes_on_hull();
        let touching_hull = |k: usize| on_hull.binary_search(&(k as u32)).is_ok();
        let mut falling_asleep = Vec::new();
        // The active floes and those joining them (coasting ones are looked at when their
        // interval ends).
        let mut looked: Vec<usize> = self.active_list.iter().map(|&k| k as usize).collect();
        if !joining.is_empty() {
            looked.extend(joining);
            looked.sort_unstable();
            looked.dedup();
        }
        for k in looked {
            if self.is_calm(k, &rule) && !touching_hull(k) {
                self.calm_time[k] += self.dt;
            } else {
                self.calm_time[k] = 0.0;
            }
            if self.calm_time[k] >= rule.duration_s {
                falling_asleep.push(k);
            }
        }
        for k in falling_asleep {
            self.fall_asleep(k);
            changed = true;
        }
        if changed {
            self.refresh_mask();
        }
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

    /// The last snapshot that passed the checks.
    pub fn last_good_state(&self) -> Option<&FloeSnapshot> {
        self.last_good.as_ref()
    }

    fn check(&mut self) -> Result<(), Blowup> {
        let b = &self.bodies;
        let limit2 = RUNAWAY_SPEED_MPS * RUNAWAY_SPEED_MPS;
        // Only the floes that moved can have gone bad.
        let bad = self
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
        let duration =
            |pair: &MaterialPair, m_star: Real, r_star: Real| pair.contact_time(m_star, r_star, v);
        let mut contact = duration(
            &self.interactions.sphere_sphere,
            0.5 * lightest,
            0.5 * r_min,
        )
        .min(duration(&self.interactions.sphere_wall, lightest, r_min));
        if let Some(hull) = &self.hull {
            contact = contact.min(duration(&hull.pair, lightest, r_min));
        }
        StepLimits::new(rayleigh, contact)
    }

    /// The state to save for a restart (see [`FloeSimState`]).
    pub fn save_state(&self) -> FloeSimState {
        let (b, s) = (&self.bodies, &self.spheres);
        FloeSimState {
            x: b.x.clone(),
            q: b.q.clone(),
            v: b.v.clone(),
            l: b.l.clone(),
            w: b.w.clone(),
            f: b.f.clone(),
            t: b.t.clone(),
            sphere_x: s.x.clone(),
            sphere_v: s.v.clone(),
            sphere_w: s.w.clone(),
            sphere_f: s.f.clone(),
            sphere_t: s.t.clone(),
            sphere_mass: s.mass.clone(),
            list: self.list.clone(),
            wall_history: self.wall_history.clone(),
            near_walls: self.near_walls.clone(),
            hull_history: self.hull_history.clone(),
            plate_list: self.plates.as_ref().map(|p| p.list.clone()),
            plate_wall_history: self
                .plates
                .as_ref()
                .map_or(Vec::new(), |p| p.wall_history.clone()),
            plate_near_walls: self
                .plates
                .as_ref()
                .map_or(Vec::new(), |p| p.near_walls.clone()),
            dt: self.dt,
            time: self.time,
            steps: self.steps,
            seconds: self.seconds,
            awake: self.awake.clone(),
            calm_time: self.calm_time.clone(),
            awake_body_steps: self.awake_body_steps,
            external_every: self.external_every,
            held: self.held.clone(),
            held_stale: self.held_stale.clone(),
            hull_touched: self.hull_touched.clone(),
            hull_near: self.hull_near.clone(),
            coasting: self.coasting.clone(),
            in_contact: self.in_contact.clone(),
            coast_steps: self.coast_steps,
            coast_violations: self.coast_violations,
            coasting_body_steps: self.coasting_body_steps,
            moved_since_check: self.moved_since_check.clone(),
            list_stale: self.list_stale,
            built_pose: self.built_pose.clone(),
            held_parts: self.held_parts.clone(),
            energy: self.energy,
        }
    }

    /// Continues from `state`, saved from a simulation built the same way (same floes, same
    /// model); refused when the counts do not match.
    pub fn restore_state(&mut self, state: FloeSimState) -> Result<(), String> {
        let (nb, ns) = (self.bodies.len(), self.spheres.len());
        if state.x.len() != nb || state.sphere_x.len() != ns {
            return Err(format!(
                "the saved state has {} floes and {} spheres, this field {nb} and {ns}",
                state.x.len(),
                state.sphere_x.len()
            ));
        }
        if state.plate_list.is_some() != self.plates.is_some() {
            return Err("the saved state is of the other floe model".into());
        }
        let b = &mut self.bodies;
        (b.x, b.q, b.v, b.l, b.w, b.f, b.t) = (
            state.x, state.q, state.v, state.l, state.w, state.f, state.t,
        );
        let s = &mut self.spheres;
        (s.x, s.v, s.w, s.f, s.t, s.mass) = (
            state.sphere_x,
            state.sphere_v,
            state.sphere_w,
            state.sphere_f,
            state.sphere_t,
            state.sphere_mass,
        );
        self.list = state.list;
        self.wall_history = state.wall_history;
        self.near_walls = state.near_walls;
        self.hull_history = state.hull_history;
        if let (Some(p), Some(list)) = (self.plates.as_mut(), state.plate_list) {
            p.list = list;
            p.wall_history = state.plate_wall_history;
            p.near_walls = state.plate_near_walls;
            // Recomputed from the poses at the next step, as they were made.
            p.shapes = Vec::new();
        }
        self.dt = state.dt;
        self.time = state.time;
        self.steps = state.steps;
        self.seconds = state.seconds;
        self.awake = state.awake;
        self.calm_time = state.calm_time;
        self.awake_body_steps = state.awake_body_steps;
        self.external_every = state.external_every;
        self.held = state.held;
        self.held_stale = state.held_stale;
        self.hull_touched = state.hull_touched;
        self.hull_near = state.hull_near;
        self.coasting = state.coasting;
        self.in_contact = state.in_contact;
        self.coast_steps = state.coast_steps;
        self.coast_violations = state.coast_violations;
        self.coasting_body_steps = state.coasting_body_steps;
        self.moved_since_check = state.moved_since_check;
        self.list_stale = state.list_stale;
        self.built_pose = state.built_pose;
        self.held_parts = state.held_parts;
        self.held_parts.resize(nb, ExternalParts::default());
        self.energy = state.energy;
        self.refresh_listed();
        self.last_good = None;
        self.refresh_mask();
        Ok(())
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

/// Read-only views of the floes' state for the frames packice writes (see
/// [`crate::output::vtk`]).
impl FloeSim {
    /// Whether floe `k` is coasting through the current coupling interval (a coasting floe
    /// is awake, and moved by its held force alone).
    pub fn is_coasting(&self, k: usize) -> bool {
        self.coasting.get(k).copied().unwrap_or(false)
    }

    /// The contact force on floe `k` in the last force stage, N: the sum of its contacts with
    /// other floes, the walls and the hull (its total force less gravity and the held
    /// external force). Zero for a floe the stage did not step (asleep, coasting, or woken
    /// after it).
    pub fn contact_force(&self, k: usize) -> Vector3 {
        let stepped = self.active.get(k).copied().unwrap_or(false)
            && !self.coasting[k]
            && !self.held_stale[k];
        if !stepped {
            return Vector3::zeros();
        }
        self.bodies.f[k] - self.gravity * self.bodies.mass[k] - self.held[k].0
    }
}
