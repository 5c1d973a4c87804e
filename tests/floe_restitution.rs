//! Body-level restitution of floes: several contacts that act together (a floe meeting
//! another face-on over a row of sphere pairs, or landing flat on its face) must rebound with
//! the e of one contact. Each of the N parallel contacts damps with m*/N, so the floe bounces
//! with e = 0.5 within 2 %, for composite floes and rounded plates, against another floe, a
//! wall and a triangle mesh (the hull path). Without the sharing, the composite face-on impact
//! rebounded with 0.26. The same holds at the automatic step each built-in scene takes for its
//! floe model (a step of a hundredth of the contact elsewhere here).

mod common;
use common::*;

use packice::dem::floes::{FloeModel, FloeSimBuilder};
use packice::dem::hull_contact::MeshCollider;
use packice::dem::spheres::SphereInteractions;
use packice::dem::walls::Wall;
use packice::hull::Offsets;
use packice::math::{Point3, Pose, Real, Rotation, Vector3};

fn inter(walls: Vec<Wall>) -> SphereInteractions {
    SphereInteractions {
        sphere_sphere: pair(ICE, ICE, 0.0),
        sphere_wall: pair(ICE, RIGID, 0.0),
        walls,
        gravity: Vector3::zeros(),
    }
}

const SIZE: Vector3 = Vector3::new(0.1, 0.1, 0.02);
const MODELS: [FloeModel; 2] = [FloeModel::Composite, FloeModel::RoundedPlate];

fn assert_e(what: &str, model: FloeModel, e: Real) {
    assert!((e - 0.5).abs() <= 0.01, "{model:?}, {what}: e = {e}");
}

/// Two floes meeting face-on along x at 0.25 m/s each, 1 mm apart.
fn face_on_pair(model: FloeModel) -> FloeSimBuilder {
    let mut b = FloeSimBuilder::new().model(model);
    for (x, v) in [(-0.0505, 0.25), (0.0505, -0.25)] {
        b.floe(
            Vector3::new(x, 0.0, 0.0),
            Rotation::identity(),
            Vector3::new(v, 0.0, 0.0),
            Vector3::zeros(),
            SIZE,
            917.0,
        );
    }
    b
}

/// A level floe falling flat at 0.5 m/s, 0.5 mm above z = 0.
fn dropped_flat(model: FloeModel) -> FloeSimBuilder {
    let mut b = FloeSimBuilder::new().model(model);
    b.floe(
        Vector3::new(0.0, 0.0, 0.0105),
        Rotation::identity(),
        Vector3::new(0.0, 0.0, -0.5),
        Vector3::zeros(),
        SIZE,
        917.0,
    );
    b
}

/// The floor (and walls) of an open box around the origin.
fn floor() -> Vec<Wall> {
    Wall::open_box(Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, 1.0, 1.0))
}

#[test]
fn face_on_floe_floe_impact_rebounds_with_e() {
    for model in MODELS {
        let mut sim = face_on_pair(model).build(inter(vec![]), Vector3::zeros(), None, 0.002, 2e-6);
        sim.run(20_000).unwrap();
        assert_e(
            "floe-floe",
            model,
            (sim.bodies.v[1].x - sim.bodies.v[0].x) / 0.5,
        );
    }
}

#[test]
fn flat_landing_on_a_wall_rebounds_with_e() {
    for model in MODELS {
        let mut sim =
            dropped_flat(model).build(inter(floor()), Vector3::zeros(), None, 0.002, 2e-6);
        sim.run(20_000).unwrap();
        assert_e("flat on a wall", model, sim.bodies.v[0].z / 0.5);
    }
}

#[test]
fn flat_landing_on_a_triangle_mesh_rebounds_with_e() {
    let station = |x: Real| {
        [-0.1, -0.05, 0.0]
            .iter()
            .map(|&z| Point3::new(x, 0.5, z))
            .collect()
    };
    let slab = Offsets {
        points: vec![station(-1.0), station(1.0)],
    }
    .to_mesh();
    for model in MODELS {
        let collider = MeshCollider::new(&slab, Pose::identity(), pair(ICE, RIGID, 0.0)).unwrap();
        let mut sim =
            dropped_flat(model).build(inter(vec![]), Vector3::zeros(), Some(collider), 0.002, 2e-6);
        sim.run(20_000).unwrap();
        assert_e("flat on a mesh", model, sim.bodies.v[0].z / 0.5);
    }
}

#[test]
fn rebounds_with_e_at_the_scenes_automatic_steps() {
    for (scene, model, safety) in shipped_steps() {
        let mut sim = face_on_pair(model).build(inter(vec![]), Vector3::zeros(), None, 0.002, 1e-6);
        sim.dt = sim.step_limits(2e8, 0.3, 0.5).automatic(safety);
        sim.run((0.04 / sim.dt) as usize).unwrap();
        let e = (sim.bodies.v[1].x - sim.bodies.v[0].x) / 0.5;
        assert_e(
            &format!("{scene}, floe-floe, dt {:.2e} s", sim.dt),
            model,
            e,
        );

        let mut sim =
            dropped_flat(model).build(inter(floor()), Vector3::zeros(), None, 0.002, 1e-6);
        sim.dt = sim.step_limits(2e8, 0.3, 0.5).automatic(safety);
        sim.run((0.04 / sim.dt) as usize).unwrap();
        let e = sim.bodies.v[0].z / 0.5;
        assert_e(
            &format!("{scene}, flat on a wall, dt {:.2e} s", sim.dt),
            model,
            e,
        );
    }
}
