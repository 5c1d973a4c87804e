//! `packice run [SCENE]`: the resistance run, speed by speed.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use serde::Serialize;

use packice::hull;
use packice::ice_field::{self, FieldSpec};
use packice::math::GRAVITY_MPS2;
use packice::open_water;
use packice::run::speed::{SpeedRun, run_speed};
use packice::scene::{self, DEFAULT_KG_FRACTION_OF_DEPTH};
use packice::stats::MeanWithInterval;

/// Arguments of `packice run`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in scene name or path to a scene file.
    #[arg(default_value = "quick")]
    scene: String,
    /// Speeds to run, m/s [default: the scene's `ship.speeds_mps`].
    #[arg(long, value_delimiter = ',')]
    speeds: Option<Vec<f64>>,
    /// Simulated seconds per speed [default: the scene's `time.duration_s`, else until the
    /// stern has left the ice].
    #[arg(long)]
    duration: Option<f64>,
    /// Output folder [default: run-<scene name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Record a time-series sample every this many DEM steps.
    #[arg(long, default_value_t = 100)]
    record_every: usize,
}

#[derive(Serialize)]
struct SpeedSummary {
    speed_mps: f64,
    froude: f64,
    ice_resistance_n: Option<MeanWithInterval>,
    open_water_resistance_n: f64,
    total_resistance_n: Option<f64>,
    window_s: (f64, f64),
    wall_s: f64,
    steps: usize,
    dt_s: f64,
    max_hull_overlap_m: f64,
}

#[derive(Serialize)]
struct Summary<'a> {
    packice_version: &'static str,
    scene: &'a str,
    seed: u64,
    floes: usize,
    speeds: Vec<SpeedSummary>,
}

pub fn run(args: Args) -> Result<()> {
    // NOTE: as for the bench, the run executes inside the thread pool so that its parallel
    // loops start from a worker instead of handing over from the main thread each time.
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .context("setting up the thread pool")?;
    pool.install(|| run_in_pool(args))
}

fn run_in_pool(args: Args) -> Result<()> {
    let loaded = scene::load(&args.scene)?;
    let s = &loaded.scene;
    let Some(ship) = &s.ship else {
        bail!("{} has no [ship]: nothing to run", loaded.origin);
    };
    let hull = hull::from_scene(&loaded)?.expect("a ship has a hull");
    let speeds = args
        .speeds
        .clone()
        .unwrap_or_else(|| ship.speeds_mps.iter().map(|v| v.get()).collect());
    if let Some(v) = speeds.iter().find(|v| !(**v > 0.0 && v.is_finite())) {
        bail!("--speeds: {v} is not a positive speed");
    }
    let duration = args.duration.or_else(|| s.time.duration_s.map(|d| d.get()));
    if duration.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
        bail!("--duration must be a positive number of seconds");
    }
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from(format!("run-{}", s.name)));
    std::fs::create_dir_all(&out).with_context(|| format!("creating `{}`", out.display()))?;
    let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed)?;
    let kg = ship
        .kg_m
        .map_or(DEFAULT_KG_FRACTION_OF_DEPTH * hull.depth_m, |k| k.get());
    let h = open_water::design_hydrostatics(&hull, &s.water, kg);
    let open = open_water::resistance_curve(&hull, &h, &s.water, &speeds);
    let mut summary = Summary {
        packice_version: env!("CARGO_PKG_VERSION"),
        scene: &s.name,
        seed: s.seed,
        floes: field.floes.len(),
        speeds: Vec::new(),
    };
    println!(
        "{}: {} floes, {} speed(s); writing {}",
        s.name,
        field.floes.len(),
        speeds.len(),
        out.display()
    );
    for (k, &u) in speeds.iter().enumerate() {
        let r = run_speed(s, &hull, &field, u, duration, args.record_every.max(1))?;
        write_timeseries(&out.join(format!("timeseries_U{u:.3}.csv")), &r)?;
        let ow = open[k].holtrop_mennen_n;
        println!(
            "  U = {u:.3} m/s: {} steps of {:.2e} s in {:.1} s; ice resistance {}",
            r.steps,
            r.dt_s,
            r.wall_s,
            r.ice_resistance_n.map_or(
                "- (the whole hull never was in the ice)".to_owned(),
                |m| format!("{:.3} +- {:.3} N", m.mean, m.ci95)
            )
        );
        summary.speeds.push(SpeedSummary {
            speed_mps: u,
            froude: u / (GRAVITY_MPS2 * hull.lpp_m).sqrt(),
            ice_resistance_n: r.ice_resistance_n,
            open_water_resistance_n: ow,
            total_resistance_n: r.ice_resistance_n.map(|m| m.mean + ow),
            window_s: r.window_s,
            wall_s: r.wall_s,
            steps: r.steps,
            dt_s: r.dt_s,
            max_hull_overlap_m: r.max_hull_overlap_m,
        });
        let path = out.join("summary.json");
        std::fs::write(&path, serde_json::to_string_pretty(&summary)? + "\n")
            .with_context(|| format!("writing `{}`", path.display()))?;
    }
    Ok(())
}

fn write_timeseries(path: &std::path::Path, r: &SpeedRun) -> Result<()> {
    let file =
        std::fs::File::create(path).with_context(|| format!("writing `{}`", path.display()))?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(
        w,
        "t_s,bow_x_m,heave_m,pitch_rad,ice_fx_n,ice_fy_n,ice_fz_n,ice_mx_nm,ice_my_nm,ice_mz_nm,hull_contacts,floes_awake,wall_s"
    )?;
    for x in &r.samples {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            x.t_s,
            x.bow_x_m,
            x.heave_m,
            x.pitch_rad,
            x.ice_force_n[0],
            x.ice_force_n[1],
            x.ice_force_n[2],
            x.ice_moment_nm[0],
            x.ice_moment_nm[1],
            x.ice_moment_nm[2],
            x.hull_contacts,
            x.floes_awake,
            x.wall_s
        )?;
    }
    w.flush()?;
    Ok(())
}
