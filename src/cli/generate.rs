//! `packice generate SCENE`: the ice field alone.

use std::path::PathBuf;

use anyhow::{Context, Result};
use serde::Serialize;

use packice::ice_field::{self, FieldSpec, GenerationReport};
use packice::output::{floes_csv, top_view, vtk};
use packice::scene::{self, OpenFraction};

/// Arguments of `packice generate`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in scene name (`packice scene list`) or path to a scene file.
    scene: String,
    /// Seed of the field (default: the scene's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Target concentration, overriding the scene's `ice.field.concentration` (0 < C < 1).
    #[arg(long)]
    concentration: Option<f64>,
    /// Output folder (created if missing) [default: field-<scene name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Skip the PNG top view and the VTK file.
    #[arg(long)]
    no_pictures: bool,
}

/// `generation.json`.
#[derive(Serialize)]
struct GenerationJson<'a> {
    packice_version: &'static str,
    scene: &'a str,
    floes: usize,
    #[serde(flatten)]
    report: &'a GenerationReport,
}

pub fn run(args: Args) -> Result<()> {
    let mut loaded = scene::load(&args.scene)?;
    if let Some(c) = args.concentration {
        loaded.scene.ice.field.concentration = OpenFraction::new(c)
            .with_context(|| format!("--concentration {c}: expected {}", OpenFraction::EXPECTED))?;
    }
    let scene = &loaded.scene;
    let seed = args.seed.unwrap_or(scene.seed);
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from(format!("field-{}", scene.name)));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("creating output folder `{}`", out.display()))?;

    let spec = FieldSpec::from_scene(scene);
    let field = ice_field::generate(&spec, seed)?;
    let report = &field.report;

    floes_csv::write(&field, &out.join("floes.csv"))?;
    let json = GenerationJson {
        packice_version: env!("CARGO_PKG_VERSION"),
        scene: &scene.name,
        floes: field.floes.len(),
        report,
    };
    let json_path = out.join("generation.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&json)? + "\n")
        .with_context(|| format!("writing `{}`", json_path.display()))?;
    if !args.no_pictures {
        top_view::write(&field, &out.join("field.png"))?;
        vtk::write_floes(&field, &out.join("floes.vtp"))?;
    }

    println!(
        "{} ({}), {} floes in {} m x {} m",
        scene.name,
        loaded.origin,
        field.floes.len(),
        spec.area.max.x - spec.area.min.x,
        spec.area.max.y - spec.area.min.y
    );
    print!("{}", report.table());
    println!("wrote {}", out.display());
    Ok(())
}
