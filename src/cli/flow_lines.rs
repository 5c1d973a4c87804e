//! `packice flow-lines`: the recorded CFD flow against the double-body flow on lines round the
//! hull (along its side 2, 5, 10 and 20 cm off it, ahead of the stem, across the bow wave) at
//! the floes' depth: a CSV of both, and a table of how far they differ on each line.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};

use packice::fluid::flow_lines::{LineSample, hull_lines, sample_lines};
use packice::fluid::panel::{PanelSolution, wetted_panels};
use packice::fluid::sampled::RecordedHull;
use packice::ice_field::FieldSpec;
use packice::run::recordings::{load_recordings, recording_at, recording_source};
use packice::run::world;
use packice::scene::{self, RecordingsSource, ShippedRecordings};

/// Arguments of `packice flow-lines`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in scene name or path to a scene file (its hull and floes).
    #[arg(default_value = "quick")]
    scene: String,
    /// Ship speed, m/s [default: the scene's fastest].
    #[arg(long)]
    speed: Option<f64>,
    /// A recording, or a folder of them [default: the scene's recorded flow, else the coarse
    /// recordings shipped with packice].
    #[arg(long)]
    recording: Option<PathBuf>,
    /// CSV file to write [default: flow_lines_U<speed>.csv, the speed to 3 decimals]. The
    /// recorded values come from the recording's grid (0.1 m for the shipped coarse ones, 0.05 m for refined-held), whose
    /// nodes inside the hull hold nothing: next to the hull they are those of the nearest
    /// nodes in water, up to a grid step further out.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    let loaded = scene::load(&args.scene)?;
    let Some(hull) = world::ship_hull(&loaded)? else {
        bail!(
            "{} has no [ship]: there is no hull to compare round",
            loaded.origin
        );
    };
    let s = &loaded.scene;
    let speed = match (args.speed, &s.ship) {
        (Some(u), _) => u,
        (None, Some(ship)) => ship
            .speeds_mps
            .iter()
            .map(|u| u.get())
            .fold(f64::NAN, f64::max),
        (None, None) => unreachable!("a hull implies a ship"),
    };
    if !(speed.is_finite() && speed > 0.0) {
        bail!("--speed {speed}: expected a speed > 0 m/s");
    }
    let from = match (&args.recording, s.flow.recordings_source()) {
        (Some(p), _) => RecordingsSource::Path(p),
        (None, Some(source)) => source,
        (None, None) => RecordingsSource::Shipped(ShippedRecordings::default()),
    };
    let recordings = load_recordings(from)?;
    let source = recording_source(from);
    let Some(recording) = recording_at(&recordings, speed) else {
        let speeds: Vec<f64> = recordings.iter().map(|r| r.speed_mps).collect();
        bail!("no flow recorded at {speed} m/s in {source}: it holds {speeds:?} m/s");
    };
    if let Some(m) = recording.hull.mismatch(&RecordedHull::of(&hull)) {
        bail!(
            "{source} was recorded around another hull than {}'s ({m})",
            s.name
        );
    }
    let depth = FieldSpec::from_scene(s).water_sampling_depth_m();
    if (recording.below_surface_m - depth).abs() > 1e-9 {
        bail!(
            "{source} was sampled {} m below the surface, {}'s floes float with their centre \
             {depth} m below it: the lines would compare two depths",
            recording.below_surface_m,
            s.name
        );
    }
    let panels = wetted_panels(&world::panel_mesh(&hull)?, hull.draft_m);
    let solution = PanelSolution::solve(panels, true);
    let samples = sample_lines(
        hull_lines(&solution, depth),
        &solution,
        depth,
        speed,
        &recording.field(),
    );
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from(format!("flow_lines_U{speed:.3}.csv")));
    write_csv(&out, &samples).with_context(|| format!("writing `{}`", out.display()))?;
    println!(
        "{}: the flow recorded in {source}, scene `{}`, {:.2}-{:.2} s, against the double-body \
         flow at {speed} m/s, {depth:.4} m below the surface",
        s.name, recording.scene, recording.window_s.0, recording.window_s.1
    );
    print_table(&samples, speed);
    println!("wrote {}", out.display());
    Ok(())
}

fn write_csv(path: &std::path::Path, samples: &[LineSample]) -> std::io::Result<()> {
    use std::io::Write;
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        f,
        "line,s_m,x_m,y_m,panel_u_mps,panel_v_mps,recorded_u_mps,recorded_v_mps,recorded_surface_z_m"
    )?;
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for s in samples {
        let p = &s.point;
        writeln!(
            f,
            "{},{},{},{},{},{},{},{},{}",
            p.line,
            p.s_m,
            p.x_m,
            p.y_m,
            s.panel.x,
            s.panel.y,
            opt(s.recorded.map(|v| v.x)),
            opt(s.recorded.map(|v| v.y)),
            opt(s.surface_z_m)
        )?;
    }
    f.flush()
}

fn print_table(samples: &[LineSample], speed: f64) {
    println!(
        "{:<11} {:>6} {:>12} {:>12} {:>12} {:>12} {:>14} {:>11}",
        "line",
        "points",
        "CFD u/U",
        "panel u/U",
        "CFD v/U",
        "panel v/U",
        "rms |du|/U",
        "CFD eta (mm)"
    );
    let mut lines: Vec<&str> = samples.iter().map(|s| s.point.line.as_str()).collect();
    lines.dedup();
    for line in lines {
        let on: Vec<&LineSample> = samples
            .iter()
            .filter(|s| s.point.line == line && s.recorded.is_some())
            .collect();
        if on.is_empty() {
            println!("{line:<11} {:>6}  (no recorded water on this line)", 0);
            continue;
        }
        let n = on.len() as f64;
        let mean = |f: &dyn Fn(&LineSample) -> f64| on.iter().map(|s| f(s)).sum::<f64>() / n;
        let rec = |s: &LineSample| s.recorded.expect("filtered");
        let rms = mean(&|s| (rec(s) - s.panel).xy().norm_squared()).sqrt();
        println!(
            "{line:<11} {:>6} {:>12.3} {:>12.3} {:>12.3} {:>12.3} {:>14.3} {:>11.1}",
            on.len(),
            mean(&|s| rec(s).x) / speed,
            mean(&|s| s.panel.x) / speed,
            mean(&|s| rec(s).y.abs()) / speed,
            mean(&|s| s.panel.y.abs()) / speed,
            rms / speed,
            1e3 * mean(&|s| s.surface_z_m.unwrap_or(0.0)),
        );
    }
    println!("(means over each line's points with recorded water; v as |v|)");
}
