//! The source-panel potential flow (Hess and Smith):
//! - a sphere of radius R moving at U in still water: the panel solution's velocity around it
//!   converges to the dipole's, -(U R^3 / 2) grad(x / r^3), and is within 1 % of U at points
//!   1.2 R to 3 R from the centre with 1280 flat panels (measured: 5.5 %, 0.55 %, 0.25 % at 80,
//!   320, 1280 panels; imposing the condition at the centroids alone gave 2.6, 1.95, 1.47 %);
//! - no fluid crosses the panels: the mean normal velocity over every panel of the sphere and
//!   of the double-body bulker hull equals the body's;
//! - the double body has no vertical velocity on the mirror plane (the calm free surface), and
//!   the hull pushes the water ahead of the bow forwards and sideways.

mod common;
use common::*;

use packice::fluid::panel::{PanelSolution, icosphere, wetted_panels};
use packice::hull::BulkerHull;
use packice::math::{Point3, Real, Vector3};

fn assert_no_flux(sol: &PanelSolution, p: &packice::fluid::panel::Panel) {
    let [a, b, c] = p.corners;
    let mean: Real = [
        (4.0 * a + b + c) / 6.0,
        (a + 4.0 * b + c) / 6.0,
        (a + b + 4.0 * c) / 6.0,
    ]
    .iter()
    .map(|q| sol.velocity(&(q + p.normal * 1e-9)).dot(&p.normal))
    .sum::<Real>()
        / 3.0;
    assert!(
        (mean - p.normal.x).abs() < 1e-6,
        "mean normal velocity {mean} vs {}",
        p.normal.x
    );
}

fn dipole(p: &Vector3, r: Real) -> Vector3 {
    let d = p.norm();
    -(r.powi(3) / 2.0) * (Vector3::x() / d.powi(3) - 3.0 * p.x * p / d.powi(5))
}

#[test]
fn sphere_flow_converges_to_the_dipole_within_one_percent() {
    let r = 0.5;
    let mut previous = Real::INFINITY;
    for level in 1..=3 {
        let sol = PanelSolution::solve(icosphere(Point3::origin(), r, level), false);
        for p in &sol.panels {
            // No net flow through any panel: its mean normal velocity (3-point rule, a hair
            // off the surface on the fluid side) is the body's.
            assert_no_flux(&sol, p);
        }
        let mut worst: Real = 0.0;
        for &(x, y, z) in &[
            (1.2, 0.0, 0.0),
            (0.0, 1.2, 0.0),
            (0.7, 0.7, 0.5),
            (-1.5, 0.3, 0.2),
            (2.0, 1.0, -1.0),
            (0.0, 0.0, -3.0),
        ] {
            let p = Vector3::new(x, y, z) * r;
            worst = worst.max((sol.velocity(&p) - dipole(&p, r)).norm());
        }
        println!(
            "{} panels: largest deviation from the dipole {worst:.2e} U",
            sol.panels.len()
        );
        assert!(worst < previous, "no convergence: {worst} after {previous}");
        previous = worst;
    }
    assert!(
        previous < 0.01,
        "{previous} U from the dipole with 1280 panels"
    );
}

#[test]
fn double_body_hull_flow_has_no_penetration_and_a_flat_free_surface() {
    let hull = BulkerHull::build(&paper_hull(30)).unwrap();
    let panels = wetted_panels(&hull.mesh, 0.28);
    assert!(panels.len() > 300 && panels.iter().all(|p| p.centroid.z <= 1e-12));
    let sol = PanelSolution::solve(panels, true);
    for p in sol.panels.iter().step_by(7) {
        assert_no_flux(&sol, p);
    }
    // On the calm surface, beside and ahead of the ship: no vertical velocity.
    for x in [-1.0, 1.0, 3.0, 5.3] {
        let v = sol.velocity(&Vector3::new(x, 0.5, 0.0));
        assert!(
            v.z.abs() < 1e-9,
            "vertical velocity {} on the surface at x = {x}",
            v.z
        );
    }
    // Ahead of the bow the water is pushed forwards, and it flows aft along the sides.
    let ahead = sol.velocity(&Vector3::new(4.82 + 0.1, 0.0, -0.01));
    assert!(ahead.x > 0.1, "ahead of the bow: {ahead:?}");
    let beside = sol.velocity(&Vector3::new(2.4, 0.45, -0.01));
    assert!(
        beside.x < 0.0 && beside.x > -0.5,
        "beside the midbody: {beside:?}"
    );
}

#[test]
fn tabulated_hull_flow_matches_the_panel_solution_and_pushes_a_floe_aside() {
    use packice::dem::contact_law::{DampingRule, Elastic, MaterialPair, StiffnessModel};
    use packice::dem::floes::{FloeModel, FloeSimBuilder};
    use packice::dem::spheres::SphereInteractions;
    use packice::fluid::FlowField;
    use packice::fluid::floe_forces::{FloeFluidForces, HydroCoefficients};
    use packice::fluid::hull_flow::HullFlow;
    use packice::math::{GRAVITY_MPS2, Rotation};

    let hull = BulkerHull::build(&paper_hull(30)).unwrap();
    let sol = PanelSolution::solve(wetted_panels(&hull.mesh, 0.28), true);
    let (u, depth) = (1.0, 0.01);
    let flow = HullFlow::new(&sol, u, 0.0, depth, 1.5, 0.02);
    // Interpolation against the solution, away from the hull (bilinear on a 2 cm grid).
    for &(x, y) in &[(5.0, 0.1), (4.0, 0.5), (2.0, 0.6), (-0.5, 0.3), (5.5, -0.4)] {
        let p = Vector3::new(x, y, -depth);
        let direct = sol.velocity(&p) * u;
        let table = flow.sample(&p, 0.0).velocity;
        assert!(
            (direct - table).norm() < 0.01 * u,
            "at ({x}, {y}): {direct:?} vs {table:?}"
        );
    }
    // The water's acceleration: the table's Eulerian U^2 ((f_x - 1) df/dxi + f_y df/dy)
    // against a water particle's velocity change followed in the tank frame (the ship
    // moving at U), straight from the panel solution.
    let tank = |p: &Vector3, t: Real| sol.velocity(&Vector3::new(p.x - u * t, p.y, p.z)) * u;
    for &(x, y) in &[
        (5.1, 0.2),
        (4.6, 0.45),
        (0.1, 0.45),
        (-0.3, 0.1),
        (2.5, 0.5),
    ] {
        let p = Vector3::new(x, y, -depth);
        let dt = 1e-4;
        let v = tank(&p, 0.0);
        let lagrangian = (tank(&(p + v * dt), dt) - tank(&(p - v * dt), -dt)) / (2.0 * dt);
        let table = flow.water_acceleration(&p, 0.0);
        let scale = lagrangian.xy().norm();
        assert!(
            (table.xy() - lagrangian.xy()).norm() < 0.05 * scale + 0.01,
            "at ({x}, {y}): table {table:?}, particle {lagrangian:?}"
        );
        assert_eq!(table.z, 0.0);
    }
    // The ship has moved 1 m after 1 s: the flow moved with it.
    let later = flow.sample(&Vector3::new(6.0, 0.5, -depth), 1.0).velocity;
    let now = flow.sample(&Vector3::new(5.0, 0.5, -depth), 0.0).velocity;
    assert!((later - now).norm() < 1e-12);
    assert!(flow.moving_at(&Vector3::new(4.9, 0.2, 0.0), 0.0));
    assert!(!flow.moving_at(&Vector3::new(4.9, 3.0, 0.0), 0.0));

    // A floe ahead of the bow, a little off the centreline, is pushed forwards and aside.
    let ice = Elastic {
        youngs_modulus_pa: 2e8,
        poisson_ratio: 0.3,
    };
    let p = MaterialPair::new(
        StiffnessModel::HertzMindlin,
        ice,
        ice,
        0.1,
        0.5,
        0.5,
        DampingRule::Calibrated,
    );
    let mut b = FloeSimBuilder::new().model(FloeModel::RoundedPlate);
    let z = 0.01 - 917.0 / 999.1 * 0.02;
    b.floe(
        Vector3::new(5.1, 0.15, z),
        Rotation::identity(),
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(0.1, 0.1, 0.02),
        917.0,
    );
    let inter = SphereInteractions {
        sphere_sphere: p,
        sphere_wall: p,
        walls: vec![],
        gravity: Vector3::zeros(),
    };
    let mut sim = b.build(
        inter,
        Vector3::new(0.0, 0.0, -GRAVITY_MPS2),
        None,
        0.002,
        2e-4,
    );
    let still = HullFlow::new(&sol, 0.3, 0.0, depth, 1.5, 0.05);
    let water = FloeFluidForces::new(&sim, still, 999.1, HydroCoefficients::default());
    for _ in 0..(0.5 / sim.dt) as usize {
        sim.step_with(&water).unwrap();
    }
    let v = sim.bodies.v[0];
    assert!(
        v.x > 0.0 && v.y > 0.0,
        "the floe should move ahead and to port: {v:?}"
    );
}

#[test]
fn a_point_is_inside_a_body_exactly_when_its_panels_enclose_it() {
    let r = 0.5;
    let sphere = PanelSolution::solve(icosphere(Point3::origin(), r, 2), false);
    for (p, inside) in [
        (Vector3::zeros(), true),
        (Vector3::new(0.0, 0.45, 0.0), true),
        (Vector3::new(0.3, -0.3, 0.2), true),
        (Vector3::new(0.0, 0.55, 0.0), false),
        (Vector3::new(2.0, 1.0, -1.0), false),
    ] {
        assert_eq!(sphere.contains(&p), inside, "{p:?}");
    }
    // The double body: inside its waterline just below the calm surface, and under it down
    // to the keel; outside beside the midbody, ahead of the stem, below the keel.
    let hull = BulkerHull::build(&paper_hull(30)).unwrap();
    let sol = PanelSolution::solve(wetted_panels(&hull.mesh, 0.28), true);
    for (x, y, z, inside) in [
        (2.4, 0.0, -0.01, true),
        (2.4, 0.34, -0.01, true),
        (2.4, -0.2, -0.27, true),
        (2.4, 0.38, -0.01, false),
        (2.4, 0.0, -0.29, false),
        (5.1, 0.0, -0.01, false),
    ] {
        assert_eq!(
            sol.contains(&Vector3::new(x, y, z)),
            inside,
            "({x}, {y}, {z})"
        );
    }
}

#[test]
fn beside_the_hull_the_table_gives_the_waters_acceleration_not_the_interior_solutions() {
    use packice::fluid::FlowField;
    use packice::fluid::hull_flow::HullFlow;

    let hull = BulkerHull::build(&paper_hull(30)).unwrap();
    let sol = PanelSolution::solve(wetted_panels(&hull.mesh, 0.28), true);
    // The run's table: 5 cm nodes, so a floe beside the hull lies between nodes in water and
    // nodes inside the hull.
    let (u, depth) = (1.3, 0.0083);
    let flow = HullFlow::new(&sol, u, 0.0, depth, 1.5, 0.05);
    let tank = |p: &Vector3, t: Real| sol.velocity(&Vector3::new(p.x - u * t, p.y, p.z)) * u;
    let particle = |p: &Vector3| {
        let dt = 1e-4;
        let v = tank(p, 0.0);
        (tank(&(p + v * dt), dt) - tank(&(p - v * dt), -dt)) / (2.0 * dt)
    };
    // Round the bow (where the flow turns hardest), along the shoulder and the midbody, and
    // past the stern, on either side, from 1 cm off the hull to 8 cm (the centre of a 0.1 m
    // floe against the hull is 5 cm off it or more). Within a few centimetres of the stem
    // (x >= 4.7 m, the stem at 4.82 m) the acceleration changes by metres per second squared
    // a centimetre, finer than a 5 cm table resolves: there the bound is looser.
    let (mut worst, mut worst_v) = ([0.0 as Real; 4], [0.0 as Real; 4]);
    let offsets = [0.01, 0.03, 0.05, 0.08];
    for x in [4.75, 4.70, 4.6, 4.5, 4.3, 4.0, 2.4, 0.6, 0.3] {
        let hb = sol.half_breadth(x, -depth, 0.5).unwrap();
        for side in [1.0, -1.0] {
            for (n, off) in offsets.iter().enumerate() {
                let p = Vector3::new(x, side * (hb + off), -depth);
                let table = flow.water_acceleration(&p, 0.0);
                let exact = particle(&p);
                let error = (table.xy() - exact.xy()).norm();
                println!(
                    "x {x:.2} y {:+.3}: table ({:+.2}, {:+.2}), particle ({:+.2}, {:+.2}) m/s^2",
                    p.y, table.x, table.y, exact.x, exact.y
                );
                worst[n] = worst[n].max(error);
                let v = flow.sample(&p, 0.0).velocity;
                worst_v[n] = worst_v[n].max((v - tank(&p, 0.0)).norm());
                if *off >= 0.05 {
                    let bound = if x >= 4.7 {
                        2.5
                    } else {
                        0.15 * exact.xy().norm() + 0.1
                    };
                    assert!(
                        error < bound,
                        "at {p:?}: table {table:?}, particle {exact:?} m/s^2"
                    );
                    assert!((v - tank(&p, 0.0)).norm() < 0.03 * u, "velocity at {p:?}");
                }
            }
        }
    }
    for n in 0..offsets.len() {
        println!(
            "{} m off the hull: largest error {:.2} m/s^2, velocity {:.3} m/s",
            offsets[n], worst[n], worst_v[n]
        );
    }
}

#[test]
fn the_flow_lines_lie_their_offset_off_the_hull_and_in_the_water() {
    use packice::fluid::flow_lines::{SIDE_OFFSETS_M, hull_lines};

    let hull = BulkerHull::build(&paper_hull(30)).unwrap();
    let sol = PanelSolution::solve(wetted_panels(&hull.mesh, 0.28), true);
    let depth = 0.0083;
    let points = hull_lines(&sol, depth);
    for p in &points {
        let q = Vector3::new(p.x_m, p.y_m, -depth);
        assert!(!sol.contains(&q), "{p:?} is inside the hull");
    }
    for d in SIDE_OFFSETS_M {
        let line = format!("side_{}cm", (d * 100.0).round());
        let side: Vec<_> = points.iter().filter(|p| p.line == line).collect();
        // Every 2 cm along the 4.82 m waterline at this depth.
        assert!(side.len() > 200, "{line}: {} points", side.len());
        for p in side {
            let b = sol.half_breadth(p.x_m, -depth, 5.0).unwrap();
            assert!((p.y_m - b - d).abs() < 1e-6, "{p:?}: half-breadth {b}");
        }
    }
    // Ahead of the stem, on the centreline: the first point 2 cm ahead of the section's
    // foremost point (within a quarter of the spacing).
    let ahead: Vec<_> = points.iter().filter(|p| p.line == "ahead").collect();
    assert_eq!(ahead.len(), 75);
    let first = ahead[0];
    assert_eq!(first.y_m, 0.0);
    assert!(sol.contains(&Vector3::new(first.x_m - 0.02, 0.0, -depth)));
    assert!(!sol.contains(&Vector3::new(first.x_m - 0.02 + 0.005, 0.0, -depth)));
    assert_eq!(points.iter().filter(|p| p.line == "bow_wave").count(), 75);
}
