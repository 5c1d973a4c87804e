//! One speed of a resistance run: the ship sails from open water through the ice at a
//! prescribed surge speed (heave and pitch as the scene says), the floes feel the water of the
//! scene's flow model, and the ship-ice contact force is recorded.
//!
//! Each DEM step: pose the hull collider from the ship's state (carried along at the ship's
//! velocity between ship steps) -> one DEM step of the floes with the fluid forces. Every
//! `time.fluid_interval_s` (the coupling interval) the fluid forces on the floes are evaluated
//! afresh, the ship's body steps with the mean ice force and moment of the DEM steps since its
//! last step, and one time-series sample is recorded with those means.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::channel::{ChannelReport, FloeTop, channel_report};
use super::floe_water::{self, BoxedFlow};
use super::precision::PrecisionRule;
use super::prepared::Prepared;
use super::speed_record::{Progress, Sample, SpeedRun};
use super::world;
use crate::dem::energy::EnergyAudit;
use crate::dem::floes::{FloeSim, SleepRule};
use crate::dem::walls::Wall;
use crate::fluid::FlowField;
use crate::fluid::floe_forces::FloeFluidForces;
use crate::hull::ShipHull;
use crate::hydrostatics::Particulars;
use crate::ice_field::IceField;
use crate::math::{Pose, Real, Vector3};
use crate::scene::{DEFAULT_KG_FRACTION_OF_DEPTH, Flow, Scene};
use crate::ship::ShipBody;
use crate::stats::block_average;
use crate::{Error, Result};

/// The coasting margin (see [`crate::dem::coasting`]) as a fraction of the ice thickness.
pub const COAST_MARGIN_FRACTION_OF_H: Real = 0.05;

/// How far a stretch's start may lie before the bow's position with the whole hull in the
/// ice, m (the hull's length is measured on its mesh).
const STRETCH_TOLERANCE_M: Real = 1e-6;

/// How an [`SpeedRunner::advance`] call ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Advance {
    /// The speed is done.
    Finished,
    /// The step budget of the call is used up.
    Paused,
    /// The stop flag was raised.
    Stopped,
}

/// One speed, steppable: build it, [`advance`](Self::advance) it (in as many calls as wanted,
/// with checkpoints in between), then [`finish`](Self::finish) it.
pub struct SpeedRunner {
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// The floes.
    pub sim: FloeSim,
    /// The loop's state.
    pub progress: Progress,
    body: ShipBody,
    hull_mesh: crate::hull::HullMesh,
    water: FloeFluidForces<BoxedFlow>,
    rho: Real,
    bow_local_x: Real,
    g0: Vector3,
    window: (Real, Real),
    /// The window as the bow's tank x, m, from (in) to (out), when the scene fixes a stretch.
    stretch: Option<(Real, Real)>,
    precision: Option<PrecisionRule>,
    pub(super) steps: usize,
    sub: usize,
    mass0: Real,
    pub(super) started: Instant,
    length_m: Real,
    beam_m: Real,
    field_x_m: (Real, Real),
    field_half_width_m: Real,
    start_ap_x_m: Real,
    end_time_s: Real,
    dem_dt_max_s: Real,
    driver: ShipDriver,
}

/// What moves the ship between coupling intervals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ShipDriver {
    /// packice's own body model, every `time.fluid_interval_s`.
    Embedded,
    /// The coupled mode, every CFD step (see [`crate::run::coupled`]): the hull also turns
    /// within an interval, as the CFD mesh does.
    Cfd,
}

impl SpeedRunner {
    /// Sets up the ship at its start in open water and the field at rest, for `duration_s`
    /// of simulated time (or until the bow has left the ice).
    pub fn new(
        scene: &Scene,
        hull: &ShipHull,
        field: &IceField,
        prepared: &Prepared,
        speed: Real,
        duration_s: Option<Real>,
    ) -> Result<Self> {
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
        let start_bow = ship_cfg.start_bow_x_m.get();
        let ap_x = start_bow - hi.x;
        let rest = body.at_rest(ap_x);
        let mut ship = body.at_pose(
            ap_x,
            ship_cfg.start_heave_m.get(),
            ship_cfg.start_pitch_rad.get(),
        );
        ship.v.x = speed;

        let collider = world::hull_collider(scene, hull)?;
        let walls: Vec<Wall> = world::tank_walls(scene);
        let mut sim = world::floe_sim(scene, field, walls, Some(collider), |_| Vector3::zeros());
        sim.enable_sleeping(Default::default());
        // The field starts at rest at its floating equilibrium, where it stays until the
        // ship's flow or the ship itself reaches it.
        sim.sleep_all();
        let ice = world::ice_elastic(scene);
        let limits = sim.step_limits(ice.youngs_modulus_pa, ice.poisson_ratio, 2.0 * speed);
        sim.dt = match scene.time.dt_s {
            Some(dt) => limits
                .check(dt.get())
                .map_err(|e| Error::Setup(format!("time.dt_s: {e}")))?,
            None => limits.automatic(scene.time.dt_safety_factor.get()),
        };
        let coefficients = world::hydro_coefficients(scene);
        let start = body.frame_origin(&ship);
        let flow = floe_water::flow_at_speed(scene, hull, field, prepared, speed, ap_x, start)?;
        let water = FloeFluidForces::new(&sim, BoxedFlow(flow), rho, coefficients);
        water.apply_added_mass(&mut sim);

        let ice_start = field.spec.area.min.x;
        let ice_end = field.spec.area.max.x;
        let length = hi.x - lo.x;
        // Nothing after the bow has left the ice is needed.
        let end_time = duration_s.unwrap_or((ice_end - start_bow) / speed);
        // The window: the whole hull in the ice, until the bow leaves it (by the time at the
        // prescribed speed), or the bow on the scene's stretch (by the bow's position, which
        // holds in the coupled mode's ramp as well).
        let window = (
            (ice_start + length - start_bow) / speed,
            ((ice_end - start_bow) / speed).min(end_time),
        );
        let stretch = match scene.resistance.bow_stretch_m {
            Some([from, to]) => {
                let (from, to) = (from.get(), to.get());
                let whole_hull_in = ice_start + length;
                if from < whole_hull_in - STRETCH_TOLERANCE_M {
                    return Err(Error::Setup(format!(
                        "resistance.bow_stretch_m: the stretch starts at {from} m, before the \
                         whole hull ({length:.3} m) is in the ice (the bow at {whole_hull_in:.3} m)"
                    )));
                }
                let reached = (to - start_bow) / speed;
                if let Some(d) = duration_s
                    && d < reached
                {
                    return Err(Error::Setup(format!(
                        "resistance.bow_stretch_m: a duration of {d} s ends before the bow \
                         reaches the stretch's end ({to} m, at {reached:.3} s): give a longer \
                         one, or none (the speed ends at the stretch's end)"
                    )));
                }
                Some((from, to))
            }
            None => None,
        };
        let precision = scene
            .resistance
            .target_ci95_fraction
            .map(|fraction| PrecisionRule {
                fraction: fraction.get(),
                min_window_s: scene.resistance.min_window_m.map_or(length, |m| m.get()) / speed,
            });
        // The coupling interval in DEM steps.
        let sub = ((scene.time.fluid_interval_s.get() / sim.dt).floor() as usize).max(1);
        sim.external_every = sub;
        if scene.time.coasting {
            sim.activity.coast_margin_m = Some(COAST_MARGIN_FRACTION_OF_H * field.spec.thickness_m);
        }
        let region = scene.time.region_of_influence;
        let mass0 = sim.bodies.mass.iter().sum();
        let dt_max = sim.dt;
        let energy_start = sim.energy_snapshot();
        let mut runner = SpeedRunner {
            speed_mps: speed,
            steps: (end_time / sim.dt).ceil() as usize,
            sim,
            progress: Progress {
                step: 0,
                since_ship: 0,
                f_sum: [0.0; 3],
                m_sum: [0.0; 3],
                samples: Vec::new(),
                resistance: Vec::new(),
                max_overlap_m: 0.0,
                window_closed_s: None,
                window_opened_s: None,
                wall_before_s: 0.0,
                ship,
                energy_start: Some(energy_start),
            },
            g0: rest.g,
            body,
            hull_mesh: hull.mesh.clone(),
            water,
            rho,
            bow_local_x: hi.x,
            window,
            stretch,
            precision,
            sub,
            mass0,
            started: Instant::now(),
            length_m: length,
            beam_m: hull.beam_m,
            field_x_m: (ice_start, ice_end),
            field_half_width_m: 0.5 * (field.spec.area.max.y - field.spec.area.min.y),
            start_ap_x_m: ap_x,
            end_time_s: end_time,
            dem_dt_max_s: dt_max,
            driver: match scene.flow {
                Flow::Openfoam(_) => ShipDriver::Cfd,
                _ => ShipDriver::Embedded,
            },
        };
        if region {
            runner.enable_region();
        }
        Ok(runner)
    }

    /// Freezes the floes that can no longer reach the hull from now on (see
    /// [`crate::dem::influence`]), with the sleeping floes' hull margin: a frozen floe never
    /// comes as near as the distance that wakes a sleeping one.
    pub fn enable_region(&mut self) {
        self.sim.enable_region(SleepRule::default().hull_margin_m);
    }

    /// DEM steps of the whole speed.
    pub fn total_steps(&self) -> usize {
        self.steps
    }

    /// Simulated time at the end, s.
    pub fn end_time_s(&self) -> Real {
        self.steps as Real * self.sim.dt
    }

    /// Wall time so far, s (including the parts before a resume).
    pub fn wall_s(&self) -> Real {
        self.progress.wall_before_s + self.started.elapsed().as_secs_f64()
    }

    /// Runs up to `max_steps` DEM steps, or to the end, or until `stop` is raised (checked
    /// between coupling intervals, so that a stop always lands on a coupling boundary).
    pub fn advance(&mut self, max_steps: usize, stop: &AtomicBool) -> Result<Advance> {
        let last = self.steps.min(self.progress.step.saturating_add(max_steps));
        while self.progress.step < last && !self.done() {
            if self.progress.since_ship == 0 && stop.load(Ordering::Relaxed) {
                return Ok(Advance::Stopped);
            }
            self.dem_step()?;
        }
        Ok(if self.done() {
            Advance::Finished
        } else {
            Advance::Paused
        })
    }

    /// Whether the speed has run to its end (or the precision rule has ended it).
    fn done(&self) -> bool {
        self.progress.step >= self.steps || self.progress.window_closed_s.is_some()
    }

    fn dem_step(&mut self) -> Result<()> {
        self.ice_step()?;
        let p = &self.progress;
        if p.since_ship == self.sub || p.step == self.steps {
            let (f_mean, m_mean, dt) = self.take_interval();
            self.body.step(
                &self.hull_mesh,
                &mut self.progress.ship,
                self.rho,
                (f_mean, m_mean),
                dt,
            );
            self.record_interval(f_mean, m_mean);
        }
        Ok(())
    }

    /// One DEM step of the floes against the hull, which moves from the ship's state at the
    /// interval's start with its velocities.
    fn ice_step(&mut self) -> Result<()> {
        let p = &mut self.progress;
        let sim = &mut self.sim;
        let state = &mut p.ship;
        let lead_s = p.since_ship as Real * sim.dt;
        let lead = state.v * lead_s;
        let (rotation, origin) = match self.driver {
            ShipDriver::Embedded => (
                self.body.rotation(state),
                self.body.to_tank(state, &Vector3::zeros()) + lead,
            ),
            // The motion of `coupling/PROTOCOL.md`: G moves and the angles turn at constant
            // rates from the interval's start.
            ShipDriver::Cfd => {
                let a = state.angles + state.w * lead_s;
                let r = crate::math::Rotation::from_euler_angles(a.x, a.y, a.z);
                (r, state.g + lead - r * self.body.cog_body)
            }
        };
        let hull_c = sim.hull.as_mut().expect("run has a hull");
        hull_c.pose = Pose::from_parts(origin.into(), rotation);
        let arm = origin - state.g - lead;
        hull_c.velocity = state.v + state.w.cross(&arm);
        hull_c.angular_velocity = state.w;
        sim.step_with(&self.water)
            .map_err(|e| Error::Blowup(e.to_string()))?;
        let f = sim.hull_forces.force;
        let m_g = sim.hull_forces.moment + arm.cross(&f);
        p.max_overlap_m = p.max_overlap_m.max(sim.hull_forces.max_overlap_m);
        for d in 0..3 {
            p.f_sum[d] += f[d];
            p.m_sum[d] += m_g[d];
        }
        p.since_ship += 1;
        p.step += 1;
        Ok(())
    }

    /// The mean ice force and moment about G of the DEM steps since the ship's last step,
    /// and their duration; the sums start again.
    fn take_interval(&mut self) -> (Vector3, Vector3, Real) {
        let p = &mut self.progress;
        let k = p.since_ship as Real;
        let f_mean = Vector3::from(p.f_sum) / k;
        let m_mean = Vector3::from(p.m_sum) / k;
        p.f_sum = [0.0; 3];
        p.m_sum = [0.0; 3];
        p.since_ship = 0;
        (f_mean, m_mean, k * self.sim.dt)
    }

    /// Records the interval that ends now, with its mean ice force and moment: the window's
    /// resistance, the precision rule, the time series.
    fn record_interval(&mut self, f_mean: Vector3, m_mean: Vector3) {
        let p = &mut self.progress;
        let sim = &self.sim;
        let state = &p.ship;
        let t = sim.time;
        let bow = self
            .body
            .to_tank(state, &Vector3::new(self.bow_local_x, 0.0, 0.0));
        let in_window = match self.stretch {
            // The bow on [from, to); its reaching `to` ends the window and the speed.
            Some((from, to)) => {
                if bow.x >= to {
                    p.window_closed_s = Some(t);
                }
                bow.x >= from && bow.x < to
            }
            None => t >= self.window.0 && t <= self.window.1,
        };
        if in_window {
            if p.resistance.is_empty() {
                p.window_opened_s = Some(t);
            }
            p.resistance.push(-f_mean.x);
            if let Some(rule) = &self.precision
                && rule.met(t - self.window.0, &p.resistance, self.sub as Real * sim.dt)
            {
                p.window_closed_s = Some(t);
            }
        }
        p.samples.push(Sample {
            t_s: t,
            bow_x_m: bow.x,
            heave_m: state.g.z - self.g0.z,
            pitch_rad: state.angles.y,
            ice_force_n: f_mean.into(),
            ice_moment_nm: m_mean.into(),
            hull_contacts: sim.hull_forces.contacts,
            floes_awake: sim.awake_count(),
            wall_s: p.wall_before_s + self.started.elapsed().as_secs_f64(),
        });
    }

    /// Runs the floes over `duration_s` in as few equal DEM steps as the stable step
    /// allows, the hull moving from the ship's state with its velocities (the coupled mode's
    /// interval: one CFD step); returns the mean ice force and its moment about G. The ship's
    /// state is left at the interval's start, for the caller to move.
    pub fn ice_interval(&mut self, duration_s: Real) -> Result<(Vector3, Vector3)> {
        let n = (duration_s / self.dem_dt_max_s).ceil().max(1.0);
        self.sim.dt = duration_s / n;
        self.sub = n as usize;
        for _ in 0..self.sub {
            self.ice_step()?;
        }
        let (f, m, _) = self.take_interval();
        Ok((f, m))
    }

    /// Records the coupled interval that ends now (see [`Self::ice_interval`]).
    pub fn end_coupled_interval(&mut self, f_mean: Vector3, m_mean: Vector3) {
        self.record_interval(f_mean, m_mean);
    }

    /// The ship's body.
    pub fn body(&self) -> &ShipBody {
        &self.body
    }

    /// Tank x of the AP at the start, m.
    pub fn start_ap_x_m(&self) -> Real {
        self.start_ap_x_m
    }

    /// Whether the coupled mode has reached the speed's end (its duration, the bow out of
    /// the ice, or the precision rule).
    pub fn reached_end(&self) -> bool {
        self.sim.time >= self.end_time_s - 1e-9 || self.progress.window_closed_s.is_some()
    }

    /// Replaces the flow the floes feel (the coupled mode's samples of each CFD step).
    pub fn set_flow(&mut self, flow: Box<dyn FlowField + Send>) {
        self.water.flow = BoxedFlow(flow);
    }

    /// The floes' top views now.
    pub fn floe_tops(&self) -> Vec<FloeTop> {
        let b = &self.sim.bodies;
        (0..b.len())
            .map(|k| {
                let axis = b.q[k] * Vector3::x();
                FloeTop {
                    centre: b.x[k],
                    yaw: axis.y.atan2(axis.x),
                    size: (self.sim.size[k].x, self.sim.size[k].y),
                }
            })
            .collect()
    }

    /// x of the bow now, m.
    pub fn bow_x_m(&self) -> Real {
        let p = &self.progress;
        let lead = p.ship.v * (p.since_ship as Real * self.sim.dt);
        self.body
            .to_tank(&p.ship, &Vector3::new(self.bow_local_x, 0.0, 0.0))
            .x
            + lead.x
    }

    /// The hull's pose now (the collider's).
    pub fn hull_pose(&self) -> Pose {
        self.sim.hull.as_ref().map_or(Pose::identity(), |h| h.pose)
    }

    /// The channel behind the ship now.
    pub fn channel(&self) -> Option<ChannelReport> {
        channel_report(
            &self.floe_tops(),
            self.bow_x_m() - self.length_m,
            self.beam_m,
            self.progress.ship.g.y,
            self.field_x_m,
            self.field_half_width_m,
        )
    }

    /// The outcome.
    pub fn finish(self) -> SpeedRun {
        let wall_s = self.wall_s();
        let channel = self.channel();
        let p = &self.progress;
        SpeedRun {
            speed_mps: self.speed_mps,
            ice_resistance_n: block_average(&p.resistance),
            samples: p.samples.clone(),
            window_s: match self.stretch {
                Some(_) => (
                    p.window_opened_s.unwrap_or(self.window.0),
                    p.window_closed_s.unwrap_or(self.window.1),
                ),
                None => (self.window.0, p.window_closed_s.unwrap_or(self.window.1)),
            },
            steps: p.step,
            dt_s: self.sim.dt,
            wall_s,
            max_hull_overlap_m: p.max_overlap_m,
            floes: self.sim.bodies.len(),
            ice_mass_kg: (self.mass0, self.sim.bodies.mass.iter().sum()),
            stage_seconds: self.sim.seconds,
            floe_steps: (
                self.sim.activity.awake_body_steps,
                self.sim.activity.coasting_body_steps,
            ),
            neighbour_builds: self.sim.neighbour_builds(),
            woken_rows: self.sim.woken_rows_added(),
            coast_violations: self.sim.activity.coast_violations,
            floes_frozen: self.sim.frozen_count(),
            frozen_near_hull: self.sim.activity.frozen_near_hull,
            channel,
            energy: p
                .energy_start
                .map(|start| EnergyAudit::between(&start, &self.sim.energy_snapshot())),
            finished: match self.driver {
                ShipDriver::Embedded => p.step >= self.steps || p.window_closed_s.is_some(),
                ShipDriver::Cfd => self.reached_end(),
            },
        }
    }
}

/// Runs the scene's ship at `speed` through `field` for `duration_s` (or until the bow has
/// left the ice), in one go.
pub fn run_speed(
    scene: &Scene,
    hull: &ShipHull,
    field: &IceField,
    prepared: &Prepared,
    speed: Real,
    duration_s: Option<Real>,
) -> Result<SpeedRun> {
    let mut runner = SpeedRunner::new(scene, hull, field, prepared, speed, duration_s)?;
    runner.advance(usize::MAX, &AtomicBool::new(false))?;
    Ok(runner.finish())
}
