//! A system of free spheres between flat walls: the peer benchmark's physics, and the test bed
//! of the contact law.

use super::counters::{Stage, StageSeconds};
use super::neighbours::NeighbourList;
use super::spheres::{
    BadState, ForceStats, SphereInteractions, SphereSet, compute_forces, half_kick, kick_drift,
    walls_within_reach,
};
use super::walls::MAX_WALLS;
use crate::math::{Real, Vector3};

/// Why a run stopped.
#[derive(Debug, Clone, thiserror::Error)]
pub enum Blowup {
    /// A state became NaN or infinite.
    #[error("{body} {index}: {quantity} is not finite at t = {time_s} s (step {step})")]
    NotFinite {
        /// What kind of body ("sphere", "floe").
        body: &'static str,
        /// Its index.
        index: usize,
        /// Which quantity.
        quantity: &'static str,
        /// Simulated time, s.
        time_s: Real,
        /// Step number.
        step: usize,
    },
    /// A sphere moves faster than the runaway limit.
    #[error(
        "{body} {index}: speed {speed_mps:.3e} m/s exceeds the runaway limit {limit_mps} m/s at \
         t = {time_s} s (step {step}); the time step is probably too large"
    )]
    Runaway {
        /// What kind of body ("sphere", "floe").
        body: &'static str,
        /// Its index.
        index: usize,
        /// Its speed, m/s.
        speed_mps: Real,
        /// The limit, m/s.
        limit_mps: Real,
        /// Simulated time, s.
        time_s: Real,
        /// Step number.
        step: usize,
    },
}

impl Blowup {
    /// What went wrong with body `index` of kind `body` at step `step` (time `time_s`): the
    /// first of `quantities` (name, vector) that is not finite, or else a runaway at `speed_mps`.
    pub fn of(
        body: &'static str,
        index: usize,
        quantities: &[(&'static str, Vector3)],
        speed_mps: Real,
        time_s: Real,
        step: usize,
    ) -> Self {
        match quantities
            .iter()
            .find(|(_, v)| !v.iter().all(|c| c.is_finite()))
        {
            Some(&(quantity, _)) => Blowup::NotFinite {
                body,
                index,
                quantity,
                time_s,
                step,
            },
            None => Blowup::Runaway {
                body,
                index,
                speed_mps,
                limit_mps: RUNAWAY_SPEED_MPS,
                time_s,
                step,
            },
        }
    }
}

/// Speed above which a sphere is declared a runaway, m/s (no ice floe in a towing tank comes
/// near it; a numerical instability passes it within a few steps).
pub const RUNAWAY_SPEED_MPS: Real = 100.0;

/// Steps between snapshots of the last good state.
pub const SNAPSHOT_EVERY: usize = 100;

/// A checked state of the spheres.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// Step number.
    pub step: usize,
    /// Simulated time, s.
    pub time_s: Real,
    /// Positions, m.
    pub x: Vec<Vector3>,
    /// Velocities, m/s.
    pub v: Vec<Vector3>,
    /// Angular velocities, rad/s.
    pub w: Vec<Vector3>,
}

/// Free spheres, walls, contact history and time.
pub struct SphereSim {
    /// The spheres.
    pub spheres: SphereSet,
    /// Contact materials, walls and gravity.
    pub interactions: SphereInteractions,
    /// Broad phase (a half list) and sphere-sphere history.
    pub list: NeighbourList,
    /// Per slot of `list`: set when its pair touched since the last build, and always set
    /// where the slot's history is not zero (so a slot not set needs no reset; see
    /// [`compute_forces`]).
    touching: Vec<bool>,
    /// Sphere-wall history: `wall_history[k][i]` of sphere i against wall k (a column per
    /// wall, so that a floor that every sphere touches is one contiguous stream).
    pub wall_history: Vec<Vec<Vector3>>,
    /// Walls within reach of each sphere until the next neighbour build.
    pub near_walls: Vec<u8>,
    /// Time step, s.
    pub dt: Real,
    /// Simulated time, s.
    pub time: Real,
    /// Steps taken.
    pub steps: usize,
    /// Counts of the last force stage.
    pub stats: ForceStats,
    /// Wall time per stage.
    pub seconds: StageSeconds,
    /// Whether the force stage splits the contacts' energy (`stats.energy`; on by default):
    /// off, a step computes only the motion, as a benchmark against engines that keep no
    /// such account does.
    pub energy_audit: bool,
    /// The last checked-good snapshot, taken every [`SNAPSHOT_EVERY`] steps.
    last_good: Option<Snapshot>,
    /// Whether the velocities are the leapfrog's half-step ones.
    half_step: bool,
}

impl SphereSim {
    /// A system at rest in time, with its first forces computed.
    pub fn new(
        spheres: SphereSet,
        interactions: SphereInteractions,
        skin: Real,
        dt: Real,
    ) -> SphereSim {
        assert!(interactions.walls.len() <= MAX_WALLS);
        let n = spheres.len();
        let walls = interactions.walls.len();
        let mut sim = SphereSim {
            spheres,
            interactions,
            list: NeighbourList::new(skin),
            touching: Vec::new(),
            wall_history: vec![vec![Vector3::zeros(); n]; walls],
            near_walls: Vec::new(),
            dt,
            time: 0.0,
            steps: 0,
            stats: ForceStats::default(),
            seconds: StageSeconds::default(),
            energy_audit: true,
            last_good: None,
            half_step: false,
        };
        sim.rebuild();
        sim.stats = sim.forces(0.0);
        sim
    }

    fn forces(&mut self, dt: Real) -> ForceStats {
        compute_forces(
            &mut self.spheres,
            &mut self.list,
            &mut self.touching,
            &mut self.wall_history,
            &self.near_walls,
            &self.interactions,
            dt,
            self.energy_audit,
        )
    }

    fn rebuild(&mut self) {
        self.list
            .rebuild_half(&self.spheres.x, &self.spheres.radius);
        // The pairs carried over with a history are the ones that may be in contact.
        self.touching = self
            .list
            .history
            .iter()
            .map(|h| *h != Vector3::zeros())
            .collect();
        self.near_walls =
            walls_within_reach(&self.spheres, &self.interactions.walls, self.list.skin);
    }

    /// One step of velocity Verlet, in its leapfrog form: the second half kick of a step is
    /// fused with the first half kick of the next (one pass over the spheres instead of two),
    /// so between steps `spheres.v` and `spheres.w` are the half-step velocities that the
    /// contact forces saw; [`SphereSim::synchronize`] turns them into full-step ones.
    pub fn step(&mut self) -> Result<(), Blowup> {
        let dt = self.dt;
        let mut seconds = self.seconds;
        let skin = self.list.skin;
        let fraction = if self.half_step { 1.0 } else { 0.5 };
        let (far, bad) = seconds.time(Stage::Integrate, || {
            kick_drift(
                &mut self.spheres,
                dt,
                fraction,
                &self.list.built_at,
                skin,
                RUNAWAY_SPEED_MPS,
            )
        });
        self.half_step = true;
        self.time += dt;
        self.steps += 1;
        if !bad.is_ok() {
            self.seconds = seconds;
            return self.check(bad);
        }
        if far {
            seconds.time(Stage::BroadPhase, || self.rebuild());
        }
        self.stats = seconds.time(Stage::Forces, || self.forces(dt));
        let result = seconds.time(Stage::Checks, || self.check(BadState::default()));
        self.seconds = seconds;
        result
    }

    /// Makes `spheres.v` and `spheres.w` full-step velocities at `time` (a half kick with the
    /// current forces). The next step picks up from them.
    pub fn synchronize(&mut self) {
        if self.half_step {
            half_kick(&mut self.spheres, self.dt);
            self.half_step = false;
        }
    }

    /// Runs `n` steps.
    pub fn run(&mut self, n: usize) -> Result<(), Blowup> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// The last snapshot that passed the checks (every [`SNAPSHOT_EVERY`] steps).
    pub fn last_good_state(&self) -> Option<&Snapshot> {
        self.last_good.as_ref()
    }

    fn check(&mut self, bad: BadState) -> Result<(), Blowup> {
        let s = &self.spheres;
        let Some(index) = bad.position.or(bad.velocity) else {
            if self.steps.is_multiple_of(SNAPSHOT_EVERY) {
                self.last_good = Some(Snapshot {
                    step: self.steps,
                    time_s: self.time,
                    x: s.x.clone(),
                    v: s.v.clone(),
                    w: s.w.clone(),
                });
            }
            return Ok(());
        };
        Err(Blowup::of(
            "sphere",
            index,
            &[
                ("position", s.x[index]),
                ("velocity", s.v[index]),
                ("angular velocity", s.w[index]),
            ],
            s.v[index].norm(),
            self.time,
            self.steps,
        ))
    }
}
