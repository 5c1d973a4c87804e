//! The sphere engine against LIGGGHTS and against itself:
//! - the peer benchmark's settle and dense scenes (N = 10 000, LIGGGHTS' Hertz with Tsuji
//!   damping, history, walls) end with LIGGGHTS 3.8.0's kinetic energies within 3 % and
//!   sphere-sphere contact counts within 10 % (`scripts/bench/PEERS.md`: same physics,
//!   chaotic collisions);
//! - a run on 1 thread and on 2 threads gives bit-identical positions and velocities;
//! - a run without the contacts' energy split (as the benchmark runs) moves the same to the
//!   bit;
//! - a step above the stable limit is refused with the limit; a NaN state is reported with the
//!   sphere, the quantity and the time; a blow-up from a far too large step is caught as a
//!   runaway.

use std::path::Path;
use std::process::Command;

use packice::bench::{self, lammps_data};
use packice::dem::sphere_sim::Blowup;
use packice::dem::timestep::{check_step, rayleigh_time};
use packice::math::Vector3;

fn scene(kind: &str, n: usize) -> lammps_data::DataFile {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{kind}-{n}.data"));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/bench/gen_scene.py");
    let status = Command::new("python3")
        .arg(script)
        .arg(kind)
        .arg(n.to_string())
        .arg(&path)
        .status()
        .unwrap();
    assert!(status.success());
    lammps_data::read(&path).unwrap()
}

fn assert_close(name: &str, got: f64, liggghts: f64, tol: f64) {
    assert!(
        ((got - liggghts) / liggghts).abs() <= tol,
        "{name}: packice {got}, LIGGGHTS {liggghts} (tolerance {tol})"
    );
}

#[test]
fn settle_10k_ends_as_in_liggghts() {
    let data = scene("settle", 10_000);
    let r = bench::run(&data, "settle", 2000).unwrap();
    assert_close("translational KE", r.translational_ke_j, 2.47584, 0.03);
    assert_close("rotational KE", r.rotational_ke_j, 0.00565805, 0.03);
    assert_close("mean z", r.mean_z_m, 0.2205031, 1e-4);
    assert_close("contacts", r.sphere_sphere_contacts as f64, 632.0, 0.10);
}

#[test]
fn dense_10k_ends_as_in_liggghts() {
    let data = scene("dense", 10_000);
    let r = bench::run(&data, "dense", 2000).unwrap();
    assert_close("translational KE", r.translational_ke_j, 0.256938, 0.03);
    assert_close("rotational KE", r.rotational_ke_j, 0.0440856, 0.03);
    assert_close("mean z", r.mean_z_m, 0.009998193, 1e-4);
    assert_close("contacts", r.sphere_sphere_contacts as f64, 201.0, 0.10);
}

#[test]
fn one_and_two_threads_give_identical_trajectories() {
    let data = scene("dense", 3000);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = bench::sphere_sim(&data);
            sim.run(500).unwrap();
            (
                sim.spheres.x.clone(),
                sim.spheres.v.clone(),
                sim.spheres.w.clone(),
            )
        })
    };
    let bits = |v: &[Vector3]| -> Vec<u64> {
        v.iter()
            .flat_map(|p| p.iter().map(|c| c.to_bits()))
            .collect()
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(bits(&a.0), bits(&b.0), "positions differ");
    assert_eq!(bits(&a.1), bits(&b.1), "velocities differ");
    assert_eq!(bits(&a.2), bits(&b.2), "angular velocities differ");
}

#[test]
fn the_energy_split_off_leaves_the_motion_the_same_to_the_bit() {
    let data = scene("dense", 3000);
    let run = |audit: bool| {
        let mut sim = bench::sphere_sim(&data);
        sim.energy_audit = audit;
        sim.run(300).unwrap();
        let bits = |v: &[Vector3]| -> Vec<u64> {
            v.iter()
                .flat_map(|p| p.iter().map(|c| c.to_bits()))
                .collect()
        };
        let s = &sim.spheres;
        ([bits(&s.x), bits(&s.v), bits(&s.w), bits(&s.f)], sim.stats)
    };
    let ((with, on), (without, off)) = (run(true), run(false));
    assert_eq!(with, without, "the motion changed with the energy split");
    assert_eq!(on.wall_contacts, off.wall_contacts);
    // On, the dense layer's sliding and damping take power; off, nothing is counted.
    assert!(
        on.energy.damping_w > 0.0 && on.energy.friction_w > 0.0,
        "{on:?}"
    );
    assert!(on.energy.stored_j > 0.0, "{on:?}");
    assert_eq!(off.energy, Default::default());
}

#[test]
fn a_step_above_the_stable_limit_is_refused_with_the_limit() {
    let tr = rayleigh_time(0.01, 917.0, 2e8, 0.3);
    let err = check_step(2.0 * tr, tr, 1.0).unwrap_err();
    assert!((err.limit_s - tr).abs() < 1e-18);
    assert!(
        err.to_string().contains("exceeds the stable limit"),
        "{err}"
    );
    assert!(check_step(0.5 * tr, tr, 1.0).is_ok());
    // The contact duration limits too: ten steps per contact.
    let err = check_step(1e-4, 1.0, 5e-4).unwrap_err();
    assert!((err.limit_s - 5e-5).abs() < 1e-18);
}

#[test]
fn nan_is_reported_with_the_sphere_the_quantity_and_the_time() {
    let data = scene("dense", 500);
    let mut sim = bench::sphere_sim(&data);
    sim.run(150).unwrap();
    sim.spheres.v[123].y = f64::NAN;
    let err = sim.step().unwrap_err();
    match &err {
        Blowup::NotFinite {
            index,
            quantity,
            step,
            ..
        } => {
            assert_eq!(*index, 123);
            assert_eq!(*quantity, "position");
            assert_eq!(*step, 151);
        }
        other => panic!("expected NotFinite, got {other}"),
    }
    assert!(err.to_string().contains("sphere 123"), "{err}");
    // The last good state is the snapshot of step 100.
    assert_eq!(sim.last_good_state().unwrap().step, 100);
}

#[test]
fn a_far_too_large_step_is_caught_as_a_runaway() {
    let data = scene("dense", 500);
    let mut sim = bench::sphere_sim(&data);
    sim.dt = 5e-3; // 40 x the Rayleigh time
    let err = sim.run(2000).unwrap_err();
    assert!(
        matches!(err, Blowup::Runaway { .. } | Blowup::NotFinite { .. }),
        "{err}"
    );
}

#[test]
fn data_file_errors_name_the_line() {
    let err = lammps_data::parse("title\n\n2 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n1 1 0.02 917 0.5 0.5\n")
        .unwrap_err();
    assert_eq!(err.0, 10);
    assert!(
        err.1.contains("id type diameter density x y z"),
        "{}",
        err.1
    );
    let err = lammps_data::parse("title\n\n2 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms\n\n1 1 0.02 917 0.5 0.5 0.5\n")
        .unwrap_err();
    assert!(err.1.contains("says 2 atoms"), "{}", err.1);
}
