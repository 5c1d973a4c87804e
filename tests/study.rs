//! `packice study`: a DEM-step study of a short ship on two fields. Its runs are the runs
//! `packice run` makes of the same scene and seed (bit for bit); its errors are the paired
//! differences of those runs; a second call reuses every saved run and writes the same
//! study; the runs made from its Slurm job list give the same study; the chart is a PNG; bad
//! input is refused with a message.

mod common;

use std::collections::HashMap;
use std::path::Path;

use packice::scene;

const SPEED: &str = "0.8";

fn scene(dir: &Path) -> std::path::PathBuf {
    let text = common::short_ship_scene("study-ship", 11, 1.4, 2.4, 0.6, "rounded_plate", "still");
    let path = dir.join("study-ship.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn study(scene: &Path, out: &Path) -> std::process::Output {
    study_with(scene, out, &[])
}

fn study_with(scene: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    common::packice()
        .args(["study", scene.to_str().unwrap(), "--knob", "dt"])
        .args(extra)
        .args(["--values", "0.2,0.4", "--seeds", "3,4", "--speed", SPEED])
        .args(["--threads", "2", "--out"])
        .arg(out)
        .output()
        .unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_dt_study_pairs_the_runs_packice_run_makes() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let out = dir.path().join("study");
    let first = study(&scene, &out);
    common::assert_succeeded(&first);
    let printed = String::from_utf8_lossy(&first.stdout);
    assert!(printed.contains("4 run(s) to make, 0 saved"), "{printed}");

    // The saved runs: R per (value, seed).
    let mut r: HashMap<(String, u64), f64> = HashMap::new();
    for value in ["0.2", "0.4"] {
        for seed in [3u64, 4] {
            let run = json(&out.join(format!("results/dt={value}_seed{seed}.json")));
            let ice = run["ice_resistance_n"]["mean"].as_f64().unwrap();
            assert!(ice > 0.0, "the ice resists: {ice} N");
            r.insert((value.to_owned(), seed), ice);
        }
    }
    // The reference is the smaller step; the other value's error is the mean of its paired
    // differences, with the t interval of two (t(0.975, 1) sd / sqrt 2, t = tan(0.475 pi) =
    // 12.7062, the Cauchy's quantile).
    let s = json(&out.join("study.json"));
    assert_eq!(s["reference"], "0.2");
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows[0]["value"], "0.2");
    assert_eq!(rows[0]["error_n"]["mean"].as_f64(), Some(0.0));
    let d: Vec<f64> = [3u64, 4]
        .iter()
        .map(|&k| r[&("0.4".to_owned(), k)] - r[&("0.2".to_owned(), k)])
        .collect();
    let mean = 0.5 * (d[0] + d[1]);
    let ci = (0.475 * std::f64::consts::PI).tan() * (d[0] - d[1]).abs() / 2.0;
    let e = &rows[1]["error_n"];
    assert!(
        (e["mean"].as_f64().unwrap() - mean).abs() < 1e-9,
        "{e} vs {mean}"
    );
    assert!(
        (e["ci95"].as_f64().unwrap() - ci).abs() < 1e-6 * ci.max(1.0),
        "{e} vs {ci}"
    );
    // Two values: no Richardson estimate, and the study says why.
    assert!(
        s["richardson_note"]
            .as_str()
            .unwrap()
            .contains("three values")
    );
    // The table, the CSV and the chart.
    let csv = std::fs::read_to_string(out.join("study.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3);
    let png = std::fs::read(out.join("pareto.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(
        std::fs::read_to_string(out.join("pareto.svg"))
            .unwrap()
            .contains("<text")
    );

    // A study's run is the run `packice run` makes of that scene and field.
    let text = std::fs::read_to_string(&scene).unwrap() + "\n[time]\ndt_safety_factor = 0.4\n";
    let direct_scene = dir.path().join("direct.toml");
    std::fs::write(&direct_scene, text).unwrap();
    let direct = common::packice()
        .args(["run", direct_scene.to_str().unwrap(), "--quiet"])
        .args(["--speeds", SPEED, "--seed", "4", "--threads", "1", "--out"])
        .arg(dir.path().join("direct"))
        .output()
        .unwrap();
    common::assert_succeeded(&direct);
    let summary = json(&dir.path().join("direct/summary.json"));
    assert_eq!(
        summary["speeds"][0]["ice_resistance_n"]["mean"].as_f64(),
        Some(r[&("0.4".to_owned(), 4)])
    );
    // ... of the same scene as used, which each writes out beside its result.
    let resolved = |p: &Path| {
        let text = std::fs::read_to_string(p).unwrap();
        scene::parse(&text, scene::SceneOrigin::File(p.to_path_buf()))
            .unwrap()
            .scene
    };
    let study_scene = resolved(&out.join("results/dt=0.4_seed4.scene.resolved.toml"));
    assert_eq!(study_scene.seed, 4);
    assert_eq!(study_scene.time.dt_safety_factor.get(), 0.4);
    assert_eq!(
        study_scene,
        resolved(&dir.path().join("direct").join(scene::RESOLVED_SCENE_FILE))
    );

    // Again: nothing to run, the same study.
    let second = study(&scene, &out);
    common::assert_succeeded(&second);
    let printed = String::from_utf8_lossy(&second.stdout);
    assert!(printed.contains("0 run(s) to make, 4 saved"), "{printed}");
    assert_eq!(json(&out.join("study.json")), s);

    // A run saved by another build is made again, unless the study is told to reuse it.
    let saved = out.join("results/dt=0.4_seed4.json");
    let mut run = json(&saved);
    let (build, ice) = (
        run["build"].as_str().unwrap().to_owned(),
        run["ice_resistance_n"].clone(),
    );
    assert!(build.starts_with("packice "), "{build}");
    run["build"] = "packice 0.0.0, executable 0000000000000000".into();
    std::fs::write(&saved, run.to_string()).unwrap();
    let reused = study_with(&scene, &out, &["--any-build"]);
    common::assert_succeeded(&reused);
    let printed = String::from_utf8_lossy(&reused.stdout);
    assert!(printed.contains("0 run(s) to make, 4 saved"), "{printed}");
    let again = study(&scene, &out);
    common::assert_succeeded(&again);
    let printed = String::from_utf8_lossy(&again.stdout);
    assert!(
        printed.contains("1 run(s) to make, 3 saved")
            && printed.contains("1 of the runs to make were saved by another packice build"),
        "{printed}"
    );
    // Made again by this build: the same result (only its wall time differs).
    let remade = json(&saved);
    assert_eq!(remade["build"].as_str(), Some(build.as_str()));
    assert_eq!(remade["ice_resistance_n"], ice);
}

#[test]
fn bad_studies_are_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let cases: [(&[&str], &str); 5] = [
        (&["--knob", "dt", "--values", "0.2"], "at least two values"),
        (
            &["--knob", "dt", "--values", "0.2,-1"],
            "not a positive number",
        ),
        (
            &["--knob", "floe_model", "--values", "composite,discs"],
            "one of: composite",
        ),
        (
            &["--knob", "dt", "--reference", "0.3"],
            "not among the values",
        ),
        (&["--knob", "steps"], "one of: dt, floe_model"),
    ];
    for (args, message) in cases {
        let out = common::packice()
            .args(["study", scene.to_str().unwrap()])
            .args(args)
            .arg("--out")
            .arg(dir.path().join("bad"))
            .output()
            .unwrap();
        let err = common::stderr_of_failure(&out);
        assert!(err.contains(message), "{args:?}: {err}");
    }
}

#[test]
fn the_runs_of_a_slurm_job_list_make_the_same_study() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(dir.path());
    let (direct, listed) = (dir.path().join("direct"), dir.path().join("listed"));
    common::assert_succeeded(&study(&scene, &direct));
    let emit = |extra: &[&str]| {
        common::packice()
            .args(["study", scene.to_str().unwrap(), "--knob", "dt"])
            .args(["--values", "0.2,0.4", "--seeds", "3,4", "--speed", SPEED])
            .args(["--threads", "2", "--out"])
            .arg(&listed)
            .args(extra)
            .output()
            .unwrap()
    };
    let out = emit(&["--emit", "slurm"]);
    common::assert_succeeded(&out);
    let jobs = std::fs::read_to_string(listed.join("jobs.txt")).unwrap();
    assert_eq!(jobs.lines().count(), 4, "{jobs}");
    assert!(
        jobs.lines().all(|l| l.contains("'--threads' '1' '--job'")),
        "{jobs}"
    );
    let script = std::fs::read_to_string(listed.join("study.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=1-4"), "{script}");
    assert!(!listed.join("study.json").exists(), "--emit makes no run");
    // Each task as Slurm would start it, the last one twice (a task run again is saved).
    for task in ["1", "2", "3", "4", "4"] {
        let out = std::process::Command::new("bash")
            .arg(listed.join("study.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", task)
            .output()
            .unwrap();
        common::assert_succeeded(&out);
    }
    let out = emit(&["--job", "4"]);
    let err = common::stderr_of_failure(&out);
    assert!(
        err.contains("--job 4: the study's runs are 0 to 3"),
        "{err}"
    );
    // Collected: every run saved, and the study the direct one.
    let out = emit(&[]);
    common::assert_succeeded(&out);
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(printed.contains("0 run(s) to make, 4 saved"), "{printed}");
    let (a, b) = (
        json(&direct.join("study.json")),
        json(&listed.join("study.json")),
    );
    for (ra, rb) in a["rows"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["rows"].as_array().unwrap())
    {
        assert!(ra["ice_resistance_n"]["mean"].as_f64().is_some(), "{ra}");
        assert_eq!(ra["ice_resistance_n"], rb["ice_resistance_n"]);
        assert_eq!(ra["error_n"], rb["error_n"]);
    }
}
