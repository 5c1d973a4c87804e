//! What a coupled speed records and reports: each CFD step's forces and costs, the probes'
//! samples, the report beside the [`SpeedRun`], and the flow recorded on the sample grid.

use serde::{Deserialize, Serialize};

use super::CoupledSpeed;
use super::step::AddedMassEstimate;
use crate::coupling::protocol::Symmetry;
use crate::fluid::sampled::Recording;
use crate::math::Real;
use crate::run::cfd_samples::SampleCounts;
use crate::run::speed_record::SpeedRun;
use crate::stats::{MeanWithInterval, block_average};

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

impl CoupledSpeed {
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
