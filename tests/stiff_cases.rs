//! Stiff and extreme cases run stably with the automatic step (the limit from the Rayleigh
//! time and the shortest Hertz contact, times the safety factor of the built-in scene that
//! uses the floe model: each case runs for both models at their scenes' steps): full-scale
//! ice stiffness (E = 9 GPa), an impact at 5 m/s, floes 5 mm thick, and a 60 % field
//! compacted by a moving wall to 85 %. In each case
//! no state turns NaN or runs away; the impacts lose kinetic energy and overlap by less than a
//! fifth of the thickness (2 % at 9 GPa); in the compaction, which jams a dry field, no sphere
//! passes through another and no floe passes the piston or a wall (composite floes stay in
//! one layer; rounded plates are squeezed out upwards).

mod common;
use common::*;

use packice::dem::floes::{FloeModel, FloeSim, FloeSimBuilder};
use packice::dem::hull_contact::MeshCollider;
use packice::dem::spheres::SphereInteractions;
use packice::dem::walls::Wall;
use packice::geometry::Aabb2;
use packice::hull::{HullMesh, Offsets};
use packice::ice_field::{self, FieldSpec, FloeClass};
use packice::math::{Point2, Point3, Pose, Real, Rotation, Vector3};

fn interactions(e: Real, walls: Vec<Wall>) -> SphereInteractions {
    SphereInteractions {
        sphere_sphere: pair(ice(e), ice(e), 0.1),
        sphere_wall: pair(ice(e), RIGID, 0.4),
        walls,
        gravity: Vector3::zeros(),
    }
}

/// A closed box, x in [0, lx], y in [-ly/2, ly/2], z in [0, lz].
fn slab(lx: Real, ly: Real, lz: Real) -> HullMesh {
    let station = |x: Real| {
        [0.0, 0.5 * lz, lz]
            .iter()
            .map(|&z| Point3::new(x, 0.5 * ly, z))
            .collect()
    };
    Offsets {
        points: vec![station(0.0), station(lx)],
    }
    .to_mesh()
}

/// Runs `seconds` with the automatic step of safety factor `safety`, returning the largest
/// overlap seen.
fn run_stably(sim: &mut FloeSim, e: Real, v_max: Real, seconds: Real, safety: Real) -> Real {
    let limits = sim.step_limits(e, 0.3, v_max);
    sim.dt = limits.automatic(safety);
    let mut max_overlap: Real = 0.0;
    for _ in 0..(seconds / sim.dt) as usize {
        sim.step().unwrap_or_else(|e| panic!("blew up: {e}"));
        max_overlap = max_overlap
            .max(sim.stats.max_overlap_m)
            .max(sim.hull_forces.max_overlap_m);
    }
    max_overlap
}

#[test]
fn full_scale_stiffness_9_gpa_head_on_impact() {
    for (scene, model, safety) in shipped_steps() {
        let e = 9e9;
        let size = Vector3::new(0.1, 0.1, 0.02);
        let mut b = FloeSimBuilder::new().model(model);
        b.floe(
            Vector3::new(-0.0505, 0.0, 0.0),
            Rotation::identity(),
            Vector3::new(0.5, 0.0, 0.0),
            Vector3::zeros(),
            size,
            917.0,
        );
        b.floe(
            Vector3::new(0.0505, 0.01, 0.0),
            Rotation::identity(),
            Vector3::new(-0.5, 0.0, 0.0),
            Vector3::zeros(),
            size,
            917.0,
        );
        let mut sim = b.build(interactions(e, vec![]), Vector3::zeros(), None, 0.002, 1e-6);
        let ke0 = sim.kinetic_energy();
        let overlap = run_stably(&mut sim, e, 1.0, 0.05, safety);
        let ke1 = sim.kinetic_energy();
        assert!(ke1 < ke0, "{scene}: kinetic energy grew: {ke0} -> {ke1}");
        assert!(
            sim.bodies.v[1].x > sim.bodies.v[0].x,
            "{scene}: the floes rebound"
        );
        assert!(overlap < 0.02 * 0.02, "{scene}: overlap {overlap} m");
    }
}

#[test]
fn impact_at_5_mps_on_a_rigid_wall() {
    for (scene, model, safety) in shipped_steps() {
        let e = 2e8;
        let size = Vector3::new(0.1, 0.075, 0.02);
        let mut b = FloeSimBuilder::new().model(model);
        b.floe(
            Vector3::new(-0.06, 0.0, 0.0),
            Rotation::from_axis_angle(&Vector3::z_axis(), 0.3),
            Vector3::new(5.0, 0.0, 0.0),
            Vector3::zeros(),
            size,
            917.0,
        );
        let wall = MeshCollider::new(
            &slab(0.2, 1.0, 1.0),
            Pose::from_parts(Vector3::new(0.0, 0.0, -0.5).into(), Rotation::identity()),
            pair(ice(e), RIGID, 0.4),
        )
        .unwrap();
        let mut sim = b.build(
            interactions(e, vec![]),
            Vector3::zeros(),
            Some(wall),
            0.002,
            1e-6,
        );
        let ke0 = sim.kinetic_energy();
        let overlap = run_stably(&mut sim, e, 5.0, 0.05, safety);
        assert!(
            sim.bodies.v[0].x < 0.0,
            "{scene}: the floe rebounds: v = {:?}",
            sim.bodies.v[0]
        );
        assert!(sim.kinetic_energy() < ke0, "{scene}");
        assert!(overlap < 0.2 * 0.02, "{scene}: overlap {overlap} m");
    }
}

#[test]
fn floes_5_mm_thick_collide_stably() {
    for (scene, model, safety) in shipped_steps() {
        let e = 2e8;
        let h = 0.005;
        let size = Vector3::new(0.05, 0.04, h);
        let mut b = FloeSimBuilder::new().model(model);
        for k in 0..24 {
            let (i, j) = (k % 6, k / 6);
            let x = Vector3::new(
                0.06 * i as Real,
                0.06 * j as Real,
                0.5 * h + 0.002 * (k % 2) as Real,
            );
            let v = Vector3::new(
                ((k * 7) % 5) as Real * 0.2 - 0.4,
                ((k * 3) % 5) as Real * 0.2 - 0.4,
                0.0,
            );
            b.floe(
                x,
                Rotation::from_axis_angle(&Vector3::z_axis(), 0.4 * k as Real),
                v,
                Vector3::zeros(),
                size,
                917.0,
            );
        }
        let walls = Wall::open_box(Point3::new(-0.1, -0.1, 0.0), Point3::new(0.4, 0.3, 0.2));
        let mut sim = b.build(
            interactions(e, walls),
            Vector3::new(0.0, 0.0, -9.81),
            None,
            0.001,
            1e-6,
        );
        let ke0 = sim.kinetic_energy();
        let overlap = run_stably(&mut sim, e, 1.0, 0.3, safety);
        assert!(sim.kinetic_energy() < ke0, "{scene}");
        assert!(overlap < 0.2 * h, "{scene}: overlap {overlap} m");
    }
}

#[test]
fn a_60_percent_field_compacted_by_a_moving_wall_to_85_percent() {
    compact_to_85_percent("paper-c60");
}

#[test]
fn a_60_percent_field_of_rounded_plates_compacted_to_85_percent() {
    compact_to_85_percent("quick");
}

fn compact_to_85_percent(scene: &str) {
    let (_, model, safety) = shipped_steps()
        .into_iter()
        .find(|s| s.0 == scene)
        .expect("a built-in scene");
    let e = 2e8;
    let h = 0.02;
    let (lx, ly) = (1.2, 0.6);
    let spec = FieldSpec {
        area: Aabb2::new(Point2::new(0.0, 0.0), Point2::new(lx, ly)),
        concentration: 0.6,
        classes: vec![
            FloeClass {
                length_m: 0.1,
                width_m: 0.075,
                probability: 0.5,
            },
            FloeClass {
                length_m: 0.125,
                width_m: 0.125,
                probability: 0.5,
            },
        ],
        lattice_spacing_m: 0.005,
        min_gap_m: 0.001,
        thickness_m: h,
        ice_density_kg_m3: 917.0,
        water_density_kg_m3: 1000.0,
    };
    let field = ice_field::generate(&spec, 3).unwrap();
    let mut b = FloeSimBuilder::new().model(model);
    let ice_area: Real = field.floes.iter().map(|f| f.rect.area()).sum();
    for f in &field.floes {
        let x = Vector3::new(f.rect.centre.x, f.rect.centre.y, 0.5 * h);
        let q = Rotation::from_axis_angle(&Vector3::z_axis(), f.rect.yaw);
        let s = Vector3::new(2.0 * f.rect.half_extents.x, 2.0 * f.rect.half_extents.y, h);
        b.floe(x, q, Vector3::zeros(), Vector3::zeros(), s, 917.0);
    }
    // Floor and side walls; the end wall at x = lx; the piston enters from x < 0.
    let mut walls = Wall::open_box(Point3::new(-1.0, 0.0, 0.0), Point3::new(lx, ly, 1.0));
    walls.retain(|w| w.normal != Vector3::x());
    let speed = 0.5;
    let piston_pose = Pose::from_parts(
        Vector3::new(-0.3, 0.5 * ly, -0.05).into(),
        Rotation::identity(),
    );
    let mut piston = MeshCollider::new(
        &slab(0.3, ly + 0.2, 0.3),
        piston_pose,
        pair(ice(e), RIGID, 0.4),
    )
    .unwrap();
    piston.velocity = Vector3::new(speed, 0.0, 0.0);
    let mut sim = b.build(
        interactions(e, walls),
        Vector3::new(0.0, 0.0, -9.81),
        Some(piston),
        0.002,
        1e-6,
    );
    let limits = sim.step_limits(e, 0.3, speed);
    sim.dt = limits.automatic(safety);
    // Compact until the open area is ice_area / 0.85.
    let target_length = ice_area / 0.85 / ly;
    let travel = lx - target_length;
    let steps = (travel / speed / sim.dt) as usize;
    let mut max_overlap: Real = 0.0;
    let mut max_force: Real = 0.0;
    for _ in 0..steps {
        let p = sim.hull.as_mut().unwrap();
        p.pose.translation.vector.x += speed * sim.dt;
        sim.step().unwrap_or_else(|e| panic!("blew up: {e}"));
        max_overlap = max_overlap
            .max(sim.stats.max_overlap_m)
            .max(sim.hull_forces.max_overlap_m);
        max_force = max_force.max(sim.hull_forces.force.norm());
    }
    let front = sim.hull.as_ref().unwrap().pose.translation.vector.x + 0.3;
    let concentration = ice_area / ((lx - front) * ly);
    assert!(concentration >= 0.849, "reached {concentration}");
    // Dry, level floes on a floor cannot raft, so the field jams before 85 %: the wall force
    // climbs to kilonewtons and the overlaps grow, but no sphere passes through another (an
    // overlap of a full diameter h) and the run stays stable.
    assert!(max_overlap < h, "overlap {max_overlap} m");
    // Every floe is still inside the box: none passed the piston or a wall. Composite floes
    // lock in one layer; rounded plates, whose rims slide up over each other, are squeezed
    // out of the jam upwards (rafting under a force no floe could bear; some are thrown
    // tens of centimetres up, measured 0.2-0.47 m, more with smaller steps, so not a step
    // instability) and fall back into the open-topped box.
    let top = match model {
        FloeModel::Composite => 0.2,
        FloeModel::RoundedPlate => Real::INFINITY,
    };
    for (k, x) in sim.bodies.x.iter().enumerate() {
        assert!(
            x.x > front - 1e-3 && x.x < lx && x.y > 0.0 && x.y < ly && x.z > 0.0 && x.z < top,
            "floe {k} at {x:?}"
        );
    }
    let rafted = sim.bodies.x.iter().filter(|x| x.z > 0.8 * h).count();
    println!(
        "{model:?}: {} floes at 85 %: {rafted} rafted over others; largest overlap {:.2e} m ({:.2} h); \
         largest wall force {:.0} N; dt {:.2e} s",
        sim.bodies.len(),
        max_overlap,
        max_overlap / h,
        max_force,
        sim.dt
    );
}

/// Two floes 0.1 m x 0.1 m x h at rest, placed overlapping by 30 % of h side to side (a
/// field that a user built by hand, or a generator gone wrong): the contact pushes them apart
/// once, without a blow-up. The kinetic energy they fly apart with is at most the elastic
/// energy the overlap stored, (8/15) E* sqrt(R*) d^(5/2) per pair of touching spheres (R* = h/4,
/// the rounded plates' rims as the composite's spheres) for the ceil((b - h) / h) + 1 = 5 pairs
/// along the side, and, with a restitution of 0.5, far less; the floes end apart.
#[test]
fn floes_generated_overlapping_are_pushed_apart_without_a_blowup() {
    for (scene, model, safety) in shipped_steps() {
        let (e, nu, h) = (2e8, 0.3, 0.02);
        let side = 0.1;
        let d0 = 0.3 * h;
        let size = Vector3::new(side, side, h);
        let mut b = FloeSimBuilder::new().model(model);
        for x in [-0.5 * (side - d0), 0.5 * (side - d0)] {
            b.floe(
                Vector3::new(x, 0.0, 0.0),
                Rotation::identity(),
                Vector3::zeros(),
                Vector3::zeros(),
                size,
                917.0,
            );
        }
        let mut sim = b.build(interactions(e, vec![]), Vector3::zeros(), None, 0.002, 1e-6);
        let overlap = run_stably(&mut sim, e, 1.0, 0.02, safety);
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let stored = 5.0 * (8.0 / 15.0) * e_star * (0.25 * h).sqrt() * d0.powf(2.5);
        let ke = sim.kinetic_energy();
        let gap = (sim.bodies.x[1].x - sim.bodies.x[0].x) - side;
        println!(
            "{scene}: released {ke:.3e} J of at most {stored:.3e} J; overlap {:.2} h at most; gap {gap:.2e} m",
            overlap / h
        );
        assert!(ke > 0.0 && ke <= stored, "{scene}: {ke} J from {stored} J");
        assert!(
            overlap <= d0 * (1.0 + 1e-9),
            "{scene}: the overlap grew to {overlap} m"
        );
        assert!(gap > 0.0, "{scene}: still overlapping by {} m", -gap);
        assert!(
            sim.bodies.v[1].x > 0.0 && sim.bodies.v[0].x < 0.0,
            "{scene}: apart"
        );
    }
}
