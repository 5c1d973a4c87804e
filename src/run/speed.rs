//! One speed of a resistance run: the ship sails from open water through the ice at a
//! prescribed surge speed (heave and pitch as the scene says), the floes feel the water of the
//! scene's flow model, and the ship-ice contact force is recorded.
//!
//! Each DEM step: pose the hull collider from the ship's state (carried along at the ship's
//! velocity between ship steps) -> one DEM step of the floes with the fluid forces; every
//! [`SHIP_STEP_S`] the ship's body steps with the mean ice force and moment of those DEM
//! steps.

use std::time::Instant;

use serde::Serialize;

use super::world;
use crate::dem::walls::Wall;
use crate::fluid::floe_forces::{FloeFluidForces, HydroCoefficients};
use crate::fluid::hull_flow::HullFlow;
use crate::fluid::panel::{PanelSolution, wetted_panels};
use crate::fluid::{FlowField, StillWater};
use crate::hull::ShipHull;
use crate::hydrostatics::Particulars;
use crate::ice_field::IceField;
use crate::math::{Pose, Real, Vector3};
use crate::scene::{DEFAULT_KG_FRACTION_OF_DEPTH, Flow, Scene};
use crate::ship::ShipBody;
use crate::stats::{MeanWithInterval, block_average};
use crate::{Error, Result};

/// Time step of the ship's body, s (the DEM sub-cycles inside it).
pub const SHIP_STEP_S: Real = 1e-3;

/// One recorded instant.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Sample {
    /// Time, s.
    pub t_s: Real,
    /// x of the bow, m.
    pub bow_x_m: Real,
    /// Heave of G from rest, m.
    pub heave_m: Real,
    /// Pitch, rad (bow down positive).
    pub pitch_rad: Real,
    /// Ice force on the hull, N.
    pub ice_force_n: [Real; 3],
    /// Its moment about G, N m.
    pub ice_moment_nm: [Real; 3],
    /// Sphere-hull contacts.
    pub hull_contacts: usize,
    /// Floes awake.
    pub floes_awake: usize,
    /// Wall time since the start of this speed, s.
    pub wall_s: Real,
}

/// The outcome of one speed.
#[derive(Clone, Debug, Serialize)]
pub struct SpeedRun {
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// Recorded samples.
    pub samples: Vec<Sample>,
    /// Mean ice resistance (-x force on the hull) with its 95 % interval over the window.
    pub ice_resistance_n: Option<MeanWithInterval>,
    /// Averaging window (start, end), s.
    pub window_s: (Real, Real),
    /// DEM steps.
    pub steps: usize,
    /// Time step, s.
    pub dt_s: Real,
    /// Wall time, s.
    pub wall_s: Real,
    /// Largest sphere-hull overlap, m.
    pub max_hull_overlap_m: Real,
    /// Floes at the end (conserved).
    pub floes: usize,
}

/// Runs the scene's ship at `speed` through `field` for `duration_s` (or until the stern has
/// left the ice), recording every `record_every` steps.
pub fn run_speed(
    scene: &Scene,
    hull: &ShipHull,
    field: &IceField,
    speed: Real,
    duration_s: Option<Real>,
    record_every: usize,
) -> Result<SpeedRun> {
    let ship_cfg = scene
        .ship
        .as_ref()
        .ok_or_else(|| Error::Setup("the scene has no [ship]".into()))?;
    let rho = scene.water.density_kg_m3.get();
    let (lo, hi) = hull.mesh.bounds();
    let kg = ship_cfg
        .kg_m
        .map_or(DEFAULT_KG_FRACTION_OF_DEPTH * hull.depth_m, |k| k.get());
    let particulars = Particulars {
        lpp_m: hull.lpp_m,
        beam_m: hull.beam_m,
    };
    let body = ShipBody::floating_at_design(
        &hull.mesh,
        particulars,
        hull.draft_m,
        kg,
        rho,
        ship_cfg.dof.clone(),
        speed,
        0.1,
    );
    let ap_x = ship_cfg.start_bow_x_m.get() - hi.x;
    let mut state = body.at_rest(ap_x);
    state.v.x = speed;

    let collider = world::hull_collider(scene, hull)?;
    let walls: Vec<Wall> = world::tank_walls(scene);
    let mut sim = world::floe_sim(scene, field, walls, Some(collider), |_| Vector3::zeros());
    sim.enable_sleeping(Default::default());
    let ice = world::ice_elastic(scene);
    let limits = sim.step_limits(ice.youngs_modulus_pa, ice.poisson_ratio, 2.0 * speed);
    sim.dt = match scene.time.dt_s {
        Some(dt) => limits
            .check(dt.get())
            .map_err(|e| Error::Setup(format!("time.dt_s: {e}")))?,
        None => limits.automatic(scene.time.dt_safety_factor.get()),
    };
    let coefficients = HydroCoefficients::from(&scene.ice.hydrodynamics);
    let depth = 0.5 * field.spec.thickness_m;
    let flow: Box<dyn FlowField> = match &scene.flow {
        Flow::Still => Box::new(StillWater),
        Flow::Potential => {
            let panels = wetted_panels(&world::panel_mesh(hull)?, hull.draft_m);
            let solution = PanelSolution::solve(panels, true);
            Box::new(HullFlow::new(&solution, speed, ap_x, depth, 1.5, 0.05))
        }
        Flow::Openfoam { .. } => {
            return Err(Error::Setup(
                "flow model `openfoam` runs in the coupled mode, not in `packice run`".into(),
            ));
        }
    };
    let water = FloeFluidForces::new(&sim, DynFlow(flow.as_ref()), rho, coefficients);

    let ice_start = field.spec.area.min.x;
    let ice_end = field.spec.area.max.x;
    let length = hi.x - lo.x;
    let end_time = duration_s.unwrap_or((ice_end + length - ship_cfg.start_bow_x_m.get()) / speed);
    // The window: the whole hull in the ice, until the bow leaves it.
    let window = (
        (ice_start + length - ship_cfg.start_bow_x_m.get()) / speed,
        ((ice_end - ship_cfg.start_bow_x_m.get()) / speed).min(end_time),
    );
    let start = Instant::now();
    let mut samples = Vec::new();
    let mut resistance = Vec::new();
    let mut max_overlap: Real = 0.0;
    let steps = (end_time / sim.dt).ceil() as usize;
    let g0 = state.g;
    // The ship's heave and pitch are slow (periods near a second): its body is stepped every
    // `sub` DEM steps with the mean ice load of those steps, and the hull is carried along at
    // the ship's velocity in between.
    let sub = ((SHIP_STEP_S / sim.dt).floor() as usize).max(1);
    let (mut f_sum, mut m_sum) = (Vector3::zeros(), Vector3::zeros());
    let mut since_ship = 0usize;
    for step in 0..steps {
        let lead = state.v * (since_ship as Real * sim.dt);
        let rotation = body.rotation(&state);
        let origin = body.to_tank(&state, &Vector3::zeros()) + lead;
        let hull_c = sim.hull.as_mut().expect("run has a hull");
        hull_c.pose = Pose::from_parts(origin.into(), rotation);
        hull_c.velocity = state.v + state.w.cross(&(origin - state.g - lead));
        hull_c.angular_velocity = state.w;
        sim.step_with(&water)
            .map_err(|e| Error::Blowup(e.to_string()))?;
        let f = sim.hull_forces.force;
        let m_g = sim.hull_forces.moment + (origin - state.g - lead).cross(&f);
        max_overlap = max_overlap.max(sim.hull_forces.max_overlap_m);
        f_sum += f;
        m_sum += m_g;
        since_ship += 1;
        if since_ship == sub {
            let k = sub as Real;
            body.step(
                &hull.mesh,
                &mut state,
                rho,
                (f_sum / k, m_sum / k),
                k * sim.dt,
            );
            f_sum = Vector3::zeros();
            m_sum = Vector3::zeros();
            since_ship = 0;
        }
        let t = sim.time;
        if t >= window.0 && t <= window.1 {
            resistance.push(-f.x);
        }
        if step % record_every == 0 {
            let lead = state.v * (since_ship as Real * sim.dt);
            samples.push(Sample {
                t_s: t,
                bow_x_m: body.to_tank(&state, &Vector3::new(hi.x, 0.0, 0.0)).x + lead.x,
                heave_m: state.g.z - g0.z,
                pitch_rad: state.angles.y,
                ice_force_n: [f.x, f.y, f.z],
                ice_moment_nm: [m_g.x, m_g.y, m_g.z],
                hull_contacts: sim.hull_forces.contacts,
                floes_awake: sim.awake_count(),
                wall_s: start.elapsed().as_secs_f64(),
            });
        }
    }
    Ok(SpeedRun {
        speed_mps: speed,
        samples,
        ice_resistance_n: block_average(&resistance),
        window_s: window,
        steps,
        dt_s: sim.dt,
        wall_s: start.elapsed().as_secs_f64(),
        max_hull_overlap_m: max_overlap,
        floes: sim.bodies.len(),
    })
}

/// A boxed flow field as a flow field.
struct DynFlow<'a>(&'a dyn FlowField);

impl FlowField for DynFlow<'_> {
    fn sample(&self, p: &Vector3, t: Real) -> crate::fluid::FluidSample {
        self.0.sample(p, t)
    }

    fn moving_at(&self, p: &Vector3, t: Real) -> bool {
        self.0.moving_at(p, t)
    }
}
