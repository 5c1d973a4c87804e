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
    /// The parts of the broad-phase, force and sleep stages (each inside its stage's time).
    #[serde(default)]
    pub parts: StageParts,
}

/// Where the floe engine's broad-phase, force and sleep stages spend their time, s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct StageParts {
    /// Broad phase: the hull's (the spheres near it); the rest of the stage is the floe
    /// pairs' neighbour list and the sphere poses, s.
    pub hull_broad_phase: f64,
    /// Forces: the floes' contacts among themselves and with the walls (narrow phase and
    /// contact law), s.
    pub floe_contacts: f64,
    /// Forces: the hull's contacts (narrow phase and contact law), s.
    pub hull_contacts: f64,
    /// Forces: each floe's sum with gravity and the water, at the steps that evaluate the
    /// water afresh (every `time.fluid_interval_s`), s.
    pub water_evaluated: f64,
    /// Forces: the same at the steps in between, which hold the water's forces, s.
    pub water_held: f64,
    /// Sleep: the tests of which sleeping floes the flow or the hull wakes, and the region
    /// of influence's update, at the steps that evaluate the water, s.
    pub wake_tests: f64,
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

    /// The time spent since `earlier`, stage by stage.
    pub fn since(&self, earlier: &StageSeconds) -> StageSeconds {
        let (p, q) = (&self.parts, &earlier.parts);
        StageSeconds {
            broad_phase: self.broad_phase - earlier.broad_phase,
            forces: self.forces - earlier.forces,
            integrate: self.integrate - earlier.integrate,
            checks: self.checks - earlier.checks,
            sleep: self.sleep - earlier.sleep,
            parts: StageParts {
                hull_broad_phase: p.hull_broad_phase - q.hull_broad_phase,
                floe_contacts: p.floe_contacts - q.floe_contacts,
                hull_contacts: p.hull_contacts - q.hull_contacts,
                water_evaluated: p.water_evaluated - q.water_evaluated,
                water_held: p.water_held - q.water_held,
                wake_tests: p.wake_tests - q.wake_tests,
            },
        }
    }
}
