//! One speed of a resistance run coupled to OpenFOAM (`coupling/PROTOCOL.md`): the CFD solves
//! the water around the hull, packice the ice and the ship's body. Per CFD step, on the
//! solver's request (time t_k+1, the hull's fluid force, the water sampled on packice's grid):
//!
//! 1. the samples become the flow the floes feel ([`ShipFrameFlow`], the same force model as
//!    the embedded flows), carried along with the ship;
//! 2. the DEM sub-cycles over [t_k, t_k+1] with the hull moving exactly as the CFD mesh moved
//!    (the constant-velocity motion of the last reply);
//! 3. the ship's pose is advanced to t_k+1 by the same motion ("advance consistently", the
//!    protocol's answer to the one-step lag), then its velocities are updated with the CFD
//!    force plus the mean ice force of the interval and gravity;
//! 4. the reply carries the motion for the next step and the next sample points.
//!
//! **Stability of the explicit coupling.** Heave and pitch feel the CFD force of a mesh that
//! moved with the previous velocities. That force holds the water's added-mass reaction
//! -m_a a to the previous acceleration, and for a ship m_a is of the order of its mass, where
//! the plain explicit scheme diverges. The update therefore uses an added-mass estimate m_e:
//! (m + m_e) a_k+1 = F_k+1 + m_e a_k, which is the body's equation of motion when m_e equals
//! the true added mass and damps the partitioned instability for any m_e near it. The
//! estimate is the zero-frequency strip-theory value of a half-immersed circular section of
//! the ship's beam, rho pi B^2 / 8 per unit length over Lpp, for heave, and that distribution's
//! moment about G for pitch (m_e Lpp^2 / 12): derived from the hull, not tuned.
//!
//! The surge speed is prescribed and rises over `ramp_s` (half a cosine); heave and pitch are
//! held until the ramp is over.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::cfd_samples::{SampleCounts, SampleLayout};
use super::prepared::Prepared;
use super::speed::{SpeedRun, SpeedRunner};
use crate::coupling::motion::CfdFrame;
use crate::coupling::protocol::{
    self, Body, Hello, HullMotion, Message, NamedArray, Step, SurfaceProbe, Symmetry,
};
use crate::fluid::sampled::{FlowRecorder, RecordedHull, Recording, ShipFrameFlow};
use crate::fluid::ship_grid::ShipGrid;
use crate::hull::ShipHull;
use crate::ice_field::IceField;
use crate::math::{GRAVITY_MPS2, Real, Vector2, Vector3};
use crate::scene::{DofMode, DofModes, Flow, OpenfoamFlow, Scene};
use crate::ship::Inertia;
use crate::stats::{MeanWithInterval, block_average};
use crate::{Error, Result};

/// The added-mass estimate of the explicit coupling (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AddedMassEstimate {
    /// Heave, kg.
    pub heave_kg: Real,
    /// Pitch about G, kg m^2.
    pub pitch_kg_m2: Real,
}

impl AddedMassEstimate {
    /// rho pi B^2 / 8 Lpp, and its moment m_e Lpp^2 / 12.
    pub fn strip_theory(water_density_kg_m3: Real, beam_m: Real, lpp_m: Real) -> Self {
        let heave = water_density_kg_m3 * std::f64::consts::PI * beam_m * beam_m / 8.0 * lpp_m;
        AddedMassEstimate {
            heave_kg: heave,
            pitch_kg_m2: heave * lpp_m * lpp_m / 12.0,
        }
    }
}

/// One CFD step as packice saw it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CfdSample {
    /// packice time at the step's end, s.
    pub t_s: Real,
    /// The CFD step, s.
    pub dt_s: Real,
    /// Fluid force on the whole hull (mirrored on a half mesh): pressure, N.
    pub pressure_n: [Real; 3],
    /// Viscous part, N.
    pub viscous_n: [Real; 3],
    /// Fluid moment about G, N m.
    pub moment_g_nm: [Real; 3],
    /// Surge speed commanded for the next step, m/s.
    pub surge_mps: Real,
    /// The hull patches' centroid as the CFD mesh had it (if the solver said), CFD frame, m.
    pub hull_centroid_m: Option<[Real; 3]>,
    /// Wall time packice waited for this request since its last reply (the CFD step and the
    /// exchange), s.
    pub wait_s: Real,
    /// Wall time of the DEM sub-steps, s.
    pub dem_s: Real,
    /// DEM sub-steps.
    pub dem_steps: usize,
    /// Wall time of the rest of packice's answer (decoding, flow, encoding), s.
    pub answer_s: Real,
    /// What the sample grid's nodes gave.
    pub samples: SampleCounts,
}

/// The hull patches' centroid the CFD reports may be this far from where packice's pose
/// puts it, m: the mesh moves as a rigid body by the motion packice sent, so only
/// round-off separates them.
pub const HULL_POSE_TOLERANCE_M: Real = 1e-4;

/// The probes' samples at one step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProbeSample {
    /// packice time, s.
    pub t_s: Real,
    /// Velocity and surface height per probe (`None`: not sampled).
    pub values: Vec<Option<([Real; 3], Real)>>,
}

/// What a coupled speed reports beside the [`SpeedRun`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CoupledReport {
    /// The solver's hello.
    pub solver: String,
    /// Its ranks.
    pub ranks: u32,
    /// Half or whole mesh.
    pub symmetry: Symmetry,
    /// CFD steps answered.
    pub cfd_steps: usize,
    /// Points sampled per step (grid and probes).
    pub points: usize,
    /// The CFD's open-water resistance (-x fluid force) over the recording window, N.
    pub open_water_cfd_n: Option<MeanWithInterval>,
    /// The added-mass estimate used.
    pub added_mass: AddedMassEstimate,
    /// Why the run ended.
    pub ended: String,
}

/// A speed driven by the CFD's requests.
pub struct CoupledSpeed {
    /// The ice, the ship and their records.
    pub runner: SpeedRunner,
    /// Each CFD step's forces and costs.
    pub cfd_log: Vec<CfdSample>,
    /// The probes' samples.
    pub probe_log: Vec<ProbeSample>,
    cfg: OpenfoamFlow,
    scene_name: String,
    speed_mps: Real,
    frame: CfdFrame,
    symmetry: Symmetry,
    solver: (String, u32),
    /// The sample grid's nodes and their state (whole or mirrored once the hello says).
    layout: SampleLayout,
    /// The ship's degrees of freedom (a half mesh needs sway, roll and yaw fixed).
    dofs: DofModes,
    /// The hull as recorded with the flow.
    hull: RecordedHull,
    /// Probe points, CFD frame.
    probes: Vec<Vector3>,
    /// Ship-frame origin (CFD frame, x and y) the last points were placed at.
    sent_origin: Option<Vector2>,
    t0_cfd: Real,
    t_ref_cfd: Real,
    /// Step index last answered.
    index: u64,
    /// Whether the hello was welcomed.
    welcomed: bool,
    /// The motion of the last reply: the mesh's motion until the next step.
    last_motion: Option<HullMotion>,
    /// The hull patches' centroid at rest (CFD frame), from the first step that gave it.
    centroid_rest: Option<Vector3>,
    added: AddedMassEstimate,
    last_accel: (Vector3, Vector3),
    recorder: FlowRecorder,
    /// x the moving zone's front may reach in the CFD frame (the mesh's end), m.
    zone_room_x: Option<Real>,
    replied_at: Option<Instant>,
    ended: Option<String>,
}

/// What to do after a request.
pub enum Answer {
    /// Reply and go on.
    Continue(Message),
    /// Reply, and the run is over (why).
    Last(Message, String),
}

impl CoupledSpeed {
    /// The speed `speed` of `scene` (whose flow must be `openfoam`), waiting for the hello.
    pub fn new(
        scene: &Scene,
        hull: &ShipHull,
        field: &IceField,
        prepared: &Prepared,
        speed: Real,
        duration_s: Option<Real>,
    ) -> Result<Self> {
        let Flow::Openfoam(cfg) = &scene.flow else {
            return Err(Error::Setup(
                "the scene's flow model is not `openfoam`: `packice serve` couples only \
                 scenes with `[flow] model = \"openfoam\"`"
                    .into(),
            ));
        };
        if cfg.surface_probes < 2 {
            return Err(Error::Setup(format!(
                "flow.surface_probes = {}: at least 2 are needed to find the surface",
                cfg.surface_probes
            )));
        }
        let mut runner = SpeedRunner::new(scene, hull, field, prepared, speed, duration_s)?;
        // The ramp starts from rest.
        runner.progress.ship.v.x = 0.0;
        let frame = CfdFrame {
            ap_x0_m: runner.start_ap_x_m(),
        };
        let (lo, hi) = hull.mesh.bounds();
        let margin = cfg.sample_margin_m.get();
        let grid = ShipGrid::symmetric(
            lo.x - margin,
            hi.x + margin,
            0.5 * hull.beam_m + margin,
            cfg.sample_spacing_m.get(),
        );
        let dofs = scene
            .ship
            .as_ref()
            .map(|s| s.dof.clone())
            .unwrap_or_default();
        Ok(CoupledSpeed {
            cfd_log: Vec::new(),
            probe_log: Vec::new(),
            scene_name: scene.name.clone(),
            speed_mps: speed,
            frame,
            symmetry: Symmetry::None,
            solver: (String::new(), 0),
            recorder: FlowRecorder::new(grid),
            layout: sample_layout(cfg, grid, false, field.spec.water_sampling_depth_m()),
            dofs,
            hull: RecordedHull::of(hull),
            probes: cfg.probes.iter().map(|p| Vector3::from(*p)).collect(),
            sent_origin: None,
            t0_cfd: 0.0,
            t_ref_cfd: 0.0,
            index: 0,
            welcomed: false,
            last_motion: None,
            centroid_rest: None,
            added: AddedMassEstimate::strip_theory(
                scene.water.density_kg_m3.get(),
                hull.beam_m,
                hull.lpp_m,
            ),
            last_accel: (Vector3::zeros(), Vector3::zeros()),
            zone_room_x: None,
            replied_at: None,
            ended: None,
            cfg: cfg.clone(),
            runner,
        })
    }

    /// The surge speed at packice time `t`: U (1 - cos(pi t / T)) / 2 during the ramp.
    pub fn surge_at(&self, t: Real) -> Real {
        let ramp = self.cfg.ramp_s.get();
        if t >= ramp {
            self.speed_mps
        } else {
            0.5 * self.speed_mps * (1.0 - (std::f64::consts::PI * t / ramp).cos())
        }
    }

    /// The ship-frame origin (x, y of G less G's body x), tank frame.
    fn ship_origin(&self) -> Vector2 {
        let s = &self.runner.progress.ship;
        Vector2::new(s.g.x - self.runner.body().cog_body.x, s.g.y)
    }

    /// The points of the next request: the grid where the ship will be after a step as long
    /// as the last, then the probes.
    fn next_points(&mut self, dt_guess: Real) -> NamedArray {
        let s = &self.runner.progress.ship;
        let ahead = self.ship_origin() + Vector2::new(s.v.x, s.v.y) * dt_guess;
        let at = Vector2::new(ahead.x - self.frame.ap_x0_m, ahead.y);
        self.sent_origin = Some(at);
        let mut points = self.layout.points(at);
        points.extend(self.probes.iter().map(|p| [p.x, p.y, p.z]));
        NamedArray::vectors("points", &points)
    }

    /// Answers any request.
    pub fn answer(&mut self, request: &Message) -> Result<Answer> {
        let started = Instant::now();
        let wait_s = self
            .replied_at
            .map_or(0.0, |t| started.duration_since(t).as_secs_f64());
        let answer = match &request.body {
            Body::Hello(_) if self.welcomed => {
                let why = format!(
                    "a second hello after step {}: the solver restarted mid-run (a restarted \
                     case needs a new `packice serve`, resumed from its checkpoint)",
                    self.index
                );
                // (A new function object waits for a welcome or a refusal.)
                Answer::Last(refusal(&why), why)
            }
            Body::Hello(hello) => self.welcome(request.protocol, hello),
            Body::Step(step) => self.step(step, request, wait_s, started)?,
            Body::Goodbye { reason, .. } => {
                let why = format!(
                    "the solver ended ({})",
                    reason.as_deref().unwrap_or("no reason given")
                );
                self.ended = Some(why.clone());
                Answer::Last(
                    Message::new(Body::Goodbye {
                        time: None,
                        reason: None,
                    }),
                    why,
                )
            }
            other => {
                let why = format!("a `{}` message from the solver", type_name(other));
                Answer::Last(stop(false, &why), why)
            }
        };
        self.replied_at = Some(Instant::now());
        Ok(answer)
    }

    fn welcome(&mut self, version: u32, hello: &Hello) -> Answer {
        let checked = protocol::check_hello(version, hello, &self.cfg.hull_patch)
            .and_then(|()| half_mesh_dofs(hello.symmetry, &self.dofs));
        if let Err(reason) = checked {
            return Answer::Last(refusal(&reason), format!("refused the solver: {reason}"));
        }
        self.welcomed = true;
        self.symmetry = hello.symmetry;
        if hello.symmetry == Symmetry::Y0 {
            self.layout = sample_layout(
                &self.cfg,
                self.layout.grid,
                true,
                self.layout.below_surface_m,
            );
        }
        self.solver = (hello.solver.clone(), hello.ranks);
        self.t0_cfd = hello.time;
        self.t_ref_cfd = hello.time;
        if let (Some(zone_max), Some(domain_max)) = (hello.zone_max, hello.domain_max) {
            self.zone_room_x = Some(domain_max[0] - zone_max[0]);
        }
        let body = self.runner.body();
        let motion = self
            .frame
            .motion(body, &self.runner.progress.ship, hello.time);
        let range = self.cfg.surface_range_m.get();
        let points = self.next_points(0.0);
        self.last_motion = Some(motion);
        Answer::Continue(
            Message::new(Body::Welcome {
                units: protocol::UNITS.into(),
                frame: protocol::FRAME.into(),
                scene: self.scene_name.clone(),
                surface: SurfaceProbe {
                    z_min: -range,
                    z_max: range,
                    n: self.cfg.surface_probes,
                },
                motion,
            })
            .with(points),
        )
    }

    fn step(
        &mut self,
        step: &Step,
        request: &Message,
        wait_s: Real,
        started: Instant,
    ) -> Result<Answer> {
        let fail = |why: String| Ok(Answer::Last(stop(false, &why), why));
        let Some(sent) = self.sent_origin else {
            return fail("a step before the hello".to_owned());
        };
        let interval = step.time - self.t_ref_cfd;
        if interval.is_nan() || interval <= 0.0 {
            return fail(format!(
                "step {}: the solver's time went from {} to {} s",
                step.index, self.t_ref_cfd, step.time
            ));
        }
        // The solver's time and its step agree to round-off (not after a restart, a lost
        // step, or with a function object that does not run every step: the DEM would then
        // sub-cycle in one go over steps whose flow it never saw).
        let gap = (step.dt - interval).abs();
        if gap.is_nan() || gap > 1e-9 * (1.0 + step.time.abs()) {
            return fail(format!(
                "step {}: dt = {} s, but the solver's time advanced by {interval} s (from {} \
                 to {} s): the function object must run every step (executeInterval 1)",
                step.index, step.dt, self.t_ref_cfd, step.time
            ));
        }
        let n_grid = self.layout.len();
        let n_points = n_grid + self.probes.len();
        let arrays = (
            request.array("velocity"),
            request.array("surface_z"),
            request.array("alpha"),
        );
        let (velocity, surface, alpha) = match arrays {
            (Some(v), Some(z), Some(a))
                if v.shape == [n_points, 3] && z.shape == [n_points] && a.shape == [n_points] =>
            {
                (v, z, a)
            }
            _ => {
                return fail(format!(
                    "step {}: the samples are not `velocity` [{n_points}, 3], `surface_z` \
                     [{n_points}] and `alpha` [{n_points}]",
                    step.index
                ));
            }
        };
        if let Err(why) = self.check_hull_pose(step) {
            return fail(why);
        }
        let t_new = step.time - self.t0_cfd;
        let mirrored = self.symmetry == Symmetry::Y0;

        // 1. The samples as the flow of the interval, in the frame of the ship at t_new.
        let v_ship = self.runner.progress.ship.v;
        let origin_now = self.ship_origin() + Vector2::new(v_ship.x, v_ship.y) * interval;
        let origin_now_cfd = Vector2::new(origin_now.x - self.frame.ap_x0_m, origin_now.y);
        let min_fraction = self.cfg.min_sampled_fraction.get();
        let (field, samples) = match self.layout.read(
            velocity,
            surface,
            alpha,
            sent - origin_now_cfd,
            min_fraction,
        ) {
            Ok(read) => read,
            Err(why) => return fail(format!("step {}: {why}", step.index)),
        };
        self.runner.set_flow(Box::new(ShipFrameFlow {
            field: field.clone(),
            origin: origin_now,
            t0: t_new,
            velocity: Vector2::new(v_ship.x, v_ship.y),
            wake_speed_mps: 0.01 * self.speed_mps,
        }));
        self.probe_log.push(ProbeSample {
            t_s: t_new,
            values: (n_grid..n_points)
                .map(|i| {
                    let v = [0, 1, 2].map(|d| velocity.data[3 * i + d]);
                    let z = surface.data[i];
                    (v.iter().all(|x| x.is_finite()) && z.is_finite()).then_some((v, z))
                })
                .collect(),
        });
        if t_new >= self.cfg.record_after_s.get() {
            // Only what this step sampled: a node's held sample may predate the window.
            self.recorder.add(&self.layout.fresh_part(&field), t_new);
        }

        // 2. The ice over the interval, the hull moving as the mesh did.
        let dem_started = Instant::now();
        let steps_before = self.runner.progress.step;
        let (f_ice, m_ice) = self.runner.ice_interval(interval)?;
        let dem_s = dem_started.elapsed().as_secs_f64();
        let dem_steps = self.runner.progress.step - steps_before;

        // 3. The pose at t_new by the same motion, then the velocities.
        let state = &mut self.runner.progress.ship;
        crate::ship::ShipBody::drift(state, interval);
        let (pressure, viscous, moment_o) = whole_hull(step, mirrored);
        let f_fluid = pressure + viscous;
        let g_cfd = Vector3::from(self.frame.to_cfd(&state.g));
        let m_fluid = moment_o - g_cfd.cross(&f_fluid);
        let body = self.runner.body().clone();
        let weight = Vector3::new(0.0, 0.0, -body.mass_kg * GRAVITY_MPS2);
        let mut f = f_fluid + f_ice + weight;
        let mut m = m_fluid + m_ice;
        let inertia = Inertia {
            mass_kg: Vector3::new(
                body.mass_kg,
                body.mass_kg,
                body.mass_kg + self.added.heave_kg,
            ),
            moment_kg_m2: body.inertia + Vector3::new(0.0, self.added.pitch_kg_m2, 0.0),
        };
        f.z += self.added.heave_kg * self.last_accel.0.z;
        m.y += self.added.pitch_kg_m2 * self.last_accel.1.y;
        let surge = self.surge_at(t_new + 0.5 * interval);
        let state = &mut self.runner.progress.ship;
        let (v0, w0) = (state.v, state.w);
        body.kick(state, f, m, interval, surge, &inertia);
        if t_new < self.cfg.ramp_s.get() {
            // Held until the ramp is over.
            state.v.z = 0.0;
            state.w.y = 0.0;
        }
        self.last_accel = ((state.v - v0) / interval, (state.w - w0) / interval);
        self.runner.end_coupled_interval(f_ice, m_ice);

        // 4. The reply.
        self.t_ref_cfd = step.time;
        self.index = step.index;
        let motion = self
            .frame
            .motion(&body, &self.runner.progress.ship, step.time);
        let points = self.next_points(interval);
        self.last_motion = Some(motion);
        self.cfd_log.push(CfdSample {
            t_s: t_new,
            dt_s: interval,
            pressure_n: pressure.into(),
            viscous_n: viscous.into(),
            moment_g_nm: m_fluid.into(),
            surge_mps: surge,
            hull_centroid_m: step.hull_centroid,
            wait_s,
            dem_s,
            dem_steps,
            answer_s: started.elapsed().as_secs_f64() - dem_s,
            samples,
        });
        let end = if self.runner.reached_end() {
            Some("the scene's end time is reached".to_owned())
        } else {
            self.zone_room_x.and_then(|room| {
                let c0 = Vector3::from(motion.centre0);
                let ahead = motion.centre_at(step.time + 2.0 * interval) - c0;
                (ahead.x >= room).then(|| {
                    format!(
                        "the hull zone would leave the CFD mesh (it has {room:.2} m of room \
                         ahead along x)"
                    )
                })
            })
        };
        Ok(match end {
            Some(why) => {
                self.ended = Some(why.clone());
                Answer::Last(stop(true, &why), why)
            }
            None => Answer::Continue(
                Message::new(Body::Motion {
                    index: step.index,
                    motion,
                })
                .with(points),
            ),
        })
    }

    /// Whether the hull patches' centroid the step reports is where the motion packice sent
    /// puts it (the first centroid fixes its rest position).
    fn check_hull_pose(&mut self, step: &Step) -> std::result::Result<(), String> {
        let (Some(c), Some(motion)) = (step.hull_centroid, self.last_motion) else {
            return Ok(());
        };
        let c = Vector3::from(c);
        let Some(rest) = self.centroid_rest else {
            let r = motion.rotation_at(step.time);
            self.centroid_rest = Some(
                Vector3::from(motion.centre0) + r.inverse() * (c - motion.centre_at(step.time)),
            );
            return Ok(());
        };
        let expected = motion.point_at(&rest, step.time);
        let off = (c - expected).norm();
        if off > HULL_POSE_TOLERANCE_M {
            return Err(format!(
                "step {}: the CFD's hull is {:.3} mm from where packice's motion puts it (its \
                 patches' centroid at {c:?}, expected {expected:?}): is the hull zone moved by \
                 `packiceMotion`?",
                step.index,
                1e3 * off
            ));
        }
        Ok(())
    }

    /// The step answered last.
    pub fn index(&self) -> u64 {
        self.index
    }

    /// The flow recorded so far, if any step was recorded.
    pub fn recording(&self) -> Option<Recording> {
        (self.recorder.steps() > 0).then(|| Recording {
            max_extra_depth_m: self.layout.max_extra_depth_m(),
            ..self.recorder.recording(
                &self.scene_name,
                self.speed_mps,
                self.layout.below_surface_m,
                self.symmetry == Symmetry::Y0,
                self.hull,
            )
        })
    }

    /// The CFD's open-water resistance over the recording window.
    pub fn open_water_cfd(&self) -> Option<MeanWithInterval> {
        let after = self.cfg.record_after_s.get();
        let r: Vec<Real> = self
            .cfd_log
            .iter()
            .filter(|c| c.t_s >= after)
            .map(|c| -(c.pressure_n[0] + c.viscous_n[0]))
            .collect();
        block_average(&r)
    }

    /// The outcome.
    pub fn finish(self, ended: Option<String>) -> (SpeedRun, CoupledReport) {
        let report = CoupledReport {
            solver: self.solver.0.clone(),
            ranks: self.solver.1,
            symmetry: self.symmetry,
            cfd_steps: self.cfd_log.len(),
            points: self.layout.len() + self.probes.len(),
            open_water_cfd_n: self.open_water_cfd(),
            added_mass: self.added,
            ended: ended
                .or(self.ended.clone())
                .unwrap_or_else(|| "stopped".into()),
        };
        (self.runner.finish(), report)
    }
}

/// The force on the whole hull: on a half mesh, twice the half's x and z and no y; the
/// moment about the CFD origin likewise (pitch only).
fn whole_hull(step: &Step, mirrored: bool) -> (Vector3, Vector3, Vector3) {
    let (p, v) = (
        Vector3::from(step.force_pressure),
        Vector3::from(step.force_viscous),
    );
    let m = Vector3::from(step.moment_pressure) + Vector3::from(step.moment_viscous);
    if mirrored {
        let mirror = |f: Vector3| Vector3::new(2.0 * f.x, 0.0, 2.0 * f.z);
        (mirror(p), mirror(v), Vector3::new(0.0, 2.0 * m.y, 0.0))
    } else {
        (p, v, m)
    }
}

/// The sample layout of the coupled settings `cfg` on `grid`: points `below_surface_m` below
/// the local surface, lowered by one surface-probe spacing at a time, never below the lowest
/// probe.
fn sample_layout(
    cfg: &OpenfoamFlow,
    grid: ShipGrid,
    mirrored: bool,
    below_surface_m: Real,
) -> SampleLayout {
    let range = cfg.surface_range_m.get();
    let probe_spacing = 2.0 * range / (cfg.surface_probes.max(2) - 1) as Real;
    SampleLayout::new(
        grid,
        mirrored,
        below_surface_m,
        probe_spacing,
        (-range, range),
    )
}

/// Why a half mesh cannot serve a ship of these degrees of freedom, if it cannot: its
/// symmetry plane holds the hull upright on the centreline, so sway, roll and yaw must be
/// fixed.
fn half_mesh_dofs(symmetry: Symmetry, dofs: &DofModes) -> std::result::Result<(), String> {
    if symmetry != Symmetry::Y0 {
        return Ok(());
    }
    let free: Vec<&str> = [("sway", dofs.sway), ("roll", dofs.roll), ("yaw", dofs.yaw)]
        .into_iter()
        .filter(|(_, m)| *m != DofMode::Fixed)
        .map(|(name, _)| name)
        .collect();
    if free.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "the CFD mesh is a half tank (symmetry plane y = 0), but the scene's ship has {} \
             not fixed: set them `fixed` in [ship.dof], or mesh the whole tank",
            free.join(", ")
        ))
    }
}

/// A refusal that says `why`.
pub fn refusal(why: &str) -> Message {
    Message::new(Body::Refuse { reason: why.into() })
}

/// The end of the run: done (`ok`, the solver ends cleanly) or failed, and why.
pub fn stop(ok: bool, reason: &str) -> Message {
    Message::new(Body::Stop {
        ok,
        reason: reason.into(),
    })
}

fn type_name(b: &Body) -> &'static str {
    match b {
        Body::Hello(_) => "hello",
        Body::Welcome { .. } => "welcome",
        Body::Refuse { .. } => "refuse",
        Body::Step(_) => "step",
        Body::Motion { .. } => "motion",
        Body::Stop { .. } => "stop",
        Body::Goodbye { .. } => "goodbye",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_added_mass_estimate_is_the_half_cylinders() {
        let a = AddedMassEstimate::strip_theory(1000.0, 0.72, 4.82);
        // 1000 pi 0.72^2 / 8 * 4.82 = 981.2 kg: about the displacement (826 kg for Cb 0.85).
        assert!((a.heave_kg - 981.23).abs() < 0.01, "{}", a.heave_kg);
        assert!((a.pitch_kg_m2 - a.heave_kg * 4.82 * 4.82 / 12.0).abs() < 1e-9);
    }

    #[test]
    fn a_half_mesh_gives_the_whole_hull_by_its_mirror() {
        let step = Step {
            index: 1,
            time: 0.1,
            dt: 0.1,
            force_pressure: [-5.0, 300.0, 2000.0],
            force_viscous: [-1.0, 2.0, 0.0],
            moment_pressure: [700.0, 40.0, -3.0],
            moment_viscous: [1.0, 2.0, 3.0],
            hull_centroid: None,
        };
        let (p, v, m) = whole_hull(&step, true);
        assert_eq!(p, Vector3::new(-10.0, 0.0, 4000.0));
        assert_eq!(v, Vector3::new(-2.0, 0.0, 0.0));
        assert_eq!(m, Vector3::new(0.0, 84.0, 0.0));
        let (p, _, m) = whole_hull(&step, false);
        assert_eq!(p, Vector3::from(step.force_pressure));
        assert_eq!(m, Vector3::new(701.0, 42.0, 0.0));
    }
}
