//! `packice bench`: the peer DEM benchmark.

use std::path::PathBuf;

use anyhow::{Context, Result};

use packice::bench::{self, lammps_data};

/// Floe models on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum FloeModelArg {
    /// Rigid clumps of spheres (the paper's composite particle).
    Composite,
    /// One rounded rectangle per floe.
    RoundedPlate,
}

/// Arguments of `packice bench`.
#[derive(clap::Args)]
pub struct Args {
    /// LAMMPS/LIGGGHTS granular data file (written by `scripts/bench/gen_scene.py`).
    #[arg(long, conflicts_with_all = ["floes", "exchange"], required_unless_present_any = ["floes", "exchange"])]
    data: Option<PathBuf>,
    /// Instead: the coupling's exchange on loopback, with this many sample points a CFD
    /// step (`coupling/PROTOCOL.md`): request and reply, encoding included.
    #[arg(long, value_name = "POINTS", conflicts_with = "floes")]
    exchange: Option<usize>,
    /// Instead: the ice field of this scene (built-in name or file) as composite floes on a
    /// dry floor, agitated.
    #[arg(long)]
    floes: Option<String>,
    /// Floe model for --floes, overriding the scene's `ice.floe_model`.
    #[arg(long, value_enum)]
    floe_model: Option<FloeModelArg>,
    /// In-plane agitation of the floes, m/s (uniform in +-value).
    #[arg(long, default_value_t = 0.3)]
    agitation: f64,
    /// Timed steps (after one warm-up step).
    #[arg(long, default_value_t = 2000)]
    steps: usize,
    /// Threads [default: all cores].
    #[arg(long)]
    threads: Option<usize>,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = args.threads {
        anyhow::ensure!(t > 0, "--threads must be at least 1");
        pool = pool.num_threads(t);
    }
    let pool = pool.build().context("setting up the thread pool")?;
    if let Some(points) = args.exchange {
        let endpoint = "tcp://127.0.0.1:5599";
        let rounds = args.steps.min(1000);
        let r = bench::exchange::run(endpoint, points, rounds)
            .with_context(|| format!("the exchange benchmark on {endpoint}"))?;
        if args.json {
            println!("{}", serde_json::to_string(&r)?);
        } else {
            println!(
                "exchange of {} points on loopback ({} + {} bytes): median {:.3} ms, max {:.3} ms over {} round trips",
                r.points, r.bytes.0, r.bytes.1, r.median_ms, r.max_ms, r.rounds
            );
        }
        return Ok(());
    }
    if let Some(scene) = &args.floes {
        let mut loaded = packice::scene::load(scene)?;
        if let Some(m) = args.floe_model {
            loaded.scene.ice.floe_model = match m {
                FloeModelArg::Composite => packice::scene::FloeModel::Composite,
                FloeModelArg::RoundedPlate => packice::scene::FloeModel::RoundedPlate,
            };
        }
        let r = pool.install(|| bench::floe_field(&loaded, args.agitation, args.steps))?;
        if args.json {
            println!("{}", serde_json::to_string(&r)?);
        } else {
            println!(
                "{} ({}): {} floes ({} spheres), {} steps of {:.3e} s on {} threads: {:.3} s, {:.0} floe-steps/s, {:.2} M sphere-steps/s, {:.0} contacts/step",
                r.scene,
                r.floe_model,
                r.floes,
                r.spheres,
                r.steps,
                r.dt_s,
                r.threads,
                r.loop_s,
                r.floe_steps_per_s,
                r.sphere_steps_per_s / 1e6,
                r.contacts_per_step
            );
            let st = &r.stage_seconds;
            println!(
                "  stages: broad phase {:.3} s, forces {:.3} s, integrate {:.3} s, checks {:.3} s",
                st.broad_phase, st.forces, st.integrate, st.checks
            );
        }
        return Ok(());
    }
    let path = args.data.expect("clap requires --data without --floes");
    let data = lammps_data::read(&path)?;
    let name = path.display().to_string();
    // NOTE: the whole run executes inside the pool, so that its parallel loops start from a
    // worker thread instead of handing each loop over from the main thread (which costs two
    // context switches per loop, a quarter of the step time at 10 000 spheres).
    let report = pool.install(|| bench::run(&data, &name, args.steps))?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "{}: {} spheres, {} steps on {} threads: {:.3} s, {:.2} M particle-steps/s",
        report.data,
        report.n,
        report.steps,
        report.threads,
        report.loop_s,
        report.particle_steps_per_s / 1e6
    );
    let st = &report.stage_seconds;
    println!(
        "  stages: broad phase {:.3} s ({} builds), forces {:.3} s, integrate {:.3} s, checks {:.3} s",
        st.broad_phase, report.neighbour_builds, st.forces, st.integrate, st.checks
    );
    println!(
        "  contacts per step {:.1}; end state: KE {:.6} J translational, {:.6} J rotational, mean z {:.7} m, {} sphere-sphere contacts",
        report.contacts_per_step,
        report.translational_ke_j,
        report.rotational_ke_j,
        report.mean_z_m,
        report.sphere_sphere_contacts
    );
    Ok(())
}
