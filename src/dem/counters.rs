//! Wall-clock time per stage of a step.

use std::time::Instant;

use serde::Serialize;

/// Stages of a DEM step, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Neighbour-list check and rebuild.
    BroadPhase,
    /// Contact detection, contact law and gravity.
    Forces,
    /// Velocity-Verlet integration.
    Integrate,
    /// NaN and runaway checks.
    Checks,
    /// Sleeping and waking, and the choice of coasting floes.
    Sleep,
}

/// Accumulated seconds per stage.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct StageSeconds {
    /// Broad phase, s.
    pub broad_phase: f64,
    /// Forces, s.
    pub forces: f64,
    /// Integration, s.
    pub integrate: f64,
    /// Checks, s.
    pub checks: f64,
    /// Sleeping and waking, and the choice of coasting floes, s.
    pub sleep: f64,
}

impl StageSeconds {
    /// Runs `f`, adding its wall time to `stage`.
    pub fn time<T>(&mut self, stage: Stage, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        let s = start.elapsed().as_secs_f64();
        match stage {
            Stage::BroadPhase => self.broad_phase += s,
            Stage::Forces => self.forces += s,
            Stage::Integrate => self.integrate += s,
            Stage::Checks => self.checks += s,
            Stage::Sleep => self.sleep += s,
        }
        out
    }

    /// Sum of the stages, s.
    pub fn total(&self) -> f64 {
        self.broad_phase + self.forces + self.integrate + self.checks + self.sleep
    }
}
