//! What `run`, `serve`, `study`, `check` and `bench` share, defined once: the arguments that
//! name a scene and change it, the checks of the numbers they take, the Ctrl-C handler, and
//! what a run builds from its scene.

use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};

use packice::hull::ShipHull;
use packice::ice_field::{self, FieldSpec, IceField};
use packice::math::Real;
use packice::open_water;
use packice::run::world;
use packice::scene::{self, DEFAULT_KG_FRACTION_OF_DEPTH, LoadedScene, Scene};

/// The scene a command runs and the changes made to it first.
#[derive(clap::Args, Clone, Debug)]
pub struct SceneArgs {
    /// Built-in scene name (`packice scene list`) or path to a scene file.
    #[arg(default_value = "quick")]
    pub scene: String,
    /// Change a scene value first, as a dotted key of the scene file (e.g. `--set
    /// ice.floe_model=composite --set time.dt_safety_factor=0.2`); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl SceneArgs {
    /// The scene with the `--set` changes.
    pub fn load(&self) -> Result<LoadedScene> {
        Ok(scene::load_with(&self.scene, &self.set)?)
    }
}

/// `--seed`: another field of the same pack ice.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct SeedArg {
    /// Generate the ice field from this seed instead of the scene's `seed` (another sample
    /// of the same pack ice: a few seeds give the spread between fields).
    #[arg(long)]
    pub seed: Option<u64>,
}

impl SeedArg {
    /// Sets the scene's seed, if one was given.
    pub fn apply(&self, loaded: &mut LoadedScene) {
        if let Some(seed) = self.seed {
            loaded.scene.seed = seed;
        }
    }
}

/// `speed`, checked to be a positive speed (`flag` names it in the error), m/s.
pub fn positive_speed(flag: &str, speed: Real) -> Result<Real> {
    if !(speed > 0.0 && speed.is_finite()) {
        bail!("{flag}: {speed} is not a positive speed");
    }
    Ok(speed)
}

/// The simulated seconds per speed: `--duration`, else the scene's `time.duration_s`, else
/// none (until the bow has left the ice); refused unless positive.
pub fn duration_s(arg: Option<Real>, scene: &Scene) -> Result<Option<Real>> {
    let duration = arg.or_else(|| scene.time.duration_s.map(|d| d.get()));
    if duration.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
        bail!("--duration must be a positive number of seconds");
    }
    Ok(duration)
}

/// `--checkpoint-every`, refused unless a positive number of seconds.
pub fn checkpoint_every_s(seconds: Real) -> Result<Real> {
    if !(seconds > 0.0 && seconds.is_finite()) {
        bail!("--checkpoint-every must be a positive number of seconds");
    }
    Ok(seconds)
}

/// The threads of `--threads`, else all cores.
pub fn thread_count(threads: Option<usize>) -> Result<usize> {
    Ok(match threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    })
}

/// The first Ctrl-C raises `stop` and says `what` happens now; a second one ends the process
/// at once.
pub fn on_ctrl_c(stop: &'static AtomicBool, what: &'static str) -> Result<()> {
    ctrlc::set_handler(move || {
        if stop.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!("stopping: {what} (Ctrl-C again to quit at once)");
    })
    .context("installing the Ctrl-C handler")
}

/// What a run builds from its scene (which has a ship): the hull, the ice field and the
/// open-water resistance at `speeds`.
pub fn scene_parts(
    loaded: &LoadedScene,
    speeds: &[Real],
) -> Result<(ShipHull, IceField, Vec<open_water::OpenWaterPoint>)> {
    let s = &loaded.scene;
    let ship = s.ship.as_ref().context("the scene has no [ship]")?;
    let hull = world::ship_hull(loaded)?.context("a ship has a hull")?;
    let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed)?;
    let kg = ship
        .kg_m
        .map_or(DEFAULT_KG_FRACTION_OF_DEPTH * hull.depth_m, |k| k.get());
    let h = open_water::design_hydrostatics(&hull, &s.water, kg);
    let open = open_water::resistance_curve(&hull, &h, &s.water, speeds);
    Ok((hull, field, open))
}
