//! The coupled mode end to end: `foam_case/Allrun` on the coarse mesh, OpenFOAM's
//! overInterDyMFoam with the coupling library answering to `packice serve`.
//!
//! One test, in order (the sections share the case folder and its mesh):
//! 1. a serial smoke run of a few tens of CFD steps: both processes exit 0; the hull zone in
//!    the CFD is where packice commanded it (the function object reports the hull patch's
//!    centroid); heave and pitch stay bounded; the CFD drag opposes the motion once the ramp
//!    is over; what packice received at a point ahead of the bow equals OpenFOAM's own
//!    `probes` there;
//! 2. the same on two MPI ranks gives the serial forces to 3 significant figures;
//! 3. killing packice mid-run stops the solver, with the message, within the timeout;
//! 4. killing the solver makes packice stop, with its outputs and a checkpoint;
//! 5. the flow recorded by run 1, replayed by `packice run`, carries the ship through the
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

fn free_endpoint() -> String {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    format!("tcp://127.0.0.1:{port}")
}

/// `quick` with the coupled settings of these runs (Allrun adds OpenFOAM's probe point).
fn coupled_scene(dir: &Path, timeout_s: f64) -> PathBuf {
    let quick = packice::scene::load("quick").unwrap().source;
    let flow = format!(
        "[flow]\nmodel = \"openfoam\"\ntimeout_s = {timeout_s}\nramp_s = {RAMP_S}\n\
         record_after_s = 0.2\n"
    );
    let text = quick.replace("[flow]\nmodel = \"potential\"\n", &flow);
    assert!(text.contains("openfoam"), "quick's [flow] section moved");
    let path = dir.join(format!("coupled-{timeout_s}.toml"));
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
        .args(["--endpoint", &free_endpoint()])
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

fn kill(pattern: &str) {
    let _ = Command::new("pkill")
        .args(["-KILL", "-f", pattern])
        .status();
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

    // 2. Two ranks: the serial forces to 3 significant figures.
    let parallel = tmp.as_path().join("parallel");
    let out = run(allrun(&scene, &parallel, 0.4, 2, 30.0));
    assert!(out.status.success(), "the coupled run on 2 ranks failed");
    let cfd2 = csv(&parallel.join("cfd_U1.304.csv"));
    assert_eq!(cfd2.len(), cfd.len());
    // Once the ship moves (at rest the x force is the noise of the pressure's 4 kN, which
    // the decomposition changes).
    for (a, b) in cfd
        .iter()
        .zip(&cfd2)
        .filter(|(a, _)| a["t_s"] > 2.0 * RAMP_S)
    {
        for key in ["fx_pressure_n", "fz_pressure_n", "fx_viscous_n", "my_g_nm"] {
            let (x, y) = (a[key], b[key]);
            assert!(
                (x - y).abs() <= 5e-4 * x.abs().max(y.abs()) + 1e-9,
                "t = {}: {key} serial {x}, 2 ranks {y}",
                a["t_s"]
            );
        }
    }

    // 3. packice killed mid-run: the solver stops within its timeout, saying why.
    let timeout_s = 10.0;
    let killed = tmp.as_path().join("killed-packice");
    let mut child = allrun(&scene, &killed, 5.0, 1, timeout_s)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for("five coupled steps", Duration::from_secs(300), || {
        solver_steps(&case) >= 5
    });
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

    // 4. The solver killed mid-run: packice stops within its timeout with its outputs and
    //    a checkpoint.
    let short = coupled_scene(tmp.as_path(), 5.0);
    let killed = tmp.as_path().join("killed-solver");
    let mut child = allrun(&short, &killed, 5.0, 1, 30.0)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for("five coupled steps", Duration::from_secs(300), || {
        solver_steps(&case) >= 5
    });
    kill("overInterDyMFoam");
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

    // 5. The recorded flow carries the ship through the whole quick field.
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
