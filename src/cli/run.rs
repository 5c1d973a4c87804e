//! `packice run [SCENE]`: the resistance run. The speeds run side by side (as many at a time
//! as there are threads, each on its own thread: their DEM steps are too short to share
//! well), each writing its time series, frames and pictures; the table comes at the end.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use packice::hull::ShipHull;
use packice::ice_field::{self, FieldSpec, IceField};
use packice::math::Real;
use packice::open_water;
use packice::output::run_view;
use packice::run::checkpoint::{FrameLog, SpeedCheckpoint};
use packice::run::prepared::Prepared;
use packice::run::speed::{Advance, SpeedRunner};
use packice::run::speed_record::SpeedRun;
use packice::run::world;
use packice::scene::{self, DEFAULT_KG_FRACTION_OF_DEPTH};

use super::run_folder::{RunManifest, RunParameters, SpeedSummary, Summary, write_resolved_scene};
use super::run_output::{Shared, print_table, write_frame, write_timeseries};

/// Raised by Ctrl-C: the speeds stop at their next coupling step and write what they have.
static STOP: AtomicBool = AtomicBool::new(false);

/// DEM steps between progress updates.
const PROGRESS_EVERY: usize = 2000;

/// Arguments of `packice run`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in scene name or path to a scene file.
    #[arg(default_value = "quick", conflicts_with = "resume")]
    scene: String,
    /// Change a scene value first, as a dotted key of the scene file (e.g. `--set
    /// ice.floe_model=composite --set time.dt_safety_factor=0.2`); repeatable; kept in
    /// run.json for --resume.
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "resume")]
    set: Vec<String>,
    /// Speeds to run, m/s [default: the scene's `ship.speeds_mps`].
    #[arg(long, value_delimiter = ',')]
    speeds: Option<Vec<f64>>,
    /// Simulated seconds per speed [default: the scene's `time.duration_s`, else until the
    /// bow has left the ice].
    #[arg(long)]
    duration: Option<f64>,
    /// Output folder [default: run-<scene name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Threads [default: all cores]; the speeds share them.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Simulated seconds between checkpoints of each speed.
    #[arg(long, default_value_t = 1.0)]
    checkpoint_every: f64,
    /// Generate the ice field from this seed instead of the scene's `seed` (another sample
    /// of the same pack ice: a few seeds give the spread between fields) [default output
    /// folder then: run-<scene name>-seed<SEED>].
    #[arg(long, conflicts_with = "resume")]
    seed: Option<u64>,
    /// Continue the interrupted run in DIR (its scene, speeds, duration and seed are the ones
    /// it was started with; speeds already done are not run again).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["speeds", "duration", "out"])]
    resume: Option<PathBuf>,
}

/// Runs `packice run`: the run folder (new, or the one resumed), the scene's parts, the
/// speeds, then the summary and the table.
pub fn run(args: Args) -> Result<()> {
    // A new run, or the interrupted one in --resume DIR.
    let (manifest, out) = match &args.resume {
        Some(dir) => (read_resumed(dir)?, dir.clone()),
        None => start_new(&args)?,
    };
    if !(args.checkpoint_every > 0.0 && args.checkpoint_every.is_finite()) {
        bail!("--checkpoint-every must be a positive number of seconds");
    }
    let loaded = load_run_scene(&manifest)?;
    let s = &loaded.scene;
    let speeds = &manifest.speeds;
    let threads = thread_count(args.threads)?;
    for sub in ["results", "checkpoints"] {
        let dir = out.join(sub);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating `{}`", dir.display()))?;
    }
    // The first Ctrl-C stops the speeds at their next coupling step, where they write their
    // checkpoints and partial outputs.
    on_ctrl_c(&STOP, "writing checkpoints")?;
    let (hull, field, open) = scene_parts(&loaded, speeds)?;
    write_resolved_scene(
        &out.join(scene::RESOLVED_SCENE_FILE),
        &loaded,
        &hull,
        speeds,
        manifest.duration_s,
    )?;
    println!(
        "{}: {} floes, {} speed(s) on {} thread(s), in {}; {} {}",
        s.name,
        field.floes.len(),
        speeds.len(),
        threads,
        s.flow.describe(),
        if args.resume.is_some() {
            "resuming"
        } else {
            "writing"
        },
        out.display()
    );
    let prepared = Prepared::new(s, &hull, &field)?;
    let shared = Shared {
        scene: s,
        hull: &hull,
        field: &field,
        prepared: &prepared,
        duration: manifest.duration_s,
        out: &out,
        checkpoint_every_s: args.checkpoint_every,
    };
    let results = run_speeds(&shared, speeds, threads, args.quiet);
    let (summary, errors) = summarize(&shared, threads, speeds, &open, results);
    summary.write(&out)?;
    print_table(&summary, field.spec.thickness_m);
    outcome(&summary, &errors, &out)
}

/// The manifest of the interrupted run in `dir`, refused if another packice version
/// started it.
fn read_resumed(dir: &Path) -> Result<RunManifest> {
    let manifest = RunManifest::read(dir)?;
    if manifest.packice_version != env!("CARGO_PKG_VERSION") {
        bail!(
            "the run in `{}` was started by packice {}; this is {}",
            dir.display(),
            manifest.packice_version,
            env!("CARGO_PKG_VERSION")
        );
    }
    Ok(manifest)
}

/// A new run: its manifest from the arguments, written to its output folder (created), where
/// it replaces the results, checkpoints and frames of an old run.
fn start_new(args: &Args) -> Result<(RunManifest, PathBuf)> {
    let (manifest, out) = new_manifest(args)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating `{}`", out.display()))?;
    for sub in ["results", "checkpoints", "frames"] {
        let dir = out.join(sub);
        if dir.exists() {
            std::fs::remove_dir_all(&dir)
                .with_context(|| format!("clearing `{}`", dir.display()))?;
        }
    }
    manifest.write(&out)?;
    Ok((manifest, out))
}

/// The manifest of a new run and its output folder, from the arguments and the scene (which
/// must have a ship); refuses speeds and a duration that are not positive numbers.
fn new_manifest(args: &Args) -> Result<(RunManifest, PathBuf)> {
    let loaded = scene::load_with(&args.scene, &args.set)?;
    let Some(ship) = &loaded.scene.ship else {
        bail!("{} has no [ship]: nothing to run", loaded.origin);
    };
    let speeds = args
        .speeds
        .clone()
        .unwrap_or_else(|| ship.speeds_mps.iter().map(|v| v.get()).collect());
    if let Some(v) = speeds.iter().find(|v| !(**v > 0.0 && v.is_finite())) {
        bail!("--speeds: {v} is not a positive speed");
    }
    if speeds.is_empty() {
        bail!("--speeds: no speed given");
    }
    let duration = args
        .duration
        .or_else(|| loaded.scene.time.duration_s.map(|d| d.get()));
    if duration.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
        bail!("--duration must be a positive number of seconds");
    }
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(match args.seed {
            Some(seed) => format!("run-{}-seed{seed}", loaded.scene.name),
            None => format!("run-{}", loaded.scene.name),
        })
    });
    let manifest = RunManifest {
        packice_version: env!("CARGO_PKG_VERSION").to_owned(),
        scene_arg: args.scene.clone(),
        scene_source: loaded.source.clone(),
        set: args.set.clone(),
        speeds,
        duration_s: duration,
        seed: args.seed,
    };
    Ok((manifest, out))
}

/// The run's scene from its manifest, with the manifest's seed; refused without a ship or
/// with the coupled flow.
fn load_run_scene(manifest: &RunManifest) -> Result<scene::LoadedScene> {
    let mut loaded = manifest.load_scene()?;
    if let Some(seed) = manifest.seed {
        loaded.scene.seed = seed;
    }
    let s = &loaded.scene;
    let Some(_) = &s.ship else {
        bail!("{} has no [ship]: nothing to run", loaded.origin);
    };
    if matches!(s.flow, scene::Flow::Openfoam(_)) {
        bail!(
            "{}: flow model `openfoam` runs coupled to OpenFOAM: `packice serve` (started by \
             foam_case/Allrun); `packice run` takes `still`, `potential` or `recorded`",
            loaded.origin
        );
    }
    Ok(loaded)
}

/// The threads of `--threads`, else all cores.
fn thread_count(threads: Option<usize>) -> Result<usize> {
    Ok(match threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    })
}

/// Runs the speeds in lanes, as many at a time as threads, the rest of the threads shared
/// among them, the slowest first; their outcomes in the order of `speeds` (`None`: not run).
fn run_speeds(
    shared: &Shared,
    speeds: &[Real],
    threads: usize,
    quiet: bool,
) -> Vec<Option<Result<SpeedRun>>> {
    let lanes = threads.min(speeds.len());
    let per_lane = (threads / lanes).max(1);
    // The slowest speed sails longest: start it first.
    let mut order: Vec<usize> = (0..speeds.len()).collect();
    order.sort_by(|&a, &b| speeds[a].total_cmp(&speeds[b]));
    let next = AtomicUsize::new(0);
    let bars = MultiProgress::with_draw_target(if quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    });
    let results: Mutex<Vec<Option<Result<SpeedRun>>>> =
        Mutex::new((0..speeds.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..lanes {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(per_lane)
                    .build();
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&k) = order.get(i) else { break };
                    let r = match &pool {
                        Ok(pool) => pool.install(|| run_one(shared, speeds[k], &bars)),
                        Err(e) => Err(anyhow::anyhow!("setting up the thread pool: {e}")),
                    };
                    results.lock().expect("no panics")[k] = Some(r);
                }
            });
        }
    });
    results.into_inner().expect("no panics")
}

/// The run's summary from the speeds' outcomes (`open`: their open-water resistance), and a
/// line for each speed that failed or did not run.
fn summarize(
    shared: &Shared,
    threads: usize,
    speeds: &[Real],
    open: &[open_water::OpenWaterPoint],
    results: Vec<Option<Result<SpeedRun>>>,
) -> (Summary, Vec<String>) {
    let (s, hull, field) = (shared.scene, shared.hull, shared.field);
    let mut summary = Summary {
        packice_version: env!("CARGO_PKG_VERSION").to_owned(),
        scene: s.name.clone(),
        seed: s.seed,
        floes: field.floes.len(),
        threads,
        parameters: Some(RunParameters::new(hull, field)),
        speeds: Vec::new(),
    };
    let mut errors = Vec::new();
    for (k, r) in results.into_iter().enumerate() {
        match r {
            Some(Ok(r)) => {
                summary.speeds.push(SpeedSummary::new(
                    &r,
                    open[k].holtrop_mennen_n,
                    hull.lpp_m,
                    None,
                ));
            }
            Some(Err(e)) => errors.push(format!("U = {} m/s: {e:#}", speeds[k])),
            None => errors.push(format!("U = {} m/s: not run", speeds[k])),
        }
    }
    (summary, errors)
}

/// The run's end: the speeds' errors, or, when a speed was interrupted, how to continue it.
fn outcome(summary: &Summary, errors: &[String], out: &Path) -> Result<()> {
    if !errors.is_empty() {
        bail!("{}", errors.join("\n"));
    }
    if summary.speeds.iter().any(|r| !r.run.finished) {
        bail!(
            "interrupted: the partial results are in `{}`; `packice run --resume {}` continues",
            out.display(),
            out.display()
        );
    }
    Ok(())
}

/// The first Ctrl-C raises `stop` and says `what` happens now; a second one ends the process
/// at once.
pub(super) fn on_ctrl_c(stop: &'static AtomicBool, what: &'static str) -> Result<()> {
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
pub(super) fn scene_parts(
    loaded: &scene::LoadedScene,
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

/// Runs one speed with its outputs: from its saved result if it is done, from its checkpoint
/// if it was interrupted, else from the start.
fn run_one(shared: &Shared, speed: Real, bars: &MultiProgress) -> Result<SpeedRun> {
    let s = shared.scene;
    let tag = format!("U{speed:.3}");
    let result_path = shared.out.join("results").join(format!("{tag}.json"));
    if result_path.is_file() {
        let text = std::fs::read_to_string(&result_path)
            .with_context(|| format!("reading `{}`", result_path.display()))?;
        return serde_json::from_str(&text)
            .with_context(|| format!("reading `{}`", result_path.display()));
    }
    let mut runner = SpeedRunner::new(
        s,
        shared.hull,
        shared.field,
        shared.prepared,
        speed,
        shared.duration,
    )?;
    let checkpoint_path = shared.out.join("checkpoints").join(format!("{tag}.ckpt"));
    let mut frames = FrameLog::default();
    if checkpoint_path.is_file() {
        let checkpoint = SpeedCheckpoint::read(&checkpoint_path)?;
        frames = checkpoint.frames.clone();
        runner
            .restore(checkpoint)
            .with_context(|| format!("resuming from `{}`", checkpoint_path.display()))?;
    }
    let frames_dir = shared.out.join("frames").join(&tag);
    let frame_every = s.output.frame_interval_s.get();
    let (write_vtk, write_png) = (s.output.vtk, s.output.png);
    if write_vtk || write_png {
        std::fs::create_dir_all(&frames_dir)
            .with_context(|| format!("creating `{}`", frames_dir.display()))?;
    }
    let bar = bars.add(ProgressBar::new(runner.total_steps() as u64));
    bar.set_style(
        ProgressStyle::with_template("{prefix:>9} [{bar:30}] {percent:>3}% {msg} ETA {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("{speed:.3} m/s"));
    bar.set_position(runner.progress.step as u64);
    bar.reset_eta();
    let save = |runner: &SpeedRunner, frames: &FrameLog| -> Result<()> {
        let mut checkpoint = runner.checkpoint();
        checkpoint.frames = frames.clone();
        checkpoint.write(&checkpoint_path)?;
        Ok(())
    };
    let mut next_checkpoint_s = runner.sim.time + shared.checkpoint_every_s;
    let status = loop {
        if runner.sim.time + 0.5 * runner.sim.dt >= frames.next_s {
            write_frame(shared, &runner, &frames_dir, &tag, &mut frames)?;
            frames.next_s += frame_every;
        }
        let to_frame = ((frames.next_s - runner.sim.time) / runner.sim.dt)
            .ceil()
            .max(1.0) as usize;
        let status = runner.advance(to_frame.min(PROGRESS_EVERY), &STOP)?;
        bar.set_position(runner.progress.step as u64);
        bar.set_message(format!(
            "t {:.2}/{:.2} s, {} awake ({} coasting)",
            runner.sim.time,
            runner.end_time_s(),
            runner.sim.awake_count(),
            runner.sim.coasting_count()
        ));
        match status {
            Advance::Paused => {
                if runner.sim.time >= next_checkpoint_s {
                    save(&runner, &frames)?;
                    next_checkpoint_s = runner.sim.time + shared.checkpoint_every_s;
                }
            }
            Advance::Stopped => {
                save(&runner, &frames)?;
                break status;
            }
            Advance::Finished => break status,
        }
    };
    bar.finish_and_clear();
    if status == Advance::Finished {
        // The last state (its frame rewrites the collection).
        write_frame(shared, &runner, &frames_dir, &tag, &mut frames)?;
    }
    let r = runner.finish();
    write_timeseries(&shared.out.join(format!("timeseries_{tag}.csv")), &r)?;
    if write_png {
        run_view::write_force_history(
            &r.samples,
            r.window_s,
            r.ice_resistance_n.map(|m| m.mean),
            &format!("{}: ice resistance at {speed:.3} m/s", s.name),
            &shared.out.join(format!("force_{tag}.svg")),
        )?;
    }
    if r.finished {
        std::fs::write(&result_path, serde_json::to_string(&r)? + "\n")
            .with_context(|| format!("writing `{}`", result_path.display()))?;
        if checkpoint_path.is_file() {
            std::fs::remove_file(&checkpoint_path)
                .with_context(|| format!("removing `{}`", checkpoint_path.display()))?;
        }
    }
    Ok(r)
}
