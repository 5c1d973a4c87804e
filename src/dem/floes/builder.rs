//! Building a [`FloeSim`] floe by floe: the floes' bodies, the spheres of the composite
//! particle, the floe contact model's stores, and the first forces.

use super::FloeSim;
use super::activity::Activity;
use super::contacts::{FloeContacts, FloeModel};
use super::held::HeldForces;
use super::hull::HullContacts;
use super::pose::FloeSpheres;
use crate::dem::bodies::{BodySet, box_inertia};
use crate::dem::counters::StageSeconds;
use crate::dem::energy::EnergyTally;
use crate::dem::hull_contact::{MeshCollider, MeshForces};
use crate::dem::spheres::{ForceStats, SphereInteractions};
use crate::dem::timestep::floe_contact_mass;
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
        let spheres = FloeSpheres::new(&self.offsets, &self.size);
        let nb = self.bodies.len();
        let contacts = FloeContacts::new(self.model, &self.bodies, &self.size, &spheres, skin);
        let mut contact_scales = (Real::INFINITY, Real::INFINITY);
        for k in 0..nb {
            let s = self.size[k];
            let m = floe_contact_mass(self.bodies.mass[k], s.x, s.y, s.z);
            contact_scales.0 = contact_scales.0.min(m);
            contact_scales.1 = contact_scales.1.min(0.5 * s.z);
        }
        let mut sim = FloeSim {
            hull_contacts: HullContacts::new(spheres.len()),
            activity: Activity::new(nb),
            held: HeldForces::new(nb),
            bodies: self.bodies,
            size: self.size,
            spheres,
            interactions: SphereInteractions {
                gravity: Vector3::zeros(),
                ..interactions
            },
            gravity,
            hull,
            hull_forces: MeshForces::default(),
            stats: ForceStats::default(),
            dt,
            time: 0.0,
            steps: 0,
            seconds: StageSeconds::default(),
            model: self.model,
            contacts,
            last_good: None,
            external_every: 1,
            contact_scales,
            energy: EnergyTally::default(),
        };
        // The first broad phase (a build) and forces, at dt 0.
        sim.activity.list_stale = true;
        sim.broad_phase();
        sim.forces(&(), 0.0);
        // (Their time is the set-up's, not a step's.)
        sim.seconds = StageSeconds::default();
        sim
    }
}
