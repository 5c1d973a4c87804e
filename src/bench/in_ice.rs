//! The benchmark of a run's expensive part: a speed of a scene resumed from its state with the
//! bow some metres into the ice, stepped for a fixed stretch of simulated time, and timed.
//!
//! The state is the checkpoint the resistance run itself would write at that moment (the same
//! [`SpeedRunner`], so the benchmark steps exactly what a run steps). It is made once by
//! sailing the scene from its start to that point, and kept in a cache folder beside a JSON
//! file that says what it is the state of (packice version, the scene with every default
//! filled in, seed, speed, bow position); a cache entry that does not match is made again.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::dem::counters::StageSeconds;
use crate::hull::ShipHull;
use crate::ice_field::IceField;
use crate::math::Real;
use crate::run::checkpoint::SpeedCheckpoint;
use crate::run::prepared::Prepared;
use crate::run::speed::{Advance, SpeedRunner};
use crate::scene::Scene;
use crate::{Error, Result};

/// What a cached state is the state of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateKey {
    /// The packice that wrote it.
    pub packice_version: String,
    /// The scene as TOML with every default filled in ([`crate::scene::LoadedScene::resolved`]),
    /// so that a changed default or an override makes the state again.
    pub scene_resolved: String,
    /// The field's seed.
    pub seed: u64,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// How far the bow is into the ice, m.
    pub bow_in_ice_m: Real,
}

impl StateKey {
    /// The cache file of this state in `dir` (the JSON key beside it: same name, `.json`).
    pub fn path(&self, dir: &Path, scene_name: &str) -> PathBuf {
        dir.join(format!(
            "{scene_name}-seed{}-U{:.3}-bow{:.2}m.ckpt",
            self.seed, self.speed_mps, self.bow_in_ice_m
        ))
    }
}

/// What the benchmark measured.
#[derive(Clone, Debug, Serialize)]
pub struct InIceReport {
    /// The scene's name.
    pub scene: String,
    /// The field's seed.
    pub seed: u64,
    /// Floes in the field.
    pub floes: usize,
    /// Ship speed, m/s.
    pub speed_mps: Real,
    /// The bow's distance into the ice at the start, m.
    pub bow_in_ice_m: Real,
    /// Simulated time at the start, s.
    pub start_s: Real,
    /// Simulated time stepped, s.
    pub simulated_s: Real,
    /// DEM steps.
    pub steps: usize,
    /// The DEM step, s.
    pub dt_s: Real,
    /// Threads of the pool it ran in.
    pub threads: usize,
    /// Wall time of the stepping, s.
    pub wall_s: Real,
    /// Simulated seconds per wall second.
    pub simulated_per_wall: Real,
    /// Awake floe-steps done (coasting included).
    pub awake_floe_steps: u64,
    /// Of those, coasting.
    pub coasting_floe_steps: u64,
    /// Awake floe-steps per wall second.
    pub awake_floe_steps_per_s: Real,
    /// Floes awake: the mean over the steps, and at the end.
    pub floes_awake_mean: Real,
    /// See `floes_awake_mean`.
    pub floes_awake_end: usize,
    /// Floes frozen at the end, out of the hull's reach.
    pub floes_frozen_end: usize,
    /// Wall seconds per stage over the stretch.
    pub stage_seconds: StageSeconds,
    /// Neighbour-list builds over the stretch.
    pub neighbour_builds: usize,
    /// Woken floes given their neighbour rows without a build over the stretch.
    pub woken_rows: usize,
    /// Mean ice force on the hull along -x over the stretch, N (a check that the state is the
    /// run's: the same stretch of a run gives the same number).
    pub mean_ice_resistance_n: Real,
    /// Wall time spent making the state, s; `None` when it came from the cache.
    pub state_made_s: Option<Real>,
}

/// Where a state came from.
#[derive(Clone, Debug, Default)]
pub struct StateOrigin {
    /// Wall time spent making it, s; `None` when it came from the cache.
    pub made_s: Option<Real>,
    /// Why a cached state was not used, when one was there but could not be read.
    pub unusable_cache: Option<String>,
}

/// The state of `speed` with the bow `bow_in_ice_m` into the ice: from the cache in `dir`
/// when it holds it, else made by sailing there (and cached). Returns the runner, ready to
/// step, and where the state came from. `resolved` is `scene` resolved
/// ([`crate::scene::LoadedScene::resolved`]): the cache's key.
#[allow(clippy::too_many_arguments)]
pub fn state(
    scene: &Scene,
    resolved: &Scene,
    hull: &ShipHull,
    field: &IceField,
    prepared: &Prepared,
    speed: Real,
    bow_in_ice_m: Real,
    dir: &Path,
) -> Result<(SpeedRunner, StateOrigin)> {
    let ship = scene
        .ship
        .as_ref()
        .ok_or_else(|| Error::Setup("the scene has no [ship]".into()))?;
    let ice_edge = scene.ice.field.x_start_m.get();
    let ice_length = scene.ice.field.length_m.get();
    if !(bow_in_ice_m >= 0.0 && bow_in_ice_m < ice_length) {
        return Err(Error::Setup(format!(
            "the bow can be 0 to {ice_length} m into this scene's ice, not {bow_in_ice_m} m"
        )));
    }
    let start_s = (ice_edge + bow_in_ice_m - ship.start_bow_x_m.get()) / speed;
    if start_s < 0.0 {
        return Err(Error::Setup(format!(
            "the ship starts {} m past that point",
            -start_s * speed
        )));
    }
    let key = StateKey {
        packice_version: env!("CARGO_PKG_VERSION").to_owned(),
        scene_resolved: resolved
            .to_toml("")
            .map_err(|e| Error::Setup(format!("writing the scene as TOML: {e}")))?,
        seed: scene.seed,
        speed_mps: speed,
        bow_in_ice_m,
    };
    let path = key.path(dir, &scene.name);
    let key_path = path.with_extension("json");
    let mut runner = SpeedRunner::new(scene, hull, field, prepared, speed, None)?;
    let cached = std::fs::read_to_string(&key_path)
        .ok()
        .and_then(|text| serde_json::from_str::<StateKey>(&text).ok())
        .is_some_and(|k| k == key)
        && path.is_file();
    let mut origin = StateOrigin::default();
    if cached {
        // NOTE: a state this build cannot read (a checkpoint of another layout under the same
        // version) is made again rather than refused: the cache is only a cache.
        match SpeedCheckpoint::read(&path).and_then(|c| runner.restore(c)) {
            Ok(()) => return Ok((runner, origin)),
            Err(e) => {
                origin.unusable_cache = Some(format!("`{}`: {e}", path.display()));
                runner = SpeedRunner::new(scene, hull, field, prepared, speed, None)?;
            }
        }
    }
    let started = Instant::now();
    let steps = (start_s / runner.sim.dt).round() as usize;
    let stop = AtomicBool::new(false);
    if runner.advance(steps, &stop)? == Advance::Finished {
        return Err(Error::Setup(format!(
            "the speed ended before the bow was {bow_in_ice_m} m into the ice"
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io("creating", dir, e))?;
    // NOTE: the old key goes first, so that a stop between the two writes leaves a state
    // without a key (made again) rather than a new state under an old key.
    if key_path.exists() {
        std::fs::remove_file(&key_path).map_err(|e| Error::io("removing", &key_path, e))?;
    }
    runner.checkpoint().write(&path)?;
    let text = serde_json::to_string_pretty(&key).expect("a key serialises");
    std::fs::write(&key_path, text + "\n").map_err(|e| Error::io("writing", &key_path, e))?;
    origin.made_s = Some(started.elapsed().as_secs_f64());
    Ok((runner, origin))
}

/// Steps `runner` for `simulated_s` and measures it.
pub fn measure(
    mut runner: SpeedRunner,
    simulated_s: Real,
    scene: &Scene,
    bow_in_ice_m: Real,
    state_made_s: Option<Real>,
) -> Result<InIceReport> {
    let start_s = runner.sim.time;
    let steps = (simulated_s / runner.sim.dt).round().max(1.0) as usize;
    let (stages0, awake0, coasting0, builds0, rows0) = (
        runner.sim.seconds,
        runner.sim.activity.awake_body_steps,
        runner.sim.activity.coasting_body_steps,
        runner.sim.neighbour_builds(),
        runner.sim.woken_rows_added(),
    );
    let samples0 = runner.progress.samples.len();
    let stop = AtomicBool::new(false);
    let started = Instant::now();
    let mut awake_sum = 0usize;
    let mut done = 0;
    // NOTE: the awake floes are counted every `SAMPLE_EVERY` steps; stepping in chunks adds
    // nothing to what a run does.
    const SAMPLE_EVERY: usize = 256;
    while done < steps {
        let chunk = (steps - done).min(SAMPLE_EVERY);
        let before = runner.progress.step;
        let status = runner.advance(chunk, &stop)?;
        let did = runner.progress.step - before;
        awake_sum += runner.sim.awake_count() * did;
        done += did;
        if status == Advance::Finished || did == 0 {
            break;
        }
    }
    let wall_s = started.elapsed().as_secs_f64();
    let s = &runner.sim;
    let stages = s.seconds.since(&stages0);
    let awake = s.activity.awake_body_steps - awake0;
    let simulated = done as Real * s.dt;
    let new_samples = &runner.progress.samples[samples0..];
    let mean_ice_resistance_n = if new_samples.is_empty() {
        0.0
    } else {
        -new_samples.iter().map(|x| x.ice_force_n[0]).sum::<Real>() / new_samples.len() as Real
    };
    Ok(InIceReport {
        scene: scene.name.clone(),
        seed: scene.seed,
        floes: s.bodies.len(),
        speed_mps: runner.speed_mps,
        bow_in_ice_m,
        start_s,
        simulated_s: simulated,
        steps: done,
        dt_s: s.dt,
        threads: rayon::current_num_threads(),
        wall_s,
        simulated_per_wall: simulated / wall_s,
        awake_floe_steps: awake,
        coasting_floe_steps: s.activity.coasting_body_steps - coasting0,
        awake_floe_steps_per_s: awake as Real / wall_s,
        floes_awake_mean: awake_sum as Real / done.max(1) as Real,
        floes_awake_end: s.awake_count(),
        floes_frozen_end: s.frozen_count(),
        stage_seconds: stages,
        neighbour_builds: s.neighbour_builds() - builds0,
        woken_rows: s.woken_rows_added() - rows0,
        mean_ice_resistance_n,
        state_made_s,
    })
}
