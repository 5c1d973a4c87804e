//! A coupled run resumed from a time the solver wrote (`coupling/PROTOCOL.md`, "Restarts").
//!
//! At a step the solver sends `written`, the speed's whole state after its answer is saved as
//! a [`CfdCheckpoint`]: the runner's checkpoint (the ice, the ship, the records), every log
//! and sample the coupling holds (the sample nodes' held samples and depths, the recorder,
//! the last acceleration of the added-mass update, the hull's rest centroid), and the reply
//! itself, its motion and points. `packice serve --resume K` restores it and answers the
//! restarted solver's hello with that reply: OpenFOAM's motion solver places the hull zone
//! from the rest mesh by the motion it is given, so the mesh is where it was at step K, and
//! every later step is answered as in an unbroken run.
//!
//! The runner's flow is not saved: each step replaces it with its samples before the DEM.

use serde::{Deserialize, Serialize};

use super::report::{CfdSample, ProbeSample};
use super::{Answer, CoupledSpeed, refusal};
use crate::coupling::protocol::{self, Body, Hello, HullMotion, Message, NamedArray, Symmetry};
use crate::digest::Fnv1a;
use crate::fluid::sampled::FlowRecorder;
use crate::math::{Real, Vector2, Vector3};
use crate::run::cfd_samples::SampleLayout;
use crate::run::checkpoint::{
    FrameLog, SpeedCheckpoint, checkpoint_writer, read_postcard, write_postcard,
};
use crate::scene::{Flow, Scene};
use crate::{Error, Result};

/// The format of a coupled checkpoint's own part, raised whenever it changes.
pub const CFD_CHECKPOINT_FORMAT: u32 = 1;

fn cfd_checkpoint_writer() -> String {
    format!(
        "{} (coupled checkpoint format {CFD_CHECKPOINT_FORMAT})",
        checkpoint_writer()
    )
}

/// What the coupling holds beyond the runner after answering a step.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct CoupledState {
    cfd_log: Vec<CfdSample>,
    probe_log: Vec<ProbeSample>,
    symmetry: Symmetry,
    solver: (String, u32),
    layout: SampleLayout,
    recorder: FlowRecorder,
    sent_origin: Option<Vector2>,
    t0_cfd: Real,
    t_ref_cfd: Real,
    index: u64,
    centroid_rest: Option<Vector3>,
    last_accel: (Vector3, Vector3),
    zone_room_x: Option<Real>,
    /// The reply to step `index`: its motion and points.
    motion: HullMotion,
    points: Vec<[Real; 3]>,
}

/// A coupled speed's state after answering a step the solver wrote, for `packice serve
/// --resume`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CfdCheckpoint {
    /// The packice and the formats that wrote it (a resume needs the same).
    writer: String,
    /// The run it belongs to ([`run_digest`]).
    pub run_digest: String,
    /// The ice, the ship and the frames written.
    speed: SpeedCheckpoint,
    state: CoupledState,
}

impl CfdCheckpoint {
    /// The CFD step it follows.
    pub fn index(&self) -> u64 {
        self.state.index
    }

    /// The CFD time of that step, s.
    pub fn time_cfd(&self) -> Real {
        self.state.t_ref_cfd
    }

    /// Writes it to `path` (through a temporary file).
    pub fn write(&self, path: &std::path::Path) -> Result<()> {
        write_postcard(self, path)
    }

    /// Reads one written by [`Self::write`].
    pub fn read(path: &std::path::Path) -> Result<Self> {
        read_postcard(path, &cfd_checkpoint_writer())
    }
}

/// What identifies a coupled run for a resume: the scene as served (its endpoint and
/// timeouts aside, which may change between the two halves), the speed and the duration.
pub fn run_digest(scene: &Scene, speed_mps: Real, duration_s: Option<Real>) -> String {
    let mut s = scene.clone();
    if let Flow::Openfoam(cfg) = &mut s.flow {
        cfg.endpoint.clear();
        cfg.timeout_s = crate::scene::OpenfoamFlow::default().timeout_s;
    }
    let mut d = Fnv1a::default();
    d.write(&serde_json::to_vec(&s).expect("a scene always serialises"));
    d.write(&speed_mps.to_le_bytes());
    d.write(&duration_s.unwrap_or(-1.0).to_le_bytes());
    d.hex()
}

/// Where a resumed speed picks up: the step and time it follows and its reply.
#[derive(Clone, Debug)]
pub(super) struct ResumePoint {
    index: u64,
    time_cfd: Real,
    motion: HullMotion,
    points: Vec<[Real; 3]>,
}

impl CoupledSpeed {
    /// The checkpoint of this speed after it answered the step it last answered with
    /// `reply` (a motion), with the frames written so far; `None` for another reply.
    pub fn cfd_checkpoint(
        &self,
        reply: &Message,
        frames: &FrameLog,
        run_digest: &str,
    ) -> Option<CfdCheckpoint> {
        let Body::Motion { index, motion } = reply.body else {
            return None;
        };
        if index != self.index {
            return None;
        }
        let points = reply.array("points")?.as_vectors()?;
        let mut speed = self.runner.checkpoint();
        speed.frames = frames.clone();
        Some(CfdCheckpoint {
            writer: cfd_checkpoint_writer(),
            run_digest: run_digest.to_owned(),
            speed,
            state: CoupledState {
                cfd_log: self.cfd_log.clone(),
                probe_log: self.probe_log.clone(),
                symmetry: self.symmetry,
                solver: self.solver.clone(),
                layout: self.layout.clone(),
                recorder: self.recorder.clone(),
                sent_origin: self.sent_origin,
                t0_cfd: self.t0_cfd,
                t_ref_cfd: self.t_ref_cfd,
                index: self.index,
                centroid_rest: self.centroid_rest,
                last_accel: self.last_accel,
                zone_room_x: self.zone_room_x,
                motion,
                points,
            },
        })
    }

    /// Continues from `checkpoint`, which must be of this run ([`run_digest`]): the next
    /// message must be the hello of the solver restarted at its step. Returns the frames
    /// written before it.
    pub fn resume(&mut self, checkpoint: CfdCheckpoint, run_digest: &str) -> Result<FrameLog> {
        if checkpoint.run_digest != run_digest {
            return Err(Error::Setup(format!(
                "the checkpoint of step {} is of another run (its scene, speed or duration \
                 differ from this one's)",
                checkpoint.state.index
            )));
        }
        let state = checkpoint.state;
        if state.layout.grid != self.layout.grid {
            return Err(Error::Setup(
                "the checkpoint's sample grid is not this scene's".into(),
            ));
        }
        let frames = checkpoint.speed.frames.clone();
        self.runner.restore(checkpoint.speed)?;
        self.cfd_log = state.cfd_log;
        self.probe_log = state.probe_log;
        self.symmetry = state.symmetry;
        self.solver = state.solver;
        self.layout = state.layout;
        self.recorder = state.recorder;
        self.sent_origin = state.sent_origin;
        self.t0_cfd = state.t0_cfd;
        self.t_ref_cfd = state.t_ref_cfd;
        self.index = state.index;
        self.centroid_rest = state.centroid_rest;
        self.last_accel = state.last_accel;
        self.zone_room_x = state.zone_room_x;
        self.last_motion = Some(state.motion);
        self.resume_at = Some(ResumePoint {
            index: state.index,
            time_cfd: state.t_ref_cfd,
            motion: state.motion,
            points: state.points,
        });
        Ok(frames)
    }

    /// The welcome of a solver restarted at the step `at` follows: its reply to that step
    /// again, if the hello is that solver's.
    pub(super) fn welcome_resumed(
        &mut self,
        version: u32,
        hello: &Hello,
        at: ResumePoint,
    ) -> Answer {
        let checked = protocol::check_hello(version, hello, &self.cfg.hull_patch).and_then(|()| {
            if hello.index != at.index || !same_time(hello.time, at.time_cfd) {
                return Err(format!(
                    "the solver starts at step {} (t = {} s), but packice resumes after step \
                     {} (t = {} s): restart the solver from that step's time, or resume \
                     packice with `--resume {}` from its checkpoint of that step",
                    hello.index, hello.time, at.index, at.time_cfd, hello.index
                ));
            }
            if hello.symmetry != self.symmetry {
                return Err(format!(
                    "the solver's mesh has symmetry {:?}, the run it resumes had {:?}",
                    hello.symmetry, self.symmetry
                ));
            }
            Ok(())
        });
        if let Err(reason) = checked {
            return Answer::Last(refusal(&reason), format!("refused the solver: {reason}"));
        }
        self.welcomed = true;
        self.solver = (hello.solver.clone(), hello.ranks);
        Answer::Continue(self.welcome_message(at.motion, NamedArray::vectors("points", &at.points)))
    }
}

/// Whether the solver's restart time is the step's time: its time directory's name rounds
/// it (to `timePrecision` digits).
fn same_time(restarted: Real, saved: Real) -> bool {
    (restarted - saved).abs() <= 1e-9 * (1.0 + saved.abs())
}
