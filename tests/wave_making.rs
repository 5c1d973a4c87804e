//! The wave-making potential flow (Dawson's linearised free surface, `fluid::dawson`) around
//! `quick`'s hull:
//! - as g grows the surface condition tends to phi_z = 0, the rigid lid: the flow is then the
//!   double body's;
//! - at 1.304 m/s its waves behind the stern are as long as Kelvin's transverse waves,
//!   2 pi U^2 / g, and ahead of the bow, where no wave can travel, there is the hull's near
//!   field only: the surface there varies by a small part of the waves' height.

use packice::fluid::dawson::{DawsonFlow, SurfaceDomain};
use packice::fluid::panel::{Panel, PanelSolution, wetted_panels};
use packice::hull::ShipHull;
use packice::hull::waterplane::WaterplaneSection;
use packice::math::{GRAVITY_MPS2, Real, Vector3};
use packice::run::world;
use packice::scene;

const SPEED: Real = 1.304;
/// The floes' depth on `quick` (their floating centre), m.
const DEPTH: Real = 0.0084;

fn quick_hull() -> (ShipHull, Vec<Panel>, WaterplaneSection) {
    let loaded = scene::load("quick").expect("the quick scene");
    let hull = world::ship_hull(&loaded).unwrap().expect("a hull");
    let panels = wetted_panels(&world::panel_mesh(&hull).unwrap(), hull.draft_m);
    let waterline = WaterplaneSection::new(&hull.mesh, hull.draft_m);
    (hull, panels, waterline)
}

fn domain(hull: &ShipHull) -> SurfaceDomain {
    SurfaceDomain {
        aft_m: 1.7,
        ahead_m: 1.7,
        half_width_m: 0.5 * hull.beam_m + 1.7,
    }
}

#[test]
fn as_gravity_grows_the_wave_making_flow_becomes_the_double_body() {
    let (hull, panels, waterline) = quick_hull();
    let flow = DawsonFlow::solve_in_gravity(&panels, &waterline, &domain(&hull), SPEED, 1e6)
        .expect("solved");
    let double_body = PanelSolution::solve(panels, true);
    let (lo, hi) = hull.mesh.bounds();
    let half = 0.5 * hull.beam_m;
    let mut worst: Real = 0.0;
    for x in [lo.x + 0.3, 0.5 * (lo.x + hi.x), hi.x - 0.3] {
        for off in [0.05, 0.2, 0.5] {
            let p = Vector3::new(x, half + off, -DEPTH);
            let gap = (flow.velocity(&p) - double_body.velocity(&p) * SPEED).norm();
            worst = worst.max(gap / SPEED);
            // Its surface is the lid's: Bernoulli's height in this gravity, U^2 / (2 g) at
            // the most, is micrometres (in Earth's it would be centimetres).
            let height = flow.bernoulli_height(&p);
            assert!(height.abs() < SPEED * SPEED / 1e6, "{height} m at {p:?}");
        }
    }
    let ahead = Vector3::new(hi.x + 0.3, 0.0, -DEPTH);
    worst =
        worst.max((flow.velocity(&ahead) - double_body.velocity(&ahead) * SPEED).norm() / SPEED);
    assert!(worst < 0.02, "largest difference {worst} U");
}

#[test]
fn the_waves_behind_the_stern_are_kelvins_and_none_run_ahead_of_the_bow() {
    let (hull, panels, waterline) = quick_hull();
    let flow = DawsonFlow::solve(&panels, &waterline, &domain(&hull), SPEED).expect("solved");
    drop(panels);
    let (lo, hi) = hull.mesh.bounds();
    // The surface on the centreline from the stern 1.6 m aft, every centimetre.
    let heights: Vec<(Real, Real)> = (0..=160)
        .map(|k| {
            let x = lo.x - 0.02 - k as Real * 0.01;
            (x, flow.bernoulli_height(&Vector3::new(x, 0.0, -DEPTH)))
        })
        .collect();
    // Where it falls through the calm level, on a 5 cm running mean (the source panels'
    // edges leave centimetre-scale ripples at the floes' depth).
    let smooth: Vec<(Real, Real)> = heights
        .windows(5)
        .map(|w| (w[2].0, w.iter().map(|p| p.1).sum::<Real>() / 5.0))
        .collect();
    let falls: Vec<Real> = smooth
        .windows(2)
        .filter(|w| w[0].1 > 0.0 && w[1].1 <= 0.0)
        .map(|w| w[0].0)
        .collect();
    let kelvin = 2.0 * std::f64::consts::PI * SPEED * SPEED / GRAVITY_MPS2;
    assert!(
        falls.len() >= 2,
        "the surface falls through the calm level at {falls:?}"
    );
    let spacing = falls[0] - falls[1];
    assert!(
        (spacing / kelvin - 1.0).abs() < 0.10,
        "waves {spacing} m long behind the stern, Kelvin's transverse waves {kelvin} m"
    );
    // Ahead of the bow no wave: the surface there varies by a small part of the waves'
    // height behind the stern.
    let range = |z: &[Real]| {
        z.iter().copied().fold(Real::NEG_INFINITY, Real::max)
            - z.iter().copied().fold(Real::INFINITY, Real::min)
    };
    let behind: Vec<Real> = heights
        .iter()
        .filter(|p| p.0 < lo.x - 0.4)
        .map(|p| p.1)
        .collect();
    let ahead: Vec<Real> = (0..=80)
        .map(|k| flow.bernoulli_height(&Vector3::new(hi.x + 0.8 + k as Real * 0.01, 0.0, -DEPTH)))
        .collect();
    let (waves, calm) = (range(&behind), range(&ahead));
    assert!(
        calm < 0.2 * waves,
        "the surface 0.8-1.6 m ahead of the bow varies by {calm} m, behind the stern by {waves} m"
    );
}
