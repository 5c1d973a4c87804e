//! `packice bench --in-ice`: the state it times is the run's own (the stretch after a cached
//! state gives the ice force of the same stretch without the cache, bit for bit), a cache
//! entry of another scene text is not used, and the stages' times are split into their parts.

mod common;
use common::*;

fn bench(cache: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let out = packice()
        .args([
            "bench",
            "--in-ice",
            "quick",
            "--bow-in-ice",
            "0.4",
            "--for",
            "0.05",
        ])
        .args(["--threads", "1", "--json", "--cache"])
        .arg(cache)
        .args(extra)
        .output()
        .unwrap();
    assert_succeeded(&out);
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_cached_state_is_the_runs_state() {
    let dir = tempfile::tempdir().unwrap();
    let first = bench(dir.path(), &[]);
    assert!(
        first["state_made_s"].as_f64().is_some(),
        "made the first time"
    );
    let again = bench(dir.path(), &[]);
    assert!(
        again["state_made_s"].is_null(),
        "read from the cache the second time"
    );
    for key in [
        "mean_ice_resistance_n",
        "steps",
        "awake_floe_steps",
        "floes_awake_end",
        "start_s",
    ] {
        assert_eq!(first[key], again[key], "{key}");
    }
    // The bow 0.4 m into the ice at 1.304 m/s: the hull is pushing floes (at 0.2 m the bow's
    // flow still holds them off it: no contact in the 0.05 s).
    assert!(first["mean_ice_resistance_n"].as_f64().unwrap() > 0.0);
    assert!(first["floes_awake_end"].as_u64().unwrap() > 0);
    let start = first["start_s"].as_f64().unwrap();
    let dt = first["dt_s"].as_f64().unwrap();
    assert!(
        (start - 1.4 / 1.304).abs() <= 0.5 * dt,
        "{start}: the nearest step"
    );
    // The stages' parts: each inside its stage, and every part that ran was timed (the hull
    // in contact, the water evaluated and held, the wake tests at the coupling steps).
    let st = &first["stage_seconds"];
    let p = &st["parts"];
    let sec = |v: &serde_json::Value, key: &str| v[key].as_f64().unwrap();
    assert!(sec(p, "hull_broad_phase") <= sec(st, "broad_phase"));
    let forces: f64 = [
        "floe_contacts",
        "hull_contacts",
        "water_evaluated",
        "water_held",
    ]
    .iter()
    .map(|key| sec(p, key))
    .sum();
    assert!(forces <= sec(st, "forces"), "{st}");
    assert!(sec(p, "wake_tests") <= sec(st, "sleep"), "{st}");
    for key in [
        "hull_broad_phase",
        "floe_contacts",
        "hull_contacts",
        "water_evaluated",
        "water_held",
        "wake_tests",
    ] {
        assert!(sec(p, key) > 0.0, "{key}: {st}");
    }
}

#[test]
fn a_state_of_another_bow_position_or_speed_is_another_cache_entry() {
    let dir = tempfile::tempdir().unwrap();
    bench(dir.path(), &[]);
    let other = bench(dir.path(), &["--speed", "0.997"]);
    assert!(other["state_made_s"].as_f64().is_some());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        4,
        "two states, two keys"
    );
    let out = packice()
        .args(["bench", "--in-ice", "quick", "--bow-in-ice", "7", "--cache"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = stderr_of_failure(&out);
    assert!(err.contains("0 to 6 m into this scene's ice"), "{err}");
}
