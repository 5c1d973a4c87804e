//! The rounded-plate floe model (one core rectangle swept by a sphere of radius h/2):
//! - a plate on an inclined plane (a wall) slides iff tan(theta) > mu, with
//!   a = g (sin theta - mu cos theta);
//! - a resting pile of plates stays at rest;
//! - a glancing floe-floe impact (0.5 m/s, offset, the struck floe turned 0.2 rad): the
//!   rounded plate and a composite floe with a smooth rim (spheres 0.5 h apart) give the same
//!   outgoing velocities and spins within 10 % of the impact speed (velocities, and spins as
//!   rim speeds at 0.05 m). With touching spheres (spacing h, the default) the composite rim is
//!   scalloped: a corner landing between two rim spheres is pushed up to ~35 deg off the face
//!   normal, and the composite floe is deflected 0.12 m/s sideways against the plate's
//!   0.026 m/s, with spins of -0.85/-2.38 against -3.54/-3.81 rad/s (measured; 19 % and 27 % of
//!   the impact speed). That difference of the models is stated here, not hidden; both keep
//!   the same share of the kinetic energy (0.683 and 0.686, asserted within 0.05);
//! - runs are bit-identical on 1 and 2 threads;
//! - with no walls and no gravity, a field of colliding plates keeps its linear and angular
//!   momentum to round-off (each pair's force is one force, applied to both floes reversed)
//!   and loses kinetic energy.

mod common;
use common::*;

use packice::dem::floes::{FloeModel, FloeSim, FloeSimBuilder};
use packice::dem::spheres::SphereInteractions;
use packice::dem::walls::Wall;
use packice::math::{Point3, Real, Rotation, Vector3};

const G: Real = 9.81;

fn inter(walls: Vec<Wall>, mu_wall: Real) -> SphereInteractions {
    SphereInteractions {
        sphere_sphere: pair(ICE, ICE, 0.1),
        sphere_wall: pair(ICE, RIGID, mu_wall),
        walls,
        gravity: Vector3::zeros(),
    }
}

fn slide(theta: Real, mu: Real, t: Real) -> Real {
    let tilt = Rotation::from_axis_angle(&Vector3::y_axis(), theta);
    let plane = Wall {
        point: Point3::origin(),
        normal: tilt * Vector3::z(),
    };
    let h = 0.02;
    let mut b = FloeSimBuilder::new().model(FloeModel::RoundedPlate);
    b.floe(
        tilt * Vector3::new(0.0, 0.0, 0.5 * h),
        tilt,
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(0.1, 0.1, h),
        917.0,
    );
    let dt = 2e-5;
    let mut sim = b.build(
        inter(vec![plane], mu),
        Vector3::new(0.0, 0.0, -G),
        None,
        0.002,
        dt,
    );
    sim.run((0.05 / dt) as usize).unwrap();
    let x0 = sim.bodies.x[0];
    sim.run((t / dt) as usize).unwrap();
    (sim.bodies.x[0] - x0).dot(&(tilt * Vector3::x()))
}

#[test]
fn plate_on_a_slope_slides_iff_tan_theta_exceeds_mu() {
    let t = 0.5;
    for mu in [0.1_f64, 0.4] {
        let critical = mu.atan();
        let held = slide(critical - 3f64.to_radians(), mu, t);
        assert!(
            held.abs() < 1e-4,
            "mu = {mu}: moved {held} m below the friction angle"
        );
        let above = critical + 5f64.to_radians();
        let slid = slide(above, mu, t);
        let a = G * (above.sin() - mu * above.cos());
        let expected = 0.5 * a * (t + 0.05).powi(2) - 0.5 * a * 0.05_f64.powi(2);
        assert!(
            ((slid - expected) / expected).abs() < 0.05,
            "mu = {mu}: slid {slid} m, expected {expected} m"
        );
    }
}

#[test]
fn resting_pile_of_plates_stays_at_rest() {
    let h = 0.02;
    let size = Vector3::new(0.1, 0.1, h);
    let mut b = FloeSimBuilder::new().model(FloeModel::RoundedPlate);
    for i in 0..3 {
        for j in 0..3 {
            b.floe(
                Vector3::new(0.1 * i as Real, 0.1 * j as Real, 0.5 * h),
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
            b.floe(
                Vector3::new(0.05 + 0.1 * i as Real, 0.05 + 0.1 * j as Real, 1.5 * h),
                Rotation::identity(),
                Vector3::zeros(),
                Vector3::zeros(),
                size,
                917.0,
            );
        }
    }
    let floor = Wall::open_box(Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, 1.0, 1.0));
    let dt = 2e-5;
    let mut sim: FloeSim = b.build(
        inter(floor, 0.4),
        Vector3::new(0.0, 0.0, -G),
        None,
        0.002,
        dt,
    );
    sim.run((0.3 / dt) as usize).unwrap();
    let x0 = sim.bodies.x.clone();
    sim.run((0.5 / dt) as usize).unwrap();
    for (k, (a, b)) in x0.iter().zip(&sim.bodies.x).enumerate() {
        assert!(
            (a - b).norm() < 1e-5,
            "plate {k} moved {} m",
            (a - b).norm()
        );
        assert!(sim.bodies.v[k].norm() < 1e-4);
    }
}

/// A 0.1 x 0.1 floe moving at 0.5 m/s into a resting one, offset by 0.06 m sideways, in the
/// plane, no gravity: the outgoing velocities and spins after 0.1 s.
fn glancing(model: FloeModel, spacing: Real) -> [Vector3; 4] {
    let h = 0.02;
    let size = Vector3::new(0.1, 0.1, h);
    let mut b = FloeSimBuilder::new().model(model).sphere_spacing(spacing);
    b.floe(
        Vector3::new(-0.11, 0.06, 0.0),
        Rotation::identity(),
        Vector3::new(0.5, 0.0, 0.0),
        Vector3::zeros(),
        size,
        917.0,
    );
    b.floe(
        Vector3::new(0.0, 0.0, 0.0),
        Rotation::from_axis_angle(&Vector3::z_axis(), 0.2),
        Vector3::zeros(),
        Vector3::zeros(),
        size,
        917.0,
    );
    let mut sim = b.build(inter(vec![], 0.4), Vector3::zeros(), None, 0.002, 2e-5);
    sim.run(5000).unwrap();
    [
        sim.bodies.v[0],
        sim.bodies.v[1],
        sim.bodies.w[0],
        sim.bodies.w[1],
    ]
}

#[test]
fn composite_and_rounded_plate_agree_on_a_glancing_impact() {
    let u = 0.5;
    let plate = glancing(FloeModel::RoundedPlate, 1.0);
    let smooth = glancing(FloeModel::Composite, 0.5);
    let scalloped = glancing(FloeModel::Composite, 1.0);
    for (name, v) in [
        ("plate", &plate),
        ("composite 0.5 h", &smooth),
        ("composite h", &scalloped),
    ] {
        println!(
            "{name:>16}: v1 {:.4?} v2 {:.4?} w1 {:.4} w2 {:.4}",
            v[0], v[1], v[2].z, v[3].z
        );
        // Momentum is conserved.
        assert!((v[0] + v[1] - Vector3::new(u, 0.0, 0.0)).norm() < 1e-9);
    }
    for k in 0..2 {
        assert!(
            (plate[k] - smooth[k]).norm() < 0.1 * u,
            "velocity of floe {k}: plate {:?}, composite {:?}",
            plate[k],
            smooth[k]
        );
        assert!(
            ((plate[k + 2] - smooth[k + 2]) * 0.05).norm() < 0.1 * u,
            "spin of floe {k}: plate {:?}, composite {:?}",
            plate[k + 2],
            smooth[k + 2]
        );
    }
    let m = 917.0 * 0.1 * 0.1 * 0.02;
    let inertia_z = m * (0.01 + 0.01) / 12.0;
    let kept = |v: &[Vector3; 4]| {
        (0.5 * m * (v[0].norm_squared() + v[1].norm_squared())
            + 0.5 * inertia_z * (v[2].z * v[2].z + v[3].z * v[3].z))
            / (0.5 * m * u * u)
    };
    println!(
        "kinetic energy kept: plate {:.3}, scalloped composite {:.3}",
        kept(&plate),
        kept(&scalloped)
    );
    assert!(kept(&plate) < 1.0 && (kept(&plate) - kept(&scalloped)).abs() < 0.05);
}

#[test]
fn plates_run_bit_identically_on_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut b = FloeSimBuilder::new().model(FloeModel::RoundedPlate);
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
                b.floe(
                    x,
                    Rotation::from_axis_angle(&Vector3::z_axis(), 0.3 * k as Real),
                    v,
                    Vector3::zeros(),
                    Vector3::new(0.1, 0.075, 0.02),
                    917.0,
                );
            }
            let walls = Wall::open_box(Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, 1.0, 1.0));
            let mut sim = b.build(
                inter(walls, 0.4),
                Vector3::new(0.0, 0.0, -G),
                None,
                0.002,
                2e-5,
            );
            sim.run(3000).unwrap();
            sim.bodies
                .x
                .iter()
                .chain(sim.bodies.l.iter())
                .flat_map(|v| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
                .collect::<Vec<u64>>()
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn colliding_plates_keep_their_momentum_and_lose_energy() {
    let mut b = FloeSimBuilder::new().model(FloeModel::RoundedPlate);
    for k in 0..60 {
        let (i, j) = (k % 10, k / 10);
        let x = Vector3::new(-0.8 + 0.16 * i as Real, -0.5 + 0.16 * j as Real, 0.0);
        let v = Vector3::new(
            ((k * 7) % 5) as Real * 0.5 - 1.0,
            ((k * 3) % 5) as Real * 0.5 - 1.0,
            0.0,
        );
        b.floe(
            x,
            Rotation::from_axis_angle(&Vector3::z_axis(), 0.3 * k as Real),
            v,
            Vector3::new(0.0, 0.0, 2.0 * (k % 3) as Real - 2.0),
            Vector3::new(0.1, 0.075, 0.02),
            917.0,
        );
    }
    let mut sim = b.build(inter(Vec::new(), 0.4), Vector3::zeros(), None, 0.002, 2e-5);
    let totals = |sim: &FloeSim| {
        let bodies = &sim.bodies;
        let (mut p, mut l, mut e) = (Vector3::zeros(), Vector3::zeros(), 0.0);
        for k in 0..bodies.x.len() {
            let pk = bodies.v[k] * bodies.mass[k];
            p += pk;
            l += bodies.x[k].cross(&pk) + bodies.l[k];
            e += 0.5 * pk.dot(&bodies.v[k]) + 0.5 * bodies.l[k].dot(&bodies.w[k]);
        }
        (p, l, e)
    };
    let (p0, l0, e0) = totals(&sim);
    let (mass, v0): (Real, Vec<Vector3>) = (sim.bodies.mass.iter().sum(), sim.bodies.v.clone());
    sim.run(15000).unwrap();
    let (p1, l1, e1) = totals(&sim);
    let struck = v0
        .iter()
        .zip(&sim.bodies.v)
        .filter(|(a, b)| (*a - *b).norm() > 0.05)
        .count();
    assert!(struck >= 10, "{struck} plates struck");
    // Scales: the total mass at 1 m/s, and at 1 m/s on a 1 m arm.
    assert!((p1 - p0).norm() < 1e-12 * mass, "momentum {p0} -> {p1}");
    assert!(
        (l1 - l0).norm() < 1e-12 * mass,
        "angular momentum {l0} -> {l1}"
    );
    assert!(e1 < e0, "kinetic energy {e0} -> {e1} J");
}
