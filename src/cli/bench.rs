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

/// A switch on the command line.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

/// Arguments of `packice bench`.
#[derive(clap::Args)]
pub struct Args {
    /// LAMMPS/LIGGGHTS granular data file (written by `scripts/bench/gen_scene.py`).
    #[arg(long, conflicts_with_all = ["floes", "exchange", "in_ice"], required_unless_present_any = ["floes", "exchange", "in_ice"])]
    data: Option<PathBuf>,
    /// Instead: a resistance run's stretch in the ice. The scene's speed `--speed` resumes
    /// from its state with the bow `--bow-in-ice` metres into the ice (made once by sailing
    /// there, then kept in `--cache`) and steps `--for` simulated seconds, as the run does.
    #[arg(long, value_name = "SCENE", conflicts_with_all = ["floes", "exchange"])]
    in_ice: Option<String>,
    /// Ship speed for --in-ice, m/s [default: the scene's fastest].
    #[arg(long, requires = "in_ice")]
    speed: Option<f64>,
    /// How far the bow is into the ice when the timing starts, m (--in-ice).
    #[arg(long, default_value_t = 10.0, requires = "in_ice")]
    bow_in_ice: f64,
    /// Simulated seconds timed (--in-ice).
    #[arg(
        long = "for",
        value_name = "SECONDS",
        default_value_t = 0.2,
        requires = "in_ice"
    )]
    for_s: f64,
    /// The region of influence (`time.region_of_influence`) for the whole speed, the state
    /// included (--in-ice) [default: the scene's].
    #[arg(long, value_enum, requires = "in_ice")]
    region: Option<OnOff>,
    /// Folder of the cached states (--in-ice); not committed: a `paper-c60` state is tens of MB.
    #[arg(long, default_value = "bench-cache", requires = "in_ice")]
    cache: PathBuf,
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
    if let Some(scene) = &args.in_ice {
        return in_ice(&args, scene, &pool);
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

/// `packice bench --in-ice SCENE`.
fn in_ice(args: &Args, scene: &str, pool: &rayon::ThreadPool) -> Result<()> {
    use packice::bench::in_ice;
    let mut loaded = packice::scene::load(scene)?;
    if let Some(region) = args.region {
        loaded.scene.time.region_of_influence = region == OnOff::On;
    }
    let s = &loaded.scene;
    let ship = s
        .ship
        .as_ref()
        .with_context(|| format!("{} has no [ship]", loaded.origin))?;
    let speed = args
        .speed
        .unwrap_or_else(|| ship.speeds_mps.iter().map(|u| u.get()).fold(0.0, f64::max));
    anyhow::ensure!(
        speed > 0.0 && speed.is_finite(),
        "--speed must be a positive speed"
    );
    anyhow::ensure!(
        args.for_s > 0.0 && args.for_s.is_finite(),
        "--for must be a positive number of seconds"
    );
    let (hull, field, _) = super::setup::scene_parts(&loaded, &[speed])?;
    let prepared = packice::run::prepared::Prepared::new(s, &hull, &field)?;
    let r = pool.install(|| -> Result<_> {
        eprintln!(
            "{}: the state at {speed} m/s with the bow {} m into the ice (from {} if cached)",
            s.name,
            args.bow_in_ice,
            args.cache.display()
        );
        let (runner, origin) = in_ice::state(
            s,
            &loaded.resolved(&hull),
            &hull,
            &field,
            &prepared,
            speed,
            args.bow_in_ice,
            &args.cache,
        )?;
        if let Some(why) = &origin.unusable_cache {
            eprintln!("  note: the cached state {why}: made again");
        }
        if let Some(made) = origin.made_s {
            eprintln!("  made in {made:.0} s and cached");
        }
        Ok(in_ice::measure(
            runner,
            args.for_s,
            s,
            args.bow_in_ice,
            origin.made_s,
        )?)
    })?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
        return Ok(());
    }
    let st = &r.stage_seconds;
    let share = |x: f64| 100.0 * x / r.wall_s;
    println!(
        "{} (seed {}, {} floes) at {} m/s, bow {} m into the ice (t = {:.3} s): {:.3} s simulated \
         in {} steps of {:.3e} s on {} thread(s)",
        r.scene,
        r.seed,
        r.floes,
        r.speed_mps,
        r.bow_in_ice_m,
        r.start_s,
        r.simulated_s,
        r.steps,
        r.dt_s,
        r.threads
    );
    println!(
        "  {:.3} s wall: {:.5} simulated s per wall s, {:.3e} awake floe-steps/s ({:.0} % coasting)",
        r.wall_s,
        r.simulated_per_wall,
        r.awake_floe_steps_per_s,
        100.0 * r.coasting_floe_steps as f64 / r.awake_floe_steps.max(1) as f64
    );
    println!(
        "  floes awake: {:.0} on average, {} at the end ({} frozen); mean ice resistance {:.2} N",
        r.floes_awake_mean, r.floes_awake_end, r.floes_frozen_end, r.mean_ice_resistance_n
    );
    println!(
        "  stages: broad phase {:.3} s ({:.0} %, {} builds, {} woken floes given rows), forces {:.3} s ({:.0} %), integrate {:.3} s ({:.0} %), checks {:.3} s ({:.0} %), sleep {:.3} s ({:.0} %); the rest {:.0} %",
        st.broad_phase,
        share(st.broad_phase),
        r.neighbour_builds,
        r.woken_rows,
        st.forces,
        share(st.forces),
        st.integrate,
        share(st.integrate),
        st.checks,
        share(st.checks),
        st.sleep,
        share(st.sleep),
        100.0 - share(st.total())
    );
    let p = &st.parts;
    println!(
        "  in them: hull broad phase {:.3} s ({:.0} %), floe pairs' list and poses {:.3} s ({:.0} %); floe contacts {:.3} s ({:.0} %), hull contacts {:.3} s ({:.0} %), water evaluated {:.3} s ({:.0} %) and held {:.3} s ({:.0} %); wake tests {:.3} s ({:.0} %)",
        p.hull_broad_phase,
        share(p.hull_broad_phase),
        st.broad_phase - p.hull_broad_phase,
        share(st.broad_phase - p.hull_broad_phase),
        p.floe_contacts,
        share(p.floe_contacts),
        p.hull_contacts,
        share(p.hull_contacts),
        p.water_evaluated,
        share(p.water_evaluated),
        p.water_held,
        share(p.water_held),
        p.wake_tests,
        share(p.wake_tests)
    );
    Ok(())
}
