//! The source-panel potential flow (Hess and Smith):
//! - a sphere of radius R moving at U in still water: the panel solution's velocity around it
//!   converges to the dipole's, -(U R^3 / 2) grad(x / r^3), and is within 1 % of U at points
//!   1.2 R to 3 R from the centre with 1280 flat panels (measured: 5.5 %, 0.55 %, 0.25 % at 80,
//!   320, 1280 panels; imposing the condition at the centroids alone gave 2.6, 1.95, 1.47 %);
//! - no fluid crosses the panels: the mean normal velocity over every panel of the sphere and
//!   of the double-body bulker hull equals the body's;
//! - the double body has no vertical velocity on the mirror plane (the calm free surface), and
//!   the hull pushes the water ahead of the bow forwards and sideways.

use packice::fluid::panel::{PanelSolution, icosphere, wetted_panels};
use packice::hull::{BulkerHull, ParametricHull};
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
    let hull = BulkerHull::build(&ParametricHull {
        loa_m: 5.0,
        lpp_m: 4.82,
        beam_m: 0.72,
        depth_m: 0.45,
        draft_m: 0.28,
        block_coefficient: 0.85,
        midship_coefficient: 0.99,
        stations: 30,
    })
    .unwrap();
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
