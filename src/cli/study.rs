//! `packice study SCENE --knob K`: error against run time. Runs the scene at one speed with
//! the knob at each value on the same fields (seeds), and writes the table (`study.md`,
//! `study.csv`, `study.json`) and the chart of error against wall time (`pareto.png`,
//! `pareto.svg`). Every finished run is kept in `results/`, so a study stopped (Ctrl-C) or
//! extended with more values or seeds reruns only what is missing. `--emit` writes the runs
//! still to make as a job list for a cluster instead (`study_jobs`), each line `--job K`, one
//! run. See [`packice::study`] for the statistics.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};

use packice::math::Real;
use packice::run::prepared::{Prepared, UnitFlows};
use packice::run::recordings::recordings_fingerprints;
use packice::run::speed::SpeedRunner;
use packice::scene::{self, Flow, LoadedScene};
use packice::study::{self, Knob, StudyRun};

use super::build_id::{same_build, this_build};
use super::run_folder::write_resolved_scene;
use super::setup::{SceneArgs, duration_s, on_ctrl_c, positive_speed, scene_parts, thread_count};
use super::study_jobs::{self, Emit};
use super::study_report;

static STOP: AtomicBool = AtomicBool::new(false);

/// Arguments of `packice study`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// The setting varied: dt (time.dt_safety_factor; default values 0.1,0.2,0.4),
    /// floe_model (ice.floe_model; composite,rounded_plate), sphere_spacing
    /// (ice.composite_sphere_spacing; 0.5,1.0), field_length (ice.field.length_m; 6,9,12),
    /// flow (flow.model; potential,still; also dawson, the wave-making flow; recorded: a
    /// recorded scene's own recordings, else the CFD recordings shipped with packice, for the
    /// paper's hull; and recorded:PATH, the recordings in the file or folder PATH, e.g.
    /// another mesh level's),
    /// region (time.region_of_influence; off,on),
    /// pressure_gradient (ice.hydrodynamics.pressure_gradient; off,on), added_mass
    /// (ice.hydrodynamics.added_mass; off,on), fill_gaps (flow.fill_gaps of a recorded
    /// scene, e.g. quick-cfd; off,on), flow_velocity and flow_surface (flow.velocity and
    /// flow.surface of a recorded scene: that part of the water from the recording or from
    /// the double body; recorded,potential; also dawson, the wave-making flow's).
    #[arg(long, value_parser = parse_knob)]
    knob: Knob,
    /// The values tried [default: the knob's, above].
    #[arg(long, value_delimiter = ',')]
    values: Option<Vec<String>>,
    /// The value the others are compared with [default: the finest: the smallest step or
    /// spacing, the longest field, composite floes, the shipped CFD recordings (else the
    /// potential flow), the region of influence off, the pressure gradient and the added
    /// mass on, the recording's own velocity and surface].
    #[arg(long)]
    reference: Option<String>,
    /// The fields: one run per value and seed.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    seeds: Vec<u64>,
    /// Ship speed, m/s [default: the scene's fastest].
    #[arg(long)]
    speed: Option<f64>,
    /// Simulated seconds per run [default: the scene's, else until the bow leaves the ice].
    #[arg(long)]
    duration: Option<f64>,
    /// Output folder [default: study-<scene name>-<knob>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Threads [default: all cores]: one run per thread at a time.
    #[arg(long)]
    threads: Option<usize>,
    /// Instead of making the runs: write those still to make as a job list into the study's
    /// folder, for a cluster or a big node: `list` (jobs.txt, one command a line: `bash
    /// jobs.txt`, or `parallel < jobs.txt`) or `slurm` (jobs.txt and study.sbatch, a job array
    /// of one run a task: `sbatch study.sbatch`). The same study command without --emit then
    /// collects what finished.
    #[arg(long, value_enum, conflicts_with = "job")]
    emit: Option<Emit>,
    /// Make only run K of the study (its values by seeds, in order, from 0) and no table: a
    /// line of the job list.
    #[arg(long, value_name = "K")]
    job: Option<usize>,
    /// Reuse saved runs made by another packice build too (by default they are made again:
    /// another build may have other physics).
    #[arg(long)]
    any_build: bool,
}

fn parse_knob(name: &str) -> Result<Knob, String> {
    Knob::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Knob::ALL.iter().map(|k| k.name()).collect();
        format!("one of: {}", names.join(", "))
    })
}

/// One run to make: a value's scene on a field.
struct Job {
    /// Its place among the study's values by seeds (`--job`).
    index: usize,
    value: String,
    seed: u64,
    loaded: LoadedScene,
    path: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    let base = args.scene.load()?;
    // This executable's digest now, before a run could take long enough for it to be rebuilt.
    this_build();
    let knob = args.knob;
    let Some(ship) = &base.scene.ship else {
        bail!("{} has no [ship]: nothing to study", base.origin);
    };
    if matches!(base.scene.flow, scene::Flow::Openfoam(_)) && knob != Knob::Flow {
        bail!(
            "{}'s flow is coupled: study it with an embedded or recorded flow, or vary the flow \
             itself (--knob flow)",
            base.origin
        );
    }
    let of_a_recording = matches!(
        knob,
        Knob::FillGaps | Knob::FlowVelocity | Knob::FlowSurface
    );
    if of_a_recording && !matches!(base.scene.flow, Flow::Recorded { .. }) {
        bail!(
            "--knob {} varies a recorded flow's {}, and {} sails {}: study a scene that replays \
             a recording (e.g. quick-cfd)",
            knob.name(),
            knob.key(),
            base.origin,
            base.scene.flow.describe()
        );
    }
    let speed = match args.speed {
        Some(u) => positive_speed("--speed", u)?,
        None => ship.speeds_mps.iter().map(|v| v.get()).fold(0.0, f64::max),
    };
    let duration = duration_s(args.duration, &base.scene)?;
    let values: Vec<String> = args.values.clone().unwrap_or_else(|| {
        knob.default_values()
            .iter()
            .map(|v| v.to_string())
            .collect()
    });
    if values.len() < 2 {
        bail!("--values: a study needs at least two values");
    }
    if let Some((a, b)) = study::file_name_clash(&values) {
        if a == b {
            bail!("--values: `{a}` is given twice");
        }
        bail!(
            "--values: `{a}` and `{b}` would save their runs under one file name ({}): \
             name one of them otherwise (e.g. another path to the same folder)",
            study::file_name_part(a)
        );
    }
    if args.seeds.is_empty() {
        bail!("--seeds: no seed given");
    }
    let reference = knob
        .reference(&values, args.reference.as_deref())
        .map_err(anyhow::Error::msg)?;
    let threads = thread_count(args.threads)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("study-{}-{}", base.scene.name, knob.name())));
    let results_dir = out.join("results");
    std::fs::create_dir_all(&results_dir)
        .with_context(|| format!("creating `{}`", results_dir.display()))?;

    // Every value's scene, checked before anything runs.
    let mut jobs = Vec::new();
    let mut runs = Vec::new();
    let mut other_builds = 0;
    for value in &values {
        let text = knob
            .apply(&base.source, value)
            .map_err(anyhow::Error::msg)?;
        let mut loaded = scene::parse(&text, base.origin.clone())
            .with_context(|| format!("the scene with {} = {value}", knob.key()))?;
        let (text, legacy_text) = with_flow_fingerprint(text, &loaded.scene.flow, speed)
            .with_context(|| format!("the scene with {} = {value}", knob.key()))?;
        loaded.source = text.clone();
        let name = study::file_name_part(value);
        for &seed in &args.seeds {
            let index = runs.len() + jobs.len();
            let path = results_dir.join(format!("{}={name}_seed{seed}.json", knob.name()));
            let found = saved(&path, &text, speed, duration)
                .or_else(|| saved(&path, &legacy_text, speed, duration));
            match found {
                Some(r) if args.any_build || same_build(&r.build) => runs.push(r),
                found => {
                    other_builds += usize::from(found.is_some());
                    let mut loaded = loaded.clone();
                    loaded.scene.seed = seed;
                    jobs.push(Job {
                        index,
                        value: value.clone(),
                        seed,
                        loaded,
                        path,
                    });
                }
            }
        }
    }
    println!(
        "study of {}, knob {} ({}), U = {speed} m/s, values {}, seeds {}; {} run(s) to make, \
         {} saved; writing {}",
        base.scene.name,
        knob.name(),
        knob.key(),
        values.join(", "),
        join(&args.seeds),
        jobs.len(),
        runs.len(),
        out.display()
    );
    if other_builds > 0 {
        println!(
            "  {other_builds} of the runs to make were saved by another packice build and are \
             made again (--any-build reuses them)"
        );
    }
    if let Some(format) = args.emit {
        if jobs.is_empty() {
            println!(
                "no run to make: every run is saved; this command without --emit collects the study"
            );
            return Ok(());
        }
        let argv = std::env::args_os()
            .skip(1)
            .map(|a| {
                a.into_string().map_err(|a| {
                    anyhow::anyhow!(
                        "--emit: the argument {a:?} is not UTF-8 text, which a job list cannot hold"
                    )
                })
            })
            .collect::<Result<Vec<String>>>()?;
        let indices: Vec<usize> = jobs.iter().map(|j| j.index).collect();
        let files = study_jobs::emit(format, &out, &argv, &indices)?;
        let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
        println!(
            "wrote {} run(s) to make as {}; when they are done, this command without --emit \
             collects the study",
            jobs.len(),
            names.join(" and ")
        );
        return Ok(());
    }
    if let Some(k) = args.job {
        return one_job(
            k,
            values.len() * args.seeds.len(),
            jobs,
            threads,
            speed,
            duration,
        );
    }
    on_ctrl_c(&STOP, "after the runs under way (finished runs are kept)")?;

    // Lanes of one thread each, taking the runs in the order of the values and seeds.
    let lanes = threads.min(jobs.len()).max(1);
    let next = AtomicUsize::new(0);
    let made: Mutex<Vec<Result<StudyRun>>> = Mutex::new(Vec::new());
    // The runs' double-body flow, solved once for all (most knobs keep the hull).
    let flows = UnitFlows::default();
    std::thread::scope(|scope| {
        for _ in 0..lanes {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build();
                while !STOP.load(Ordering::Relaxed) {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let r = match &pool {
                        Ok(pool) => pool.install(|| one_run(job, speed, duration, &flows)),
                        Err(e) => Err(anyhow::anyhow!("setting up the thread pool: {e}")),
                    };
                    let mut made = made.lock().expect("no panics");
                    if let Ok(r) = &r {
                        let done = made.len() + 1;
                        println!(
                            "  [{done}/{}] {} = {}, seed {}: ice R {} in {:.0} s{}",
                            jobs.len(),
                            knob.name(),
                            r.value,
                            r.seed,
                            r.ice_resistance_n.map_or("-".to_owned(), |m| format!(
                                "{:.2} ± {:.2} N",
                                m.mean, m.ci95
                            )),
                            r.wall_s,
                            time_left(&made, r.wall_s, jobs.len() - done, lanes)
                        );
                    }
                    made.push(r);
                }
            });
        }
    });
    let mut errors = Vec::new();
    for r in made.into_inner().expect("no panics") {
        match r {
            Ok(r) => runs.push(r),
            Err(e) => errors.push(format!("{e:#}")),
        }
    }
    if STOP.load(Ordering::Relaxed) {
        bail!(
            "interrupted: {} run(s) kept in `{}`; the same command goes on from there",
            runs.len(),
            results_dir.display()
        );
    }
    if !errors.is_empty() {
        bail!("{}", errors.join("\n"));
    }

    let s = study::combine(&base.scene.name, knob, speed, &values, reference, &runs);
    write_json(&s, &out.join("study.json"))?;
    study_report::write(&s, &out)
}

/// `--job K`: makes run `k` of the `total` if it is among the `jobs` still to make, on
/// `threads` threads.
fn one_job(
    k: usize,
    total: usize,
    jobs: Vec<Job>,
    threads: usize,
    speed: Real,
    duration: Option<Real>,
) -> Result<()> {
    if k >= total {
        bail!("--job {k}: the study's runs are 0 to {}", total - 1);
    }
    let Some(job) = jobs.into_iter().find(|j| j.index == k) else {
        println!("run {k} is saved already");
        return Ok(());
    };
    on_ctrl_c(&STOP, "the run is not kept")?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("setting up the thread pool")?;
    let r = pool.install(|| one_run(&job, speed, duration, &UnitFlows::default()))?;
    println!(
        "  run {k}: {} = {}, seed {}: ice R {} N in {:.0} s",
        job.loaded.scene.name,
        r.value,
        r.seed,
        study_report::interval(r.ice_resistance_n),
        r.wall_s
    );
    Ok(())
}

/// "; about T left" for `left` runs still to make on `lanes` lanes at the mean wall time of
/// the runs made so far (`made` and the one of `wall_s`), or nothing when none are left.
fn time_left(made: &[Result<StudyRun>], wall_s: Real, left: usize, lanes: usize) -> String {
    if left == 0 {
        return String::new();
    }
    let walls: Vec<Real> = made
        .iter()
        .filter_map(|r| r.as_ref().ok().map(|r| r.wall_s))
        .chain([wall_s])
        .collect();
    let mean = walls.iter().sum::<Real>() / walls.len() as Real;
    let seconds = mean * left.div_ceil(lanes) as Real;
    if seconds < 120.0 {
        format!("; about {seconds:.0} s left")
    } else {
        format!("; about {:.0} min left", seconds / 60.0)
    }
}

/// The scene text with, for a recorded flow, a last comment line holding the fingerprint of
/// the recording a run at `speed` replays: the text is the key of a saved run, and the
/// recordings at a path may change. Second, the text with the fingerprint of every recording
/// at the path, the key of runs saved before the key covered one speed's only.
fn with_flow_fingerprint(text: String, flow: &Flow, speed: Real) -> Result<(String, String)> {
    let Some(source) = flow.recordings_source() else {
        return Ok((text.clone(), text));
    };
    let keyed = |print: String| {
        let mut text = text.clone();
        if !text.ends_with('\n') {
            text.push('\n');
        }
        text.push_str(&format!("# packice study: recordings {print}\n"));
        text
    };
    let prints = recordings_fingerprints(source, speed)?;
    Ok((keyed(prints.at_speed), keyed(prints.all)))
}

/// A saved run for this scene text, speed and duration, if there is one.
fn saved(path: &Path, scene_source: &str, speed: Real, duration: Option<Real>) -> Option<StudyRun> {
    let text = std::fs::read_to_string(path).ok()?;
    let r: StudyRun = serde_json::from_str(&text).ok()?;
    (r.scene_source == scene_source && r.speed_mps == speed && r.duration_s == duration)
        .then_some(r)
}

fn one_run(job: &Job, speed: Real, duration: Option<Real>, flows: &UnitFlows) -> Result<StudyRun> {
    let s = &job.loaded.scene;
    let context = || {
        format!(
            "{} = {}, seed {}",
            job.loaded.scene.name, job.value, job.seed
        )
    };
    let (hull, field, _) = scene_parts(&job.loaded, &[speed]).with_context(context)?;
    // The scene as this run uses it, beside its result (`<knob>=<value>_seed<K>.json`).
    write_resolved_scene(
        &job.path.with_extension(scene::RESOLVED_SCENE_FILE),
        &job.loaded,
        &hull,
        &[speed],
        duration,
    )?;
    let prepared = Prepared::sharing(s, &hull, &field, flows).with_context(context)?;
    let mut runner =
        SpeedRunner::new(s, &hull, &field, &prepared, speed, duration).with_context(context)?;
    runner.advance(usize::MAX, &STOP).with_context(context)?;
    let r = runner.finish();
    if !r.finished {
        bail!("{}: interrupted", context());
    }
    let run = StudyRun {
        value: job.value.clone(),
        seed: job.seed,
        speed_mps: speed,
        duration_s: duration,
        ice_resistance_n: r.ice_resistance_n,
        wall_s: r.wall_s,
        steps: r.steps,
        dt_s: r.dt_s,
        scene_source: job.loaded.source.clone(),
        build: this_build().to_owned(),
    };
    write_json(&run, &job.path)?;
    Ok(run)
}

fn write_json<T: serde::Serialize>(value: &T, path: &Path) -> Result<()> {
    std::fs::write(path, serde_json::to_string_pretty(value)? + "\n")
        .with_context(|| format!("writing `{}`", path.display()))
}

fn join(seeds: &[u64]) -> String {
    seeds
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}
