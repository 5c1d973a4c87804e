//! The flow recordings shipped with packice (assets/flows/coarse and refined-held, embedded in
//! the binary; the other folders of assets/flows are replayed with a path):
//! - they parse, one per speed of the paper's ship, and fit the hull and the floes' depth of
//!   every built-in scene that sails that ship, so a replay is never refused for them;
//! - they hold the flow a ship makes: ahead of the stem the water is pushed forwards and the
//!   surface stands up in the bow wave, far out to the side the water is at rest, and the
//!   bow wave is higher at the higher speed;
//! - `packice check quick-cfd` (`quick` replaying them) sails into the ice on them and passes,
//!   with no OpenFOAM and no path given, and so does `quick` with the refined held set named;
//! - the embedded sets are the files of their folders, byte for byte.

mod common;
use common::*;

use packice::fluid::sampled::{RecordedHull, Recording};
use packice::ice_field::FieldSpec;
use packice::run::recordings::load_recordings;
use packice::scene::{RecordingsSource, ShippedRecordings};

fn shipped_recordings() -> packice::Result<Vec<Recording>> {
    ShippedRecordings::Coarse.recordings()
}

#[test]
fn the_shipped_recordings_fit_the_paper_ship_and_hold_its_flow() {
    let recordings = shipped_recordings().unwrap();
    let speeds: Vec<f64> = recordings.iter().map(|r| r.speed_mps).collect();
    assert_eq!(speeds, [0.537, 0.690, 0.997, 1.304]);
    for name in ["quick", "quick-cfd", "paper-c60"] {
        let loaded = packice::scene::load(name).unwrap();
        let hull = packice::run::world::ship_hull(&loaded).unwrap().unwrap();
        let depth = FieldSpec::from_scene(&loaded.scene).water_sampling_depth_m();
        for r in &recordings {
            assert_eq!(r.hull.mismatch(&RecordedHull::of(&hull)), None, "{name}");
            assert!((r.below_surface_m - depth).abs() < 1e-12, "{name}");
            assert!(r.mirrored, "a half-tank recording");
        }
    }
    let bow_wave: Vec<f64> = recordings.iter().map(holds_a_ships_flow).collect();
    assert!(
        bow_wave[3] > bow_wave[0],
        "the bow wave grows with speed: {bow_wave:?} m"
    );
}

/// Checks that `r` holds the flow a ship makes; returns the bow wave's height 5 cm ahead of
/// the stem, m.
fn holds_a_ships_flow(r: &Recording) -> f64 {
    let field = r.field();
    let u = r.speed_mps;
    // The grid has a row on the centreline; 5 cm ahead of the stem (x = 4.82 m from the AP),
    // on it.
    let ahead = field.at(4.87, 0.0).expect("sampled ahead of the stem");
    assert!(
        ahead.velocity.x > 0.05 * u,
        "{u} m/s: the water ahead of the stem is pushed forwards: {ahead:?}"
    );
    assert!(ahead.surface_z > 0.0, "{u} m/s: the bow wave: {ahead:?}");
    // The grid's outer row, about 1.5 m off the hull's side: water nearly at rest.
    let (y_out, x_mid) = (r.grid.y0 + (r.grid.ny - 1) as f64 * r.grid.step - 1e-9, 2.4);
    let side = field.at(x_mid, y_out).expect("sampled at the side");
    assert!(
        side.velocity.xy().norm() < 0.1 * u,
        "{u} m/s: the water 1.5 m off the side: {side:?}"
    );
    // Mirrored: the same water on either side, v reversed.
    let (port, starboard) = (field.at(3.0, 0.5).unwrap(), field.at(3.0, -0.5).unwrap());
    assert_eq!(port.velocity.x, starboard.velocity.x);
    assert_eq!(port.velocity.y, -starboard.velocity.y);
    ahead.surface_z
}

/// The recordings in `assets/flows/<folder>` (not embedded: replayed with `[flow] path` or
/// `study --knob flow --values recorded:...`) fit the paper's ship, sampled every `step_m`;
/// returns them.
fn fits_the_paper_ship(folder: &str, step_m: f64) -> Vec<Recording> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/flows")
        .join(folder);
    let recordings = load_recordings(RecordingsSource::Path(&dir)).unwrap();
    assert!(!recordings.is_empty());
    let loaded = packice::scene::load("quick").unwrap();
    let hull = packice::run::world::ship_hull(&loaded).unwrap().unwrap();
    let depth = FieldSpec::from_scene(&loaded.scene).water_sampling_depth_m();
    for r in &recordings {
        assert!(
            [0.537, 0.690, 0.997, 1.304].contains(&r.speed_mps),
            "{}",
            r.speed_mps
        );
        assert_eq!(r.hull.mismatch(&RecordedHull::of(&hull)), None);
        assert!((r.below_surface_m - depth).abs() < 1e-12);
        assert!(r.mirrored);
        assert_eq!(r.grid.step, step_m);
        holds_a_ships_flow(r);
    }
    recordings
}

#[test]
fn each_embedded_set_is_its_folders_files_byte_for_byte() {
    for set in ShippedRecordings::ALL {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(set.folder());
        let mut on_disk: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read(&p).unwrap())
            })
            .collect();
        on_disk.sort();
        let embedded: Vec<(String, Vec<u8>)> = set
            .files_and_bytes()
            .map(|(f, b)| (f.to_owned(), b.to_vec()))
            .collect();
        let names = |v: &[(String, Vec<u8>)]| v.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
        assert_eq!(names(&embedded), names(&on_disk), "{}", set.folder());
        assert!(embedded == on_disk, "{}: the bytes differ", set.folder());
        // And they parse as the folder's recordings do.
        assert_eq!(
            set.recordings().unwrap(),
            load_recordings(RecordingsSource::Path(&dir)).unwrap()
        );
    }
}

#[test]
fn quick_replays_the_shipped_refined_held_set_by_name_and_refuses_a_speed_it_lacks() {
    let check_at = |speed: &str| {
        packice()
            .args(["check", "quick", "--set", "flow.model=\"recorded\""])
            .args(["--set", "flow.shipped=\"refined-held\"", "--speed", speed])
            .args(["--duration", "0.3"])
            .output()
            .unwrap()
    };
    let out = check_at("1.304");
    assert_succeeded(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("verdict: pass"), "{stdout}");
    // A speed the set does not hold (none of the paper's, so that it stays lacking as the
    // set grows) is refused, naming the set and the speeds it has.
    let out = check_at("0.800");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("assets/flows/refined-held") && stderr.contains("0.69"),
        "{stderr}"
    );
}

#[test]
fn the_refined_levels_recordings_fit_the_paper_ship_and_hold_its_flow() {
    // foam_case's refined level, sampled every 5 cm, gzipped.
    fits_the_paper_ship("refined", 0.05);
}

#[test]
fn the_held_recordings_are_averaged_a_hull_length_of_flow_after_the_ramp() {
    // Each level with the ship held at its settled sinkage and trim (docs/coupled.md, "The
    // start's heave transient"), coarse also with the side's sloshing damped and with the
    // free surface's turbulence stabilised: each window
    // starts at least Lpp / U after the 0.5 s surge ramp, once the water has passed along the
    // whole hull.
    for (folder, step_m) in [
        ("coarse-held", 0.1),
        ("coarse-held-side-damped", 0.1),
        ("coarse-held-stabilised", 0.1),
        ("refined-held", 0.05),
    ] {
        for r in fits_the_paper_ship(folder, step_m) {
            assert_eq!(r.scene, "quick-open-water-held", "{folder}");
            let after_ramp = r.window_s.0 - 0.5;
            assert!(
                after_ramp >= 4.82 / r.speed_mps,
                "{folder}, {} m/s: window from {} s",
                r.speed_mps,
                r.window_s.0
            );
            assert!(r.steps >= 90, "{folder}: {} steps", r.steps);
        }
    }
}

#[test]
fn quick_replays_the_shipped_flow_with_no_path_and_no_openfoam() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("check.json");
    let out = packice()
        .args([
            "check",
            "quick-cfd",
            "--speed",
            "1.304",
            "--duration",
            "0.3",
            "--json",
        ])
        .arg(&json)
        .output()
        .unwrap();
    assert_succeeded(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("verdict: pass"));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["scene"], "quick-cfd");
    let rows = report["rows"].as_array().unwrap();
    assert!(rows.iter().all(|r| r["verdict"] == "pass"), "{report:#}");
    // The same through `--set` on the scene that ships with the double-body flow: a path-less
    // recorded flow is the shipped one.
    let out = packice()
        .args([
            "check",
            "quick",
            "--set",
            "flow.model=\"recorded\"",
            "--speed",
            "0.997",
        ])
        .args(["--duration", "0.3"])
        .output()
        .unwrap();
    assert_succeeded(&out);
}

#[test]
fn a_gzipped_recording_reads_as_its_json() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let plain = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/flows/coarse/flow_U1.304.json");
    let text = std::fs::read(&plain).unwrap();
    let gz = dir.path().join("flow_U1.304.json.gz");
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    e.write_all(&text).unwrap();
    std::fs::write(&gz, e.finish().unwrap()).unwrap();
    let a = packice::fluid::sampled::Recording::read(&plain).unwrap();
    let b = packice::fluid::sampled::Recording::read(&gz).unwrap();
    assert_eq!(a, b);
    // A folder of .json.gz files is a folder of recordings.
    let all = load_recordings(RecordingsSource::Path(dir.path())).unwrap();
    assert_eq!(all, vec![a]);
    // A corrupt one is refused with its path.
    std::fs::write(&gz, b"not gzip").unwrap();
    let e = packice::fluid::sampled::Recording::read(&gz).unwrap_err();
    assert!(e.to_string().contains("flow_U1.304.json.gz"), "{e}");
}

#[test]
fn the_gap_ahead_of_the_coarse_stem_is_filled_with_water_and_the_hull_is_not() {
    // The coarse CFD's bow wave is mixed water at the floes' depth 0.25-0.55 m ahead of the
    // stem (x = 4.82 m from the AP), |y| <= 0.4 m: the recording holds no sample there.
    let r = shipped_recordings()
        .unwrap()
        .into_iter()
        .find(|r| r.speed_mps == 1.304)
        .unwrap();
    let loaded = packice::scene::load("quick").unwrap();
    let hull = packice::run::world::ship_hull(&loaded).unwrap().unwrap();
    let section = packice::hull::waterplane::WaterplaneSection::new(&hull.mesh, hull.draft_m);
    let raw = r.field();
    let mut field = raw.clone();
    let filled = field.fill_water_gaps(|x, y| section.contains(x, y));
    let hole: Vec<usize> = (0..raw.grid.len())
        .filter(|&k| {
            let (x, y) = raw.grid.node(k);
            (5.05..5.4).contains(&x) && y.abs() <= 0.4 + 1e-9 && raw.velocity[k].is_none()
        })
        .collect();
    assert!(hole.len() >= 15, "{} nodes of the hole", hole.len());
    println!(
        "{filled} nodes filled, {} of them ahead of the stem",
        hole.len()
    );
    let sampled_eta: Vec<f64> = (0..raw.grid.len())
        .filter(|&k| {
            let (x, y) = raw.grid.node(k);
            (4.5..5.8).contains(&x) && y.abs() < 1.0
        })
        .filter_map(|k| raw.surface_z[k])
        .collect();
    let (lo, hi) = sampled_eta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &z| {
            (a.0.min(z), a.1.max(z))
        });
    for &k in &hole {
        let (v, z) = (field.velocity[k].unwrap(), field.surface_z[k].unwrap());
        // Pushed forwards in the bow wave, between the heights around it.
        assert!(
            v.x > 0.0 && (lo..=hi).contains(&z),
            "node {k}: {v:?}, {z} m"
        );
    }
    for k in 0..raw.grid.len() {
        let (x, y) = raw.grid.node(k);
        if section.contains(x, y) && raw.velocity[k].is_none() {
            assert!(field.velocity[k].is_none(), "({x}, {y}) is inside the hull");
        }
    }
    // Every node filled lies within 0.6 m of the hull (no water made far from it).
    for k in 0..raw.grid.len() {
        if raw.velocity[k].is_none() && field.velocity[k].is_some() {
            let (x, y) = raw.grid.node(k);
            assert!((-0.6..5.5).contains(&x) && y.abs() < 1.0, "({x}, {y})");
        }
    }
}

/// `packice run quick` at 1.304 m/s for `seconds` with `sets`, quiet, one thread; its time
/// series' text.
fn quick_time_series(sets: &[&str], seconds: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let mut cmd = packice();
    cmd.args(["run", "quick", "--speeds", "1.304", "--duration", seconds]);
    cmd.args(["--threads", "1", "--quiet", "--out"])
        .arg(dir.path());
    for set in sets {
        cmd.args(["--set", set]);
    }
    let out = cmd.output().unwrap();
    assert_succeeded(&out);
    let text = std::fs::read_to_string(dir.path().join("timeseries_U1.304.csv")).unwrap();
    // All but the last column, the wall time.
    text.lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(physics, _wall)| physics))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first line where time series `a` and `b` differ, if any.
fn first_difference(a: &str, b: &str) -> Option<(usize, String, String)> {
    let (la, lb): (Vec<_>, Vec<_>) = (a.lines().collect(), b.lines().collect());
    (0..la.len().max(lb.len()))
        .find(|&i| la.get(i) != lb.get(i))
        .map(|i| {
            let line = |l: &[&str]| l.get(i).copied().unwrap_or("(none)").to_owned();
            (i, line(&la), line(&lb))
        })
}

#[test]
fn a_recorded_flow_with_both_parts_from_the_double_body_sails_as_the_double_body() {
    // 1.2 s: the bow meets the ice after 0.77 s, so floes are pushed by the water and the hull.
    let potential = quick_time_series(&[], "1.2");
    let parts = [
        "flow.model=\"recorded\"",
        "flow.path=\"assets/flows/refined-held\"",
        "flow.velocity=\"potential\"",
        "flow.surface=\"potential\"",
    ];
    let both = quick_time_series(&parts, "1.2");
    assert_eq!(first_difference(&both, &potential), None);
    // The hull met floes (its contacts, column 10, not all 0).
    assert!(
        potential
            .lines()
            .skip(1)
            .any(|l| l.split(',').nth(10) != Some("0"))
    );
    // The double body's velocity under the recorded surface is another water.
    let velocity_only = quick_time_series(&parts[..3], "1.2");
    assert!(first_difference(&velocity_only, &potential).is_some());
}
