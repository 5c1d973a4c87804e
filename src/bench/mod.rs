//! The peer DEM benchmark (`../shared/bench/` of the project): LAMMPS/LIGGGHTS granular data
//! files, and the scene they describe run on packice's engine; and the benchmarks of packice's
//! own work: the floe field, a run's stretch in the ice ([`in_ice`]), the coupling's exchange.

pub mod exchange;
pub mod in_ice;
pub mod lammps_data;

use serde::Serialize;

use crate::dem::contact_law::{DampingRule, Elastic, MaterialPair, StiffnessModel};
use crate::dem::counters::StageSeconds;
use crate::dem::sphere_sim::{Blowup, SphereSim};
use crate::dem::spheres::{SphereInteractions, SphereSet};
use crate::dem::walls::Wall;
use crate::math::{Point3, Real, Vector3};
use lammps_data::DataFile;

/// The benchmark's material and run settings (`../shared/bench/PEERS.md`).
pub mod peer {
    use crate::math::Real;
    /// Young's modulus, Pa.
    pub const YOUNGS_MODULUS_PA: Real = 2.0e8;
    /// Poisson's ratio.
    pub const POISSON_RATIO: Real = 0.3;
    /// Restitution (normal and tangential).
    pub const RESTITUTION: Real = 0.5;
    /// Friction, spheres and walls.
    pub const FRICTION: Real = 0.1;
    /// Time step, s.
    pub const DT_S: Real = 2e-5;
    /// Neighbour skin, m.
    pub const SKIN_M: Real = 0.005;
    /// Gravity, m/s^2 (the peer runs use 9.81).
    pub const GRAVITY_MPS2: Real = 9.81;
}

/// What `packice bench` reports.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// The data file.
    pub data: String,
    /// Spheres.
    pub n: usize,
    /// Timed steps.
    pub steps: usize,
    /// Threads of the rayon pool.
    pub threads: usize,
    /// Wall time of the timed loop, s.
    pub loop_s: f64,
    /// n x steps / loop_s.
    pub particle_steps_per_s: f64,
    /// Mean sphere-sphere plus sphere-wall contacts per timed step.
    pub contacts_per_step: f64,
    /// Neighbour-list builds during the timed loop.
    pub neighbour_builds: usize,
    /// Seconds per stage in the timed loop.
    pub stage_seconds: StageSeconds,
    /// End state: translational kinetic energy, J.
    pub translational_ke_j: Real,
    /// End state: rotational kinetic energy, J.
    pub rotational_ke_j: Real,
    /// End state: mean z, m.
    pub mean_z_m: Real,
    /// End state: sphere-sphere contacts.
    pub sphere_sphere_contacts: usize,
}

/// The peer benchmark's sphere system for a data file.
pub fn sphere_sim(data: &DataFile) -> SphereSim {
    let mut spheres = SphereSet::default();
    for a in &data.atoms {
        spheres.push(a.x, a.v, a.w, 0.5 * a.diameter, a.density);
    }
    let e = Elastic {
        youngs_modulus_pa: peer::YOUNGS_MODULUS_PA,
        poisson_ratio: peer::POISSON_RATIO,
    };
    let pair = MaterialPair::new(
        StiffnessModel::HertzMindlin,
        e,
        e,
        peer::FRICTION,
        peer::RESTITUTION,
        peer::RESTITUTION,
        // The peer runs use LIGGGHTS' hertz damping, whose rebound is livelier than e.
        DampingRule::Tsuji,
    );
    // Walls are rigid in LIGGGHTS' fix wall/gran with the same material: the effective modulus
    // is that of two equal materials, as in the peer runs (one material type for all).
    let interactions = SphereInteractions {
        sphere_sphere: pair,
        sphere_wall: pair,
        walls: Wall::open_box(Point3::from(data.lo), Point3::from(data.hi)),
        gravity: Vector3::new(0.0, 0.0, -peer::GRAVITY_MPS2),
    };
    let mut sim = SphereSim::new(spheres, interactions, peer::SKIN_M, peer::DT_S);
    // The peers keep no account of where the contacts' energy goes: neither does this run.
    sim.energy_audit = false;
    sim
}

/// Runs one warm-up step and `steps` timed steps, as the peer runs do.
pub fn run(data: &DataFile, name: &str, steps: usize) -> Result<BenchReport, Blowup> {
    let mut sim = sphere_sim(data);
    sim.step()?;
    let builds0 = sim.list.builds;
    sim.seconds = StageSeconds::default();
    let mut contacts = 0usize;
    let start = std::time::Instant::now();
    for _ in 0..steps {
        sim.step()?;
        contacts += sim.stats.sphere_contacts + sim.stats.wall_contacts;
    }
    let loop_s = start.elapsed().as_secs_f64();
    sim.synchronize();
    let s = &sim.spheres;
    let n = s.len();
    Ok(BenchReport {
        data: name.to_owned(),
        n,
        steps,
        threads: rayon::current_num_threads(),
        loop_s,
        particle_steps_per_s: (n * steps) as f64 / loop_s,
        contacts_per_step: contacts as f64 / steps.max(1) as f64,
        neighbour_builds: sim.list.builds - builds0,
        stage_seconds: sim.seconds,
        translational_ke_j: s.translational_energy(),
        rotational_ke_j: s.rotational_energy(),
        mean_z_m: s.x.iter().map(|p| p.z).sum::<Real>() / n.max(1) as Real,
        sphere_sphere_contacts: sim.stats.sphere_contacts,
    })
}

/// What `packice bench --floes` reports.
#[derive(Clone, Debug, Serialize)]
pub struct FloeBenchReport {
    /// The scene.
    pub scene: String,
    /// Floe model.
    pub floe_model: String,
    /// Floes.
    pub floes: usize,
    /// Spheres of the composite floes.
    pub spheres: usize,
    /// Timed steps.
    pub steps: usize,
    /// Time step (the scene's `time.dt_s`, checked, or the automatic one), s.
    pub dt_s: f64,
    /// Threads of the rayon pool.
    pub threads: usize,
    /// Wall time of the timed loop, s.
    pub loop_s: f64,
    /// floes x steps / loop_s.
    pub floe_steps_per_s: f64,
    /// spheres x steps / loop_s.
    pub sphere_steps_per_s: f64,
    /// Mean sphere contacts (sphere-sphere plus sphere-wall) per step.
    pub contacts_per_step: f64,
    /// Seconds per stage in the timed loop.
    pub stage_seconds: StageSeconds,
    /// Kinetic energy at the end, J.
    pub kinetic_energy_j: Real,
}

/// The scene's ice field as composite floes resting on a dry floor inside walls at the field's
/// edges, agitated with in-plane velocities uniform in +-`agitation_mps` (seeded), and run for
/// `steps` steps of the automatic time step: the DEM cost of a field, without fluid.
pub fn floe_field(
    loaded: &crate::scene::LoadedScene,
    agitation_mps: Real,
    steps: usize,
) -> Result<FloeBenchReport, crate::Error> {
    use crate::ice_field::{self, FieldSpec};
    let scene = &loaded.scene;
    let spec = FieldSpec::from_scene(scene);
    let field = ice_field::generate(&spec, scene.seed)?;
    let mut rng = crate::rng::SeededRng::new(scene.seed ^ 0x5eed);
    let velocities: Vec<Vector3> = (0..field.floes.len())
        .map(|_| {
            Vector3::new(
                agitation_mps * (2.0 * rng.uniform() - 1.0),
                agitation_mps * (2.0 * rng.uniform() - 1.0),
                0.0,
            )
        })
        .collect();
    // On a dry floor at the field's edges: the floes rest at the floor's height.
    let h = spec.thickness_m;
    let area = spec.area;
    let walls = Wall::open_box(
        Point3::new(
            area.min.x,
            area.min.y,
            field.spec.floating_centre_z_m() - 0.5 * h,
        ),
        Point3::new(area.max.x, area.max.y, 1.0),
    );
    let mut sim = crate::run::world::floe_sim(scene, &field, walls, None, |k| velocities[k]);
    let ice = crate::run::world::ice_elastic(scene);
    let floe_model = sim.model;
    let limits = sim.step_limits(
        ice.youngs_modulus_pa,
        ice.poisson_ratio,
        2.0 * agitation_mps,
    );
    sim.dt = match scene.time.dt_s {
        Some(dt) => limits
            .check(dt.get())
            .map_err(|e| crate::Error::Setup(format!("{}: time.dt_s: {e}", loaded.origin)))?,
        None => limits.automatic(scene.time.dt_safety_factor.get()),
    };
    sim.step()
        .map_err(|e| crate::Error::Blowup(e.to_string()))?;
    sim.seconds = StageSeconds::default();
    let mut contacts = 0usize;
    let start = std::time::Instant::now();
    for _ in 0..steps {
        sim.step()
            .map_err(|e| crate::Error::Blowup(e.to_string()))?;
        contacts += sim.stats.sphere_contacts + sim.stats.wall_contacts;
    }
    let loop_s = start.elapsed().as_secs_f64();
    Ok(FloeBenchReport {
        scene: scene.name.clone(),
        floe_model: format!("{floe_model:?}"),
        floes: sim.bodies.len(),
        spheres: sim.spheres.len(),
        steps,
        dt_s: sim.dt,
        threads: rayon::current_num_threads(),
        loop_s,
        floe_steps_per_s: (sim.bodies.len() * steps) as f64 / loop_s,
        sphere_steps_per_s: (sim.spheres.len() * steps) as f64 / loop_s,
        contacts_per_step: contacts as f64 / steps.max(1) as f64,
        stage_seconds: sim.seconds,
        kinetic_energy_j: sim.kinetic_energy(),
    })
}
