//! One speed of a resistance run, end to end, on a small field: the bulker sails at 0.5 m/s
//! into 40 % pack ice (rounded plates, still water) for 1.2 s. No floe passes through the hull
//! (largest overlap below a quarter of the thickness), the floes' number and mass are kept,
//! the ice pushes back on the hull (mean longitudinal force against the motion once the bow is
//! in the ice), floes ahead of the bow are pushed forwards, and the ship keeps its prescribed
//! speed with heave and pitch small.

mod common;

use packice::ice_field::{self, FieldSpec};
use packice::run::prepared::Prepared;
use packice::run::speed::run_speed;
use packice::run::speed_record::SpeedRun;
use packice::run::world;
use packice::scene;

/// The small scene: 1 m of ice at concentration 0.4.
fn small_run() -> String {
    common::small_run_scene("small-run", 40, 1.0, 0.40, 0.002, "")
}

/// Sails the ship of the scene `text` (named `name`) at `speed` for `duration_s` (or until
/// the bow leaves the ice): the run, and the number of floes the field was generated with.
fn sail(text: &str, name: &'static str, speed: f64, duration_s: Option<f64>) -> (SpeedRun, usize) {
    let loaded = scene::parse(text, scene::SceneOrigin::Builtin(name)).unwrap();
    let s = &loaded.scene;
    let hull = world::ship_hull(&loaded).unwrap().unwrap();
    let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed).unwrap();
    let prepared = Prepared::new(s, &hull, &field).unwrap();
    let run = run_speed(s, &hull, &field, &prepared, speed, duration_s).unwrap();
    (run, field.floes.len())
}

#[test]
fn ship_enters_the_ice_pushing_floes_without_passing_through_them() {
    let (run, n) = sail(&small_run(), "small-run", 0.5, Some(1.2));
    assert!((run.ice_mass_kg.0 - run.ice_mass_kg.1).abs() < 1e-12 * run.ice_mass_kg.0);
    let h = 0.02;
    println!(
        "{} steps of {:.2e} s in {:.1} s; largest hull overlap {:.2e} m",
        run.steps, run.dt_s, run.wall_s, run.max_hull_overlap_m
    );
    assert_eq!(run.floes, n);
    assert!(
        run.max_hull_overlap_m < 0.25 * h,
        "overlap {} m",
        run.max_hull_overlap_m
    );
    let late: Vec<_> = run.samples.iter().filter(|x| x.t_s > 0.6).collect();
    let mean_fx = late.iter().map(|x| x.ice_force_n[0]).sum::<f64>() / late.len() as f64;
    assert!(
        mean_fx < 0.0,
        "the ice should push back on the hull: mean F_x {mean_fx} N"
    );
    assert!(late.iter().any(|x| x.hull_contacts > 0));
    let last = run.samples.last().unwrap();
    // Surge prescribed: G sails at 0.5 m/s exactly; the bow point (on the keel line, below G
    // by less than the hull's depth, 0.15 m) moves off G's track as the pitch changes from
    // its value at the start (bow at 5.1 m): by at most 0.15 m times twice the largest pitch.
    let off = (last.bow_x_m - (5.1 + 0.5 * last.t_s)).abs();
    let pitch = run
        .samples
        .iter()
        .map(|x| x.pitch_rad.abs())
        .fold(0.0, f64::max);
    assert!(
        off < 1e-9 + 0.15 * 2.0 * pitch,
        "bow at {}, {off:.2e} m off, largest pitch {pitch:.2e} rad",
        last.bow_x_m
    );
    assert!(
        last.heave_m.abs() < 0.01 && last.pitch_rad.abs() < 0.01,
        "{last:?}"
    );
}

#[test]
fn packice_run_writes_the_time_series_and_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let scene_path = dir.path().join("small.toml");
    std::fs::write(&scene_path, small_run()).unwrap();
    let out = common::packice()
        .args([
            "run",
            scene_path.to_str().unwrap(),
            "--duration",
            "0.1",
            "--out",
        ])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    let csv = std::fs::read_to_string(dir.path().join("out/timeseries_U0.500.csv")).unwrap();
    assert!(csv.starts_with("t_s,bow_x_m,heave_m,pitch_rad,ice_fx_n,"));
    assert!(csv.lines().count() > 5);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    let speed = &summary["speeds"][0];
    assert_eq!(speed["speed_mps"], 0.5);
    // Too short for the whole hull to be in the ice: no ice resistance is claimed.
    assert!(speed["ice_resistance_n"].is_null());
    assert!(speed["open_water_resistance_n"].as_f64().unwrap() > 0.0);
    assert!(speed["steps"].as_u64().unwrap() > 1000);
    // The particulars the resistances are for, as the scene gave them.
    let p = &summary["parameters"];
    for (key, value) in [
        ("lpp_m", 4.82),
        ("beam_m", 0.72),
        ("draft_m", 0.28),
        ("ice_thickness_m", 0.02),
        ("ice_density_kg_m3", 917.0),
        ("concentration_target", 0.40),
    ] {
        assert_eq!(p[key].as_f64(), Some(value), "{key} in {p}");
    }
    let achieved = p["concentration_achieved"].as_f64().unwrap();
    assert!((achieved - 0.40).abs() < 0.02, "concentration {achieved}");
    // Frames: the collection lists floes and hull at each frame, both closed and outward, the
    // floes with their state.
    let out_dir = dir.path().join("out");
    let pvd = std::fs::read_to_string(out_dir.join("frames_U0.500.pvd")).unwrap();
    assert!(pvd.contains("frames/U0.500/floes_0000.vtp") && pvd.contains("hull_0001.vtp"));
    let frames = out_dir.join("frames/U0.500");
    // (The script reads them with its own reader and, where the wheel is installed, vtk's.)
    let reports = common::assert_meshes_valid(&[
        &frames.join("floes_0001.vtp"),
        &frames.join("hull_0001.vtp"),
        &out_dir.join("frames_U0.500.pvd"),
    ]);
    let floe_arrays = &reports[0]["arrays"]["cell"];
    for name in [
        "floe_id",
        "class",
        "velocity",
        "angular_velocity",
        "contact_force",
        "activity",
    ] {
        assert!(
            floe_arrays.as_array().unwrap().iter().any(|a| a == name),
            "{name} missing: {floe_arrays}"
        );
    }
    assert!(frames.join("top_0000.png").is_file());
    let svg = std::fs::read_to_string(out_dir.join("force_U0.500.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("ice resistance"));
}

/// The short ship through a 2.4 m x 1.4 m field of 0.1 m floes at 60 %, in the potential
/// flow, until its bow leaves the ice, at the step `quick` takes for rounded plates: the
/// track behind it is clear.
fn channel_scene() -> String {
    let (_, _, safety) = common::shipped_steps()
        .into_iter()
        .find(|s| s.0 == "quick")
        .expect("a built-in scene");
    let scene = common::short_ship_scene(
        "small-channel",
        11,
        1.4,
        2.4,
        0.6,
        "rounded_plate",
        "potential",
    );
    format!("{scene}\n[time]\ndt_safety_factor = {safety}\n")
}

#[test]
fn a_pass_opens_a_channel_and_keeps_every_floe() {
    let (run, generated) = sail(&channel_scene(), "small-channel", 0.8, None);
    let h = 0.03;
    let channel = run.channel.expect("the stern is in the ice at the end");
    println!(
        "{} floes, {} steps of {:.2e} s in {:.1} s; overlap {:.2e} m; ice resistance {:?}; {channel:?}",
        run.floes, run.steps, run.dt_s, run.wall_s, run.max_hull_overlap_m, run.ice_resistance_n
    );
    assert!(run.finished);
    assert_eq!(run.floes, generated);
    let (m0, m1) = run.ice_mass_kg;
    assert!((m0 - m1).abs() < 1e-12 * m0);
    // No floe passes through the hull.
    assert!(
        run.max_hull_overlap_m < 0.25 * h,
        "{}",
        run.max_hull_overlap_m
    );
    // Beside the track the field keeps about its 60 %; the track is mostly open water.
    assert!(
        (channel.beside_concentration - 0.6).abs() < 0.15,
        "beside {}",
        channel.beside_concentration
    );
    assert!(
        channel.track_concentration < 0.5 * channel.beside_concentration,
        "track {} vs beside {}",
        channel.track_concentration,
        channel.beside_concentration
    );
    let r = run.ice_resistance_n.expect("the whole hull was in the ice");
    assert!(r.mean > 0.0, "{r:?}");
}

/// With a precision target, a speed ends once the ice resistance's 95 % interval is within
/// the target fraction of its mean (and no earlier than the shortest window), before the bow
/// leaves the ice; without one, it sails on to the end of the ice.
#[test]
fn a_precision_target_ends_the_window_when_the_interval_is_narrow_enough() {
    let base = common::short_ship_scene(
        "small-precision",
        3,
        1.0,
        4.0,
        0.4,
        "rounded_plate",
        "still",
    );
    let text = format!("{base}\n[resistance]\ntarget_ci95_fraction = 0.5\nmin_window_m = 0.4\n");
    let (run, _) = sail(&text, "small-precision", 0.8, None);
    let r = run.ice_resistance_n.expect("a window");
    let (start, end) = run.window_s;
    // The bow leaves the ice at (2.0 + 4.0 - 1.95) / 0.8 s.
    let bow_out = (2.0 + 4.0 - 1.95) / 0.8;
    println!("window {start:.3}-{end:.3} s (bow out at {bow_out:.3} s): {r:?}");
    assert!(run.finished);
    assert!(end < bow_out - 0.1, "the rule did not end the window");
    assert!(
        end - start >= 0.4 / 0.8 - 1e-9,
        "window shorter than the minimum"
    );
    assert!(r.mean > 0.0 && r.ci95 <= 0.5 * r.mean, "{r:?}");
    let last = run.samples.last().unwrap();
    assert!((last.t_s - end).abs() < 1e-9);
}

/// With a stretch of field fixed in advance, a speed averages the ice resistance while the
/// bow is on it, [from, to) by the bow's position (as `scripts/force_stats.py --bow` selects),
/// and ends when the bow reaches its end: the same samples as a run sailed to that moment
/// without it (a run is causal), and the window's mean is theirs on the stretch. A stretch
/// that starts before the whole hull is in the ice, or a duration that ends before the bow
/// reaches the stretch's end, is refused.
#[test]
fn a_stretch_of_field_fixed_in_advance_is_the_window_and_ends_the_speed() {
    let base =
        common::short_ship_scene("small-stretch", 3, 1.0, 4.0, 0.4, "rounded_plate", "still");
    // The ice from 2 m, the bow from 1.95 m, a 1.6 m hull: the whole hull is in the ice
    // once the bow is at 3.6 m.
    let text = format!("{base}\n[resistance]\nbow_stretch_m = [3.65, 4.0]\n");
    let (run, _) = sail(&text, "small-stretch", 0.8, None);
    let on = |x: &packice::run::speed_record::Sample| x.bow_x_m >= 3.65 && x.bow_x_m < 4.0;
    let first_on = run.samples.iter().find(|x| on(x)).unwrap();
    let last = run.samples.last().unwrap();
    println!(
        "window {:.4}-{:.4} s, bow {:.4}-{:.4} m: {:?}",
        run.window_s.0, run.window_s.1, first_on.bow_x_m, last.bow_x_m, run.ice_resistance_n
    );
    assert!(run.finished);
    assert_eq!(run.window_s, (first_on.t_s, last.t_s));
    // The last sample is the first with the bow at the stretch's end, a coupling interval
    // (0.8 mm of sailing) past it at most.
    assert!(
        last.bow_x_m >= 4.0 && last.bow_x_m < 4.0 + 0.8 * 1e-3 + 1e-9,
        "{last:?}"
    );
    let before = &run.samples[run.samples.len() - 2];
    assert!(before.bow_x_m < 4.0);

    let (cut, _) = sail(&base, "small-stretch", 0.8, Some(last.t_s));
    assert!(cut.samples.len() >= run.samples.len());
    for (a, b) in run.samples.iter().zip(&cut.samples) {
        assert_eq!(
            (a.t_s, a.ice_force_n, a.bow_x_m),
            (b.t_s, b.ice_force_n, b.bow_x_m)
        );
    }
    let on_stretch: Vec<f64> = cut
        .samples
        .iter()
        .filter(|x| on(x))
        .map(|x| -x.ice_force_n[0])
        .collect();
    let expected = packice::stats::block_average(&on_stretch).unwrap();
    let got = run.ice_resistance_n.expect("a window");
    assert_eq!((got.mean, got.ci95), (expected.mean, expected.ci95));
    assert!(got.mean > 0.0, "{got:?}");

    let refused = |extra: &str, duration: Option<f64>| {
        let text = format!("{base}\n[resistance]\n{extra}\n");
        let loaded = scene::parse(&text, scene::SceneOrigin::Builtin("small-stretch")).unwrap();
        let s = &loaded.scene;
        let hull = world::ship_hull(&loaded).unwrap().unwrap();
        let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed).unwrap();
        let prepared = Prepared::new(s, &hull, &field).unwrap();
        run_speed(s, &hull, &field, &prepared, 0.8, duration)
            .expect_err("refused")
            .to_string()
    };
    let early = refused("bow_stretch_m = [3.0, 4.0]", None);
    assert!(
        early.contains("resistance.bow_stretch_m") && early.contains("before the whole hull"),
        "{early}"
    );
    let short = refused("bow_stretch_m = [3.65, 4.0]", Some(2.0));
    assert!(
        short.contains("ends before the bow reaches the stretch's end"),
        "{short}"
    );
}

#[test]
fn a_seed_on_the_command_line_samples_another_field_and_names_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let scene_path = dir.path().join("small.toml");
    std::fs::write(&scene_path, small_run()).unwrap();
    let first_frame = |seed: &str| {
        let out = common::packice()
            .current_dir(dir.path())
            .args(["run", "small.toml", "--duration", "0.01", "--quiet"])
            .args(["--seed", seed])
            .output()
            .unwrap();
        common::assert_succeeded(&out);
        let folder = dir.path().join(format!("run-small-run-seed{seed}"));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["seed"].as_u64(), Some(seed.parse().unwrap()));
        let manifest = std::fs::read_to_string(folder.join("run.json")).unwrap();
        assert!(
            manifest.contains(&format!("\"seed\": {seed}")),
            "{manifest}"
        );
        std::fs::read(folder.join("frames/U0.500/floes_0000.vtp")).unwrap()
    };
    assert_ne!(first_frame("7"), first_frame("8"), "two seeds, one field");
    // A resumed run keeps the seed it started with: --seed is refused with --resume.
    let out = common::packice()
        .current_dir(dir.path())
        .args(["run", "--resume", "run-small-run-seed7", "--seed", "9"])
        .output()
        .unwrap();
    let err = common::stderr_of_failure(&out);
    assert!(err.contains("--seed") && err.contains("--resume"), "{err}");
}

/// `scene.resolved.toml`, beside `run.json` (which keeps the text as written): the scene as
/// the run used it, with --seed, --speeds and --duration applied and every default filled in,
/// a scene file that reads back to exactly the scene the library resolves for the same run.
#[test]
fn the_run_folder_holds_the_scene_as_used_and_it_reads_back_equal() {
    let dir = tempfile::tempdir().unwrap();
    let scene_path = dir.path().join("small.toml");
    std::fs::write(&scene_path, small_run()).unwrap();
    let out_dir = dir.path().join("out");
    let out = common::packice()
        .args([
            "run",
            scene_path.to_str().unwrap(),
            "--quiet",
            "--seed",
            "11",
        ])
        .args(["--speeds", "0.6", "--duration", "0.01", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    let path = out_dir.join(scene::RESOLVED_SCENE_FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("# The scene as packice"), "{text}");
    let back = scene::parse(&text, scene::SceneOrigin::File(path)).unwrap();

    // The same run, resolved by the library.
    let mut loaded = scene::load(scene_path.to_str().unwrap()).unwrap();
    let hull = world::ship_hull(&loaded).unwrap().unwrap();
    loaded.scene.seed = 11;
    loaded.scene.ship.as_mut().unwrap().speeds_mps = vec![scene::Positive::new(0.6).unwrap()];
    loaded.scene.time.duration_s = scene::Positive::new(0.01);
    let expected = loaded.resolved(&hull);
    assert_eq!(back.scene, expected);
    // ... which is the scene as given with what the run filled in.
    let s = &back.scene;
    let ship = s.ship.as_ref().unwrap();
    assert_eq!(s.seed, 11);
    assert_eq!(ship.speeds_mps, [scene::Positive::new(0.6).unwrap()]);
    assert_eq!(s.time.duration_s.map(|d| d.get()), Some(0.01));
    assert_eq!(ship.kg_m.map(|k| k.get()), Some(0.55 * 0.45));
    assert_eq!(s.contact.wall_ice.as_ref(), Some(&s.contact.ice_ice));
    assert_eq!(s.time.dt_safety_factor.get(), 0.2);
    assert_eq!(s.resistance.min_window_m.map(|m| m.get()), Some(5.0));
    for key in [
        "stations = 40",
        "block_coefficient = 0.85",
        "coasting = true",
    ] {
        assert!(text.contains(key), "{key} missing from\n{text}");
    }
    // Resolving it again changes nothing, and run.json still has the text as written.
    assert_eq!(back.resolved(&hull), back.scene);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(manifest["scene_source"], small_run().as_str());
}

/// `--set` changes the scene before the run, as `packice check --set` does: the run uses and
/// keeps the changed scene, `--resume` finds it again from the built-in scene and the
/// assignments kept in `run.json`, and a bad value is refused with its key.
#[test]
fn a_set_changes_the_scene_of_the_run_and_a_resume_finds_it_again() {
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        common::packice()
            .current_dir(dir.path())
            .args([
                "run",
                "quick",
                "--quiet",
                "--speeds",
                "1.304",
                "--duration",
                "0.002",
            ])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = run(&[
        "--out",
        "r",
        "--set",
        "time.dt_safety_factor=0.1",
        "--set",
        "ice.floe_model=composite",
    ]);
    common::assert_succeeded(&out);
    let folder = dir.path().join("r");
    let path = folder.join(scene::RESOLVED_SCENE_FILE);
    let used = scene::parse(
        &std::fs::read_to_string(&path).unwrap(),
        scene::SceneOrigin::File(path),
    )
    .unwrap()
    .scene;
    assert_eq!(used.ice.floe_model, scene::FloeModel::Composite);
    assert_eq!(used.time.dt_safety_factor.get(), 0.1);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        manifest["set"],
        serde_json::json!(["time.dt_safety_factor=0.1", "ice.floe_model=composite"])
    );
    // The step is the automatic one at the changed factor: a quarter of the step at quick's
    // own factor, 0.4.
    let summary = |folder: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(folder.join("summary.json")).unwrap())
            .unwrap()
    };
    common::assert_succeeded(&run(&[
        "--out",
        "plain",
        "--set",
        "ice.floe_model=composite",
    ]));
    let (dt_set, dt_plain) = (
        summary(&folder)["speeds"][0]["dt_s"].as_f64().unwrap(),
        summary(&dir.path().join("plain"))["speeds"][0]["dt_s"]
            .as_f64()
            .unwrap(),
    );
    assert!(
        (dt_set / dt_plain - 0.25).abs() < 1e-12,
        "{dt_set} against {dt_plain}"
    );
    // Resuming the finished run reads the built-in scene with the kept assignments (without
    // them its text would not be the one the run started with).
    let out = common::packice()
        .current_dir(dir.path())
        .args(["run", "--resume", "r", "--quiet"])
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    let err = common::stderr_of_failure(&run(&["--out", "bad", "--set", "ice.thickness_m=-1"]));
    assert!(err.contains("ice.thickness_m"), "{err}");
}

#[test]
fn the_double_body_flow_is_tabulated_at_the_floes_floating_centre() {
    // The depth every flow model samples (the coupled grid and its recordings too, checked in
    // tests/coupling_protocol.rs): 917/999.1 h - h/2 below the surface, 0.0083 m for h = 0.02.
    let text = small_run().replace("model = \"still\"", "model = \"potential\"");
    let loaded = scene::parse(&text, scene::SceneOrigin::Builtin("small-run")).unwrap();
    let s = &loaded.scene;
    let hull = world::ship_hull(&loaded).unwrap().unwrap();
    let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed).unwrap();
    let prepared = Prepared::new(s, &hull, &field).unwrap();
    let table = prepared.unit_flow.expect("the potential flow is prepared");
    let h = s.ice.thickness_m.get();
    let expected = 917.0 / s.water.density_kg_m3.get() * h - 0.5 * h;
    assert!(
        (table.depth_m - expected).abs() < 1e-15,
        "{}",
        table.depth_m
    );
    assert_eq!(table.depth_m, field.spec.water_sampling_depth_m());
}
