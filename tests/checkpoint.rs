//! Checkpoint and resume: a speed stopped half-way, written to disk, read back into a freshly
//! built run and continued ends bit for bit where the uninterrupted run ends (time series,
//! resistance samples, floe poses), for both floe models; a checkpoint of another speed or
//! a damaged file is refused with a message.

mod common;

use std::sync::atomic::AtomicBool;

use packice::ice_field::{self, FieldSpec};
use packice::run::checkpoint::SpeedCheckpoint;
use packice::run::prepared::Prepared;
use packice::run::speed::{Advance, SpeedRunner};
use packice::run::world;
use packice::scene;

/// The short ship into a 0.6 m strip of 0.1 m floes at 50 %.
fn scene(model: &str) -> String {
    common::short_ship_scene("small-resume", 3, 1.2, 0.6, 0.5, model, "potential")
}

fn resumed_equals_uninterrupted(model: &str) {
    resumed_equals_uninterrupted_with(&scene(model), model, 0.25, 0.5);
}

/// A run of `text` for `duration_s`, and the same run stopped a little after the fraction
/// `split` of its steps, checkpointed and resumed: they end in the same state, bit for bit.
/// Returns the uninterrupted run and the stopped one as it was saved.
fn resumed_equals_uninterrupted_with(
    text: &str,
    model: &str,
    duration_s: f64,
    split: f64,
) -> (SpeedRunner, SpeedRunner) {
    let loaded = scene::parse(text, scene::SceneOrigin::Builtin("small-resume")).unwrap();
    let s = &loaded.scene;
    let hull = world::ship_hull(&loaded).unwrap().unwrap();
    let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed).unwrap();
    let prepared = Prepared::new(s, &hull, &field).unwrap();
    let duration = Some(duration_s);
    let never = AtomicBool::new(false);

    let mut whole = SpeedRunner::new(s, &hull, &field, &prepared, 0.8, duration).unwrap();
    assert_eq!(
        whole.advance(usize::MAX, &never).unwrap(),
        Advance::Finished
    );

    let mut first = SpeedRunner::new(s, &hull, &field, &prepared, 0.8, duration).unwrap();
    let half = (first.total_steps() as f64 * split) as usize + 7;
    assert_eq!(first.advance(half, &never).unwrap(), Advance::Paused);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("U0.800.ckpt");
    first.checkpoint().write(&path).unwrap();

    let mut second = SpeedRunner::new(s, &hull, &field, &prepared, 0.8, duration).unwrap();
    second
        .restore(SpeedCheckpoint::read(&path).unwrap())
        .unwrap();
    assert_eq!(second.progress.step, half);
    assert_eq!(
        second.advance(usize::MAX, &never).unwrap(),
        Advance::Finished
    );

    let (a, b) = (&whole.progress, &second.progress);
    assert!(whole.sim.hull_forces.contacts > 0 || a.samples.iter().any(|x| x.hull_contacts > 0));
    assert_eq!(a.step, b.step);
    assert_eq!(a.resistance, b.resistance);
    assert_eq!(a.samples.len(), b.samples.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        let (mut x, mut y) = (*x, *y);
        (x.wall_s, y.wall_s) = (0.0, 0.0);
        assert_eq!(x, y);
    }
    assert_eq!(whole.sim.bodies.x, second.sim.bodies.x);
    assert_eq!(whole.sim.bodies.q, second.sim.bodies.q);
    assert_eq!(whole.sim.bodies.l, second.sim.bodies.l);
    let flags = |r: &SpeedRunner| -> Vec<(bool, bool)> {
        (0..r.sim.bodies.len())
            .map(|k| (r.sim.is_awake(k), r.sim.is_frozen(k)))
            .collect()
    };
    assert_eq!(flags(&whole), flags(&second), "awake and frozen floes");
    assert_eq!(a.ship, b.ship);
    // The energy audit goes on through the restart.
    assert_eq!(a.energy_start, b.energy_start);
    assert_eq!(whole.sim.energy, second.sim.energy);
    println!(
        "{model}: {} steps, {} hull contacts at the end, {} awake",
        a.step,
        whole.sim.hull_forces.contacts,
        whole.sim.awake_count()
    );
    (whole, first)
}

#[test]
fn a_resumed_run_with_the_region_of_influence_ends_where_the_uninterrupted_one_does() {
    // Sailed until the stern has passed the field, so that floes are frozen behind it (the
    // frozen set is not saved: it is made afresh before it is read).
    let text = scene("rounded_plate") + "\n[time]\nregion_of_influence = true\n";
    let (_, saved) = resumed_equals_uninterrupted_with(&text, "rounded_plate", 4.0, 0.85);
    assert!(
        saved.sim.frozen_count() > 0,
        "{} floes frozen when the checkpoint was written",
        saved.sim.frozen_count()
    );
}

#[test]
fn a_resumed_plate_run_ends_where_the_uninterrupted_one_does() {
    resumed_equals_uninterrupted("rounded_plate");
}

#[test]
fn a_resumed_composite_run_ends_where_the_uninterrupted_one_does() {
    resumed_equals_uninterrupted("composite");
}

#[test]
fn a_wrong_or_damaged_checkpoint_is_refused() {
    let text = scene("rounded_plate");
    let loaded = scene::parse(&text, scene::SceneOrigin::Builtin("small-resume")).unwrap();
    let s = &loaded.scene;
    let hull = world::ship_hull(&loaded).unwrap().unwrap();
    let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed).unwrap();
    let prepared = Prepared::new(s, &hull, &field).unwrap();
    let runner = SpeedRunner::new(s, &hull, &field, &prepared, 0.8, Some(0.01)).unwrap();
    let checkpoint = runner.checkpoint();
    let mut other = SpeedRunner::new(s, &hull, &field, &prepared, 0.5, Some(0.01)).unwrap();
    let err = other.restore(checkpoint).unwrap_err().to_string();
    assert!(err.contains("0.8 m/s"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.ckpt");
    std::fs::write(&path, b"not a checkpoint").unwrap();
    let err = SpeedCheckpoint::read(&path).unwrap_err().to_string();
    assert!(err.contains("is not a packice checkpoint"), "{err}");
}

/// Everything of a summary but the wall times.
fn without_wall_times(mut v: serde_json::Value) -> serde_json::Value {
    for speed in v["speeds"].as_array_mut().unwrap() {
        let o = speed.as_object_mut().unwrap();
        o.remove("wall_s");
        o.remove("stage_seconds");
    }
    v
}

fn csv_without_wall(path: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_owned())
        .collect()
}

#[test]
fn packice_run_interrupted_and_resumed_gives_the_uninterrupted_summary() {
    let dir = tempfile::tempdir().unwrap();
    let scene_path = dir.path().join("small.toml");
    std::fs::write(&scene_path, scene("rounded_plate")).unwrap();
    let args = |out: &str| {
        vec![
            "run".to_owned(),
            scene_path.to_str().unwrap().to_owned(),
            "--duration".into(),
            "0.4".into(),
            "--threads".into(),
            "1".into(),
            "--checkpoint-every".into(),
            "0.02".into(),
            "--out".into(),
            dir.path().join(out).to_str().unwrap().to_owned(),
        ]
    };
    let whole = common::packice().args(args("whole")).output().unwrap();
    common::assert_succeeded(&whole);

    // Interrupt as soon as a checkpoint exists (or let it finish, if it is faster).
    let mut child = common::packice()
        .args(args("parts"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = dir.path().join("parts/checkpoints/U0.800.ckpt");
    let start = std::time::Instant::now();
    while !checkpoint.exists() && start.elapsed().as_secs() < 120 {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let status = child.wait().unwrap();
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("parts/summary.json")).unwrap(),
    )
    .unwrap();
    if !status.success() {
        // Stopped: the partial summary says so, and a checkpoint is left.
        assert_eq!(summary["speeds"][0]["finished"], false);
        assert!(checkpoint.exists());
    }
    let resumed = common::packice()
        .args(["run", "--threads", "1", "--resume"])
        .arg(dir.path().join("parts"))
        .output()
        .unwrap();
    common::assert_succeeded(&resumed);
    let read = |d: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(d).join("summary.json")).unwrap(),
        )
        .unwrap()
    };
    assert_eq!(
        without_wall_times(read("whole")),
        without_wall_times(read("parts"))
    );
    assert_eq!(
        csv_without_wall(&dir.path().join("whole/timeseries_U0.800.csv")),
        csv_without_wall(&dir.path().join("parts/timeseries_U0.800.csv"))
    );
    assert!(!checkpoint.exists(), "a finished speed keeps no checkpoint");
    println!("interrupted: {}", !status.success());
}
