//! What a run folder holds for the commands that read it back: `run.json`, what the run was
//! started with (for `packice run --resume`), and `summary.json`, its results (for the
//! table, and for `packice ensemble`). One definition of each file, written and read here.
//! Beside them, for the reader, `scene.resolved.toml`: the scene as the run used it.

use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use packice::hull::ShipHull;
use packice::ice_field::IceField;
use packice::math::GRAVITY_MPS2;
use packice::run::coupled::CoupledReport;
use packice::run::speed_record::SpeedRun;
use packice::scene::{self, LoadedScene, Positive, SceneOrigin};

/// What a run was started with, kept in its folder for `--resume`.
#[derive(Serialize, Deserialize)]
pub struct RunManifest {
    pub packice_version: String,
    /// The scene argument (a built-in name or a path).
    pub scene_arg: String,
    /// The scene's text when the run started, the `--set` assignments applied.
    pub scene_source: String,
    /// The `--set` assignments the run was started with (absent in runs started before it
    /// existed, and when there were none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
    pub speeds: Vec<f64>,
    pub duration_s: Option<f64>,
    /// The seed given with `--seed`, if any (absent in runs started before it existed).
    #[serde(default)]
    pub seed: Option<u64>,
}

impl RunManifest {
    pub const FILE: &'static str = "run.json";

    /// Reads `DIR/run.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        read_json(dir, Self::FILE)
    }

    /// Writes `DIR/run.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        write_json(self, dir, Self::FILE)
    }

    /// The scene the run was started with: its text as the run kept it (a file's, with
    /// paths in it relative to the file), or the built-in one with the run's `--set`
    /// assignments if its text has not changed since.
    pub fn load_scene(&self) -> Result<LoadedScene> {
        let path = Path::new(&self.scene_arg);
        let loaded = if path.is_file() {
            scene::parse(&self.scene_source, SceneOrigin::File(path.to_path_buf()))?
        } else {
            let loaded = scene::load_with(&self.scene_arg, &self.set)?;
            if loaded.source != self.scene_source {
                bail!(
                    "the scene `{}` is not the one this run started with",
                    self.scene_arg
                );
            }
            loaded
        };
        Ok(loaded)
    }
}

/// Writes `path` (a run folder's [`scene::RESOLVED_SCENE_FILE`]): the scene of `loaded` as a
/// run with `hull` uses it at `speeds` for `duration_s` (the seed already set on `loaded`),
/// Makes `out` the folder of a new run: created if missing, an old run's results,
/// checkpoints and frames removed, and empty `results/` and `checkpoints/` made.
pub fn fresh_run_folder(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating `{}`", out.display()))?;
    for sub in ["results", "checkpoints", "frames"] {
        let dir = out.join(sub);
        if dir.exists() {
            std::fs::remove_dir_all(&dir)
                .with_context(|| format!("clearing `{}`", dir.display()))?;
        }
    }
    for sub in ["results", "checkpoints"] {
        let dir = out.join(sub);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating `{}`", dir.display()))?;
    }
    Ok(())
}

/// every default filled in (see [`LoadedScene::resolved`]), a scene file `packice run` reads.
pub fn write_resolved_scene(
    path: &Path,
    loaded: &LoadedScene,
    hull: &ShipHull,
    speeds: &[f64],
    duration_s: Option<f64>,
) -> Result<()> {
    let mut used = loaded.clone();
    if let Some(ship) = &mut used.scene.ship {
        ship.speeds_mps = speeds
            .iter()
            .map(|&v| Positive::new(v).with_context(|| format!("speed {v} m/s")))
            .collect::<Result<_>>()?;
    }
    if let Some(d) = duration_s {
        used.scene.time.duration_s =
            Some(Positive::new(d).with_context(|| format!("duration {d} s"))?);
    }
    let header = format!(
        "The scene as packice {} ran it, from the {}:\n\
         every default filled in, the seed, speeds and duration the run was given, paths made\n\
         absolute. A scene file (`packice run` reads it); run.json keeps the text as written.\n\
         \n\
         These keys, where absent, have no one value: time.dt_s (the stable step, computed per\n\
         speed: see summary.json), time.duration_s (sail until the bow has left the ice),\n\
         resistance.target_ci95_fraction (no precision rule), resistance.bow_stretch_m (the\n\
         window from the whole hull in the ice until the bow leaves it),\n\
         contact.hull_youngs_modulus_pa (a rigid hull).",
        env!("CARGO_PKG_VERSION"),
        loaded.origin
    );
    let text = used
        .resolved(hull)
        .to_toml(&header)
        .with_context(|| format!("writing the scene as TOML for `{}`", path.display()))?;
    std::fs::write(path, text).with_context(|| format!("writing `{}`", path.display()))
}

/// One speed's line of `summary.json`: the speed's outcome (its time series left to
/// `timeseries_*.csv`) with the resistances it adds up to and, in the coupled mode, what the
/// CFD gave.
#[derive(Clone, Serialize, Deserialize)]
pub struct SpeedSummary {
    /// The speed's outcome, its fields at the top level of the line.
    #[serde(flatten)]
    pub run: SpeedRun,
    pub froude: f64,
    /// The open-water resistance the total uses: Holtrop-Mennen on an embedded flow, the
    /// CFD's mean in the coupled mode (Holtrop-Mennen there too until the CFD has one).
    pub open_water_resistance_n: f64,
    /// Holtrop-Mennen (1982) at the speed, whatever the flow (absent in older folders).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holtrop_mennen_n: Option<f64>,
    pub total_resistance_n: Option<f64>,
    /// The coupled mode's CFD open-water resistance and what the coupling did (absent in
    /// runs on an embedded flow).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coupled: Option<CoupledReport>,
}

impl SpeedSummary {
    /// A speed's line from its outcome, with the Holtrop-Mennen open-water resistance
    /// `holtrop_mennen_n` and, in the coupled mode, the CFD's (which the total then uses).
    pub fn new(
        r: &SpeedRun,
        holtrop_mennen_n: f64,
        lpp_m: f64,
        coupled: Option<CoupledReport>,
    ) -> Self {
        let open_water = coupled
            .as_ref()
            .and_then(|c| c.open_water_cfd_n)
            .map_or(holtrop_mennen_n, |m| m.mean);
        SpeedSummary {
            run: SpeedRun {
                samples: Vec::new(),
                ..r.clone()
            },
            froude: r.speed_mps / (GRAVITY_MPS2 * lpp_m).sqrt(),
            open_water_resistance_n: open_water,
            holtrop_mennen_n: Some(holtrop_mennen_n),
            total_resistance_n: r.ice_resistance_n.map(|m| m.mean + open_water),
            coupled,
        }
    }
}

/// `summary.json`: the run's results, per speed.
#[derive(Clone, Serialize, Deserialize)]
pub struct Summary {
    pub packice_version: String,
    pub scene: String,
    pub seed: u64,
    pub floes: usize,
    pub threads: usize,
    /// The ship and ice the results are for (absent in runs written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameters: Option<RunParameters>,
    pub speeds: Vec<SpeedSummary>,
}

/// The particulars a reader compares a run's resistances by (the formulas of
/// `scripts/compare.py` take them from here), SI units.
#[derive(Clone, Serialize, Deserialize)]
pub struct RunParameters {
    /// Length between perpendiculars (an STL hull: its waterline length at the draft).
    pub lpp_m: f64,
    /// Moulded breadth (an STL hull: its waterline breadth at the draft).
    pub beam_m: f64,
    pub draft_m: f64,
    pub ice_thickness_m: f64,
    pub ice_density_kg_m3: f64,
    pub water_density_kg_m3: f64,
    /// The concentration the scene asked for and the one the generated field has.
    pub concentration_target: f64,
    pub concentration_achieved: f64,
}

impl RunParameters {
    pub fn new(hull: &ShipHull, field: &IceField) -> Self {
        RunParameters {
            lpp_m: hull.lpp_m,
            beam_m: hull.beam_m,
            draft_m: hull.draft_m,
            ice_thickness_m: field.spec.thickness_m,
            ice_density_kg_m3: field.spec.ice_density_kg_m3,
            water_density_kg_m3: field.spec.water_density_kg_m3,
            concentration_target: field.report.concentration_target,
            concentration_achieved: field.report.concentration_achieved,
        }
    }
}

impl Summary {
    pub const FILE: &'static str = "summary.json";

    /// Reads `DIR/summary.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        read_json(dir, Self::FILE)
    }

    /// Writes `DIR/summary.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        write_json(self, dir, Self::FILE)
    }
}

/// Reads `DIR/FILE` as JSON; a missing file asks whether `DIR` is a run folder.
fn read_json<T: DeserializeOwned>(dir: &Path, file: &str) -> Result<T> {
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "reading `{}` (is `{}` a run folder?)",
            path.display(),
            dir.display()
        )
    })?;
    serde_json::from_str(&text).with_context(|| format!("reading `{}`", path.display()))
}

/// Writes `value` to `DIR/FILE` as pretty JSON.
fn write_json<T: Serialize>(value: &T, dir: &Path, file: &str) -> Result<()> {
    let path = dir.join(file);
    std::fs::write(&path, serde_json::to_string_pretty(value)? + "\n")
        .with_context(|| format!("writing `{}`", path.display()))
}
