//! `packice ensemble DIR DIR...`: combines finished runs of one scene on different fields
//! (`packice run SCENE --seed K`) into the ice resistance per speed with the 95 % interval
//! of the spread between fields, next to the standard error one run states.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::Serialize;

use packice::run::ensemble::{self, FieldResult, SpeedEnsemble};

use super::run_folder::{RunManifest, Summary};

/// Arguments of `packice ensemble`.
#[derive(clap::Args)]
pub struct Args {
    /// Run folders of one scene, each on a field of its own seed (`packice run SCENE --seed
    /// K`); speeds a run did not finish are left out of it.
    #[arg(required = true, num_args = 2.., value_name = "DIR")]
    runs: Vec<PathBuf>,
    /// Print the result as JSON instead of the table.
    #[arg(long)]
    json: bool,
}

/// The ensemble at one speed, with the resistances that do not vary between fields.
#[derive(Serialize)]
struct SpeedLine {
    #[serde(flatten)]
    ensemble: SpeedEnsemble,
    open_water_resistance_n: f64,
    total_resistance_n: Option<f64>,
}

#[derive(Serialize)]
struct Report {
    scene: String,
    runs: Vec<PathBuf>,
    seeds: Vec<u64>,
    speeds: Vec<SpeedLine>,
    /// Speeds of a run left out because it did not finish them.
    skipped: Vec<String>,
}

pub fn run(args: Args) -> Result<()> {
    let mut runs = Vec::new();
    for dir in &args.runs {
        runs.push((dir, RunManifest::read(dir)?, Summary::read(dir)?));
    }
    let (dir0, manifest0, summary0) = &runs[0];
    let mut seen_seeds = BTreeMap::new();
    for (dir, manifest, summary) in &runs {
        if summary.scene != summary0.scene || manifest.scene_source != manifest0.scene_source {
            bail!(
                "`{}` ran the scene `{}` and `{}` ran `{}` (or another text of it): an ensemble \
                 is of one scene",
                dir0.display(),
                summary0.scene,
                dir.display(),
                summary.scene
            );
        }
        if manifest.duration_s != manifest0.duration_s {
            bail!(
                "`{}` and `{}` ran for different durations (--duration): their windows differ",
                dir0.display(),
                dir.display()
            );
        }
        if let Some(other) = seen_seeds.insert(summary.seed, dir) {
            bail!(
                "`{}` and `{}` both ran the field of seed {}: the same field twice is not an \
                 independent sample (`packice run {} --seed K` runs another)",
                other.display(),
                dir.display(),
                summary.seed,
                summary.scene
            );
        }
        if summary.packice_version != summary0.packice_version {
            eprintln!(
                "warning: `{}` was run by packice {} and `{}` by {}",
                dir0.display(),
                summary0.packice_version,
                dir.display(),
                summary.packice_version
            );
        }
    }

    let mut fields = Vec::new();
    let mut open_water = BTreeMap::new();
    let mut skipped = Vec::new();
    for (dir, _, summary) in &runs {
        for s in &summary.speeds {
            open_water.insert(s.run.speed_mps.to_bits(), s.open_water_resistance_n);
            match (s.run.finished, s.run.ice_resistance_n) {
                (true, Some(ice)) => fields.push(FieldResult {
                    seed: summary.seed,
                    speed_mps: s.run.speed_mps,
                    ice_resistance_n: ice,
                    wall_s: s.run.wall_s,
                }),
                (finished, _) => skipped.push(format!(
                    "U = {} m/s of `{}`: {}",
                    s.run.speed_mps,
                    dir.display(),
                    if finished {
                        "no ice resistance (the ship was never wholly in the ice)"
                    } else {
                        "not finished (`packice run --resume` it first)"
                    }
                )),
            }
        }
    }
    let speeds: Vec<SpeedLine> = ensemble::combine(&fields)
        .into_iter()
        .map(|e| {
            let ow = open_water[&e.speed_mps.to_bits()];
            SpeedLine {
                total_resistance_n: e.ice_resistance_n.map(|m| m.mean + ow),
                open_water_resistance_n: ow,
                ensemble: e,
            }
        })
        .collect();
    let report = Report {
        scene: summary0.scene.clone(),
        runs: args.runs.clone(),
        seeds: runs.iter().map(|(_, _, s)| s.seed).collect(),
        speeds,
        skipped,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    if report
        .speeds
        .iter()
        .all(|s| s.ensemble.ice_resistance_n.is_none())
    {
        bail!("no speed was finished by two runs or more: nothing to combine");
    }
    Ok(())
}

fn print_table(report: &Report) {
    let seeds: Vec<String> = report.seeds.iter().map(u64::to_string).collect();
    println!(
        "{}: {} fields of the same pack ice (seeds {})",
        report.scene,
        report.seeds.len(),
        seeds.join(", ")
    );
    println!(
        "{:>7}  {:>6}  {:>17}  {:>14}  {:>16}  {:>10}  {:>9}  {:>9}",
        "U (m/s)",
        "fields",
        "ice R (N, 95 %)",
        "sd between (N)",
        "one run's se (N)",
        "open R (N)",
        "total (N)",
        "wall (s)"
    );
    for s in &report.speeds {
        let e = &s.ensemble;
        let dash = || "-".to_owned();
        println!(
            "{:>7.3}  {:>6}  {:>17}  {:>14}  {:>16.2}  {:>10.2}  {:>9}  {:>9.1}",
            e.speed_mps,
            e.seeds.len(),
            e.ice_resistance_n
                .map_or_else(dash, |m| format!("{:.2} ± {:.2}", m.mean, m.ci95)),
            e.between_field_sd_n
                .map_or_else(dash, |d| format!("{d:.2}")),
            e.one_run_standard_error_n,
            s.open_water_resistance_n,
            s.total_resistance_n
                .map_or_else(dash, |t| format!("{t:.2}")),
            e.wall_s
        );
    }
    for line in &report.skipped {
        println!("left out: {line}");
    }
}
