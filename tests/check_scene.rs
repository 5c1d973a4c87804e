//! The stiff and extreme table (docs/stiff-cases.md): `packice check` on the `quick` scene
//! changed one way at a time. Every row passes or is refused with the number that would make
//! it runnable; none ends in NaN or a silently wrong answer. CI runs each row for 0.3 s of
//! simulated time from the ice edge (docs/stiff-cases.md has the same rows over 1 s; the
//! checks and their limits are the same).

mod common;

use packice::check::{self, CheckOptions, CheckReport, Verdict};
use packice::scene;

/// Simulated seconds of each row here.
const DURATION_S: f64 = 0.3;

fn check(sets: &[&str], speed: Option<f64>) -> CheckReport {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let loaded = scene::load_with("quick", &sets).expect("the changed scene reads");
    let report = check::check(
        &loaded,
        &CheckOptions {
            speed_mps: speed,
            duration_s: DURATION_S,
        },
    )
    .expect("the check runs");
    println!("{}", report.table());
    report
}

/// A row that must pass: every check made (the hull met the ice), none failed.
fn assert_passes(sets: &[&str], speed: Option<f64>) -> CheckReport {
    let r = check(sets, speed);
    assert_eq!(r.verdict(), Verdict::Pass, "{sets:?}:\n{}", r.table());
    for row in [
        "ice field",
        "time step",
        "finite state",
        "overlap",
        "fastest floe",
        "energy",
        "conservation",
    ] {
        assert!(r.row(row).is_some(), "{sets:?}: no `{row}` row");
    }
    let f = &r.figures;
    assert!(f.ship_work_j > 0.0, "{sets:?}: the hull met no ice");
    assert!(f.dt_s <= f.dt_limit_s);
    assert!(f.max_floe_overlap_m.max(f.max_hull_overlap_m) <= 0.2 * f.thickness_m);
    assert!(f.energy_residual_fraction.abs() <= f.energy_bound_fraction);
    r
}

#[test]
fn the_scene_as_shipped_passes() {
    assert_passes(&[], None);
}

#[test]
fn full_scale_ice_stiffness_9_gpa() {
    let r = assert_passes(&["ice.youngs_modulus_pa=9e9"], None);
    let base = check(&[], None);
    // The Hertz contact time goes as E^(-2/5) and the overlap as E^(-2/5) too.
    let ratio = base.figures.dt_limit_s / r.figures.dt_limit_s;
    assert!((ratio - 45f64.powf(0.4)).abs() < 0.15 * ratio, "{ratio}");
}

#[test]
fn ship_at_3_mps() {
    let r = assert_passes(&[], Some(3.0));
    assert!(
        r.figures.max_floe_speed_mps > 1.304,
        "floes struck at 3 m/s move faster"
    );
}

#[test]
fn floes_5_mm_thin_and_1_m_wide_fail_with_the_stiffness_they_need() {
    // 4.6 kg floes with rims of 2.5 mm radius: a Hertz contact stops them only 0.6 h deep
    // (1.3 h by the law for a head-on impact at 2.6 m/s), where the rims pass through each
    // other. The check says so, and names the modulus that keeps the overlap under 0.2 h.
    let thin = [
        "ice.thickness_m=0.005",
        "ice.classes=[{length_m = 1.0, width_m = 1.0, probability = 1.0}]",
        "ice.field.concentration=0.4",
    ];
    let run = |extra: &[&str]| {
        let sets: Vec<String> = thin.iter().chain(extra).map(|s| s.to_string()).collect();
        let loaded = scene::load_with("quick", &sets).unwrap();
        let opts = CheckOptions {
            speed_mps: None,
            duration_s: 1.0, // the first of the 8 floes is 0.4 m into the field
        };
        let r = check::check(&loaded, &opts).unwrap();
        println!("{}", r.table());
        r
    };
    let r = run(&[]);
    assert_eq!(r.verdict(), Verdict::Fail);
    let row = r.row("overlap").unwrap();
    assert_eq!(row.verdict, Verdict::Fail);
    assert!(r.figures.ship_work_j > 0.0);
    assert!(r.row("finite state").unwrap().verdict == Verdict::Pass);
    let needed: f64 = row
        .note
        .split("ice.youngs_modulus_pa >= ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no modulus in: {}", row.note));
    assert!(needed > 2e8);
    // Twice the named modulus brings the overlap under the limit (2^-0.4 = 0.76 of it by
    // the law).
    let stiffer = format!("ice.youngs_modulus_pa={:e}", 2.0 * needed);
    let r = run(&[&stiffer]);
    assert_eq!(
        r.row("overlap").unwrap().verdict,
        Verdict::Pass,
        "{}",
        r.table()
    );
}

#[test]
fn restitution_0_05_and_0_95() {
    for e in ["0.05", "0.95"] {
        let n = format!("contact.ice_ice.normal_restitution={e}");
        let s = format!("contact.ship_ice.normal_restitution={e}");
        assert_passes(&[&n, &s], None);
    }
}

#[test]
fn friction_0_and_1() {
    for mu in ["0.0", "1.0"] {
        let a = format!("contact.ice_ice.friction={mu}");
        let b = format!("contact.ship_ice.friction={mu}");
        assert_passes(&[&a, &b], None);
    }
}

#[test]
fn composite_floes() {
    assert_passes(&["ice.floe_model=composite"], None);
}

#[test]
fn the_densest_field_the_generator_reaches_on_this_tank() {
    // `quick`'s 6 m x 3.5 m field of the paper's classes, seed 2024: 0.82 with every count
    // met (0.83 and 0.84 miss two floes of 0.125 m; paper-c60's larger field reaches 0.90:
    // docs/stiff-cases.md).
    assert_passes(&["ice.field.concentration=0.82"], None);
}

#[test]
fn a_concentration_above_the_reachable_is_refused_with_what_was_reached() {
    let r = check(&["ice.field.concentration=0.9"], None);
    assert_eq!(r.verdict(), Verdict::Refused);
    let row = r.row("ice field").unwrap();
    assert_eq!(row.verdict, Verdict::Refused);
    // The number it names is one the generator meets.
    let met = row
        .note
        .split("ice.field.concentration = ")
        .nth(1)
        .and_then(|t| t.split(',').next())
        .unwrap_or_else(|| panic!("no concentration in: {}", row.note));
    assert_eq!(met, "0.82", "{}", row.note);
    let at = format!("ice.field.concentration={met}");
    let loaded = scene::load_with("quick", &[at]).unwrap();
    let spec = packice::ice_field::FieldSpec::from_scene(&loaded.scene);
    assert!(packice::ice_field::generate(&spec, loaded.scene.seed).is_ok());
    assert!(
        r.row("finite state").is_none(),
        "a refused scene is not run"
    );
}

#[test]
fn a_step_above_the_limit_is_refused_with_the_limit() {
    let r = check(&["time.dt_s=1e-3"], None);
    assert_eq!(r.verdict(), Verdict::Refused);
    let row = r.row("time step").unwrap();
    assert_eq!(row.verdict, Verdict::Refused);
    let limit = format!("{:.3e}", r.figures.dt_limit_s);
    assert!(row.note.contains(&limit), "{} lacks {limit}", row.note);
    assert!(r.figures.dt_limit_s < 1e-3);
    // The limit is honoured: just under it, the scene runs.
    let under = format!("time.dt_s={:e}", 0.99 * r.figures.dt_limit_s);
    assert_passes(&[&under], None);
}

#[test]
fn a_check_that_meets_no_ice_fails() {
    // At 1 cm/s for 0.3 s the bow, started 1 cm before the ice edge, stays 7 mm short of it.
    let loaded = scene::load_with("quick", &[]).unwrap();
    let r = check::check(
        &loaded,
        &CheckOptions {
            speed_mps: Some(0.01),
            duration_s: 0.3,
        },
    )
    .unwrap();
    assert_eq!(r.verdict(), Verdict::Fail, "{}", r.table());
    assert!(r.row("energy").unwrap().note.contains("no work"));
}

#[test]
fn the_command_exits_with_its_verdict_and_writes_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let json = |name: &str| dir.path().join(name);
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(json(name)).unwrap()).unwrap()
    };
    let verdicts = |report: &serde_json::Value| -> Vec<String> {
        report["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["verdict"].as_str().unwrap().to_string())
            .collect()
    };
    // Passes: exit 0, every row of the JSON a pass, the printed verdict.
    let out = common::packice()
        .args(["check", "quick", "--duration", "0.3", "--json"])
        .arg(json("pass.json"))
        .output()
        .unwrap();
    common::assert_succeeded(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("verdict: pass"));
    let pass = read("pass.json");
    assert!(verdicts(&pass).iter().all(|v| v == "pass"), "{pass}");
    assert_eq!(pass["scene"], "quick");
    // A step above the limit: refused, a non-zero exit, the report written all the same.
    let out = common::packice()
        .args(["check", "quick", "--set", "time.dt_s=1e-3", "--json"])
        .arg(json("refused.json"))
        .output()
        .unwrap();
    let err = common::stderr_of_failure(&out);
    assert!(err.contains("cannot run as it is"), "{err}");
    assert!(verdicts(&read("refused.json")).contains(&"refused".to_string()));
    // A ship that never reaches the ice: a failed check, a non-zero exit.
    let out = common::packice()
        .args(["check", "quick", "--speed", "0.01", "--duration", "0.3"])
        .output()
        .unwrap();
    let err = common::stderr_of_failure(&out);
    assert!(err.contains("failed its check"), "{err}");
}
