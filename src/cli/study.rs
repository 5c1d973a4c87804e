//! `packice study SCENE --knob K`: error against run time. Runs the scene at one speed with
//! the knob at each value on the same fields (seeds), and writes the table (`study.md`,
//! `study.csv`, `study.json`) and the chart of error against wall time (`pareto.png`,
//! `pareto.svg`). Every finished run is kept in `results/`, so a study stopped (Ctrl-C) or
//! extended with more values or seeds reruns only what is missing. See
//! [`packice::study`] for the statistics.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use plotters::prelude::*;

use packice::math::Real;
use packice::output::font;
use packice::run::prepared::Prepared;
use packice::run::recordings::recordings_fingerprint;
use packice::run::speed::SpeedRunner;
use packice::scene::{self, Flow, LoadedScene};
use packice::study::{self, Knob, Study, StudyRun};

use super::run_folder::write_resolved_scene;
use super::run_output::create_buffered;
use super::setup::{SceneArgs, duration_s, on_ctrl_c, positive_speed, scene_parts, thread_count};

static STOP: AtomicBool = AtomicBool::new(false);

/// Arguments of `packice study`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// The setting varied: dt (time.dt_safety_factor; default values 0.1,0.2,0.4),
    /// floe_model (ice.floe_model; composite,rounded_plate), sphere_spacing
    /// (ice.composite_sphere_spacing; 0.5,1.0), field_length (ice.field.length_m; 6,9,12),
    /// flow (flow.model; potential,still; also recorded: a recorded scene's own recordings,
    /// else the CFD recordings shipped with packice, for the paper's hull; and
    /// recorded:PATH, the recordings in the file or folder PATH, e.g. another mesh level's),
    /// region (time.region_of_influence; off,on),
    /// pressure_gradient (ice.hydrodynamics.pressure_gradient; off,on), added_mass
    /// (ice.hydrodynamics.added_mass; off,on), fill_gaps (flow.fill_gaps of a recorded or
    /// coupled scene, e.g. quick-cfd; off,on).
    #[arg(long, value_parser = parse_knob)]
    knob: Knob,
    /// The values tried [default: the knob's, above].
    #[arg(long, value_delimiter = ',')]
    values: Option<Vec<String>>,
    /// The value the others are compared with [default: the finest: the smallest step or
    /// spacing, the longest field, composite floes, the shipped CFD recordings (else the
    /// potential flow), the region of influence off, the pressure gradient and the added
    /// mass on].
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
}

fn parse_knob(name: &str) -> Result<Knob, String> {
    Knob::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Knob::ALL.iter().map(|k| k.name()).collect();
        format!("one of: {}", names.join(", "))
    })
}

/// One run to make: a value's scene on a field.
struct Job {
    value: String,
    seed: u64,
    loaded: LoadedScene,
    path: PathBuf,
}

pub fn run(args: Args) -> Result<()> {
    let base = args.scene.load()?;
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
    if knob == Knob::FillGaps && !matches!(base.scene.flow, Flow::Recorded { .. }) {
        bail!(
            "--knob fill_gaps varies a recorded flow's flow.fill_gaps, and {} sails {}: study a \
             scene that replays a recording (e.g. quick-cfd)",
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
    for value in &values {
        let text = knob
            .apply(&base.source, value)
            .map_err(anyhow::Error::msg)?;
        let mut loaded = scene::parse(&text, base.origin.clone())
            .with_context(|| format!("the scene with {} = {value}", knob.key()))?;
        let text = with_flow_fingerprint(text, &loaded.scene.flow)
            .with_context(|| format!("the scene with {} = {value}", knob.key()))?;
        loaded.source = text.clone();
        let name = study::file_name_part(value);
        for &seed in &args.seeds {
            let path = results_dir.join(format!("{}={name}_seed{seed}.json", knob.name()));
            match saved(&path, &text, speed, duration) {
                Some(r) => runs.push(r),
                None => {
                    let mut loaded = loaded.clone();
                    loaded.scene.seed = seed;
                    jobs.push(Job {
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
    on_ctrl_c(&STOP, "after the runs under way (finished runs are kept)")?;

    // Lanes of one thread each, taking the runs in the order of the values and seeds.
    let lanes = threads.min(jobs.len()).max(1);
    let next = AtomicUsize::new(0);
    let made: Mutex<Vec<Result<StudyRun>>> = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..lanes {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build();
                while !STOP.load(Ordering::Relaxed) {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let r = match &pool {
                        Ok(pool) => pool.install(|| one_run(job, speed, duration)),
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
    write_csv(&s, &out.join("study.csv"))?;
    let table = table(&s);
    std::fs::write(out.join("study.md"), markdown(&s, &table))
        .with_context(|| format!("writing `{}`", out.join("study.md").display()))?;
    pareto(&s, &out.join("pareto.svg"), &out.join("pareto.png"))?;
    print!("{table}");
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

/// The scene text with, for a recorded flow, a last comment line holding its recordings'
/// fingerprint: the text is the key of a saved run, and the recordings at a path may change.
fn with_flow_fingerprint(mut text: String, flow: &Flow) -> Result<String> {
    if let Flow::Recorded { path, .. } = flow {
        let print = recordings_fingerprint(path.as_deref())?;
        if !text.ends_with('\n') {
            text.push('\n');
        }
        text.push_str(&format!("# packice study: recordings {print}\n"));
    }
    Ok(text)
}

/// A saved run for this scene text, speed and duration, if there is one.
fn saved(path: &Path, scene_source: &str, speed: Real, duration: Option<Real>) -> Option<StudyRun> {
    let text = std::fs::read_to_string(path).ok()?;
    let r: StudyRun = serde_json::from_str(&text).ok()?;
    (r.scene_source == scene_source && r.speed_mps == speed && r.duration_s == duration)
        .then_some(r)
}

fn one_run(job: &Job, speed: Real, duration: Option<Real>) -> Result<StudyRun> {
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
    let prepared = Prepared::new(s, &hull, &field).with_context(context)?;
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

fn interval(m: Option<packice::stats::MeanWithInterval>) -> String {
    m.map_or("-".to_owned(), |m| format!("{:.2} ± {:.2}", m.mean, m.ci95))
}

/// The printed table (also the body of `study.md`).
fn table(s: &Study) -> String {
    // The first column as wide as the longest value (a recorded:PATH value is long).
    let w = s
        .rows
        .iter()
        .map(|r| r.value.chars().count())
        .chain([s.knob.name().len(), 14])
        .max()
        .unwrap_or(14);
    let mut t = format!(
        "{:<w$} {:>7}  {:>18}  {:>22}  {:>9}  {:>10}\n",
        s.knob.name(),
        "fields",
        "ice R (N, 95 %)",
        format!("error vs {} (N)", s.reference),
        "relative",
        "wall (s)"
    );
    for r in &s.rows {
        t += &format!(
            "{:<w$} {:>7}  {:>18}  {:>22}  {:>9}  {:>10.1}\n",
            r.value,
            r.seeds.len(),
            interval(r.ice_resistance_n),
            interval(r.error_n) + if r.significant { " *" } else { "  " },
            r.relative_error
                .map_or("-".to_owned(), |e| format!("{:+.1} %", 100.0 * e)),
            r.wall_s
        );
    }
    t += "ice R: mean over the fields, 95 % t interval of their spread (one field: its own \
          interval); error: mean of the paired differences on the same fields, 95 % t \
          interval (* excludes 0); wall: one run, one thread.\n";
    match (&s.richardson, &s.richardson_note) {
        (Some(r), _) => {
            t += &format!(
                "Richardson ({} = {}, {}, {}; ratio {}): order {:.2}, zero-step limit {:.2} N; \
                 error against it:",
                s.knob.name(),
                r.values[0],
                r.values[1],
                r.values[2],
                r.ratio,
                r.order,
                r.limit_n
            );
            for row in &s.rows {
                if let Some(e) = row.error_vs_limit_n {
                    t += &format!(" {} {e:+.2} N", row.value);
                }
            }
            t += "\n";
        }
        (None, Some(why)) => t += &format!("Richardson: not estimated: {why}.\n"),
        (None, None) => {}
    }
    t
}

fn markdown(s: &Study, table: &str) -> String {
    format!(
        "# Study of `{}`: {} (`{}`) at {} m/s\n\n```\n{table}```\n\n![error against wall \
         time](pareto.png)\n",
        s.scene,
        s.knob.name(),
        s.key,
        s.speed_mps
    )
}

fn write_csv(s: &Study, path: &Path) -> Result<()> {
    use std::io::Write;
    let mut w = create_buffered(path)?;
    let cell = |v: Option<Real>| v.map_or(String::new(), |v| format!("{v}"));
    writeln!(
        w,
        "knob,value,fields,seeds,ice_resistance_n,ice_ci95_n,error_n,error_ci95_n,\
         relative_error,significant,wall_s,error_vs_richardson_limit_n"
    )?;
    for r in &s.rows {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            s.knob.name(),
            r.value,
            r.seeds.len(),
            r.seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(" "),
            cell(r.ice_resistance_n.map(|m| m.mean)),
            cell(r.ice_resistance_n.map(|m| m.ci95)),
            cell(r.error_n.map(|m| m.mean)),
            cell(r.error_n.map(|m| m.ci95)),
            cell(r.relative_error),
            r.significant,
            r.wall_s,
            cell(r.error_vs_limit_n)
        )?;
    }
    w.flush()
        .with_context(|| format!("writing `{}`", path.display()))
}

/// The chart: |error| against the wall time of one run, with the error's 95 % interval,
/// each point labelled with its value. SVG and PNG alike.
fn pareto(s: &Study, svg: &Path, png: &Path) -> Result<()> {
    font::register();
    draw(s, SVGBackend::new(svg, (900, 600)).into_drawing_area())
        .with_context(|| format!("drawing `{}`", svg.display()))?;
    draw(s, BitMapBackend::new(png, (900, 600)).into_drawing_area())
        .with_context(|| format!("drawing `{}`", png.display()))
}

fn draw<DB: DrawingBackend>(s: &Study, root: DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let points: Vec<(Real, Real, Real, &str)> = s
        .rows
        .iter()
        .filter_map(|r| {
            let e = r.error_n?;
            Some((r.wall_s.max(1e-3), e.mean.abs(), e.ci95, r.value.as_str()))
        })
        .collect();
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e:?}");
    root.fill(&WHITE).map_err(err)?;
    let (w0, w1) = points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let top = points
        .iter()
        .map(|p| p.1 + p.2)
        .fold(0.0f64, f64::max)
        .max(1e-3)
        * 1.15;
    let caption = format!(
        "{}: |error in ice resistance| against wall time, {} at {} m/s",
        s.scene,
        s.knob.name(),
        s.speed_mps
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, (font::FAMILY, 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (w0 / 1.5..w1 * 1.5)
                .log_scale()
                .with_key_points(log_ticks(w0 / 1.5, w1 * 1.5)),
            0.0..top,
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("wall time of one run (s, one thread)")
        .x_label_formatter(&|v| {
            if *v >= 10.0 {
                format!("{v:.0}")
            } else {
                format!("{v}")
            }
        })
        .y_desc(format!("|error| vs {} (N), 95 % interval", s.reference))
        .label_style((font::FAMILY, 14))
        .draw()
        .map_err(err)?;
    for &(w, e, ci, _) in &points {
        let lo = (e - ci).max(0.0);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(w, lo), (w, e + ci)],
                BLUE.stroke_width(2),
            )))
            .map_err(err)?;
    }
    chart
        .draw_series(points.iter().map(|&(w, e, _, value)| {
            EmptyElement::at((w, e))
                + Circle::new((0, 0), 5, BLUE.filled())
                + Text::new(value.to_owned(), (8, -18), (font::FAMILY, 15))
        }))
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Ticks of a log axis from `lo` to `hi`: 1, 2 and 5 times the powers of ten between them (a
/// range within one decade has no power of ten to label), and 1 to 9 times where those give
/// fewer than two.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let coarse = ticks_of(lo, hi, &[1.0, 2.0, 5.0]);
    if coarse.len() >= 2 {
        return coarse;
    }
    ticks_of(lo, hi, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
}

fn ticks_of(lo: f64, hi: f64, multiples: &[f64]) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut decade = 10f64.powf(lo.max(1e-12).log10().floor());
    while decade <= hi {
        for &m in multiples {
            let t = m * decade;
            if t >= lo && t <= hi {
                ticks.push(t);
            }
        }
        decade *= 10.0;
    }
    ticks
}

#[cfg(test)]
mod tests {
    use super::log_ticks;

    #[test]
    fn a_log_axis_within_one_decade_still_gets_labels() {
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * y)
        };
        let t = log_ticks(126.0, 570.0);
        assert!(close(&t, &[200.0, 500.0]), "{t:?}");
        let t = log_ticks(0.5, 30.0);
        assert!(close(&t, &[0.5, 1.0, 2.0, 5.0, 10.0, 20.0]), "{t:?}");
        let t = log_ticks(2.13, 4.8);
        assert!(close(&t, &[3.0, 4.0]), "{t:?}");
    }
}
