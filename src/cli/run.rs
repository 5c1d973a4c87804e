//! `packice run [SCENE]`: the resistance run. The speeds run side by side (as many at a time
//! as there are threads, each on its own thread: their DEM steps are too short to share
//! well), each writing its time series, frames and pictures; the table comes at the end.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use packice::math::Real;
use packice::open_water;
use packice::output::run_view;
use packice::run::checkpoint::{FrameLog, SpeedCheckpoint};
use packice::run::prepared::Prepared;
use packice::run::speed::{Advance, SpeedRunner};
use packice::run::speed_record::SpeedRun;
use packice::scene;

use super::run_folder::{
    RunManifest, RunParameters, SpeedSummary, Summary, fresh_run_folder, write_resolved_scene,
};
use super::run_output::{Shared, print_table, write_frame, write_timeseries};
use super::setup::{
    SceneArgs, SeedArg, checkpoint_every_s, duration_s, on_ctrl_c, positive_speed, scene_parts,
    thread_count,
};

/// Raised by Ctrl-C: the speeds stop at their next coupling step and write what they have.
static STOP: AtomicBool = AtomicBool::new(false);

/// DEM steps between progress updates.
const PROGRESS_EVERY: usize = 2000;

/// Arguments of `packice run`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Speeds to run, m/s [default: the scene's `ship.speeds_mps`].
    #[arg(long, value_delimiter = ',')]
    speeds: Option<Vec<f64>>,
    /// Simulated seconds per speed [default: the scene's `time.duration_s`, else until the
    /// bow has left the ice].
    #[arg(long)]
    duration: Option<f64>,
    /// Output folder [default: run-<scene name>, run-<scene name>-seed<SEED> with --seed].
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
    #[command(flatten)]
    seed: SeedArg,
    /// Continue the interrupted run in DIR (its scene, `--set` changes, speeds, duration and
    /// seed are the ones it was started with, kept in its run.json; speeds already done are
    /// not run again).
    #[arg(
        long,
        value_name = "DIR",
        conflicts_with_all = ["scene", "set", "seed", "speeds", "duration", "out"]
    )]
    resume: Option<PathBuf>,
}

/// Runs `packice run`: the run folder (new, or the one resumed), the scene's parts, the
/// speeds, then the summary and the table.
pub fn run(args: Args) -> Result<()> {
    // (The arguments are checked before a new run clears its folder.)
    let checkpoint_every_s = checkpoint_every_s(args.checkpoint_every)?;
    let threads = thread_count(args.threads)?;
    // A new run, or the interrupted one in --resume DIR.
    let (manifest, out) = match &args.resume {
        Some(dir) => (read_resumed(dir)?, dir.clone()),
        None => start_new(&args)?,
    };
    let loaded = load_run_scene(&manifest)?;
    let s = &loaded.scene;
    let speeds = &manifest.speeds;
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
        checkpoint_every_s,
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
    fresh_run_folder(&out)?;
    manifest.write(&out)?;
    Ok((manifest, out))
}

/// The manifest of a new run and its output folder, from the arguments and the scene (which
/// must have a ship); refuses speeds and a duration that are not positive numbers.
fn new_manifest(args: &Args) -> Result<(RunManifest, PathBuf)> {
    let loaded = args.scene.load()?;
    let Some(ship) = &loaded.scene.ship else {
        bail!("{} has no [ship]: nothing to run", loaded.origin);
    };
    let speeds = args
        .speeds
        .clone()
        .unwrap_or_else(|| ship.speeds_mps.iter().map(|v| v.get()).collect());
    for &v in &speeds {
        positive_speed("--speeds", v)?;
    }
    if speeds.is_empty() {
        bail!("--speeds: no speed given");
    }
    let duration = duration_s(args.duration, &loaded.scene)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(match args.seed.seed {
            Some(seed) => format!("run-{}-seed{seed}", loaded.scene.name),
            None => format!("run-{}", loaded.scene.name),
        })
    });
    let manifest = RunManifest {
        packice_version: env!("CARGO_PKG_VERSION").to_owned(),
        scene_arg: args.scene.scene.clone(),
        scene_source: loaded.source.clone(),
        set: args.scene.set.clone(),
        speeds,
        duration_s: duration,
        seed: args.seed.seed,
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
             foam_case/Allrun); `packice run` takes `still`, `potential`, `dawson` or `recorded`",
            loaded.origin
        );
    }
    Ok(loaded)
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
