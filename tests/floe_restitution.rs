//! Body-level restitution of floes: several contacts that act together (a floe meeting
//! another face-on over a row of sphere pairs, or landing flat on its face) must rebound with
//! the e of one contact. Each of the N parallel contacts damps with m*/N, so the floe bounces
//! with e = 0.5 within 2 %, for composite floes and rounded plates, against another floe, a
//! wall and a triangle mesh (the hull path). Without the sharing, the composite face-on impact
//! rebounded with 0.26.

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

#[test]
fn face_on_floe_floe_impact_rebounds_with_e() {
    for model in MODELS {
        let mut b = FloeSimBuilder::new().model(model);
        b.floe(
            Vector3::new(-0.0505, 0.0, 0.0),
            Rotation::identity(),
            Vector3::new(0.25, 0.0, 0.0),
            Vector3::zeros(),
            SIZE,
            917.0,
        );
        b.floe(
            Vector3::new(0.0505, 0.0, 0.0),
            Rotation::identity(),
            Vector3::new(-0.25, 0.0, 0.0),
            Vector3::zeros(),
            SIZE,
            917.0,
        );
        let mut sim = b.build(inter(vec![]), Vector3::zeros(), None, 0.002, 2e-6);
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
        let mut b = FloeSimBuilder::new().model(model);
        b.floe(
            Vector3::new(0.0, 0.0, 0.0105),
            Rotation::identity(),
            Vector3::new(0.0, 0.0, -0.5),
            Vector3::zeros(),
            SIZE,
            917.0,
        );
        let floor = Wall::open_box(Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, 1.0, 1.0));
        let mut sim = b.build(inter(floor), Vector3::zeros(), None, 0.002, 2e-6);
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
        let mut b = FloeSimBuilder::new().model(model);
        b.floe(
            Vector3::new(0.0, 0.0, 0.0105),
            Rotation::identity(),
            Vector3::new(0.0, 0.0, -0.5),
            Vector3::zeros(),
            SIZE,
            917.0,
        );
        let mut sim = b.build(inter(vec![]), Vector3::zeros(), Some(collider), 0.002, 2e-6);
        sim.run(20_000).unwrap();
        assert_e("flat on a mesh", model, sim.bodies.v[0].z / 0.5);
    }
}
