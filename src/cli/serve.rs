//! `packice serve SCENE --speed U`: the coupled mode. packice listens on the scene's endpoint
//! for OpenFOAM's function object (`coupling/`, started by `foam_case/Allrun`), answers each
//! CFD step (see `packice::run::coupled`) and writes the same run folder as `packice run`,
//! plus the CFD's forces (`cfd_U*.csv`), the probes' samples (`probes_U*.csv`) and the flow
//! recording (`flow_U*.json`, for `flow.model = "recorded"`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, bail};

use packice::coupling::link::CfdLink;
use packice::coupling::protocol::{self, Body, Message, PROTOCOL_VERSION};
use packice::open_water;
use packice::output::run_view;
use packice::run::checkpoint::FrameLog;
use packice::run::coupled::{Answer, CfdCheckpoint, CoupledSpeed, refusal, run_digest, stop};
use packice::run::prepared::Prepared;
use packice::scene::{self, Flow, NonNegative, OpenfoamFlow, Positive};

use super::run_folder::{
    RunManifest, RunParameters, SpeedSummary, Summary, fresh_run_folder, write_resolved_scene,
};
use super::run_output::{Shared, create_buffered, print_table, write_frame, write_timeseries};
use super::setup::{
    SceneArgs, SeedArg, checkpoint_every_s, duration_s, on_ctrl_c, positive_speed, scene_parts,
};

/// Raised by Ctrl-C: the next request is answered with a stop and the outputs are written.
static STOP: AtomicBool = AtomicBool::new(false);

/// Arguments of `packice serve`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Ship speed, m/s (one speed per CFD run).
    #[arg(long)]
    speed: f64,
    /// Output folder [default: run-<scene name>-coupled].
    #[arg(long)]
    out: Option<PathBuf>,
    /// ZeroMQ endpoint to listen on [default: the scene's `flow.endpoint`,
    /// tcp://127.0.0.1:5555].
    #[arg(long)]
    endpoint: Option<String>,
    /// Seconds to wait for each message of the solver [default: the scene's
    /// `flow.timeout_s`, 120].
    #[arg(long)]
    timeout: Option<f64>,
    /// Seconds of the surge ramp [default: the scene's `flow.ramp_s`, 0.5].
    #[arg(long)]
    ramp: Option<f64>,
    /// Record the flow from this time on, s [default: the scene's `flow.record_after_s`, 2].
    #[arg(long)]
    record_after: Option<f64>,
    /// A point (x,y,z in the CFD frame, m) whose samples go to `probes_U*.csv`, beside the
    /// scene's `flow.probes` (foam_case/Allrun passes OpenFOAM's own probe point).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point)]
    probe: Option<[f64; 3]>,
    /// Simulated seconds at most [default: the scene's `time.duration_s`, else until the bow
    /// has left the ice, or the solver ends].
    #[arg(long)]
    duration: Option<f64>,
    /// Simulated seconds between checkpoints.
    #[arg(long, default_value_t = 1.0)]
    checkpoint_every: f64,
    /// Continue the run in --out after CFD step K, from its checkpoint of that step
    /// (`checkpoints/U<speed>.cfd/K.ckpt`, saved at each step the solver wrote its fields):
    /// the solver must restart from the time it wrote at step K (foam_case/Allrun --resume
    /// does both). The scene, speed and duration must be the run's.
    #[arg(long, value_name = "K")]
    resume: Option<u64>,
    #[command(flatten)]
    seed: SeedArg,
}

/// `x,y,z` as a point.
fn parse_point(text: &str) -> std::result::Result<[f64; 3], String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|c| c.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| format!("`{text}`: {e}"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        _ => Err(format!("`{text}` is not three finite numbers x,y,z")),
    }
}

pub fn run(args: Args) -> Result<()> {
    let speed = positive_speed("--speed", args.speed)?;
    let checkpoint_every_s = checkpoint_every_s(args.checkpoint_every)?;
    let mut loaded = args.scene.load()?;
    args.seed.apply(&mut loaded);
    let duration = duration_s(args.duration, &loaded.scene)?;
    let mut cfg = match &loaded.scene.flow {
        Flow::Openfoam(cfg) => cfg.clone(),
        _ => OpenfoamFlow::default(),
    };
    if let Some(e) = &args.endpoint {
        cfg.endpoint = e.clone();
    }
    if let Some(t) = args.timeout {
        cfg.timeout_s = Positive::new(t)
            .with_context(|| format!("--timeout: {t} is not a positive number of seconds"))?;
    }
    if let Some(r) = args.ramp {
        cfg.ramp_s = NonNegative::new(r)
            .with_context(|| format!("--ramp: {r} is not a number of seconds >= 0"))?;
    }
    if let Some(r) = args.record_after {
        cfg.record_after_s = NonNegative::new(r)
            .with_context(|| format!("--record-after: {r} is not a number of seconds >= 0"))?;
    }
    if let Some(p) = args.probe {
        cfg.probes.push(p);
    }
    loaded.scene.flow = Flow::Openfoam(cfg.clone());
    let s = &loaded.scene;
    let Some(_) = &s.ship else {
        bail!("{} has no [ship]: nothing to run", loaded.origin);
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("run-{}-coupled", s.name)));
    let tag = format!("U{speed:.3}");
    let cfd_checkpoints = out.join("checkpoints").join(format!("{tag}.cfd"));
    let digest = run_digest(s, speed, duration);
    let resumed = match args.resume {
        // (Checked before anything is written: a resume that does not fit leaves the run
        // folder as it was.)
        Some(k) => Some(read_cfd_checkpoint(&cfd_checkpoints, k, &out, &digest)?),
        None => {
            fresh_run_folder(&out)?;
            None
        }
    };
    // A resumed run keeps the first run's record of what it ran (the same, but for the
    // endpoint and timeout).
    if resumed.is_none() {
        RunManifest {
            packice_version: env!("CARGO_PKG_VERSION").to_owned(),
            scene_arg: args.scene.scene.clone(),
            scene_source: loaded.source.clone(),
            set: args.scene.set.clone(),
            speeds: vec![speed],
            duration_s: duration,
            seed: args.seed.seed,
        }
        .write(&out)?;
    }
    on_ctrl_c(&STOP, "writing the outputs and a checkpoint")?;
    let (hull, field, open) = scene_parts(&loaded, &[speed])?;
    if resumed.is_none() {
        write_resolved_scene(
            &out.join(scene::RESOLVED_SCENE_FILE),
            &loaded,
            &hull,
            &[speed],
            duration,
        )?;
    }
    let prepared = Prepared::new(s, &hull, &field)?;
    let shared = Shared {
        scene: s,
        hull: &hull,
        field: &field,
        prepared: &prepared,
        duration,
        out: &out,
        checkpoint_every_s,
    };
    let mut coupled = CoupledSpeed::new(s, &hull, &field, &prepared, speed, duration)?;
    let mut frames = FrameLog::default();
    if let Some(checkpoint) = resumed {
        let k = checkpoint.index();
        frames = coupled
            .resume(checkpoint, &digest)
            .with_context(|| format!("resuming `{}` after CFD step {k}", out.display()))?;
        println!(
            "resuming after CFD step {k} (t = {} s in the solver)",
            coupled.cfd_time()
        );
    }
    let link = CfdLink::bind(&cfg.endpoint, Duration::from_secs_f64(cfg.timeout_s.get()))
        .with_context(|| format!("listening on {}", cfg.endpoint))?;
    println!(
        "{}: {} floes at {speed} m/s; waiting for OpenFOAM on {} (timeout {} s); writing {}",
        s.name,
        field.floes.len(),
        link.endpoint(),
        cfg.timeout_s,
        out.display()
    );
    let cfd = CfdCheckpoints {
        dir: &cfd_checkpoints,
        digest: &digest,
    };
    let result = serve(&link, &mut coupled, &shared, &tag, &cfd, &mut frames);
    if let (Err(e), Some(k)) = (&result, args.resume)
        && coupled.index() == k
    {
        // Nothing answered since the resume: the folder keeps the run as it stopped.
        bail!(
            "{e:#}; nothing was answered after step {k}, so `{}` is as it was",
            out.display()
        );
    }
    if result.is_err() {
        // A checkpoint of the state the failure found, beside the outputs.
        let mut checkpoint = coupled.runner.checkpoint();
        checkpoint.frames = frames.clone();
        checkpoint.write(&out.join("checkpoints").join(format!("{tag}.ckpt")))?;
    }
    let ended = match &result {
        Ok(why) => why.clone(),
        Err(e) => format!("failed: {e:#}"),
    };
    write_outputs(&shared, coupled, frames, Some(ended), &open[0], &tag)?;
    match result {
        Ok(why) => {
            println!("coupled run ended: {why}");
            Ok(())
        }
        Err(e) => Err(e.context(format!(
            "the coupled run stopped; its outputs and a checkpoint are in `{}`",
            out.display()
        ))),
    }
}

/// The checkpoint of step `k` in `dir` of the run `digest` ([`run_digest`]), or why there is
/// none (the steps there are) or it is another run's.
fn read_cfd_checkpoint(dir: &Path, k: u64, out: &Path, digest: &str) -> Result<CfdCheckpoint> {
    let path = dir.join(format!("{k}.ckpt"));
    if !path.exists() {
        let have = saved_steps(dir);
        bail!(
            "--resume {k}: `{}` has no checkpoint of CFD step {k} ({}); a checkpoint is saved \
             at each step the solver writes its fields",
            out.display(),
            if have.is_empty() {
                "it has none".to_owned()
            } else {
                format!(
                    "it has steps {}",
                    have.iter()
                        .map(u64::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        );
    }
    let checkpoint = CfdCheckpoint::read(&path)?;
    if checkpoint.run_digest != digest {
        bail!(
            "--resume {k}: `{}` is of another run (its scene, speed or duration differ from \
             these): resume with the first run's",
            path.display()
        );
    }
    Ok(checkpoint)
}

/// The steps of the checkpoints in `dir`, in order.
fn saved_steps(dir: &Path) -> Vec<u64> {
    let mut steps: Vec<u64> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.strip_suffix(".ckpt")?.parse().ok()
        })
        .collect();
    steps.sort_unstable();
    steps
}

/// Where the checkpoints at the solver's writes go, and the run they belong to.
struct CfdCheckpoints<'a> {
    dir: &'a Path,
    digest: &'a str,
}

/// How many checkpoints at the solver's writes are kept (the newest): the last may be of a
/// time whose fields the solver had not finished writing when it stopped.
const CFD_CHECKPOINTS_KEPT: usize = 2;

impl CfdCheckpoints<'_> {
    /// Saves the state after the reply `reply` to the step just answered, and removes those
    /// of later steps (of the history a resume replaced) and all but the newest
    /// [`CFD_CHECKPOINTS_KEPT`].
    fn save(&self, coupled: &CoupledSpeed, reply: &Message, frames: &FrameLog) -> Result<()> {
        let Some(checkpoint) = coupled.cfd_checkpoint(reply, frames, self.digest) else {
            return Ok(());
        };
        std::fs::create_dir_all(self.dir)
            .with_context(|| format!("creating `{}`", self.dir.display()))?;
        let k = checkpoint.index();
        checkpoint.write(&self.dir.join(format!("{k}.ckpt")))?;
        let (earlier, later): (Vec<u64>, Vec<u64>) =
            saved_steps(self.dir).into_iter().partition(|&s| s <= k);
        let stale = later
            .iter()
            .chain(&earlier[..earlier.len().saturating_sub(CFD_CHECKPOINTS_KEPT)]);
        for old in stale {
            let path = self.dir.join(format!("{old}.ckpt"));
            std::fs::remove_file(&path)
                .with_context(|| format!("removing `{}`", path.display()))?;
        }
        Ok(())
    }
}

/// Answers the solver until the run ends, writing frames and checkpoints into `frames` as it
/// goes; returns why it ended.
fn serve(
    link: &CfdLink,
    coupled: &mut CoupledSpeed,
    shared: &Shared,
    tag: &str,
    cfd: &CfdCheckpoints,
    frames: &mut FrameLog,
) -> Result<String> {
    let dir = shared.out.join("frames").join(tag);
    let s = shared.scene;
    let pictures = s.output.vtk || s.output.png;
    if pictures {
        std::fs::create_dir_all(&dir).with_context(|| format!("creating `{}`", dir.display()))?;
    }
    let frame_every = s.output.frame_interval_s.get();
    let checkpoint_path = shared.out.join("checkpoints").join(format!("{tag}.ckpt"));
    // (From the resumed time on, after a resume.)
    let mut next_checkpoint_s = coupled.runner.sim.time + shared.checkpoint_every_s;
    loop {
        let runner = &coupled.runner;
        if pictures && runner.sim.time + 0.5 * runner.sim.dt >= frames.next_s {
            // (The frame rewrites the `.pvd` collection, so that a long run can be watched.)
            write_frame(shared, runner, &dir, tag, frames)?;
            frames.next_s += frame_every;
        }
        if runner.sim.time >= next_checkpoint_s {
            let mut checkpoint = runner.checkpoint();
            checkpoint.frames = frames.clone();
            checkpoint.write(&checkpoint_path)?;
            next_checkpoint_s = runner.sim.time + shared.checkpoint_every_s;
        }
        let request = link.receive_unless(&STOP)?;
        let message = match request.message {
            Ok(m) => m,
            Err(e) => {
                // Say why to the solver too: another version, or a message it cannot read.
                let why = match request
                    .frames
                    .first()
                    .and_then(|f| protocol::peek_version(f))
                {
                    Some(v) if v != u64::from(PROTOCOL_VERSION) => {
                        format!("protocol version {v} asked, packice speaks {PROTOCOL_VERSION}")
                    }
                    _ => e.to_string(),
                };
                let _ = link.reply(&refusal(&why));
                bail!("refused the solver: {why}");
            }
        };
        if STOP.load(Ordering::Relaxed) {
            let why = "packice was interrupted (Ctrl-C)";
            let _ = link.reply(&stop(false, why));
            bail!("{why}");
        }
        let answer = match coupled.answer(&message) {
            Ok(a) => a,
            Err(e) => {
                let why = format!("packice failed: {e}");
                let _ = link.reply(&stop(false, &why));
                bail!("{why}");
            }
        };
        match answer {
            Answer::Continue(reply) => {
                if matches!(&message.body, Body::Step(step) if step.written) {
                    // Before the reply: once the solver has it, it may stop at any time.
                    if let Err(e) = cfd.save(coupled, &reply, frames) {
                        let why = format!("packice failed to save its checkpoint: {e:#}");
                        let _ = link.reply(&stop(false, &why));
                        bail!("{why}");
                    }
                }
                link.reply(&reply)?
            }
            Answer::Last(reply, why) => {
                link.reply(&reply)?;
                // After a stop the solver sends nothing more (coupling/PROTOCOL.md).
                return match reply.body {
                    Body::Refuse { .. } | Body::Stop { ok: false, .. } => bail!("{why}"),
                    _ => Ok(why),
                };
            }
        }
    }
}

/// Writes what `packice run` writes for a speed, and the coupled mode's own files.
fn write_outputs(
    shared: &Shared,
    coupled: CoupledSpeed,
    mut frames: FrameLog,
    ended: Option<String>,
    open: &open_water::OpenWaterPoint,
    tag: &str,
) -> Result<()> {
    let out = shared.out;
    let s = shared.scene;
    if s.output.vtk || s.output.png {
        let dir = out.join("frames").join(tag);
        write_frame(shared, &coupled.runner, &dir, tag, &mut frames)?;
    }
    write_cfd_log(&out.join(format!("cfd_{tag}.csv")), &coupled)?;
    write_probe_log(&out.join(format!("probes_{tag}.csv")), &coupled)?;
    if let Some(recording) = coupled.recording() {
        recording.write(&out.join(format!("flow_{tag}.json")))?;
    }
    let (r, report) = coupled.finish(ended);
    write_timeseries(&out.join(format!("timeseries_{tag}.csv")), &r)?;
    if s.output.png {
        run_view::write_force_history(
            &r.samples,
            r.window_s,
            r.ice_resistance_n.map(|m| m.mean),
            &format!(
                "{}: ice resistance at {:.3} m/s (coupled)",
                s.name, r.speed_mps
            ),
            &out.join(format!("force_{tag}.svg")),
        )?;
    }
    if r.finished {
        let path = out.join("results").join(format!("{tag}.json"));
        std::fs::write(&path, serde_json::to_string(&r)? + "\n")
            .with_context(|| format!("writing `{}`", path.display()))?;
    }
    let cfd = report.open_water_cfd_n;
    let summary = Summary {
        packice_version: env!("CARGO_PKG_VERSION").to_owned(),
        scene: s.name.clone(),
        seed: s.seed,
        floes: shared.field.floes.len(),
        threads: rayon::current_num_threads(),
        parameters: Some(RunParameters::new(shared.hull, shared.field)),
        speeds: vec![SpeedSummary::new(
            &r,
            open.holtrop_mennen_n,
            shared.hull.lpp_m,
            Some(report),
        )],
    };
    summary.write(out)?;
    print_table(&summary, shared.field.spec.thickness_m);
    match cfd {
        Some(m) => println!(
            "open water from the CFD: {:.2} ± {:.2} N (Holtrop-Mennen {:.2} N)",
            m.mean, m.ci95, open.holtrop_mennen_n
        ),
        None => println!(
            "open water from the CFD: - (no step after flow.record_after_s; Holtrop-Mennen \
             {:.2} N)",
            open.holtrop_mennen_n
        ),
    }
    Ok(())
}

fn write_cfd_log(path: &Path, c: &CoupledSpeed) -> Result<()> {
    let mut w = create_buffered(path)?;
    writeln!(
        w,
        "t_s,dt_s,fx_pressure_n,fy_pressure_n,fz_pressure_n,fx_viscous_n,fy_viscous_n,fz_viscous_n,mx_g_nm,my_g_nm,mz_g_nm,surge_mps,hull_centroid_x_m,hull_centroid_y_m,hull_centroid_z_m,wait_s,dem_s,dem_steps,answer_s,nodes_asked,nodes_no_velocity,nodes_no_surface,nodes_unbracketed,nodes_not_water,nodes_used,max_extra_depth_m"
    )?;
    for x in &c.cfd_log {
        let [px, py, pz] = x.pressure_n;
        let [vx, vy, vz] = x.viscous_n;
        let [mx, my, mz] = x.moment_g_nm;
        let [cx, cy, cz] = x
            .hull_centroid_m
            .map_or([String::new(), String::new(), String::new()], |c| {
                c.map(|v| v.to_string())
            });
        writeln!(
            w,
            "{},{},{px},{py},{pz},{vx},{vy},{vz},{mx},{my},{mz},{},{cx},{cy},{cz},{},{},{},{},{},{},{},{},{},{},{}",
            x.t_s,
            x.dt_s,
            x.surge_mps,
            x.wait_s,
            x.dem_s,
            x.dem_steps,
            x.answer_s,
            x.samples.asked,
            x.samples.no_velocity,
            x.samples.no_surface,
            x.samples.unbracketed,
            x.samples.not_water,
            x.samples.used,
            x.samples.max_extra_depth_m
        )?;
    }
    w.flush()?;
    Ok(())
}

fn write_probe_log(path: &Path, c: &CoupledSpeed) -> Result<()> {
    let mut w = create_buffered(path)?;
    let n = c.probe_log.first().map_or(0, |p| p.values.len());
    write!(w, "t_s")?;
    for k in 0..n {
        write!(w, ",u{k}_mps,v{k}_mps,w{k}_mps,surface_z{k}_m")?;
    }
    writeln!(w)?;
    for p in &c.probe_log {
        write!(w, "{}", p.t_s)?;
        for v in &p.values {
            match v {
                Some(([u, v, ww], z)) => write!(w, ",{u},{v},{ww},{z}")?,
                None => write!(w, ",,,,")?,
            }
        }
        writeln!(w)?;
    }
    w.flush()?;
    Ok(())
}
