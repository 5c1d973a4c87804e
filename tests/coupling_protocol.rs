//! The coupled mode's protocol (`coupling/PROTOCOL.md`) against a mock OpenFOAM: `packice
//! serve` on the short ship, answered by a REQ socket that plays the function object.
//!
//! - A round trip of hello, steps of uneven length and goodbye: every reply's pose is the
//!   previous reply's motion evaluated at the new step's time (the protocol's "advance
//!   consistently"), the surge follows the ramp then the speed, the whole hull's open-water
//!   resistance is twice the half mesh's, and the recorded flow is the sampled one.
//! - A hello of another protocol version or other units is refused with the reason.
//! - A solver that goes silent makes packice stop within its timeout, with the message, and
//!   leave its outputs and a checkpoint.

mod common;

use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use packice::coupling::link::CfdRequester;
use packice::coupling::protocol::{
    Body, FRAME, Hello, HullMotion, Message, NamedArray, Step, Symmetry, UNITS,
};
use packice::fluid::sampled::Recording;

const SPEED: f64 = 0.8;
const RAMP_S: f64 = 0.05;
const HALF_HULL_FX_N: f64 = -10.0;

/// The short ship with heave and pitch held, coupled: ramp 0.05 s, recording from 0.1 s,
/// one probe at CFD (3.0, 0.1, -0.01).
fn scene(dir: &Path) -> std::path::PathBuf {
    let text = common::short_ship_scene("coupled", 7, 1.0, 1.0, 0.3, "rounded_plate", "still")
        .replace(
            "model = \"still\"",
            "model = \"openfoam\"\nramp_s = 0.05\nrecord_after_s = 0.1\nsample_spacing_m = 0.05\n\
             sample_margin_m = 0.3\nprobes = [[3.0, 0.1, -0.01]]",
        )
        .replace(
            "[ship.hull]",
            "[ship.dof]\nsurge = \"prescribed\"\nsway = \"fixed\"\nheave = \"fixed\"\n\
             roll = \"fixed\"\npitch = \"fixed\"\nyaw = \"fixed\"\n\n[ship.hull]",
        );
    let path = dir.join("coupled.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn serve(dir: &Path, endpoint: &str, timeout_s: f64) -> Child {
    serve_scene(dir, &scene(dir), endpoint, timeout_s)
}

fn serve_scene(dir: &Path, scene: &Path, endpoint: &str, timeout_s: f64) -> Child {
    serve_args(dir, scene, endpoint, timeout_s, &[])
}

/// `packice serve` of `scene` into `dir/out` with the arguments `extra` too.
fn serve_args(dir: &Path, scene: &Path, endpoint: &str, timeout_s: f64, extra: &[&str]) -> Child {
    common::packice()
        .arg("serve")
        .arg(scene)
        .args(["--speed", &SPEED.to_string(), "--endpoint", endpoint])
        .args(["--timeout", &timeout_s.to_string()])
        .args(extra)
        .arg("--out")
        .arg(dir.join("out"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn hello() -> Hello {
    Hello {
        units: UNITS.into(),
        frame: FRAME.into(),
        solver: "mock".into(),
        openfoam: "1912".into(),
        ranks: 1,
        patches: vec!["hull".into()],
        symmetry: Symmetry::Y0,
        time: 0.0,
        index: 0,
        domain_min: Some([-10.0, 0.0, -2.0]),
        domain_max: Some([50.0, 3.0, 1.0]),
        zone_min: Some([-0.5, 0.0, -0.4]),
        zone_max: Some([2.1, 0.5, 0.2]),
    }
}

/// The mock's flow, steady in the ship's frame: u = 0.01 x, v = 0.02 y, surface 0.001 y,
/// with x from the AP; NaN ahead of x = 1.0 to stand for the hull's inside.
fn mock_flow(p: &[f64; 3], ap_x: f64) -> ([f64; 3], f64) {
    let x = p[0] - ap_x;
    if (0.2..0.4).contains(&x) && p[1] < 0.05 {
        return ([f64::NAN; 3], f64::NAN);
    }
    ([0.01 * x, 0.02 * p[1], 0.0], 0.001 * p[1])
}

fn step_message(index: u64, time: f64, dt: f64, points: &[[f64; 3]], ap_x: f64) -> Message {
    let (v, z): (Vec<[f64; 3]>, Vec<f64>) = points.iter().map(|p| mock_flow(p, ap_x)).unzip();
    Message::new(Body::Step(Step {
        index,
        time,
        dt,
        written: false,
        force_pressure: [HALF_HULL_FX_N, 0.0, 0.0],
        force_viscous: [0.0; 3],
        moment_pressure: [0.0; 3],
        moment_viscous: [0.0; 3],
        hull_centroid: None,
    }))
    .with(NamedArray::vectors("velocity", &v))
    .with(NamedArray::scalars("surface_z", z))
    .with(NamedArray::scalars("alpha", vec![1.0; points.len()]))
}

fn finish(child: Child, within: Duration) -> std::process::Output {
    let started = Instant::now();
    let mut child = child;
    while child.try_wait().unwrap().is_none() {
        assert!(
            started.elapsed() < within,
            "packice did not exit within {within:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

/// Ends a run at solver time `t` as the CFD would: a goodbye, answered in kind, and packice
/// exits with success.
fn say_goodbye(peer: &CfdRequester, child: Child, t: f64) {
    let bye = peer
        .ask(&Message::new(Body::Goodbye {
            time: Some(t),
            reason: Some("end time".into()),
        }))
        .unwrap();
    assert!(matches!(bye.body, Body::Goodbye { .. }));
    common::assert_succeeded(&finish(child, Duration::from_secs(60)));
}

/// The numbers of the last row of the CSV file at `path`.
fn last_row(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect()
}

fn motion_and_points(m: &Message) -> (HullMotion, Vec<[f64; 3]>) {
    let motion = match &m.body {
        Body::Welcome { motion, .. } | Body::Motion { motion, .. } => *motion,
        other => panic!("expected a motion, got {other:?}"),
    };
    (motion, m.array("points").unwrap().as_vectors().unwrap())
}

#[test]
fn steps_of_uneven_length_advance_the_hull_consistently_and_the_flow_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let endpoint = common::free_endpoint();
    let child = serve(dir.path(), &endpoint, 20.0);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let welcome = peer.ask(&Message::new(Body::Hello(hello()))).unwrap();
    let (mut motion, mut points) = motion_and_points(&welcome);
    // At rest: the centre at its rest position, not moving.
    assert_eq!(motion.centre, motion.centre0);
    assert_eq!(motion.velocity, [0.0; 3]);
    // A half mesh is asked only for y >= 0; the probe comes last.
    assert!(points.iter().all(|p| p[1] >= 0.0));
    assert_eq!(points.last(), Some(&[3.0, 0.1, -0.01]));

    let dts = [0.010, 0.013, 0.007];
    let mut t = 0.0;
    let steps = 45;
    for k in 0..steps {
        let dt = dts[k % 3];
        t += dt;
        let ap_x = motion.centre_at(t)[0] - motion.centre0[0];
        let reply = peer
            .ask(&step_message(k as u64 + 1, t, dt, &points, ap_x))
            .unwrap();
        let (next, next_points) = motion_and_points(&reply);
        // Advance consistently: packice's pose at t is where the last motion put the mesh.
        let expected = motion.centre_at(t);
        for d in 0..3 {
            assert!(
                (next.centre[d] - expected[d]).abs() < 1e-12,
                "step {k}: centre {:?}, the mesh was at {expected}",
                next.centre
            );
        }
        assert_eq!(next.time_ref, t);
        // The surge ramp (half a cosine over 0.05 s, at the step's middle), then the speed.
        let mid = t + 0.5 * dt;
        let u = if mid >= RAMP_S {
            SPEED
        } else {
            0.5 * SPEED * (1.0 - (std::f64::consts::PI * mid / RAMP_S).cos())
        };
        assert!((next.velocity[0] - u).abs() < 1e-12, "step {k}");
        assert_eq!(&next.velocity[1..], &[0.0, 0.0]);
        motion = next;
        points = next_points;
    }
    say_goodbye(&peer, child, t);

    let folder = dir.path().join("out");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap();
    // The scene as served: the coupled flow with the command line's endpoint and timeout
    // over the scene's own settings, and the defaults the scene left out.
    let resolved_path = folder.join(packice::scene::RESOLVED_SCENE_FILE);
    let resolved = packice::scene::parse(
        &std::fs::read_to_string(&resolved_path).unwrap(),
        packice::scene::SceneOrigin::File(resolved_path),
    )
    .unwrap()
    .scene;
    let packice::scene::Flow::Openfoam(cfg) = &resolved.flow else {
        panic!("{:?}", resolved.flow)
    };
    assert_eq!(
        (cfg.endpoint.as_str(), cfg.timeout_s.get(), cfg.ramp_s.get()),
        (endpoint.as_str(), 20.0, 0.05)
    );
    assert_eq!((cfg.hull_patch.as_str(), cfg.surface_probes), ("hull", 21));
    assert_eq!(cfg.probes, [[3.0, 0.1, -0.01]]);
    assert_eq!(resolved.ship.as_ref().unwrap().speeds_mps[0].get(), SPEED);
    let coupled = &summary["speeds"][0]["coupled"];
    // The whole hull: twice the half mesh's -10 N.
    let cfd = coupled["open_water_cfd_n"]["mean"].as_f64().unwrap();
    assert!((cfd - 20.0).abs() < 1e-9, "{cfd}");
    // The open water the total uses is the CFD's; Holtrop-Mennen's stands beside it.
    let speed = &summary["speeds"][0];
    assert_eq!(speed["open_water_resistance_n"].as_f64(), Some(cfd));
    assert!(speed["holtrop_mennen_n"].as_f64().unwrap() > 0.0);
    assert_ne!(speed["holtrop_mennen_n"].as_f64(), Some(cfd));
    assert_eq!(coupled["cfd_steps"], steps);
    let cfd_rows = std::fs::read_to_string(folder.join("cfd_U0.800.csv")).unwrap();
    assert_eq!(cfd_rows.lines().count(), steps + 1);
    let series = std::fs::read_to_string(folder.join("timeseries_U0.800.csv")).unwrap();
    assert_eq!(series.lines().count(), steps + 1);
    // The probe's samples are what the mock sent for it.
    let last = last_row(&folder.join("probes_U0.800.csv"));
    assert!((last[0] - t).abs() < 1e-12);
    assert!((last[2] - 0.002).abs() < 1e-15, "{last:?}");

    // The recording: the mock's field in the ship's frame, mirrored to port, and missing
    // where the mock sent NaN.
    let rec = Recording::read(&folder.join("flow_U0.800.json")).unwrap();
    assert!(rec.mirrored);
    assert_eq!(rec.speed_mps, SPEED);
    // At the floes' floating centre below the surface: 917/999.1 h - h/2 deep (the default
    // water).
    let h = 0.03;
    let depth = 917.0 / 999.10 * h - 0.5 * h;
    assert!(
        (rec.below_surface_m - depth).abs() < 1e-15,
        "{}",
        rec.below_surface_m
    );
    assert!(rec.steps > 0 && rec.window_s.0 >= 0.1);
    let (mut checked, mut missing) = (0, 0);
    for k in 0..rec.grid.len() {
        let (x, y) = rec.grid.node(k);
        let inner = x > rec.grid.x0 + 0.1
            && x < rec.grid.x0 + (rec.grid.nx - 3) as f64 * rec.grid.step
            && y.abs() < -rec.grid.y0 - 0.1;
        let hole = (0.15..0.45).contains(&x) && y.abs() < 0.1;
        if !inner || hole {
            continue;
        }
        let v = rec.velocity[k].expect("an interior node is sampled");
        let z = rec.surface_z[k].unwrap();
        assert!((v[0] - 0.01 * x).abs() < 1e-9, "node ({x}, {y}): {v:?}");
        assert!((v[1] - 0.02 * y).abs() < 1e-9, "node ({x}, {y}): {v:?}");
        assert!((z - 0.001 * y.abs()).abs() < 1e-9, "node ({x}, {y}): {z}");
        checked += 1;
    }
    for k in 0..rec.grid.len() {
        let (x, y) = rec.grid.node(k);
        if (0.26..0.34).contains(&x) && y.abs() < 0.001 {
            assert!(rec.velocity[k].is_none(), "node ({x}, {y})");
            missing += 1;
        }
    }
    assert!(checked > 100 && missing > 0, "{checked} {missing}");

    // `packice run` replays the recording through the whole field (a folder of recordings
    // picks the one of the run's speed).
    let text = common::short_ship_scene("replayed", 7, 1.0, 1.0, 0.3, "rounded_plate", "still")
        .replace(
            "model = \"still\"",
            &format!(
                "model = \"recorded\"\npath = {:?}",
                folder.display().to_string()
            ),
        );
    let replayed = dir.path().join("replayed.toml");
    std::fs::write(&replayed, text).unwrap();
    let out = common::packice()
        .arg("run")
        .arg(&replayed)
        .args(["--quiet", "--out"])
        .arg(dir.path().join("replay"))
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("replay/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(summary["speeds"][0]["finished"], true);
    assert_eq!(summary["speeds"][0]["speed_mps"], SPEED);
    // A speed that was not recorded is refused with the speeds that were.
    let out = common::packice()
        .arg("run")
        .arg(&replayed)
        .args(["--quiet", "--speeds", "0.5", "--out"])
        .arg(dir.path().join("replay2"))
        .output()
        .unwrap();
    let stderr = common::stderr_of_failure(&out);
    assert!(
        stderr.contains("no flow recorded at 0.5 m/s") && stderr.contains("0.8"),
        "{stderr}"
    );
    // A run the recording does not fit is refused, naming what differs: another hull, other
    // floes (their depth below the surface), a ship that does not sail straight.
    let base = std::fs::read_to_string(&replayed).unwrap();
    let refused = |edit: &dyn Fn(&str) -> String, name: &str| {
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, edit(&base)).unwrap();
        let out = common::packice()
            .arg("run")
            .arg(&path)
            .args(["--quiet", "--out"])
            .arg(dir.path().join(name))
            .output()
            .unwrap();
        common::stderr_of_failure(&out)
    };
    let e = refused(&|t| t.replace("draft_m = 0.09", "draft_m = 0.10"), "deeper");
    assert!(
        e.contains("another hull (draft 0.09 m against 0.1 m)"),
        "{e}"
    );
    let e = refused(
        &|t| t.replace("thickness_m = 0.03", "thickness_m = 0.04"),
        "thicker",
    );
    assert!(
        e.contains("below the surface") && e.contains("0.0167"),
        "{e}"
    );
    let e = refused(
        &|t| {
            t.replace(
                "[ship.hull]",
                "[ship.dof]\nsurge = \"prescribed\"\nsway = \"fixed\"\nheave = \"free\"\n\
                 roll = \"fixed\"\npitch = \"free\"\nyaw = \"free\"\n\n[ship.hull]",
            )
        },
        "yawing",
    );
    assert!(
        e.contains("sails straight") && e.contains("yaw `Free`"),
        "{e}"
    );
}

fn refused_hello(edit: impl FnOnce(&mut Hello), protocol: u32) -> (String, String) {
    let dir = tempfile::tempdir().unwrap();
    let endpoint = common::free_endpoint();
    let child = serve(dir.path(), &endpoint, 20.0);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let mut h = hello();
    edit(&mut h);
    let mut message = Message::new(Body::Hello(h));
    message.protocol = protocol;
    let reply = peer.ask(&message).unwrap();
    let reason = match reply.body {
        Body::Refuse { reason } => reason,
        other => panic!("expected a refusal, got {other:?}"),
    };
    let out = finish(child, Duration::from_secs(60));
    (reason, common::stderr_of_failure(&out))
}

#[test]
fn a_hello_of_another_version_or_other_units_is_refused_with_the_reason() {
    let version = packice::coupling::protocol::PROTOCOL_VERSION;
    let (reason, stderr) = refused_hello(|_| {}, version - 1);
    assert!(
        reason.contains(&format!("protocol version {}", version - 1))
            && reason.contains(&format!("speaks {version}")),
        "{reason}"
    );
    assert!(
        stderr.contains(&format!("protocol version {}", version - 1)),
        "{stderr}"
    );
    let (reason, stderr) = refused_hello(|h| h.units = "mm".into(), version);
    assert!(reason.contains("units `mm`"), "{reason}");
    assert!(stderr.contains("units `mm`"), "{stderr}");
}

#[test]
fn a_solver_that_goes_silent_stops_packice_within_its_timeout_with_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let endpoint = common::free_endpoint();
    let child = serve(dir.path(), &endpoint, 1.0);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let welcome = peer.ask(&Message::new(Body::Hello(hello()))).unwrap();
    let (motion, points) = motion_and_points(&welcome);
    let ap_x = motion.centre_at(0.01)[0] - motion.centre0[0];
    peer.ask(&step_message(1, 0.01, 0.01, &points, ap_x))
        .unwrap();
    // The solver dies here: nothing more comes.
    let out = finish(child, Duration::from_secs(30));
    let stderr = common::stderr_of_failure(&out);
    assert!(
        stderr.contains("no message from OpenFOAM") && stderr.contains("within 1 s"),
        "{stderr}"
    );
    let folder = dir.path().join("out");
    assert!(folder.join("checkpoints/U0.800.ckpt").is_file());
    assert!(folder.join("summary.json").is_file());
    assert!(folder.join("timeseries_U0.800.csv").is_file());
}

/// A served run that has answered the hello and `steps` good steps of 0.01 s: the peer, the
/// last motion, the points, the time and the child.
struct Running {
    peer: CfdRequester,
    motion: HullMotion,
    points: Vec<[f64; 3]>,
    t: f64,
    child: Child,
    _dir: tempfile::TempDir,
}

fn running(steps: u64) -> Running {
    let dir = tempfile::tempdir().unwrap();
    let endpoint = common::free_endpoint();
    let child = serve(dir.path(), &endpoint, 20.0);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let welcome = peer.ask(&Message::new(Body::Hello(hello()))).unwrap();
    let (mut motion, mut points) = motion_and_points(&welcome);
    let mut t = 0.0;
    for k in 1..=steps {
        t += 0.01;
        let ap_x = motion.centre_at(t)[0] - motion.centre0[0];
        let reply = peer.ask(&step_message(k, t, 0.01, &points, ap_x)).unwrap();
        (motion, points) = motion_and_points(&reply);
    }
    Running {
        peer,
        motion,
        points,
        t,
        child,
        _dir: dir,
    }
}

/// The reply must be a failed stop; returns its reason and packice's stderr (it must exit
/// non-zero).
fn failed_stop(r: Running, reply: Message) -> (String, String) {
    let reason = match reply.body {
        Body::Stop { ok: false, reason } => reason,
        other => panic!("expected a failed stop, got {other:?}"),
    };
    let out = finish(r.child, Duration::from_secs(60));
    (reason, common::stderr_of_failure(&out))
}

#[test]
fn a_second_hello_mid_run_is_refused_and_stops_the_run() {
    let r = running(3);
    let reply = r.peer.ask(&Message::new(Body::Hello(hello()))).unwrap();
    let reason = match reply.body {
        Body::Refuse { reason } => reason,
        other => panic!("expected a refusal, got {other:?}"),
    };
    assert!(reason.contains("a second hello after step 3"), "{reason}");
    let out = finish(r.child, Duration::from_secs(60));
    assert!(common::stderr_of_failure(&out).contains("a second hello"));
}

#[test]
fn a_step_whose_dt_disagrees_with_the_time_advanced_stops_the_run() {
    let r = running(2);
    // The time advances by 0.05 s, the step says 0.01 s.
    let t = r.t + 0.05;
    let ap_x = r.motion.centre_at(t)[0] - r.motion.centre0[0];
    let reply = r
        .peer
        .ask(&step_message(3, t, 0.01, &r.points, ap_x))
        .unwrap();
    let (reason, stderr) = failed_stop(r, reply);
    assert!(
        reason.contains("step 3: dt = 0.01 s") && reason.contains("advanced by 0.05"),
        "{reason}"
    );
    assert!(stderr.contains("dt = 0.01 s"), "{stderr}");
}

#[test]
fn a_malformed_step_is_answered_with_a_failed_stop_not_a_refusal() {
    let r = running(1);
    let t = r.t + 0.01;
    let ap_x = r.motion.centre_at(t)[0] - r.motion.centre0[0];
    let mut m = step_message(2, t, 0.01, &r.points, ap_x);
    m.arrays.pop(); // no `alpha`
    let reply = r.peer.ask(&m).unwrap();
    let (reason, _) = failed_stop(r, reply);
    assert!(reason.contains("`alpha` ["), "{reason}");
}

#[test]
fn a_step_with_no_surface_heights_stops_the_run_naming_the_cause() {
    let r = running(2);
    let t = r.t + 0.01;
    let ap_x = r.motion.centre_at(t)[0] - r.motion.centre0[0];
    let mut m = step_message(3, t, 0.01, &r.points, ap_x);
    // OpenFOAM without `alpha.water`: every surface height and alpha NaN.
    for a in &mut m.arrays[1..] {
        a.data.iter_mut().for_each(|x| *x = f64::NAN);
    }
    let reply = r.peer.ask(&m).unwrap();
    let (reason, stderr) = failed_stop(r, reply);
    assert!(
        reason.contains("step 3: 0 of the") && reason.contains("alpha.water"),
        "{reason}"
    );
    assert!(stderr.contains("min_sampled_fraction"), "{stderr}");
}

#[test]
fn a_hull_the_cfd_reports_away_from_packices_pose_stops_the_run() {
    let r = running(0);
    let (mut motion, mut points, mut t) = (r.motion, r.points.clone(), 0.0);
    // The patches' centroid at rest (any point of the zone: the mesh moves it rigidly).
    let rest = [2.4, 0.18, -0.1];
    for k in 1..=6u64 {
        t += 0.01;
        let ap_x = motion.centre_at(t)[0] - motion.centre0[0];
        let mut m = step_message(k, t, 0.01, &points, ap_x);
        let mut c: [f64; 3] = motion.point_at(&rest.into(), t).into();
        if k == 6 {
            c[0] -= 0.002; // the mesh lags 2 mm behind
        }
        if let Body::Step(s) = &mut m.body {
            s.hull_centroid = Some(c);
        }
        let reply = r.peer.ask(&m).unwrap();
        if k < 6 {
            (motion, points) = motion_and_points(&reply);
        } else {
            let (reason, _) = failed_stop(r, reply);
            assert!(
                reason.contains("step 6") && reason.contains("2.000 mm from where"),
                "{reason}"
            );
            return;
        }
    }
}

#[test]
fn a_half_mesh_hello_for_a_ship_free_to_sway_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let endpoint = common::free_endpoint();
    let text = std::fs::read_to_string(scene(dir.path()))
        .unwrap()
        .replace("sway = \"fixed\"", "sway = \"free\"")
        .replace("yaw = \"fixed\"", "yaw = \"free\"");
    let path = dir.path().join("swaying.toml");
    std::fs::write(&path, text).unwrap();
    let child = serve_scene(dir.path(), &path, &endpoint, 20.0);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let reply = peer.ask(&Message::new(Body::Hello(hello()))).unwrap();
    let reason = match reply.body {
        Body::Refuse { reason } => reason,
        other => panic!("expected a refusal, got {other:?}"),
    };
    assert!(
        reason.contains("half tank") && reason.contains("sway, yaw not fixed"),
        "{reason}"
    );
    let out = finish(child, Duration::from_secs(60));
    assert!(common::stderr_of_failure(&out).contains("half tank"));
}

#[test]
fn a_ship_held_at_a_start_sinkage_and_trim_sails_at_it_from_the_first_motion() {
    // Heave and pitch fixed at a pose off the design waterline (a resistance run at a
    // measured sinkage and trim): the mesh is sent there with the welcome and stays there.
    let (heave, pitch) = (-0.004, 0.003);
    let dir = tempfile::tempdir().unwrap();
    let endpoint = common::free_endpoint();
    let text = std::fs::read_to_string(scene(dir.path())).unwrap().replace(
        "start_bow_x_m = 1.95",
        &format!("start_bow_x_m = 1.95\nstart_heave_m = {heave}\nstart_pitch_rad = {pitch}"),
    );
    assert!(text.contains("start_pitch_rad"));
    let path = dir.path().join("posed.toml");
    std::fs::write(&path, text).unwrap();
    let child = serve_scene(dir.path(), &path, &endpoint, 20.0);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let welcome = peer.ask(&Message::new(Body::Hello(hello()))).unwrap();
    let (mut motion, mut points) = motion_and_points(&welcome);
    let posed = |m: &HullMotion| {
        (m.centre[0] - m.centre0[0], m.centre[1] - m.centre0[1]) == (0.0, 0.0)
            && (m.centre[2] - m.centre0[2] - heave).abs() < 1e-12
            && m.angles == [0.0, pitch, 0.0]
            && m.angular_rates == [0.0; 3]
            && m.velocity[2] == 0.0
    };
    assert!(posed(&motion), "{motion:?}");
    let mut t = 0.0;
    for k in 1..=12u64 {
        t += 0.01;
        let ap_x = motion.centre_at(t)[0] - motion.centre0[0];
        let reply = peer.ask(&step_message(k, t, 0.01, &points, ap_x)).unwrap();
        (motion, points) = motion_and_points(&reply);
        let z = motion.centre[2] - motion.centre0[2];
        assert!((z - heave).abs() < 1e-12, "step {k}: heave {z}");
        assert_eq!(motion.angles, [0.0, pitch, 0.0], "step {k}");
    }
    say_goodbye(&peer, child, t);
    // The time series reports the pose from floating level at the design draft.
    let last = last_row(&dir.path().join("out").join("timeseries_U0.800.csv"));
    assert!((last[2] - heave).abs() < 1e-12, "heave_m {}", last[2]);
    assert!((last[3] - pitch).abs() < 1e-15, "pitch_rad {}", last[3]);
}

/// The short ship of [`scene`] with heave and pitch free.
fn floating_scene(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(scene(dir))
        .unwrap()
        .replace("heave = \"fixed\"", "heave = \"free\"")
        .replace("pitch = \"fixed\"", "pitch = \"free\"");
    assert!(text.contains("pitch = \"free\""));
    let path = dir.join("floating.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A mock solver whose water holds the ship up by springs about its rest pose (the weight
/// and the hydrostatic stiffnesses of `packice hydrostatics`), and that writes its fields
/// every 10th step.
struct FloatingMock {
    weight_n: f64,
    heave_n_m: f64,
    pitch_nm_rad: f64,
}

impl FloatingMock {
    fn of(scene: &Path) -> Self {
        let out = common::packice()
            .arg("hydrostatics")
            .arg(scene)
            .arg("--json")
            .output()
            .unwrap();
        common::assert_succeeded(&out);
        let h: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let at = &h["at_draft"];
        let g = 9.80665;
        let rho = h["water_density_kg_m3"].as_f64().unwrap();
        let weight_n = h["design_mass_kg"].as_f64().unwrap() * g;
        FloatingMock {
            weight_n,
            heave_n_m: rho * g * at["waterplane_area_m2"].as_f64().unwrap(),
            pitch_nm_rad: weight_n * at["gm_l_m"].as_f64().unwrap(),
        }
    }

    /// The uneven step k ends (0.010, 0.013, 0.007 s in turn).
    fn dt(k: u64) -> f64 {
        [0.010, 0.013, 0.007][k as usize % 3]
    }

    /// Step `k` at time `t` with the mesh moved by `motion`: the half hull's force and
    /// moment, the hull's centroid where the mesh has it, and the mock's flow at `points`.
    fn step(&self, k: u64, t: f64, motion: &HullMotion, points: &[[f64; 3]]) -> Message {
        let ap_x = motion.centre_at(t)[0] - motion.centre0[0];
        let c = motion.centre_at(t);
        let heave = c[2] - motion.centre0[2];
        let pitch = motion.angles_at(t)[1];
        let f = [
            HALF_HULL_FX_N,
            0.0,
            // 2 % short of the weight, and a trimming moment: the ship sinks and trims.
            0.5 * (0.98 * self.weight_n - self.heave_n_m * heave),
        ];
        let m_g = 0.5 * (0.001 * self.weight_n - self.pitch_nm_rad * pitch);
        // About the CFD origin: the force acts at G.
        let moment = [
            c[1] * f[2] - c[2] * f[1],
            c[2] * f[0] - c[0] * f[2] + m_g,
            c[0] * f[1] - c[1] * f[0],
        ];
        let rest_centroid = packice::math::Vector3::from(motion.centre0)
            + packice::math::Vector3::new(0.2, 0.05, -0.03);
        let centroid = motion.point_at(&rest_centroid, t);
        let mut m = step_message(k, t, Self::dt(k), points, ap_x);
        if let Body::Step(s) = &mut m.body {
            s.written = k.is_multiple_of(10);
            s.force_pressure = f;
            s.moment_pressure = moment;
            s.hull_centroid = Some([centroid.x, centroid.y, centroid.z]);
        }
        m
    }
}

/// Where a mock solver stands: the last motion, the points and the time.
type MockAt = (HullMotion, Vec<[f64; 3]>, f64);

/// Drives `peer` through steps `ks` from `(motion, points)` at time `t`; returns the replies
/// (as their frames) and where the mock stands after the last.
fn drive(
    peer: &CfdRequester,
    mock: &FloatingMock,
    ks: std::ops::RangeInclusive<u64>,
    (mut motion, mut points, mut t): MockAt,
) -> (Vec<Vec<Vec<u8>>>, MockAt) {
    let mut replies = Vec::new();
    for k in ks {
        t += FloatingMock::dt(k);
        let reply = peer.ask(&mock.step(k, t, &motion, &points)).unwrap();
        replies.push(reply.encode());
        (motion, points) = motion_and_points(&reply);
    }
    (replies, (motion, points, t))
}

/// A file's text with the named CSV columns blanked (the wall-clock ones).
fn without_columns(path: &Path, blank: &[&str]) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let drop: Vec<usize> = blank
        .iter()
        .map(|b| header.iter().position(|h| h == b).unwrap())
        .collect();
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .map(|(i, v)| if drop.contains(&i) { "" } else { v })
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_run_resumed_from_a_written_step_answers_and_records_as_the_unbroken_run() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let scene_a = floating_scene(a.path());
    let scene_b = floating_scene(b.path());
    let mock = FloatingMock::of(&scene_a);
    let start = |peer: &CfdRequester| {
        let (motion, points) =
            motion_and_points(&peer.ask(&Message::new(Body::Hello(hello()))).unwrap());
        (motion, points, 0.0)
    };

    // A: 40 steps unbroken.
    let endpoint = common::free_endpoint();
    let child = serve_args(a.path(), &scene_a, &endpoint, 20.0, &[]);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let first = start(&peer);
    let (replies_a, (_, _, t_end)) = drive(&peer, &mock, 1..=40, first);
    say_goodbye(&peer, child, t_end);
    // The ship floats on the mock's springs: it heaves and pitches (the state a resume must
    // carry holds accelerations, not only a pose).
    let series = a.path().join("out/timeseries_U0.800.csv");
    let last = last_row(&series);
    assert!(last[2].abs() > 1e-6 && last[3].abs() > 1e-9, "{last:?}");

    // B: the same to step 25, then killed; the newest two written steps are saved.
    let endpoint = common::free_endpoint();
    let mut child = serve_args(b.path(), &scene_b, &endpoint, 20.0, &[]);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let first = start(&peer);
    let (replies_b, (_, _, _)) = drive(&peer, &mock, 1..=25, first.clone());
    assert_eq!(replies_b, replies_a[..25]);
    child.kill().unwrap();
    child.wait().unwrap();
    drop(peer);
    let saved = b.path().join("out/checkpoints/U0.800.cfd");
    let mut names: Vec<String> = std::fs::read_dir(&saved)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["10.ckpt", "20.ckpt"]);

    // Resumed after step 20: the restarted solver's hello at step 20's time is welcomed with
    // the reply to step 20, and every later reply is A's, bit for bit.
    let t20 = (1..=20).fold(0.0, |t, k| t + FloatingMock::dt(k));
    let (child, peer, welcome) = resumed_hello(b.path(), &scene_b, 20, (20, t20));
    let reply_20 = Message::decode(&replies_a[19]).unwrap();
    let (motion, points) = motion_and_points(&welcome);
    assert_eq!((motion, points.clone()), motion_and_points(&reply_20));
    let (replies_resumed, (_, _, t)) = drive(&peer, &mock, 21..=40, (motion, points, t20));
    assert_eq!(t, t_end);
    assert!(
        replies_resumed == replies_a[20..],
        "the resumed replies differ"
    );
    say_goodbye(&peer, child, t);
    // The outputs are the unbroken run's, wall-clock columns aside.
    let (out_a, out_b) = (a.path().join("out"), b.path().join("out"));
    for file in ["flow_U0.800.json", "probes_U0.800.csv"] {
        assert!(
            std::fs::read(out_a.join(file)).unwrap() == std::fs::read(out_b.join(file)).unwrap(),
            "{file} differs"
        );
    }
    for (file, wall) in [
        ("cfd_U0.800.csv", &["wait_s", "dem_s", "answer_s"][..]),
        ("timeseries_U0.800.csv", &["wall_s"][..]),
    ] {
        assert_eq!(
            without_columns(&out_a.join(file), wall),
            without_columns(&out_b.join(file), wall),
            "{file}"
        );
    }

    // A resume that does not fit is refused, naming why, and leaves the run folder as it was:
    // a step with no checkpoint (the resumed run saved steps 30 and 40), another run's
    // checkpoint (another duration), a solver restarted at another step.
    let folder_files = |dir: &Path| {
        let mut files: Vec<(String, Vec<u8>)> = walk(dir)
            .into_iter()
            .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
            .collect();
        files.sort();
        files
    };
    let before = folder_files(&out_b);
    let out = common::packice()
        .arg("serve")
        .arg(&scene_b)
        .args(["--speed", "0.8", "--resume", "25", "--out"])
        .arg(&out_b)
        .output()
        .unwrap();
    let e = common::stderr_of_failure(&out);
    assert!(
        e.contains("no checkpoint of CFD step 25") && e.contains("it has steps 30, 40"),
        "{e}"
    );
    let out = common::packice()
        .arg("serve")
        .arg(&scene_b)
        .args([
            "--speed",
            "0.8",
            "--resume",
            "30",
            "--duration",
            "2.0",
            "--out",
        ])
        .arg(&out_b)
        .output()
        .unwrap();
    let e = common::stderr_of_failure(&out);
    assert!(e.contains("30.ckpt") && e.contains("of another run"), "{e}");
    let (child, _peer, refused) = resumed_hello(b.path(), &scene_b, 30, (29, t20));
    match refused.body {
        Body::Refuse { reason } => assert!(
            reason.contains("starts at step 29") && reason.contains("resumes after step 30"),
            "{reason}"
        ),
        other => panic!("expected a refusal, got {other:?}"),
    }
    let e = common::stderr_of_failure(&finish(child, Duration::from_secs(60)));
    assert!(e.contains("nothing was answered after step 30"), "{e}");
    assert!(
        folder_files(&out_b) == before,
        "a refused resume changed the run folder"
    );
}

/// `packice serve --resume k` in `dir`, asked by a solver restarted at step `index` and
/// time `t`: the child, the peer and the answer.
fn resumed_hello(
    dir: &Path,
    scene: &Path,
    k: u64,
    (index, time): (u64, f64),
) -> (Child, CfdRequester, Message) {
    let endpoint = common::free_endpoint();
    let child = serve_args(dir, scene, &endpoint, 20.0, &["--resume", &k.to_string()]);
    let peer = CfdRequester::connect(&endpoint, Duration::from_secs(60)).unwrap();
    let answer = peer
        .ask(&Message::new(Body::Hello(Hello {
            index,
            time,
            ..hello()
        })))
        .unwrap();
    (child, peer, answer)
}

/// The files under `dir`, recursively.
fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(walk(&path));
        } else {
            files.push(path);
        }
    }
    files
}

#[test]
fn a_fresh_serve_refuses_a_solver_restarted_from_a_written_step() {
    let (reason, _) = refused_hello(
        |h| h.index = 20,
        packice::coupling::protocol::PROTOCOL_VERSION,
    );
    assert!(
        reason.contains("restarted from step 20") && reason.contains("--resume 20"),
        "{reason}"
    );
}
