//! Composite floes (rigid clumps of spheres, the plate's mass and inertia) on analytic cases:
//! - a floe on a plane inclined at theta (the plane a closed triangle mesh, as the hull is)
//!   stays put when tan(theta) < mu and slides with a = g (sin theta - mu cos theta) when
//!   tan(theta) > mu, for mu = 0.1 and 0.4;
//! - a resting pile of floes stays at rest;
//! - a run is bit-identical on 1 and 2 threads;
//! - a box ploughing a field of floes at rest: sleeping changes the force on it and the floes'
//!   final positions little for much less work, and the floes it wakes given their own
//!   neighbour rows step bit for bit as with the whole list rebuilt at each wake.

mod common;
use common::*;

use packice::dem::floes::{FloeSim, FloeSimBuilder};
use packice::dem::hull_contact::MeshCollider;
use packice::dem::spheres::SphereInteractions;
use packice::dem::walls::Wall;
use packice::hull::{HullMesh, Offsets};
use packice::math::{Point3, Pose, Real, Rotation, Vector3};

const G: Real = 9.81;

/// A closed slab, 3 m x 1 m x 0.1 m, whose top face is z = 0 in its own frame.
fn slab() -> HullMesh {
    let station = |x: Real| {
        [-0.1, -0.05, 0.0]
            .iter()
            .map(|&z| Point3::new(x, 0.5, z))
            .collect()
    };
    Offsets {
        points: vec![station(-1.5), station(1.5)],
    }
    .to_mesh()
}

/// Distance slid down a plane at `theta` (rad) with friction `mu` in `t` seconds, after
/// 0.05 s of settling on it.
fn slide(theta: Real, mu: Real, t: Real) -> Real {
    let tilt = Rotation::from_axis_angle(&Vector3::y_axis(), theta);
    let pose = Pose::from_parts(Vector3::zeros().into(), tilt);
    let collider = MeshCollider::new(&slab(), pose, pair(ICE, RIGID, mu)).unwrap();
    let (a, b, h) = (0.1, 0.1, 0.02);
    let mut builder = FloeSimBuilder::new();
    let centre = tilt * Vector3::new(0.0, 0.0, 0.5 * h);
    builder.floe(
        centre,
        tilt,
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(a, b, h),
        917.0,
    );
    let inter = SphereInteractions {
        sphere_sphere: pair(ICE, ICE, 0.1),
        sphere_wall: pair(ICE, ICE, 0.1),
        walls: vec![],
        gravity: Vector3::zeros(),
    };
    let dt = 2e-5;
    let mut sim = builder.build(inter, Vector3::new(0.0, 0.0, -G), Some(collider), 0.002, dt);
    sim.run((0.05 / dt) as usize).unwrap();
    let x0 = sim.bodies.x[0];
    sim.run((t / dt) as usize).unwrap();
    let down = tilt * Vector3::x();
    (sim.bodies.x[0] - x0).dot(&down)
}

#[test]
fn floe_on_a_slope_slides_iff_tan_theta_exceeds_mu() {
    let t = 0.5;
    for mu in [0.1_f64, 0.4] {
        let critical = mu.atan();
        let below = critical - 3f64.to_radians();
        let held = slide(below, mu, t);
        assert!(
            held.abs() < 1e-4,
            "mu = {mu}, {:.1} deg: moved {held} m",
            below.to_degrees()
        );
        let above = critical + 5f64.to_radians();
        let slid = slide(above, mu, t);
        let a = G * (above.sin() - mu * above.cos());
        // Sliding from (nearly) rest after the settling: s = v0 t + a t^2 / 2 with v0 ~ a * 0.05.
        let expected = 0.5 * a * (t + 0.05).powi(2) - 0.5 * a * 0.05_f64.powi(2);
        assert!(
            ((slid - expected) / expected).abs() < 0.05,
            "mu = {mu}, {:.1} deg: slid {slid} m, expected {expected} m",
            above.to_degrees()
        );
    }
}

fn floor_box() -> Vec<Wall> {
    Wall::open_box(Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, 1.0, 1.0))
}

fn ice_interactions() -> SphereInteractions {
    SphereInteractions {
        sphere_sphere: pair(ICE, ICE, 0.1),
        sphere_wall: pair(ICE, RIGID, 0.4),
        walls: floor_box(),
        gravity: Vector3::zeros(),
    }
}

#[test]
fn resting_pile_stays_at_rest() {
    let h = 0.02;
    let size = Vector3::new(0.1, 0.1, h);
    let mut b = FloeSimBuilder::new();
    for i in 0..3 {
        for j in 0..3 {
            let x = Vector3::new(0.1 * i as Real, 0.1 * j as Real, 0.5 * h);
            b.floe(
                x,
                Rotation::identity(),
                Vector3::zeros(),
                Vector3::zeros(),
                size,
                917.0,
            );
        }
    }
    for i in 0..2 {
        for j in 0..2 {
            let x = Vector3::new(0.05 + 0.1 * i as Real, 0.05 + 0.1 * j as Real, 1.5 * h);
            b.floe(
                x,
                Rotation::identity(),
                Vector3::zeros(),
                Vector3::zeros(),
                size,
                917.0,
            );
        }
    }
    let dt = 2e-5;
    let mut sim: FloeSim = b.build(
        ice_interactions(),
        Vector3::new(0.0, 0.0, -G),
        None,
        0.002,
        dt,
    );
    sim.run((0.3 / dt) as usize).unwrap();
    let x0 = sim.bodies.x.clone();
    sim.run((0.5 / dt) as usize).unwrap();
    for (k, (a, b)) in x0.iter().zip(&sim.bodies.x).enumerate() {
        assert!((a - b).norm() < 1e-5, "floe {k} moved {} m", (a - b).norm());
        assert!(
            sim.bodies.v[k].norm() < 1e-4,
            "floe {k} moves at {}",
            sim.bodies.v[k].norm()
        );
    }
}

#[test]
fn floes_run_bit_identically_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut b = FloeSimBuilder::new();
            for k in 0..60 {
                let (i, j) = (k % 10, k / 10);
                let x = Vector3::new(
                    -0.6 + 0.13 * i as Real,
                    -0.4 + 0.13 * j as Real,
                    0.05 + 0.01 * (k % 3) as Real,
                );
                let v = Vector3::new(
                    ((k * 7) % 5) as Real * 0.1 - 0.2,
                    ((k * 3) % 5) as Real * 0.1 - 0.2,
                    0.0,
                );
                let q = Rotation::from_axis_angle(&Vector3::z_axis(), 0.3 * k as Real);
                b.floe(
                    x,
                    q,
                    v,
                    Vector3::zeros(),
                    Vector3::new(0.1, 0.075, 0.02),
                    917.0,
                );
            }
            let mut sim = b.build(
                ice_interactions(),
                Vector3::new(0.0, 0.0, -G),
                None,
                0.002,
                2e-5,
            );
            sim.run(3000).unwrap();
            sim.bodies
                .x
                .iter()
                .chain(sim.bodies.v.iter())
                .chain(sim.bodies.l.iter())
                .flat_map(|v| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
                .collect::<Vec<u64>>()
        })
    };
    assert_eq!(run(1), run(2));
}

/// What a plough run gives.
struct Ploughed {
    /// Final floe positions, m.
    x: Vec<Vector3>,
    /// Mean force on the box, N.
    mean_force: Vector3,
    /// Floe-steps integrated.
    work: u64,
    /// The bits of the force on the box at every step, and of the floes' final state.
    bits: Vec<u64>,
    /// Neighbour-list builds, and woken floes given their rows without one.
    builds: usize,
    rows_added: usize,
    /// Sphere-steps the force stage computed.
    sphere_steps: usize,
    /// Sphere rows the partial neighbour builds made.
    rows_built: usize,
}

/// A 12 x 6 field of floes resting on the floor, and a 0.3 m wide box driven through its middle
/// at 0.3 m/s for 0.8 s, with `configure` applied before the floes settle.
fn plough(configure: impl FnOnce(&mut FloeSim)) -> Ploughed {
    plough_in(configure, true)
}

/// The box ploughing the floes on a floor under gravity (`floor`), or held in the plane of
/// their centres with no floor and no gravity, as floating floes are (most of their spheres
/// then touch nothing).
fn plough_in(configure: impl FnOnce(&mut FloeSim), floor: bool) -> Ploughed {
    let h = 0.02;
    let size = Vector3::new(0.1, 0.1, h);
    let mut b = FloeSimBuilder::new();
    for i in 0..12 {
        for j in 0..6 {
            let x = Vector3::new(-0.6 + 0.105 * i as Real, -0.3 + 0.105 * j as Real, 0.5 * h);
            b.floe(
                x,
                Rotation::identity(),
                Vector3::zeros(),
                Vector3::zeros(),
                size,
                917.0,
            );
        }
    }
    let plough_mesh = box_mesh(0.15, 0.15, &[0.0, 0.05, 0.1]);
    let start = Pose::from_parts(Vector3::new(-1.0, 0.0, 0.002).into(), Rotation::identity());
    let mut collider = MeshCollider::new(&plough_mesh, start, pair(ICE, RIGID, 0.4)).unwrap();
    let speed = 0.3;
    collider.velocity = Vector3::new(speed, 0.0, 0.0);
    let mut walls = Wall::open_box(Point3::new(-1.5, -1.0, 0.0), Point3::new(1.5, 1.0, 1.0));
    if !floor {
        walls.remove(0);
    }
    let gravity = if floor { -G } else { 0.0 };
    let inter = SphereInteractions {
        sphere_sphere: pair(ICE, ICE, 0.1),
        sphere_wall: pair(ICE, RIGID, 0.4),
        walls,
        gravity: Vector3::zeros(),
    };
    let dt = 2e-5;
    let mut sim = b.build(
        inter,
        Vector3::new(0.0, 0.0, gravity),
        Some(collider),
        0.002,
        dt,
    );
    configure(&mut sim);
    // The floes start exactly touching the floor: let them settle (and fall asleep).
    sim.run((0.3 / dt) as usize).unwrap();
    let mut mean_force = Vector3::zeros();
    let mut bits = Vec::new();
    let n = (0.8 / dt) as usize;
    for _ in 0..n {
        let hull = sim.hull.as_mut().unwrap();
        hull.pose.translation.vector.x += speed * dt;
        sim.step().unwrap();
        mean_force += sim.hull_forces.force / n as Real;
        bits.extend(sim.hull_forces.force.iter().map(|c| c.to_bits()));
    }
    let b = &sim.bodies;
    bits.extend(
        b.x.iter()
            .chain(&b.v)
            .chain(&b.l)
            .flat_map(|v| v.iter().map(|c| c.to_bits())),
    );
    Ploughed {
        x: b.x.clone(),
        mean_force,
        work: sim.activity.awake_body_steps,
        bits,
        builds: sim.neighbour_builds(),
        rows_added: sim.woken_rows_added(),
        sphere_steps: sim.sphere_steps(),
        rows_built: sim.sphere_rows_built(),
    }
}

fn sleeping(sim: &mut FloeSim) {
    sim.enable_sleeping(packice::dem::floes::SleepRule::default());
}

#[test]
fn sleeping_gives_the_same_result_for_less_work() {
    let awake = plough(|_| {});
    let asleep = plough(sleeping);
    let (x_awake, f_awake, work_awake) = (awake.x, awake.mean_force, awake.work);
    let (x_sleep, f_sleep, work_sleep) = (asleep.x, asleep.mean_force, asleep.work);
    println!(
        "mean force on the box {:.5} N awake, {:.5} N with sleeping; floe-steps {work_awake} vs {work_sleep}",
        f_awake.x, f_sleep.x
    );
    assert!(
        f_awake.x < -0.1,
        "the box pushes floes: mean force {f_awake:?}"
    );
    let max_dx = x_awake
        .iter()
        .zip(&x_sleep)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, Real::max);
    println!("largest difference of a floe's final position: {max_dx:.3e} m");
    assert!(max_dx < 2e-3, "floe positions differ by up to {max_dx} m");
    assert!(
        ((f_sleep.x - f_awake.x) / f_awake.x).abs() < 0.05,
        "mean force on the box: {} awake, {} with sleeping",
        f_awake.x,
        f_sleep.x
    );
    assert!(
        (work_sleep as Real) < 0.6 * work_awake as Real,
        "sleeping integrated {work_sleep} floe-steps, without {work_awake}"
    );
}

#[test]
fn woken_floes_given_their_rows_step_as_with_the_list_rebuilt() {
    // Sleeping and coasting (10-step coupling intervals), the woken floes given their rows
    // or the whole list rebuilt at each wake.
    let run = |rebuild: bool| {
        plough(|sim| {
            sleeping(sim);
            sim.external_every = 10;
            sim.activity.coast_margin_m = Some(0.002);
            sim.rebuild_list_on_wake(rebuild);
        })
    };
    let (rows, rebuilt) = (run(false), run(true));
    println!(
        "builds {} with rows for the woken floes ({} given), {} rebuilding at each wake; \
         mean force {:.5} N",
        rows.builds, rows.rows_added, rebuilt.builds, rows.mean_force.x
    );
    assert!(rows.mean_force.x < -0.1, "the box pushes floes");
    assert!(rows.rows_added > 20, "floes woke and got their rows");
    assert!(rows.bits == rebuilt.bits, "the steps differ");
    assert!(
        rows.builds + 10 < rebuilt.builds,
        "{} builds with the woken floes' rows, {} without",
        rows.builds,
        rebuilt.builds
    );
    assert_eq!(rebuilt.rows_added, 0);
}

#[test]
fn only_the_spheres_with_a_neighbour_a_wall_or_the_hull_near_are_computed_bit_for_bit() {
    // Sleeping and coasting on, as in a run: the force stage computes the spheres of the
    // touching floes that have a neighbour or a wall in the list or are near the hull, and
    // the builds make the rows of the spheres that may come within the skin of another floe;
    // or every sphere of those floes, both.
    let run = |every: bool| {
        plough_in(
            |sim| {
                sleeping(sim);
                sim.external_every = 10;
                sim.activity.coast_margin_m = Some(0.002);
                sim.compute_every_sphere(every);
            },
            false,
        )
    };
    let (some, every) = (run(false), run(true));
    println!(
        "sphere-steps computed {} of {}; mean force {:.5} N",
        some.sphere_steps, every.sphere_steps, some.mean_force.x
    );
    assert!(some.mean_force.x < -0.1, "the box pushes floes");
    assert!(some.bits == every.bits, "the steps differ");
    assert!(
        2 * some.sphere_steps < every.sphere_steps,
        "{} sphere-steps computed, {} with every sphere",
        some.sphere_steps,
        every.sphere_steps
    );
    println!(
        "sphere rows built {} of {}",
        some.rows_built, every.rows_built
    );
    assert!(
        2 * some.rows_built < every.rows_built,
        "{} sphere rows built, {} with every sphere",
        some.rows_built,
        every.rows_built
    );
}

#[test]
fn a_nan_floe_is_reported_with_its_index_and_the_last_good_state_kept() {
    let mut b = FloeSimBuilder::new();
    for k in 0..4 {
        let x = Vector3::new(0.2 * k as Real, 0.0, 0.01);
        b.floe(
            x,
            Rotation::identity(),
            Vector3::zeros(),
            Vector3::zeros(),
            Vector3::new(0.1, 0.1, 0.02),
            917.0,
        );
    }
    let mut sim = b.build(
        ice_interactions(),
        Vector3::new(0.0, 0.0, -G),
        None,
        0.002,
        2e-5,
    );
    sim.run(150).unwrap();
    sim.bodies.v[2].x = f64::NAN;
    let err = sim.step().unwrap_err();
    let text = err.to_string();
    assert!(
        text.starts_with("floe 2: floe position is not finite"),
        "{text}"
    );
    assert!(text.contains("step 151"), "{text}");
    let good = sim.last_good_state().unwrap();
    assert_eq!(good.step, 100);
    assert!(good.x.iter().all(|x| x.iter().all(|c| c.is_finite())));
}
