//! One speed of a resistance run coupled to OpenFOAM (`coupling/PROTOCOL.md`): the CFD solves
//! the water around the hull, packice the ice and the ship's body. Per CFD step, on the
//! solver's request (time t_k+1, the hull's fluid force, the water sampled on packice's grid):
//!
//! 1. the samples become the flow the floes feel
//!    ([`ShipFrameFlow`](crate::fluid::sampled::ShipFrameFlow), the same force model as the
//!    embedded flows), carried along with the ship;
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
//!
//! The parts: `hello` (the solver's hello checked, the welcome), `step` (one CFD step: the
//! request checked, steps 1 to 4 above, the hull pose check), `sample_points` (the sample grid
//! round the hull and where its points are asked for), `report` (the logs, the report, the
//! recorded flow) and `resume` (the checkpoints at the solver's writes, and a run continued
//! from one); here the speed, its set-up and the dispatch of the requests.

mod hello;
mod report;
mod resume;
mod sample_points;
mod step;

pub use report::{CfdSample, CoupledReport, ProbeSample};
pub use resume::{CFD_CHECKPOINT_FORMAT, CfdCheckpoint, run_digest};
pub use step::{AddedMassEstimate, HULL_POSE_TOLERANCE_M};

use std::time::Instant;

use self::sample_points::{sample_grid, sample_layout};
use super::cfd_samples::SampleLayout;
use super::prepared::Prepared;
use super::speed::SpeedRunner;
use crate::coupling::motion::CfdFrame;
use crate::coupling::protocol::{Body, HullMotion, Message, Symmetry};
use crate::fluid::sampled::{FlowRecorder, RecordedHull};
use crate::hull::ShipHull;
use crate::hull::waterplane::WaterplaneSection;
use crate::ice_field::IceField;
use crate::math::{Real, Vector2, Vector3};
use crate::scene::{DofModes, Flow, OpenfoamFlow, Scene};
use crate::{Error, Result};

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
    /// The hull's section at its design waterline, when the floes' water has its gaps filled
    /// (`flow.fill_gaps`).
    gaps: Option<WaterplaneSection>,
    /// x the moving zone's front may reach in the CFD frame (the mesh's end), m.
    zone_room_x: Option<Real>,
    replied_at: Option<Instant>,
    ended: Option<String>,
    /// Where a resumed run picks up, until the restarted solver's hello.
    resume_at: Option<resume::ResumePoint>,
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
        let grid = sample_grid(cfg, hull);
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
            gaps: cfg
                .fill_gaps
                .then(|| WaterplaneSection::new(&hull.mesh, hull.draft_m)),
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
            resume_at: None,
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
            Body::Hello(hello) => match self.resume_at.take() {
                Some(at) => self.welcome_resumed(request.protocol, hello, at),
                None => self.welcome(request.protocol, hello),
            },
            Body::Step(step) if self.resume_at.is_some() => {
                let why = format!(
                    "step {} before the hello of the solver restarted after step {}",
                    step.index, self.index
                );
                Answer::Last(stop(false, &why), why)
            }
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

    /// The step answered last.
    pub fn index(&self) -> u64 {
        self.index
    }

    /// The CFD time of the step answered last (the hello's before the first), s.
    pub fn cfd_time(&self) -> Real {
        self.t_ref_cfd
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
