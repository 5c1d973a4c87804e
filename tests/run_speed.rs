//! One speed of a resistance run, end to end, on a small field: the bulker sails at 0.5 m/s
//! into 40 % pack ice (rounded plates, still water) for 1.2 s. No floe passes through the hull
//! (largest overlap below a quarter of the thickness), the floes' number and mass are kept,
//! the ice pushes back on the hull (mean longitudinal force against the motion once the bow is
//! in the ice), floes ahead of the bow are pushed forwards, and the ship keeps its prescribed
//! speed with heave and pitch small.

use packice::hull;
use packice::ice_field::{self, FieldSpec};
use packice::run::speed::run_speed;
use packice::scene;

const SCENE: &str = r#"
version = 1
name = "small-run"
seed = 5

[tank]
length_m = 14.0
width_m = 1.6
water_depth_m = 2.0
air_height_m = 1.0

[ship]
speeds_mps = [0.5]
start_bow_x_m = 5.1

[ship.hull]
type = "parametric"
loa_m = 5.00
lpp_m = 4.82
beam_m = 0.72
depth_m = 0.45
draft_m = 0.28
stations = 40

[ice]
thickness_m = 0.02
density_kg_m3 = 917.0
youngs_modulus_pa = 2.0e8
poisson_ratio = 0.30
floe_model = "rounded_plate"

[ice.field]
x_start_m = 5.2
length_m = 1.0
width_m = 1.6
concentration = 0.40
min_gap_m = 0.002

[[ice.classes]]
length_m = 0.1
width_m = 0.1
probability = 1.0

[contact.ice_ice]
friction = 0.10
normal_restitution = 0.5
tangential_restitution = 0.5

[contact.ship_ice]
friction = 0.40
normal_restitution = 0.5
tangential_restitution = 0.5

[flow]
model = "still"
"#;

#[test]
fn ship_enters_the_ice_pushing_floes_without_passing_through_them() {
    let loaded = scene::parse(SCENE, scene::SceneOrigin::Builtin("small-run")).unwrap();
    let s = &loaded.scene;
    let hull = hull::from_scene(&loaded).unwrap().unwrap();
    let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed).unwrap();
    let n = field.floes.len();
    let run = run_speed(s, &hull, &field, 0.5, Some(1.2), 200).unwrap();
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
    assert!(
        (last.bow_x_m - (5.1 + 0.5 * last.t_s)).abs() < 1e-6,
        "bow at {}",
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
    std::fs::write(&scene_path, SCENE).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_packice"))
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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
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
}
