//! The VTK frames carry each floe's state as the simulation has it, and open in Kitware's vtk
//! readers (scripts/validate_mesh.py; without the vtk wheel only its own reader, with a note).
//!
//! Two floes meet face-on while a third spins free, under gravity: the contact force of the
//! pair is equal and opposite, the free floe's is exactly zero although gravity acts on it,
//! and the file holds every floe's velocity, angular velocity, contact force and activity on
//! each of its 6 faces: the simulation's values rounded to Float32, the time as Float64. A
//! floe at rest falls asleep beside a moving one: activity 0 against 2. The hull file holds
//! the ice load as field data, and a frame of no floes reads back empty. A `packice run` rewrites the `.pvd` collection after every
//! frame, so that ParaView can follow a run while it goes.

mod common;
use common::*;

use packice::dem::floes::{FloeModel, FloeSim, FloeSimBuilder, SleepRule};
use packice::dem::spheres::SphereInteractions;
use packice::hull::BulkerHull;
use packice::math::{Pose, Rotation, Vector3};
use packice::output::Activity;
use packice::output::vtk::{self, HullLoad, PosedBox};
use serde_json::Value;

const SIZE: Vector3 = Vector3::new(0.1, 0.1, 0.02);

fn interactions() -> SphereInteractions {
    SphereInteractions {
        sphere_sphere: pair(ICE, ICE, 0.1),
        sphere_wall: pair(ICE, RIGID, 0.1),
        walls: vec![],
        gravity: Vector3::zeros(),
    }
}

/// Boxes for the floes of `sim`, floe k with id 10 + k and class k.
fn boxes(sim: &FloeSim) -> Vec<PosedBox> {
    (0..sim.bodies.len())
        .map(|k| PosedBox {
            centre: sim.bodies.x[k],
            rotation: sim.bodies.q[k],
            size: sim.size[k],
            id: 10 + k as u32,
            class: k as u32,
        })
        .collect()
}

/// The `kind` (cell, field) array `name` of a report, as read by `reader` (the report
/// itself for the script's reader, its `vtk` member for vtk's).
fn array<'a>(report: &'a Value, reader: &str, kind: &str, name: &str) -> &'a Vec<Value> {
    let r = if reader == "vtk" {
        &report["vtk"]
    } else {
        &report["arrays"]
    };
    r[kind][name]
        .as_array()
        .unwrap_or_else(|| panic!("{reader} finds no {kind} array {name}: {report}"))
}

/// The readers whose arrays a report holds: the script's, and vtk's unless skipped.
fn readers(report: &Value) -> Vec<&'static str> {
    if let Some(why) = report["vtk"]["skipped"].as_str() {
        println!("only the script's own reader: {why}");
        vec!["script"]
    } else {
        assert_eq!(report["vtk"]["ok"], true, "{report}");
        vec!["script", "vtk"]
    }
}

fn as_vector(v: &Value) -> Vector3 {
    let c: Vec<f64> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    Vector3::new(c[0], c[1], c[2])
}

/// `file` is `sim` rounded to Float32, within its precision.
fn assert_float32_of(file: Vector3, sim: Vector3, what: &str) {
    for i in 0..3 {
        assert_eq!(file[i], sim[i] as f32 as f64, "{what}: {file} vs {sim}");
        assert!(
            (file[i] - sim[i]).abs() <= 6e-8 * sim.norm(),
            "{what}: {file} vs {sim}"
        );
    }
}

#[test]
fn a_frame_holds_each_floes_velocity_spin_contact_force_and_activity() {
    let mut b = FloeSimBuilder::new().model(FloeModel::RoundedPlate);
    for (x, v) in [(-0.0505, 0.25), (0.0505, -0.25)] {
        b.floe(
            Vector3::new(x, 0.0, 0.0),
            Rotation::identity(),
            Vector3::new(v, 0.03, 0.0),
            Vector3::zeros(),
            SIZE,
            917.0,
        );
    }
    b.floe(
        Vector3::new(1.0, 0.5, 0.0),
        Rotation::from_axis_angle(&Vector3::z_axis(), 0.3),
        Vector3::new(0.1, -0.05, 0.0),
        Vector3::new(0.0, 0.0, 2.0),
        SIZE,
        917.0,
    );
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let mut sim = b.build(interactions(), gravity, None, 0.002, 2e-6);
    // The pair closes its 1 mm gap in 2 ms.
    sim.run(1100).unwrap();
    let (c0, c1, c2) = (
        sim.contact_force(0),
        sim.contact_force(1),
        sim.contact_force(2),
    );
    println!("contact forces {c0} {c1} {c2}");
    assert!(
        c0.x < -1.0 && c1.x > 1.0,
        "the pair is in contact: {c0} {c1}"
    );
    assert!((c0 + c1).norm() <= 1e-9 * c0.norm(), "{c0} vs {c1}");
    assert_eq!(c2, Vector3::zeros());
    assert!(
        (sim.bodies.f[2] - gravity * sim.bodies.mass[2]).norm() == 0.0
            && sim.bodies.f[2].norm() > 0.0,
        "gravity alone acts on the free floe: {}",
        sim.bodies.f[2]
    );

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("floes.vtp");
    let motion = vtk::floe_motion(&sim);
    assert!(motion.iter().all(|m| m.activity == Activity::Awake));
    vtk::write_boxes(&boxes(&sim), Some((&motion, sim.time)), &path).unwrap();
    let report = read_vtk_arrays(&path);
    assert_eq!(report["ok"], true, "{report}");
    assert_eq!(report["surfaces"], 3);
    for reader in readers(&report) {
        let cell = |name| array(&report, reader, "cell", name);
        for name in [
            "floe_id",
            "class",
            "velocity",
            "angular_velocity",
            "contact_force",
            "activity",
        ] {
            assert_eq!(cell(name).len(), 18, "{reader}: {name} on each face");
        }
        for k in 0..3 {
            for face in 6 * k..6 * k + 6 {
                assert_eq!(cell("floe_id")[face], 10 + k as u64);
                assert_eq!(cell("class")[face], k as u64);
                assert_eq!(cell("activity")[face], Activity::Awake as u8 as u64);
                let what = |name| format!("{reader}: floe {k} face {face} {name}");
                assert_float32_of(
                    as_vector(&cell("velocity")[face]),
                    sim.bodies.v[k],
                    &what("velocity"),
                );
                assert_float32_of(
                    as_vector(&cell("angular_velocity")[face]),
                    sim.bodies.w[k],
                    &what("angular_velocity"),
                );
                assert_float32_of(
                    as_vector(&cell("contact_force")[face]),
                    sim.contact_force(k),
                    &what("contact_force"),
                );
            }
        }
        let time = array(&report, reader, "field", "TimeValue");
        assert_eq!(time[0].as_f64(), Some(sim.time), "{reader}: Float64 time");
    }
}

#[test]
fn a_floe_at_rest_falls_asleep_in_the_frame_beside_a_moving_one() {
    let mut b = FloeSimBuilder::new().model(FloeModel::RoundedPlate);
    for (x, v) in [(0.0, 0.0), (1.0, 0.2)] {
        b.floe(
            Vector3::new(x, 0.0, 0.0),
            Rotation::identity(),
            Vector3::new(v, 0.0, 0.0),
            Vector3::zeros(),
            SIZE,
            917.0,
        );
    }
    let mut sim = b.build(interactions(), Vector3::zeros(), None, 0.002, 2e-6);
    sim.enable_sleeping(SleepRule {
        speed_mps: 0.01,
        duration_s: 1e-4,
        hull_margin_m: 0.0,
    });
    sim.run(100).unwrap();
    let motion = vtk::floe_motion(&sim);
    assert_eq!(
        motion.iter().map(|m| m.activity).collect::<Vec<_>>(),
        [Activity::Asleep, Activity::Awake]
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("floes.vtp");
    vtk::write_boxes(&boxes(&sim), Some((&motion, sim.time)), &path).unwrap();
    let report = read_vtk_arrays(&path);
    for reader in readers(&report) {
        let activity: Vec<u64> = array(&report, reader, "cell", "activity")
            .iter()
            .map(|a| a.as_u64().unwrap())
            .collect();
        assert_eq!(activity, [[0; 6], [2; 6]].concat(), "{reader}");
    }
}

#[test]
fn a_hull_frame_holds_the_ice_load_and_a_field_frame_only_ids_and_classes() {
    let hull = BulkerHull::build(&paper_hull(30)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hull.vtp");
    let load = HullLoad {
        time_s: 1.25,
        ice_force_n: Vector3::new(-3.5, 0.25, 1.0 / 3.0),
        contacts: 17,
    };
    let pose = Pose::from_parts(
        Vector3::new(7.0, 0.0, 0.01).into(),
        Rotation::from_axis_angle(&Vector3::y_axis(), 0.01),
    );
    vtk::write_mesh(&hull.mesh, &pose, Some(&load), &path).unwrap();
    let report = read_vtk_arrays(&path);
    assert_eq!(report["ok"], true, "{report}");
    for reader in readers(&report) {
        let field = |name| array(&report, reader, "field", name);
        assert_eq!(field("TimeValue")[0].as_f64(), Some(1.25));
        // Float64: the force as the time series has it.
        assert_eq!(as_vector(&field("ice_force")[0]), load.ice_force_n);
        assert_eq!(field("ice_contacts")[0], 17);
    }

    let boxes = [PosedBox {
        centre: Vector3::new(3.0, 1.0, -0.008),
        rotation: Rotation::identity(),
        size: SIZE,
        id: 4,
        class: 2,
    }];
    let path = dir.path().join("field.vtp");
    vtk::write_boxes(&boxes, None, &path).unwrap();
    let report = read_vtk_arrays(&path);
    for reader in readers(&report) {
        let r = if reader == "vtk" {
            &report["vtk"]
        } else {
            &report["arrays"]
        };
        let mut names: Vec<&String> = r["cell"].as_object().unwrap().keys().collect();
        names.sort();
        assert_eq!(names, ["class", "floe_id"], "{reader}");
        assert!(r["field"].as_object().unwrap().is_empty(), "{reader}");
    }
    // No floes at all: empty arrays (no compressed block) read back empty.
    let path = dir.path().join("empty.vtp");
    vtk::write_boxes(&[], Some((&[], 0.5)), &path).unwrap();
    let report = read_vtk_arrays(&path);
    assert_eq!(report["ok"], true, "{report}");
    for reader in readers(&report) {
        assert!(
            array(&report, reader, "cell", "velocity").is_empty(),
            "{reader}"
        );
    }
}

/// A run of the small scene of the time-series test (tests/run_speed.rs), with a frame every
/// 20 ms of simulated time and no end in sight.
fn watched() -> String {
    small_run_scene(
        "watched",
        20,
        0.5,
        0.30,
        0.0,
        "\n[output]\nframe_interval_s = 0.02\nvtk = true\npng = true\n",
    )
}

#[test]
fn a_running_speed_keeps_its_collection_current_after_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("watched.toml");
    std::fs::write(&scene, watched()).unwrap();
    let out = dir.path().join("out");
    let mut child = packice()
        .arg("run")
        .arg(&scene)
        .args(["--duration", "60", "--quiet", "--threads", "1", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let frames = out.join("frames/U0.500");
    let pvd = out.join("frames_U0.500.pvd");
    let started = std::time::Instant::now();
    // Three frames written: the collection names them while the run goes on.
    while !frames.join("top_0003.png").is_file() {
        assert!(
            started.elapsed().as_secs() < 240 && child.try_wait().unwrap().is_none(),
            "no fourth frame"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let text = std::fs::read_to_string(&pvd).unwrap();
    let still_running = child.try_wait().unwrap().is_none();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        still_running,
        "the run ended before its collection was looked at"
    );
    for k in 0..3 {
        for part in ["floes", "hull"] {
            let name = format!("frames/U0.500/{part}_{k:04}.vtp");
            assert!(text.contains(&name), "{name} missing from\n{text}");
        }
    }
    assert!(text.trim_end().ends_with("</VTKFile>"), "{text}");
    // Written through a temporary file that was renamed: none is left.
    assert!(!out.join("frames_U0.500.pvd.tmp").exists());
    let report = &assert_meshes_valid(&[&pvd])[0];
    assert_eq!(report["ok"], true, "{report}");
}
