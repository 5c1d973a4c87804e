//! The coupled mode end to end: `foam_case/Allrun` on the coarse mesh, OpenFOAM's
//! overInterDyMFoam with the coupling library answering to `packice serve`.
//!
//! One test, in order (the sections share the case folder and its mesh):
//! 1. a serial smoke run of a few tens of CFD steps: both processes exit 0; the hull zone in
//!    the CFD is where packice commanded it (the function object reports the hull patch's
//!    centroid); heave and pitch stay bounded; the CFD drag opposes the motion once the ramp
//!    is over; what packice received at a point ahead of the bow equals OpenFOAM's own
//!    `probes` there;
//! 2. the same with heave and pitch held, on one rank and on two ranks whose boundary cuts
//!    the hull, gives the same forces to 3 significant figures;
//! 3. the two-rank run killed mid-run and resumed from its latest write with packice's state
//!    (`Allrun --resume`) gives the unbroken run's forces;
//! 4. killing packice mid-run stops the solver, with the message, within the timeout;
//! 5. killing the solver makes packice stop, with its outputs and a checkpoint;
//! 6. the flow recorded by run 1, replayed by `packice run`, carries the ship through the
//!    whole `quick` field.
//!
//! Skipped when OpenFOAM is not installed, unless `PACKICE_REQUIRE_OPENFOAM` is set (as
//! `scripts/test_all.sh` does where it installed OpenFOAM): then its absence is a failure.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const SPEED: f64 = 1.304;
const RAMP_S: f64 = 0.1;
/// The coarse background mesh's cell length along x near the hull's path, m.
const CELL_X_M: f64 = 0.125;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn openfoam_installed() -> bool {
    Command::new("sh")
        .args(["-c", "command -v overInterDyMFoam"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// `quick` with the coupled settings of these runs (Allrun adds OpenFOAM's probe point).
fn coupled_scene(dir: &Path, timeout_s: f64) -> PathBuf {
    scene_file(dir, timeout_s, false)
}

/// The same with heave and pitch held: the motion is then the same whatever the forces.
fn held_scene(dir: &Path) -> PathBuf {
    scene_file(dir, 30.0, true)
}

fn scene_file(dir: &Path, timeout_s: f64, held: bool) -> PathBuf {
    let quick = packice::scene::load("quick").unwrap().source;
    let flow = format!(
        "[flow]\nmodel = \"openfoam\"\ntimeout_s = {timeout_s}\nramp_s = {RAMP_S}\n\
         record_after_s = 0.2\n"
    );
    let mut text = quick.replace("[flow]\nmodel = \"potential\"\n", &flow);
    assert!(text.contains("openfoam"), "quick's [flow] section moved");
    if held {
        text = text
            .replace("heave = \"free\"", "heave = \"fixed\"")
            .replace("pitch = \"free\"", "pitch = \"fixed\"");
        assert!(
            !text.contains("\"free\""),
            "quick's [ship.dof] section moved"
        );
    }
    let path = dir.join(format!("coupled-{timeout_s}-{held}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn allrun(scene: &Path, out: &Path, end_time: f64, np: usize, timeout_s: f64) -> Command {
    let mut c = Command::new("bash");
    c.arg(repo().join("foam_case/Allrun"))
        .args(["--mesh", "coarse", "--scene"])
        .arg(scene)
        .args(["--speed", &SPEED.to_string()])
        .args(["--end-time", &end_time.to_string()])
        .args(["--np", &np.to_string()])
        .args(["--timeout", &timeout_s.to_string()])
        .args(["--endpoint", &common::free_endpoint()])
        .arg("--out")
        .arg(out)
        .env("PACKICE", env!("CARGO_BIN_EXE_packice"))
        .current_dir(repo().join("foam_case"));
    c
}

fn run(mut c: Command) -> Output {
    let out = c.output().unwrap();
    if !out.status.success() {
        eprintln!(
            "Allrun failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    out
}

/// Rows of a CSV file as maps from column name to value.
fn csv(path: &Path) -> Vec<std::collections::HashMap<String, f64>> {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("reading `{}`: {e}", path.display()));
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    lines
        .map(|l| {
            names
                .iter()
                .cloned()
                .zip(l.split(',').map(|v| v.parse().unwrap_or(f64::NAN)))
                .collect()
        })
        .collect()
}

/// OpenFOAM's probe location and its U samples (time, vector) from `postProcessing/probes`.
fn foam_probes(case: &Path) -> ([f64; 3], Vec<(f64, [f64; 3])>) {
    let file = std::fs::read_dir(case.join("postProcessing/probes"))
        .expect("the case writes postProcessing/probes")
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("U"))
        .find(|p| p.is_file())
        .expect("a probes/<time>/U file");
    let text = std::fs::read_to_string(file).unwrap();
    let numbers = |s: &str| -> Vec<f64> {
        s.replace(['(', ')'], " ")
            .split_whitespace()
            .filter_map(|v| v.parse().ok())
            .collect()
    };
    let mut location = None;
    let mut rows = Vec::new();
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("# Probe 0") {
            let v = numbers(rest);
            location = Some([v[0], v[1], v[2]]);
        } else if !line.starts_with('#') {
            let v = numbers(line);
            if v.len() >= 4 {
                rows.push((v[0], [v[1], v[2], v[3]]));
            }
        }
    }
    (location.expect("a `# Probe 0 (x y z)` line"), rows)
}

fn wait_for(what: &str, within: Duration, mut done: impl FnMut() -> bool) {
    let started = Instant::now();
    while !done() {
        assert!(started.elapsed() < within, "{what}: not within {within:?}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn exit_within(child: &mut Child, within: Duration) -> std::process::ExitStatus {
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        assert!(
            started.elapsed() < within,
            "Allrun did not exit within {within:?}"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn log(case: &Path, name: &str) -> String {
    std::fs::read_to_string(case.join(name)).unwrap_or_default()
}

/// Starts `allrun` in `case` in the background, once the last run's logs are gone, and
/// returns when its solver has logged five coupled steps.
fn started_and_stepping(case: &Path, mut allrun: Command) -> Child {
    for name in ["log.overInterDyMFoam", "log.packice"] {
        let _ = std::fs::remove_file(case.join(name));
    }
    let child = allrun
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for("five coupled steps", Duration::from_secs(300), || {
        solver_steps(case) >= 5
    });
    child
}

fn kill(pattern: &str) {
    let _ = Command::new("pkill")
        .args(["-KILL", "-f", pattern])
        .status();
}

/// Kills the solver running in `case` (and no other case's).
fn kill_solver_of(case: &Path) {
    let case = case.canonicalize().unwrap();
    let mut killed = 0;
    for entry in std::fs::read_dir("/proc").unwrap().filter_map(|e| e.ok()) {
        let proc = entry.path();
        // The command's first word (`comm` would be cut to 15 characters).
        let cmdline = std::fs::read(proc.join("cmdline")).unwrap_or_default();
        let program = cmdline.split(|b| *b == 0).next().unwrap_or_default();
        let is_solver = program.ends_with(b"overInterDyMFoam");
        let cwd = std::fs::read_link(proc.join("cwd")).ok();
        if is_solver && cwd.as_deref() == Some(case.as_path()) {
            let pid = entry.file_name().to_string_lossy().into_owned();
            let _ = Command::new("kill").args(["-KILL", &pid]).status();
            killed += 1;
        }
    }
    assert!(killed > 0, "no solver runs in `{}`", case.display());
}

/// Steps the solver has logged.
fn solver_steps(case: &Path) -> usize {
    log(case, "log.overInterDyMFoam")
        .lines()
        .filter(|l| l.starts_with("Time = "))
        .count()
}

#[test]
fn the_coarse_coupled_case() {
    if !openfoam_installed() {
        assert!(
            std::env::var_os("PACKICE_REQUIRE_OPENFOAM").is_none(),
            "PACKICE_REQUIRE_OPENFOAM is set but overInterDyMFoam is not on PATH"
        );
        eprintln!("skipped: OpenFOAM (overInterDyMFoam) is not installed");
        return;
    }
    let case = repo().join("foam_case");
    // Kept after the test, for a look at a failure.
    let tmp = tempfile::Builder::new()
        .prefix("packice-coupled-")
        .tempdir()
        .unwrap()
        .keep();
    let status = Command::new("bash")
        .arg(case.join("Allclean"))
        .current_dir(&case)
        .status()
        .unwrap();
    assert!(status.success());
    // 1. Serial smoke run.
    let scene = coupled_scene(tmp.as_path(), 30.0);
    let serial = tmp.as_path().join("serial");
    let out = run(allrun(&scene, &serial, 0.4, 1, 30.0));
    assert!(out.status.success(), "the serial coupled run failed");
    let (location, foam) = foam_probes(&case);
    // Ahead of the hull zone (whose front is 0.6 m ahead of the bow) for the whole run.
    assert!(location[0] > 6.5, "the case's probe is at {location:?}");
    let cfd = csv(&serial.join("cfd_U1.304.csv"));
    assert!(cfd.len() >= 30, "{} CFD steps", cfd.len());
    for row in &cfd {
        let t = row["t_s"];
        // The hull zone is where packice put it: the patch centroid's x moved by the
        // distance sailed (the ramp's integral), within a cell.
        let sailed = if t >= RAMP_S {
            SPEED * (t - 0.5 * RAMP_S)
        } else {
            0.5 * SPEED
                * (t - RAMP_S / std::f64::consts::PI * (std::f64::consts::PI * t / RAMP_S).sin())
        };
        let moved = row["hull_centroid_x_m"] - cfd[0]["hull_centroid_x_m"];
        let first = cfd[0]["t_s"];
        let sailed0 = 0.5
            * SPEED
            * (first
                - RAMP_S / std::f64::consts::PI * (std::f64::consts::PI * first / RAMP_S).sin());
        assert!(
            (moved - (sailed - sailed0)).abs() < CELL_X_M,
            "t = {t}: the hull moved {moved} m, packice sailed {} m",
            sailed - sailed0
        );
        if t > 2.0 * RAMP_S {
            let fx = row["fx_pressure_n"] + row["fx_viscous_n"];
            assert!(
                fx < 0.0,
                "t = {t}: the CFD's x force {fx} N does not oppose the motion"
            );
        }
    }
    let series = csv(&serial.join("timeseries_U1.304.csv"));
    for row in &series {
        assert!(row["heave_m"].abs() < 0.02, "heave {} m", row["heave_m"]);
        assert!(
            row["pitch_rad"].abs() < 0.01,
            "pitch {} rad",
            row["pitch_rad"]
        );
    }
    // What packice received at the probe is what OpenFOAM's probes wrote, step by step.
    let mine = csv(&serial.join("probes_U1.304.csv"));
    let mut compared = 0;
    for row in &mine {
        let t = row["t_s"];
        let Some((_, u)) = foam.iter().find(|(tf, _)| (tf - t).abs() < 1e-9) else {
            continue;
        };
        let got = [row["u0_mps"], row["v0_mps"], row["w0_mps"]];
        let norm = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        for d in 0..3 {
            assert!(
                (got[d] - u[d]).abs() <= 1e-6 * norm + 1e-12,
                "t = {t}: packice received {got:?}, OpenFOAM's probe {u:?}"
            );
        }
        compared += 1;
    }
    assert!(compared >= 20, "{compared} probe samples compared");
    assert!(serial.join("flow_U1.304.json").is_file());

    // 2. Two ranks give the serial forces to 3 significant figures: |F_2 - F_1| <= 5e-4 |F_1|
    //    for the hull's force vector at every step, and the drag (its x component, a
    //    fiftieth of the vector) to the same over its mean after the ramp; a force gathered
    //    twice, or a rank's part lost, misses by far. (Step by step the drag differs by
    //    1e-5 to 1e-3 of itself: the linear solvers' tolerance, which the mean averages.)
    //    The ranks are split along z (1,1,2), which cuts the
    //    hull patch between them (854 and 1202 of its 2056 faces), so the gather is of a
    //    force computed on both. Heave and pitch are held, so that the decomposition is all
    //    that differs. (With OpenFOAM's own per-rank voxel boxes for the hole cutting,
    //    `--overset-search local`, the holes differ on two ranks and the drag moved by up to
    //    1.5 %: foam_case/README.md.)
    let held = held_scene(tmp.as_path());
    let pair: Vec<_> = [(1, "held-serial", "1,1,1"), (2, "held-parallel", "1,1,2")]
        .into_iter()
        .map(|(np, name, decomposition)| {
            let dir = tmp.join(name);
            let mut c = allrun(&held, &dir, 0.3, np, 30.0);
            // (Fields written every 0.1 s: the unbroken run of section 3.)
            c.args(["--decomposition", decomposition, "--write-interval", "0.1"]);
            let out = run(c);
            assert!(
                out.status.success(),
                "the held coupled run on {np} rank(s) failed"
            );
            csv(&dir.join("cfd_U1.304.csv"))
        })
        .collect();
    let (one, two) = (&pair[0], &pair[1]);
    assert_eq!(one.len(), two.len());
    let force = |r: &std::collections::HashMap<String, f64>| {
        ["x", "y", "z"].map(|c| r[&format!("f{c}_pressure_n")] + r[&format!("f{c}_viscous_n")])
    };
    let (mut worst, mut worst_fx): (f64, f64) = (0.0, 0.0);
    let (mut drag_one, mut drag_two, mut after_ramp) = (0.0, 0.0, 0);
    for (a, b) in one.iter().zip(two) {
        let (fa, fb) = (force(a), force(b));
        let diff = (0..3).map(|d| (fa[d] - fb[d]).powi(2)).sum::<f64>().sqrt();
        let size = fa.iter().map(|v| v * v).sum::<f64>().sqrt();
        worst = worst.max(diff / size);
        if a["t_s"] > RAMP_S {
            worst_fx = worst_fx.max((fa[0] - fb[0]).abs() / fa[0].abs());
            drag_one += fa[0];
            drag_two += fb[0];
            after_ramp += 1;
        }
        assert!(
            diff <= 5e-4 * size,
            "t = {}: the force on 1 rank {fa:?}, on 2 ranks {fb:?}",
            a["t_s"]
        );
    }
    let (drag_one, drag_two) = (drag_one / after_ramp as f64, drag_two / after_ramp as f64);
    let drag_diff = (drag_one - drag_two).abs() / drag_one.abs();
    eprintln!(
        "2 ranks against 1: the force differs by at most {worst:.1e} of itself; the drag by \
         {drag_diff:.1e} over its mean after the ramp, by at most {worst_fx:.1e} in a step"
    );
    assert!(
        after_ramp >= 10 && drag_diff <= 5e-4,
        "the mean drag after the ramp: {drag_one} N on 1 rank, {drag_two} N on 2"
    );

    // 3. A run killed mid-run goes on from its latest write: the two-rank held run again,
    //    its solver killed after step 25; packice's state at the write of step 20 removed
    //    (as if the solver had been killed between its write and the step), so that the run
    //    must set 0.2 s aside and go on from 0.1 s. Its forces are the unbroken run's to 3
    //    significant figures, as two ranks' are the serial's (section 2): OpenFOAM's restart
    //    is not bit for bit (measured: 2.7e-4 of the force, 5.6e-3 of the drag, at the first
    //    step after it, 1e-5 a few steps on; the mean drag after it 1.5e-4), while the hull
    //    is where the unbroken run had it (packice checks the patches' centroid each step).
    let resumed = tmp.join("held-resumed");
    let mut first = allrun(&held, &resumed, 0.3, 2, 30.0);
    first.args(["--decomposition", "1,1,2", "--write-interval", "0.1"]);
    let mut child = started_and_stepping(&case, first);
    wait_for("25 steps", Duration::from_secs(600), || {
        solver_steps(&case) >= 25
    });
    kill_solver_of(&case);
    assert!(!exit_within(&mut child, Duration::from_secs(120)).success());
    std::fs::remove_file(resumed.join("checkpoints/U1.304.cfd/20.ckpt")).unwrap();
    let mut again = allrun(&held, &resumed, 0.3, 2, 30.0);
    again.args([
        "--decomposition",
        "1,1,2",
        "--write-interval",
        "0.1",
        "--resume",
    ]);
    let out = run(again);
    assert!(out.status.success(), "the resumed run failed");
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        said.contains("Resuming from t = 0.1 s (step 10)")
            && said.contains("(t = 0.2: packice saved no state at step 20, skipped)")
            && !said.contains("setFields")
            && !said.contains("decomposePar"),
        "{said}"
    );
    let steps = csv(&resumed.join("cfd_U1.304.csv"));
    assert_eq!(steps.len(), two.len());
    let (mut worst, mut drag_unbroken, mut drag_resumed, mut after): (f64, f64, f64, usize) =
        (0.0, 0.0, 0.0, 0);
    for (a, b) in two.iter().zip(&steps) {
        assert!(
            (a["t_s"] - b["t_s"]).abs() < 1e-9,
            "{} {}",
            a["t_s"],
            b["t_s"]
        );
        let (fa, fb) = (force(a), force(b));
        let diff = (0..3).map(|d| (fa[d] - fb[d]).powi(2)).sum::<f64>().sqrt();
        let size = fa.iter().map(|v| v * v).sum::<f64>().sqrt();
        if a["t_s"] < 0.1 + 1e-9 {
            // Up to the restart: the first run's answers.
            assert_eq!(fa, fb, "t = {}", a["t_s"]);
            continue;
        }
        worst = worst.max(diff / size);
        drag_unbroken += fa[0];
        drag_resumed += fb[0];
        after += 1;
    }
    let drag_diff = (drag_unbroken - drag_resumed).abs() / drag_unbroken.abs();
    eprintln!(
        "resumed against unbroken: the force differs by at most {worst:.1e} of itself, the \
         mean drag after the restart by {drag_diff:.1e}"
    );
    assert!(
        after >= 20 && worst <= 5e-4 && drag_diff <= 5e-4,
        "{after} steps after the restart: the force {worst:.2e}, the mean drag {drag_diff:.2e}"
    );

    // 4. packice killed mid-run: the solver stops within its timeout, saying why.
    let timeout_s = 10.0;
    let killed = tmp.as_path().join("killed-packice");
    let mut child = started_and_stepping(&case, allrun(&scene, &killed, 5.0, 1, timeout_s));
    kill(&format!("serve.*{}", killed.display()));
    let killed_at = Instant::now();
    let status = exit_within(&mut child, Duration::from_secs(120));
    assert!(
        !status.success(),
        "Allrun succeeded although packice was killed"
    );
    let solver_log = log(&case, "log.overInterDyMFoam");
    assert!(
        solver_log.contains("no reply from packice"),
        "the solver's log does not say why it stopped:\n{}",
        &solver_log[solver_log.len().saturating_sub(2000)..]
    );
    assert!(
        killed_at.elapsed() < Duration::from_secs_f64(timeout_s + 60.0),
        "the solver took {:?} to stop",
        killed_at.elapsed()
    );

    // 5. The solver killed mid-run: packice stops within its timeout with its outputs and
    //    a checkpoint.
    // (5 s: under the 10 s Allrun gives packice to notice a failed solver before it sends
    // Ctrl-C, so that packice's own timeout is what stops it.)
    let short = coupled_scene(tmp.as_path(), 5.0);
    let killed = tmp.as_path().join("killed-solver");
    let mut child = started_and_stepping(&case, allrun(&short, &killed, 5.0, 1, 30.0));
    kill_solver_of(&case);
    let status = exit_within(&mut child, Duration::from_secs(120));
    assert!(
        !status.success(),
        "Allrun succeeded although the solver was killed"
    );
    let packice_log = log(&case, "log.packice");
    assert!(
        packice_log.contains("no message from OpenFOAM") && packice_log.contains("within 5 s"),
        "packice's log does not say why it stopped:\n{packice_log}"
    );
    assert!(killed.join("checkpoints/U1.304.ckpt").is_file());
    assert!(killed.join("summary.json").is_file());
    assert!(killed.join("timeseries_U1.304.csv").is_file());

    // 6. The recorded flow carries the ship through the whole quick field.
    let quick = packice::scene::load("quick").unwrap().source;
    let recorded = tmp.as_path().join("recorded.toml");
    std::fs::write(
        &recorded,
        quick.replace(
            "[flow]\nmodel = \"potential\"\n",
            &format!(
                "[flow]\nmodel = \"recorded\"\npath = {:?}\n",
                serial.join("flow_U1.304.json").display().to_string()
            ),
        ),
    )
    .unwrap();
    let replay = tmp.as_path().join("replay");
    let out = common::packice()
        .arg("run")
        .arg(&recorded)
        .args(["--speeds", "1.304", "--quiet", "--out"])
        .arg(&replay)
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(replay.join("summary.json")).unwrap())
            .unwrap();
    let speed = &summary["speeds"][0];
    assert_eq!(speed["finished"], true);
    assert!(
        speed["ice_resistance_n"]["mean"].as_f64().unwrap() > 0.0,
        "{speed}"
    );
}
