//! `packice run [SCENE]`: the resistance run. The speeds run side by side (as many at a time
//! as there are threads, each on its own thread: their DEM steps are too short to share
//! well), each writing its time series, frames and pictures; the table comes at the end.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use packice::hull::ShipHull;
use packice::ice_field::{self, FieldSpec, IceField};
use packice::math::{Real, Vector3};
use packice::open_water;
use packice::output::Activity;
use packice::output::run_view;
use packice::output::vtk;
use packice::run::checkpoint::{FrameEntry, FrameLog, SpeedCheckpoint};
use packice::run::prepared::Prepared;
use packice::run::speed::{Advance, SpeedRun, SpeedRunner};
use packice::run::world;
use packice::scene::{self, DEFAULT_KG_FRACTION_OF_DEPTH, Scene};

use super::run_folder::{RunManifest, RunParameters, SpeedSummary, Summary, write_resolved_scene};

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

/// What one speed needs from the run.
pub(super) struct Shared<'a> {
    pub(super) scene: &'a Scene,
    pub(super) hull: &'a ShipHull,
    pub(super) field: &'a IceField,
    pub(super) prepared: &'a Prepared,
    pub(super) duration: Option<Real>,
    pub(super) out: &'a Path,
    pub(super) checkpoint_every_s: Real,
}

pub fn run(args: Args) -> Result<()> {
    // A new run, or the interrupted one in --resume DIR.
    let (manifest, out) = match &args.resume {
        Some(dir) => {
            let manifest = RunManifest::read(dir)?;
            if manifest.packice_version != env!("CARGO_PKG_VERSION") {
                bail!(
                    "the run in `{}` was started by packice {}; this is {}",
                    dir.display(),
                    manifest.packice_version,
                    env!("CARGO_PKG_VERSION")
                );
            }
            (manifest, dir.clone())
        }
        None => {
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
            std::fs::create_dir_all(&out)
                .with_context(|| format!("creating `{}`", out.display()))?;
            // A new run replaces the results, checkpoints and frames of an old one.
            for sub in ["results", "checkpoints", "frames"] {
                let dir = out.join(sub);
                if dir.exists() {
                    std::fs::remove_dir_all(&dir)
                        .with_context(|| format!("clearing `{}`", dir.display()))?;
                }
            }
            manifest.write(&out)?;
            (manifest, out)
        }
    };
    if !(args.checkpoint_every > 0.0 && args.checkpoint_every.is_finite()) {
        bail!("--checkpoint-every must be a positive number of seconds");
    }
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
    let speeds = manifest.speeds.clone();
    let threads = match args.threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    for sub in ["results", "checkpoints"] {
        let dir = out.join(sub);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating `{}`", dir.display()))?;
    }
    // The first Ctrl-C stops the speeds at their next coupling step, where they write their
    // checkpoints and partial outputs.
    on_ctrl_c(&STOP, "writing checkpoints")?;
    let (hull, field, open) = scene_parts(&loaded, &speeds)?;
    write_resolved_scene(
        &out.join(scene::RESOLVED_SCENE_FILE),
        &loaded,
        &hull,
        &speeds,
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

    // Lanes: as many speeds at a time as threads, the rest of the threads shared among them.
    let lanes = threads.min(speeds.len());
    let per_lane = (threads / lanes).max(1);
    // The slowest speed sails longest: start it first.
    let mut order: Vec<usize> = (0..speeds.len()).collect();
    order.sort_by(|&a, &b| speeds[a].total_cmp(&speeds[b]));
    let next = AtomicUsize::new(0);
    let bars = MultiProgress::with_draw_target(if args.quiet || !std::io::stderr().is_terminal() {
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
                        Ok(pool) => pool.install(|| run_one(&shared, speeds[k], &bars)),
                        Err(e) => Err(anyhow::anyhow!("setting up the thread pool: {e}")),
                    };
                    results.lock().expect("no panics")[k] = Some(r);
                }
            });
        }
    });
    let results = results.into_inner().expect("no panics");

    let mut summary = Summary {
        packice_version: env!("CARGO_PKG_VERSION").to_owned(),
        scene: s.name.clone(),
        seed: s.seed,
        floes: field.floes.len(),
        threads,
        parameters: Some(RunParameters::new(&hull, &field)),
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
    summary.write(&out)?;
    print_table(&summary, field.spec.thickness_m);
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

/// Writes the next frame of a speed: floes and hull as VTK (and the `.pvd` collection
/// anew), the top view as PNG.
pub(super) fn write_frame(
    shared: &Shared,
    runner: &SpeedRunner,
    dir: &Path,
    tag: &str,
    frames: &mut FrameLog,
) -> Result<()> {
    let s = shared.scene;
    let k = frames.written;
    frames.written += 1;
    let t = runner.sim.time;
    let pose = runner.hull_pose();
    if s.output.vtk {
        let floes = format!("floes_{k:04}.vtp");
        let hull = format!("hull_{k:04}.vtp");
        vtk::write_floe_frame(&runner.sim, shared.field, &dir.join(&floes))?;
        let load = vtk::HullLoad {
            time_s: t,
            ice_force_n: runner.sim.hull_forces.force,
            contacts: runner.sim.hull_forces.contacts,
        };
        vtk::write_mesh(&shared.hull.mesh, &pose, Some(&load), &dir.join(&hull))?;
        for (part, file) in [(0, floes), (1, hull)] {
            frames.entries.push(FrameEntry {
                time_s: t,
                part,
                file: format!("frames/{tag}/{file}"),
            });
        }
        // The collection is current after every frame, so that a long run can be watched.
        vtk::write_pvd(
            &frames.entries,
            &shared.out.join(format!("frames_{tag}.pvd")),
        )?;
    }
    if s.output.png {
        let outline = run_view::waterline_outline(&shared.hull.mesh, shared.hull.draft_m, &pose);
        let bow = runner.bow_x_m();
        let length = shared.hull.mesh.bounds().1.x - shared.hull.mesh.bounds().0.x;
        let half = 0.5 * s.tank.width_m.get();
        let x = (
            (bow - length - 2.0).max(0.0),
            (bow + 2.0).min(s.tank.length_m.get()),
        );
        let activity: Vec<Activity> = (0..runner.sim.bodies.len())
            .map(|i| Activity::of(&runner.sim, i))
            .collect();
        run_view::write_top_view(
            &runner.floe_tops(),
            &activity,
            &outline,
            x,
            (-half, half),
            &run_view::TopViewLabel {
                scene: &s.name,
                speed_mps: runner.speed_mps,
                time_s: t,
            },
            &dir.join(format!("top_{k:04}.png")),
        )?;
    }
    Ok(())
}

pub(super) fn print_table(summary: &Summary, thickness_m: Real) {
    println!(
        "{:>7}  {:>6}  {:>17}  {:>11}  {:>9}  {:>13}  {:>8}  {:>8}  {:>13}",
        "U (m/s)",
        "Fr",
        "ice R (N, 95 %)",
        "open R (N)",
        "total (N)",
        "window (s)",
        "steps",
        "wall (s)",
        "track/beside C"
    );
    for r in &summary.speeds {
        let ice = r
            .run
            .ice_resistance_n
            .map_or("-".to_owned(), |m| format!("{:.2} ± {:.2}", m.mean, m.ci95));
        let total = r
            .total_resistance_n
            .map_or("-".to_owned(), |t| format!("{t:.2}"));
        let channel = r.run.channel.map_or("-".to_owned(), |c| {
            format!(
                "{:.2} / {:.2}",
                c.track_concentration, c.beside_concentration
            )
        });
        println!(
            "{:>7.3}  {:>6.3}  {:>17}  {:>11.2}  {:>9}  {:>13}  {:>8}  {:>8.1}  {:>13}{}",
            r.run.speed_mps,
            r.froude,
            ice,
            r.open_water_resistance_n,
            total,
            if r.run.window_s.1 > r.run.window_s.0 {
                format!("{:.2}-{:.2}", r.run.window_s.0, r.run.window_s.1)
            } else {
                "-".to_owned()
            },
            r.run.steps,
            r.run.wall_s,
            channel,
            if r.run.finished {
                ""
            } else {
                "  (interrupted)"
            }
        );
        if r.run.max_hull_overlap_m > 0.25 * thickness_m {
            println!(
                "         warning: a floe reached {:.2e} m into the hull (over h/4)",
                r.run.max_hull_overlap_m
            );
        }
        if let Some(e) = &r.run.energy {
            println!("         {}", energy_line(e));
        }
    }
}

/// The energy audit of a speed in one line: the ship's work and where it went, J.
pub(super) fn energy_line(e: &packice::dem::energy::EnergyAudit) -> String {
    format!(
        "energy {:.1}-{:.1} s: ship work {:.4} J = kinetic {:+.4} + potential {:+.4} + \
         elastic {:+.4} + damping {:.4} + friction {:.4} - stiffening {:.4} + water {:.4} + \
         pressure {:+.4} + sleeping {:.4} + residual {:+.2e} ({:+.2} %)",
        e.from_s,
        e.to_s,
        e.ship_work_j,
        e.kinetic_change_j,
        e.potential_change_j,
        e.elastic_change_j,
        e.contact_damping_j,
        e.contact_friction_j,
        e.contact_stiffening_j,
        e.water_j,
        e.pressure_j,
        e.sleeping_j,
        e.residual_j,
        100.0 * e.residual_fraction
    )
}

/// A buffered writer of a new file at `path`.
pub(super) fn create_buffered(path: &Path) -> Result<std::io::BufWriter<std::fs::File>> {
    let file =
        std::fs::File::create(path).with_context(|| format!("writing `{}`", path.display()))?;
    Ok(std::io::BufWriter::new(file))
}

pub(super) fn write_timeseries(path: &Path, r: &SpeedRun) -> Result<()> {
    let mut w = create_buffered(path)?;
    writeln!(
        w,
        "t_s,bow_x_m,heave_m,pitch_rad,ice_fx_n,ice_fy_n,ice_fz_n,ice_mx_nm,ice_my_nm,ice_mz_nm,hull_contacts,floes_awake,wall_s"
    )?;
    for x in &r.samples {
        let f = Vector3::from(x.ice_force_n);
        let m = Vector3::from(x.ice_moment_nm);
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            x.t_s,
            x.bow_x_m,
            x.heave_m,
            x.pitch_rad,
            f.x,
            f.y,
            f.z,
            m.x,
            m.y,
            m.z,
            x.hull_contacts,
            x.floes_awake,
            x.wall_s
        )?;
    }
    w.flush()?;
    Ok(())
}
