//! `packice ensemble`: two real runs of one scene on fields of different seeds combine into
//! their mean with the t interval of two samples; the same field twice, a folder that is no
//! run, or runs of different scenes are refused with a message. And `scripts/force_stats.py`
//! on one of those runs agrees with its summary.

mod common;

use std::path::Path;

fn run(scene: &Path, seed: u64, out: &Path) -> serde_json::Value {
    let o = common::packice()
        .args(["run", scene.to_str().unwrap(), "--quiet", "--threads", "1"])
        .args(["--seed", &seed.to_string(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    common::assert_succeeded(&o);
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

fn ensemble(dirs: &[&Path]) -> std::process::Output {
    common::packice()
        .arg("ensemble")
        .args(dirs)
        .arg("--json")
        .output()
        .unwrap()
}

#[test]
fn two_fields_combine_into_their_mean_and_the_same_field_twice_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // The short ship through a 2.4 m field: wholly in the ice for about a second.
    let scene = dir.path().join("strip.toml");
    let text = common::short_ship_scene("strip", 3, 0.6, 2.4, 0.5, "rounded_plate", "potential");
    std::fs::write(&scene, &text).unwrap();
    let (a, b) = (dir.path().join("seed1"), dir.path().join("seed2"));
    let ice = |s: &serde_json::Value| s["speeds"][0]["ice_resistance_n"]["mean"].as_f64().unwrap();
    let (ra, rb) = (ice(&run(&scene, 1, &a)), ice(&run(&scene, 2, &b)));
    println!("ice resistance on the two fields: {ra} N, {rb} N");
    assert!(ra > 0.0 && rb > 0.0);
    assert_ne!(ra, rb, "two fields should not give the same force");

    // scripts/force_stats.py reads the same window of the time series: its mean over the n
    // samples is the run's, which block averaging takes over the last 10 floor(n / 10): the
    // d = n mod 10 leading ones dropped move the mean by at most d / n (max - min).
    let stats = std::process::Command::new("python3")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scripts/force_stats.py"
        ))
        .arg(&a)
        .arg("--json")
        .output()
        .unwrap();
    common::assert_succeeded(&stats);
    let stats: serde_json::Value = serde_json::from_slice(&stats.stdout).unwrap();
    let f = |k: &str| stats[0][k].as_f64().unwrap();
    let n = stats[0]["samples"].as_u64().unwrap();
    assert!(n >= 20, "{n} samples in the window");
    let dropped = (n % 10) as f64 / n as f64;
    assert!(
        (f("mean_n") - ra).abs() <= dropped * (f("max_n") - f("min_n")) + 1e-9 * ra,
        "{} against {ra} ({n} samples)",
        f("mean_n")
    );
    assert!(f("max_n") >= f("p99_n") && f("p99_n") > f("mean_n") && f("sd_n") > 0.0);

    let o = ensemble(&[&a, &b]);
    common::assert_succeeded(&o);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let speed = &report["speeds"][0];
    assert_eq!(report["seeds"], serde_json::json!([1, 2]));
    assert_eq!(speed["seeds"], serde_json::json!([1, 2]));
    let m = &speed["ice_resistance_n"];
    let mean = m["mean"].as_f64().unwrap();
    assert!((mean - (ra + rb) / 2.0).abs() < 1e-12 * mean);
    // Two samples: s = |a - b| / sqrt(2), half-width t(0.975, 1) s / sqrt(2), t at one
    // degree of freedom the Cauchy's tan(0.475 pi) = 12.7062.
    let ci = m["ci95"].as_f64().unwrap();
    let t1 = (0.475 * std::f64::consts::PI).tan();
    assert!((ci - t1 * (ra - rb).abs() / 2.0).abs() < 1e-9 * ci, "{ci}");
    let sd = speed["between_field_sd_n"].as_f64().unwrap();
    assert!((sd - (ra - rb).abs() / 2f64.sqrt()).abs() < 1e-9 * sd);
    let total = speed["total_resistance_n"].as_f64().unwrap();
    let ow = speed["open_water_resistance_n"].as_f64().unwrap();
    assert!(ow > 0.0 && (total - mean - ow).abs() < 1e-12 * total);

    let twice = ensemble(&[&a, &a]);
    let err = common::stderr_of_failure(&twice);
    assert!(err.contains("both ran the field of seed 1"), "{err}");

    let not_a_run = ensemble(&[&a, dir.path()]);
    let err = common::stderr_of_failure(&not_a_run);
    assert!(err.contains("a run folder?"), "{err}");

    // Another scene: the same run folder with its scene text changed.
    let c = dir.path().join("other");
    std::fs::create_dir(&c).unwrap();
    for f in ["summary.json", "run.json"] {
        std::fs::copy(b.join(f), c.join(f)).unwrap();
    }
    let manifest = std::fs::read_to_string(c.join("run.json")).unwrap();
    std::fs::write(
        c.join("run.json"),
        manifest.replace("friction = 0.10", "friction = 0.20"),
    )
    .unwrap();
    let other = ensemble(&[&a, &c]);
    let err = common::stderr_of_failure(&other);
    assert!(err.contains("an ensemble is of one scene"), "{err}");
}
