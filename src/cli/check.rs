//! `packice check SCENE`: a short stress of a scene (see `packice::check`), with its table and
//! a verdict; exits non-zero unless every check passed.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};

use packice::check::{self, CheckOptions, Verdict};

use super::setup::{SceneArgs, SeedArg};

/// Arguments of `packice check`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Ship speed, m/s [default: the scene's fastest].
    #[arg(long)]
    speed: Option<f64>,
    /// Simulated seconds from the bow at the ice edge.
    #[arg(long, default_value_t = 1.0)]
    duration: f64,
    #[command(flatten)]
    seed: SeedArg,
    /// Also write the report as JSON to this file.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    let mut loaded = args.scene.load()?;
    args.seed.apply(&mut loaded);
    let options = CheckOptions {
        speed_mps: args.speed,
        duration_s: args.duration,
    };
    let report = check::check(&loaded, &options)?;
    print!("{}", report.table());
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report).context("writing the report")?;
        std::fs::write(path, text + "\n")
            .with_context(|| format!("writing `{}`", path.display()))?;
    }
    match report.verdict() {
        Verdict::Pass => Ok(()),
        Verdict::Refused => bail!("the scene cannot run as it is: see the REFUSED rows"),
        Verdict::Fail => bail!("the scene failed its check: see the FAIL rows"),
    }
}
