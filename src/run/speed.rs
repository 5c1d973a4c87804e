//! One speed of a resistance run: the ship sails from open water through the ice at a
//! prescribed surge speed (heave and pitch as the scene says), the floes feel the water of the
//! scene's flow model, and the ship-ice contact force is recorded.
//!
//! Each DEM step: pose the hull collider from the ship's state (carried along at the ship's
//! velocity between ship steps) -> one DEM step of the floes with the fluid forces. Every
//! `time.fluid_interval_s` (the coupling interval) the fluid forces on the floes are evaluated
//! afresh, the ship's body steps with the mean ice force and moment of the DEM steps since its
//! last step, and one time-series sample is recorded with those means.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::channel::{ChannelReport, FloeTop, channel_report};
use super::world;
use crate::dem::counters::StageSeconds;
use crate::dem::energy::{EnergyAudit, EnergySnapshot};
use crate::dem::floes::{FloeSim, FloeSimState, SleepRule};
use crate::dem::walls::Wall;
use crate::fluid::floe_forces::FloeFluidForces;
use crate::fluid::hull_flow::{HullFlow, UnitFlowTable};
use crate::fluid::panel::{PanelSolution, wetted_panels};
use crate::fluid::sampled::{RecordedHull, Recording};
use crate::fluid::shipped::{SHIPPED_FOLDER, shipped_recordings, shipped_texts};
use crate::fluid::{FlowField, StillWater};
use crate::hull::ShipHull;
use crate::hydrostatics::Particulars;
use crate::ice_field::IceField;
use crate::math::{Pose, Real, Vector2, Vector3};
use crate::output::vtk::PvdEntry;
use crate::scene::{DEFAULT_KG_FRACTION_OF_DEPTH, DofMode, Flow, Scene};
use crate::ship::{ShipBody, ShipState};
use crate::stats::{MeanWithInterval, block_average};
use crate::{Error, Result};

/// The coasting margin (see [`crate::dem::coasting`]) as a fraction of the ice thickness.
pub const COAST_MARGIN_FRACTION_OF_H: Real = 0.05;

/// One recorded coupling interval: the means over its DEM steps.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct Sample {
    /// Time at the end of the interval, s.
    pub t_s: Real,
    /// x of the bow, m.
    pub bow_x_m: Real,
    /// Heave of G from rest, m.
    pub heave_m: Real,
    /// Pitch, rad (bow down positive).
    pub pitch_rad: Real,
    /// Mean ice force on the hull over the interval, N.
    pub ice_force_n: [Real; 3],
    /// Its moment about G, N m.
    pub ice_moment_nm: [Real; 3],
    /// Sphere-hull contacts at the end of the interval.
    pub hull_contacts: usize,
    /// Floes awake at the end of the interval.
    pub floes_awake: usize,
    /// Wall time since the start of this speed, s.
    pub wall_s: Real,
}

/// The outcome of one speed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpeedRun {
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// Recorded samples, one per coupling interval.
    pub samples: Vec<Sample>,
    /// Mean ice resistance (-x force on the hull) with its 95 % interval over the window.
    pub ice_resistance_n: Option<MeanWithInterval>,
    /// Averaging window (start, end), s.
    pub window_s: (Real, Real),
    /// DEM steps.
    pub steps: usize,
    /// Time step, s.
    pub dt_s: Real,
    /// Wall time, s (summed over resumed parts).
    pub wall_s: Real,
    /// Largest sphere-hull overlap, m.
    pub max_hull_overlap_m: Real,
    /// Floes at the end (conserved).
    pub floes: usize,
    /// Total floe mass at the start and at the end, kg (conserved).
    pub ice_mass_kg: (Real, Real),
    /// Wall time per stage of the DEM steps, s.
    pub stage_seconds: StageSeconds,
    /// Floe-steps done (awake floes), and of those the ones coasting.
    pub floe_steps: (u64, u64),
    /// Neighbour-list builds.
    pub neighbour_builds: usize,
    /// Woken floes given their neighbour rows without a build.
    #[serde(default)]
    pub woken_rows: usize,
    /// Coasting floes touched before their interval ended (should be 0).
    pub coast_violations: usize,
    /// Floes frozen at the end, out of the hull's reach (`time.region_of_influence`).
    #[serde(default)]
    pub floes_frozen: usize,
    /// Frozen floes found within the hull's reach at its searches (should be 0; counted
    /// since the last restart).
    #[serde(default)]
    pub frozen_near_hull: usize,
    /// The channel behind the ship at the end.
    pub channel: Option<ChannelReport>,
    /// Whether the speed ran to its end (not stopped).
    pub finished: bool,
    /// The ice's energy balance over the whole speed (see [`crate::dem::energy`]).
    #[serde(default)]
    pub energy: Option<EnergyAudit>,
}

/// What every speed of a run shares, computed once: the flow per unit speed.
pub struct Prepared {
    /// The potential flow around the hull per unit speed, if the scene's flow model needs it.
    pub unit_flow: Option<Arc<UnitFlowTable>>,
    /// The recorded flows, if the scene replays them.
    pub recordings: Vec<Recording>,
}

impl Prepared {
    /// Solves and tabulates what the scene's flow model needs.
    pub fn new(scene: &Scene, hull: &ShipHull, field: &IceField) -> Result<Self> {
        let unit_flow = match &scene.flow {
            Flow::Potential => {
                let panels = wetted_panels(&world::panel_mesh(hull)?, hull.draft_m);
                let solution = PanelSolution::solve(panels, true);
                // The double-body surface is the calm level.
                let depth = field.spec.water_sampling_depth_m();
                Some(Arc::new(UnitFlowTable::new(&solution, depth, 1.5, 0.05)))
            }
            _ => None,
        };
        let recordings = match &scene.flow {
            Flow::Recorded { path } => load_recordings(path.as_deref())?,
            _ => Vec::new(),
        };
        Ok(Prepared {
            unit_flow,
            recordings,
        })
    }

    /// The recording made at `speed`, if there is one.
    pub fn recording(&self, speed: Real) -> Option<&Recording> {
        recording_at(&self.recordings, speed)
    }

    /// The speeds recorded, m/s.
    pub fn recorded_speeds(&self) -> Vec<Real> {
        self.recordings.iter().map(|r| r.speed_mps).collect()
    }
}

/// Why `recording` cannot be replayed in this run, if it cannot: a replay sails the recorded
/// hull straight along +x at the recorded speed from t = 0, with the samples at the floes'
/// depth below the surface.
fn check_replay(
    recording: &Recording,
    source: &str,
    scene: &Scene,
    hull: &ShipHull,
    field: &IceField,
) -> Result<()> {
    let refuse = |why: String| {
        Err(Error::Setup(format!(
            "the flow recorded in {source} (scene `{}`) cannot be replayed here: {why}",
            recording.scene
        )))
    };
    if let Some(m) = recording.hull.mismatch(&RecordedHull::of(hull)) {
        return refuse(format!("it was recorded around another hull ({m})"));
    }
    let depth = field.spec.water_sampling_depth_m();
    let gap = (recording.below_surface_m - depth).abs();
    if gap.is_nan() || gap > 1e-9 {
        return refuse(format!(
            "it was sampled {} m below the surface, this run's floes float with their centre \
             {depth} m below it (another ice thickness or density)",
            recording.below_surface_m
        ));
    }
    if let Some(ship) = &scene.ship {
        let d = &ship.dof;
        let straight = [
            ("surge", d.surge, DofMode::Prescribed),
            ("sway", d.sway, DofMode::Fixed),
            ("yaw", d.yaw, DofMode::Fixed),
        ];
        for (name, mode, needed) in straight {
            if mode != needed {
                return refuse(format!(
                    "a replay sails straight at the recorded speed, and the scene's ship has \
                     {name} `{mode:?}` (it needs `{needed:?}`)"
                ));
            }
        }
    }
    Ok(())
}

/// The one of `recordings` made at `speed` (m/s, to 1e-9 of it), if there is one.
pub fn recording_at(recordings: &[Recording], speed: Real) -> Option<&Recording> {
    recordings
        .iter()
        .find(|r| (r.speed_mps - speed).abs() <= 1e-9 * speed)
}

/// Where a recorded flow's recordings come from, for messages: `path`, or the shipped ones.
pub fn recording_source(path: Option<&std::path::Path>) -> String {
    match path {
        Some(path) => format!("`{}`", path.display()),
        None => format!("the recordings shipped with packice ({SHIPPED_FOLDER})"),
    }
}

/// The recordings of a recorded flow: at `path` (see [`read_recordings`]), or the shipped
/// ones where there is none.
pub fn load_recordings(path: Option<&std::path::Path>) -> Result<Vec<Recording>> {
    match path {
        Some(path) => read_recordings(path),
        None => shipped_recordings(),
    }
}

/// A fingerprint of the recordings [`load_recordings`] reads for `path` (FNV-1a over their
/// names and bytes, as 16 hex digits): a saved result made with other recordings at the
/// same path is not taken for this one's.
pub fn recordings_fingerprint(path: Option<&std::path::Path>) -> Result<String> {
    let mut hash = Fnv1a::default();
    match path {
        Some(path) => {
            for file in recording_files(path)? {
                let bytes = std::fs::read(&file).map_err(|e| Error::io("reading", &file, e))?;
                hash.write(file.file_name().map_or(&[][..], |n| n.as_encoded_bytes()));
                hash.write(&bytes);
            }
        }
        None => {
            for (file, text) in shipped_texts() {
                hash.write(file.as_bytes());
                hash.write(text.as_bytes());
            }
        }
    }
    Ok(format!("{:016x}", hash.0))
}

/// 64-bit FNV-1a.
struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// The recording at `path`, or every `flow_U*.json` in the folder `path`.
fn read_recordings(path: &std::path::Path) -> Result<Vec<Recording>> {
    recording_files(path)?
        .iter()
        .map(|f| Recording::read(f))
        .collect()
}

/// The file `path`, or the `flow_U*.json` and `flow_U*.json.gz` files of the folder `path`
/// in name order.
fn recording_files(path: &std::path::Path) -> Result<Vec<std::path::PathBuf>> {
    if !path.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let mut files: Vec<_> = std::fs::read_dir(path)
        .map_err(|e| Error::io("reading", path, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                n.starts_with("flow_U") && (n.ends_with(".json") || n.ends_with(".json.gz"))
            })
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Error::Setup(format!(
            "the folder `{}` holds no flow recording (flow_U<speed>.json or .json.gz)",
            path.display()
        )));
    }
    Ok(files)
}

/// The loop's own state (beside the floes and the ship): what a checkpoint must keep.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Progress {
    /// DEM steps done.
    pub step: usize,
    /// DEM steps since the ship's last step.
    pub since_ship: usize,
    /// Sums of the ice force and moment (about G) since the ship's last step.
    pub f_sum: [Real; 3],
    /// See `f_sum`.
    pub m_sum: [Real; 3],
    /// Samples so far.
    pub samples: Vec<Sample>,
    /// Mean ice resistance of each coupling interval inside the window, N.
    pub resistance: Vec<Real>,
    /// Largest sphere-hull overlap so far, m.
    pub max_overlap_m: Real,
    /// When the precision rule ended the window (and the speed), s.
    pub window_closed_s: Option<Real>,
    /// Wall time of the parts before this one, s.
    pub wall_before_s: Real,
    /// The ship.
    pub ship: ShipState,
    /// The energy audit's state at the start of the speed.
    #[serde(default)]
    pub energy_start: Option<EnergySnapshot>,
}

/// The format of the floe state in a checkpoint, raised whenever it changes: 2 since the
/// state is derived from the floe engine's stores (format 1, unnumbered, cannot be resumed);
/// 3 since it keeps the count of frozen floes found within the hull's reach.
pub const CHECKPOINT_FORMAT: u32 = 3;

/// What a checkpoint records as its writer: the packice version and the checkpoint format
/// (a restart needs both the same).
fn checkpoint_writer() -> String {
    format!(
        "{} (checkpoint format {CHECKPOINT_FORMAT})",
        env!("CARGO_PKG_VERSION")
    )
}

/// A speed's state at a coupling boundary, for a restart.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpeedCheckpoint {
    /// The packice that wrote it and the checkpoint format (a restart needs the same; see
    /// [`CHECKPOINT_FORMAT`]).
    pub packice_version: String,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// DEM steps of the whole speed.
    pub total_steps: usize,
    /// The floes.
    pub sim: FloeSimState,
    /// The loop and the ship.
    pub progress: Progress,
    /// The frames written so far (kept for the caller that writes them).
    pub frames: FrameLog,
}

/// The frames a run has written: how many, when the next is due, and the `.pvd` entries.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct FrameLog {
    /// Frames written.
    pub written: usize,
    /// Simulated time of the next frame, s.
    pub next_s: Real,
    /// The collection so far.
    pub entries: Vec<PvdEntry>,
}

impl SpeedCheckpoint {
    /// Writes the checkpoint to `path` (through a temporary file, so that an interrupted
    /// write never replaces a good checkpoint).
    pub fn write(&self, path: &std::path::Path) -> Result<()> {
        let bytes = postcard::to_stdvec(self)
            .map_err(|e| Error::Setup(format!("encoding the checkpoint: {e}")))?;
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, bytes).map_err(|e| Error::io("writing", &tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io("writing", path, e))
    }

    /// Reads a checkpoint written by [`Self::write`].
    pub fn read(path: &std::path::Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io("reading", path, e))?;
        postcard::from_bytes(&bytes).map_err(|e| {
            // A checkpoint of another packice or format: its writer, the first field, says.
            let writer = postcard::take_from_bytes::<String>(&bytes)
                .ok()
                .map(|(w, _)| w)
                .filter(|w| w.len() < 64 && w.starts_with(|c: char| c.is_ascii_digit()));
            match writer {
                Some(w) if w != checkpoint_writer() => Error::Setup(format!(
                    "`{}` was written by packice {w}, this is {}: it cannot be resumed",
                    path.display(),
                    checkpoint_writer()
                )),
                _ => Error::Setup(format!(
                    "`{}` is not a packice checkpoint: {e}",
                    path.display()
                )),
            }
        })
    }
}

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
    precision: Option<PrecisionRule>,
    steps: usize,
    sub: usize,
    mass0: Real,
    started: Instant,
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
        let mut ship = body.at_rest(ap_x);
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
        let flow: Box<dyn FlowField + Send> = match &scene.flow {
            Flow::Still => Box::new(StillWater),
            Flow::Potential => {
                let table = prepared
                    .unit_flow
                    .clone()
                    .ok_or_else(|| Error::Setup("the potential flow was not prepared".into()))?;
                Box::new(HullFlow::with_table(table, speed, ap_x))
            }
            Flow::Recorded { path } => {
                let source = recording_source(path.as_deref());
                let recording = prepared.recording(speed).ok_or_else(|| {
                    Error::Setup(format!(
                        "no flow recorded at {speed} m/s in {source} (recorded: {:?} m/s)",
                        prepared.recorded_speeds()
                    ))
                })?;
                check_replay(recording, &source, scene, hull, field)?;
                let start = Vector2::new(ship.g.x - body.cog_body.x, ship.g.y);
                Box::new(recording.replay(start))
            }
            // NOTE: the coupled driver replaces this with the CFD's samples every CFD step.
            Flow::Openfoam(_) => Box::new(StillWater),
        };
        let water = FloeFluidForces::new(&sim, BoxedFlow(flow), rho, coefficients);
        water.apply_added_mass(&mut sim);

        let ice_start = field.spec.area.min.x;
        let ice_end = field.spec.area.max.x;
        let length = hi.x - lo.x;
        // Nothing after the bow has left the ice is needed.
        let end_time = duration_s.unwrap_or((ice_end - start_bow) / speed);
        // The window: the whole hull in the ice, until the bow leaves it.
        let window = (
            (ice_start + length - start_bow) / speed,
            ((ice_end - start_bow) / speed).min(end_time),
        );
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
                wall_before_s: 0.0,
                ship,
                energy_start: Some(energy_start),
            },
            g0: ship.g,
            body,
            hull_mesh: hull.mesh.clone(),
            water,
            rho,
            bow_local_x: hi.x,
            window,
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

    /// What a restart needs to continue this speed bit for bit (the wall time so far
    /// included).
    pub fn checkpoint(&self) -> SpeedCheckpoint {
        let mut progress = self.progress.clone();
        progress.wall_before_s = self.wall_s();
        SpeedCheckpoint {
            packice_version: checkpoint_writer(),
            speed_mps: self.speed_mps,
            total_steps: self.steps,
            sim: self.sim.save_state(),
            progress,
            frames: FrameLog::default(),
        }
    }

    /// Continues from `checkpoint`, which must be of this speed and set-up.
    pub fn restore(&mut self, checkpoint: SpeedCheckpoint) -> Result<()> {
        if checkpoint.packice_version != checkpoint_writer() {
            return Err(Error::Setup(format!(
                "the checkpoint was written by packice {}, this is {}",
                checkpoint.packice_version,
                checkpoint_writer()
            )));
        }
        if checkpoint.speed_mps != self.speed_mps || checkpoint.total_steps != self.steps {
            return Err(Error::Setup(format!(
                "the checkpoint is of {} m/s over {} steps, not {} m/s over {}",
                checkpoint.speed_mps, checkpoint.total_steps, self.speed_mps, self.steps
            )));
        }
        self.sim
            .restore_state(checkpoint.sim)
            .map_err(|e| Error::Setup(format!("checkpoint: {e}")))?;
        self.progress = checkpoint.progress;
        self.started = Instant::now();
        Ok(())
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
        if t >= self.window.0 && t <= self.window.1 {
            p.resistance.push(-f_mean.x);
            if let Some(rule) = &self.precision
                && rule.met(t - self.window.0, &p.resistance, self.sub as Real * sim.dt)
            {
                p.window_closed_s = Some(t);
            }
        }
        let bow = self
            .body
            .to_tank(state, &Vector3::new(self.bow_local_x, 0.0, 0.0));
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
            window_s: (self.window.0, p.window_closed_s.unwrap_or(self.window.1)),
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

/// The rule that may end a speed before the bow leaves the ice (see
/// [`crate::scene::config::Resistance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PrecisionRule {
    /// Largest 95 % half-width, as a fraction of the mean.
    fraction: Real,
    /// Shortest window, s.
    min_window_s: Real,
}

/// How often the rule looks, s of window.
const PRECISION_CHECK_S: Real = 0.1;

impl PrecisionRule {
    /// Whether the window so far (`window_s` long, one sample of `resistance` per coupling
    /// interval `interval_s`) meets the rule; looked at every [`PRECISION_CHECK_S`].
    fn met(&self, window_s: Real, resistance: &[Real], interval_s: Real) -> bool {
        let every = ((PRECISION_CHECK_S / interval_s).round() as usize).max(1);
        if window_s < self.min_window_s || !resistance.len().is_multiple_of(every) {
            return false;
        }
        block_average(resistance).is_some_and(|r| r.ci95 <= self.fraction * r.mean.abs())
    }
}

/// A boxed flow field as a flow field.
struct BoxedFlow(Box<dyn FlowField + Send>);

impl FlowField for BoxedFlow {
    fn sample(&self, p: &Vector3, t: Real) -> crate::fluid::FluidSample {
        self.0.sample(p, t)
    }

    fn moving_at(&self, p: &Vector3, t: Real) -> bool {
        self.0.moving_at(p, t)
    }

    fn water_acceleration(&self, p: &Vector3, t: Real) -> Vector3 {
        self.0.water_acceleration(p, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recordings_fingerprint_changes_with_any_byte_and_ignores_other_files() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
        write("flow_U1.000.json", "{\"a\": 1}");
        write("flow_U2.000.json", "{\"b\": 2}");
        let first = recordings_fingerprint(Some(dir.path())).unwrap();
        assert_eq!(first.len(), 16);
        assert_eq!(recordings_fingerprint(Some(dir.path())).unwrap(), first);
        write("notes.txt", "not a recording");
        assert_eq!(recordings_fingerprint(Some(dir.path())).unwrap(), first);
        write("flow_U2.000.json", "{\"b\": 3}");
        assert_ne!(recordings_fingerprint(Some(dir.path())).unwrap(), first);
        // One file, and the shipped set, have their own.
        let one = recordings_fingerprint(Some(&dir.path().join("flow_U1.000.json"))).unwrap();
        assert_ne!(one, first);
        assert_ne!(recordings_fingerprint(None).unwrap(), first);
        assert!(recordings_fingerprint(Some(&dir.path().join("missing.json"))).is_err());
    }

    #[test]
    fn the_precision_rule_waits_for_the_window_and_the_interval() {
        let rule = PrecisionRule {
            fraction: 0.1,
            min_window_s: 1.0,
        };
        let dt = 1e-3;
        // A steady force: met once the window is long enough, at a look (every 0.1 s).
        let steady = vec![10.0; 1000];
        assert!(rule.met(1.0, &steady, dt));
        assert!(!rule.met(0.999, &steady[..999], dt));
        assert!(!rule.met(1.001, &steady[..999], dt));
        // Blocks of 100 samples alternating 5 and 15 N: the mean is 10 N, the interval
        // t(0.975, 9) * 5.27 / sqrt(10) = 3.8 N, wider than 1 N.
        let noisy: Vec<Real> = (0..1000)
            .map(|k| if (k / 100) % 2 == 0 { 5.0 } else { 15.0 })
            .collect();
        assert!(!rule.met(1.0, &noisy, dt));
        let loose = PrecisionRule {
            fraction: 0.5,
            ..rule
        };
        assert!(loose.met(1.0, &noisy, dt));
    }
}
