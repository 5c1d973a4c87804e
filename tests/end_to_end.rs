//! Whole resistance runs whose answer is known without packice: a box-shaped ship (a flat,
//! vertical bow) in still water, its surge prescribed and every other motion fixed.
//!
//! - One floe on the bow: once it rides steadily in front of the flat bow, the hull pushes it
//!   through still water at the ship's speed, so the ice resistance is that floe's water drag
//!   at U, by hand from the force model (docs/dem.md, "Water on the floes"): form drag on the
//!   submerged front edge and skin friction on the bottom, 1/2 rho_w U^2 f w (C_d h + C_f a),
//!   f = rho_i / rho_w the floating floe's submerged fraction; and no side force (the bow is
//!   square to the track).
//! - Ice beside the track that the hull never touches: an ice resistance of exactly 0 with an
//!   interval of 0.
//! - A channel of floes the flat bow bulldozes: over the averaging window, the force the run
//!   reports on the hull is the rate of momentum the ice gains less the water's force on it
//!   (Newton's third law between the floes, and the leapfrog's exact momentum update), the
//!   floes kept off the tank's walls.

mod common;

use common::CONTACT_TABLES;

use packice::fluid::floe_forces::HydroCoefficients;
use packice::geometry::OrientedRect;
use packice::hull::stl;
use packice::ice_field::{self, FieldSpec, GeneratedFloe};
use packice::math::{Point2, Vector2, Vector3};
use packice::run::prepared::Prepared;
use packice::run::speed::{SpeedRunner, run_speed};
use packice::run::speed_record::SpeedRun;
use packice::run::world;
use packice::scene;

/// The box: 1 m long, 0.4 m wide, 0.3 m deep, at 0.15 m draft.
const HALF_LENGTH_M: f64 = 0.5;
const HALF_BEAM_M: f64 = 0.2;
const SPEED_MPS: f64 = 0.5;
const FLOE_M: f64 = 0.1;
const THICKNESS_M: f64 = 0.02;
const RHO_ICE: f64 = 917.0;
const RHO_WATER: f64 = 999.1;
/// The scene's (default) form drag and skin friction coefficients.
const FORM_DRAG: f64 = 1.0;
const SKIN_FRICTION: f64 = 0.004;

/// The scene of the box hull at `stl_path`, its bow at x = 1 m, and a field over x in
/// [`field_x0`, `field_x0` + `field_length`] m, y in [`y0`, `y1`] m.
fn box_scene(stl_path: &str, field: (f64, f64), y: (f64, f64), concentration: f64) -> String {
    let (field_x0, field_length) = field;
    let width = y.1 - y.0;
    format!(
        r#"
version = 1
name = "box-ship"
seed = 3

[tank]
length_m = 12.0
width_m = 2.0
water_depth_m = 2.0
air_height_m = 1.0

[water]
density_kg_m3 = {RHO_WATER}
kinematic_viscosity_m2_s = 1.1386e-6
temperature_c = 15.0

[ship]
speeds_mps = [{SPEED_MPS}]
start_bow_x_m = 1.0

[ship.hull]
type = "stl"
path = "{stl_path}"
draft_m = 0.15

[ship.dof]
surge = "prescribed"
sway = "fixed"
heave = "fixed"
roll = "fixed"
pitch = "fixed"
yaw = "fixed"

[ice]
thickness_m = {THICKNESS_M}
density_kg_m3 = {RHO_ICE}
youngs_modulus_pa = 2.0e8
poisson_ratio = 0.30
floe_model = "rounded_plate"

[ice.field]
x_start_m = {field_x0}
length_m = {field_length}
width_m = {width}
concentration = {concentration}

[[ice.classes]]
length_m = {FLOE_M}
width_m = {FLOE_M}
probability = 1.0

{CONTACT_TABLES}
[flow]
model = "still"
"#
    )
}

/// Writes the box hull's STL into `dir`: its path.
fn box_stl(dir: &std::path::Path) -> String {
    let mesh = common::box_mesh(HALF_LENGTH_M, HALF_BEAM_M, &[0.0, 0.15, 0.3]);
    let path = dir.join("box.stl");
    stl::write(&mesh, &path, stl::StlFormat::Ascii).unwrap();
    path.to_str().unwrap().replace('\\', "/")
}

/// Loads the scene `text`: the scene, its hull and its field (generated from the scene, then
/// changed by `edit`).
fn set_up(
    text: &str,
    edit: impl FnOnce(&mut ice_field::IceField),
) -> (scene::Scene, packice::hull::ShipHull, ice_field::IceField) {
    let loaded = scene::parse(text, scene::SceneOrigin::Builtin("box-ship")).unwrap();
    let hull = world::ship_hull(&loaded).unwrap().unwrap();
    let s = loaded.scene;
    let mut field = ice_field::generate(&FieldSpec::from_scene(&s), s.seed).unwrap();
    edit(&mut field);
    (s, hull, field)
}

/// Runs the scene `text` on `field` (generated from the scene, then changed by `edit`).
fn sail(text: &str, edit: impl FnOnce(&mut ice_field::IceField)) -> SpeedRun {
    let (s, hull, field) = set_up(text, edit);
    let prepared = Prepared::new(&s, &hull, &field).unwrap();
    run_speed(&s, &hull, &field, &prepared, SPEED_MPS, None).unwrap()
}

#[test]
fn one_floe_pushed_by_a_flat_bow_costs_its_water_drag() {
    let dir = tempfile::tempdir().unwrap();
    // The field's x range sets the window (the whole hull past its start, until the bow
    // reaches its end): 2 s to settle, then 5 s of averaging.
    let text = box_scene(&box_stl(dir.path()), (1.0, 3.5), (-0.5, 0.5), 0.05);
    let run = sail(&text, |field| {
        field.floes.truncate(1);
        field.floes[0] = GeneratedFloe {
            id: 0,
            class: 0,
            rect: OrientedRect {
                // 5 cm ahead of the bow (at 1 m; the box's bow is its x = +0.5 m end).
                centre: Point2::new(1.0 + 0.05 + 0.5 * FLOE_M, 0.0),
                half_extents: Vector2::new(0.5 * FLOE_M, 0.5 * FLOE_M),
                yaw: 0.0,
            },
        };
    });
    let defaults = HydroCoefficients::default();
    assert_eq!(
        (defaults.form_drag, defaults.skin_friction),
        (FORM_DRAG, SKIN_FRICTION)
    );
    let r = run.ice_resistance_n.expect("the whole hull was in the ice");
    let f = RHO_ICE / RHO_WATER;
    let drag = 0.5
        * RHO_WATER
        * SPEED_MPS
        * SPEED_MPS
        * f
        * FLOE_M
        * (FORM_DRAG * THICKNESS_M + SKIN_FRICTION * FLOE_M);
    println!(
        "ice resistance {:.5} +- {:.5} N over {:?} s; the floe's drag by hand {drag:.5} N",
        r.mean, r.ci95, run.window_s
    );
    // (Skin friction is 2 % of the drag: the tolerance holds it too.)
    assert!(
        (r.mean - drag).abs() < 0.005 * drag,
        "ice resistance {} N, the floe's drag at U {drag} N",
        r.mean
    );
    assert!(r.ci95 < 0.005 * drag, "not steady: +- {} N", r.ci95);
    // Square to the track: no side force, and the floe stayed on the bow all along.
    let window: Vec<_> = run
        .samples
        .iter()
        .filter(|x| x.t_s >= run.window_s.0 && x.t_s <= run.window_s.1)
        .collect();
    let side = window.iter().map(|x| x.ice_force_n[1]).sum::<f64>() / window.len() as f64;
    assert!(side.abs() < 1e-3 * drag, "side force {side} N");
    assert!(window.iter().all(|x| x.hull_contacts > 0));
}

#[test]
fn ice_the_hull_never_touches_gives_exactly_zero_resistance() {
    let dir = tempfile::tempdir().unwrap();
    // A strip of floes from 0.1 m beside the hull's side to the wall, starboard.
    let text = box_scene(
        &box_stl(dir.path()),
        (1.2, 2.0),
        (HALF_BEAM_M + 0.1, 0.9),
        0.4,
    );
    let run = sail(&text, |field| {
        // The scene's field is centred on the track: moved to starboard of it.
        let shift = HALF_BEAM_M + 0.1 - field.spec.area.min.y;
        for floe in &mut field.floes {
            floe.rect.centre.y += shift;
        }
        field.spec.area.min.y += shift;
        field.spec.area.max.y += shift;
        assert!(field.floes.len() > 20);
    });
    assert!(run.samples.iter().all(|x| x.hull_contacts == 0));
    let r = run
        .ice_resistance_n
        .expect("the whole hull was in the ice's x range");
    assert_eq!((r.mean, r.ci95), (0.0, 0.0), "{r:?}");
}

/// What one DEM step gave the ice, summed over the floes.
struct StepBook {
    t_s: f64,
    /// The floes' momentum at the step's end, with their added mass's, kg m/s.
    momentum: Vector3,
    /// The water's force on the floes the step moved, N.
    water_n: Vector3,
    /// The ice's force on the hull, N.
    on_hull_n: Vector3,
    /// The contact forces on the floes the step moved, N: the hull's, the walls' and the
    /// floes' among themselves (which cancel).
    contacts_n: Vector3,
    /// The least distance of a floe's centre from a tank wall, m.
    wall_clearance_m: f64,
}

#[test]
fn the_force_on_the_hull_is_the_ice_momentum_rate_less_the_water_force() {
    let dir = tempfile::tempdir().unwrap();
    // A channel of floes 1 m wide in the 2 m tank: the window (the whole hull in the ice's x
    // range) is 2.4-3.9 s, while the bow pushes a growing heap of floes. Every floe that
    // moves is stepped (no coasting, no freezing); a longer step than the other cases', as
    // only the balance matters here.
    let text = box_scene(&box_stl(dir.path()), (1.2, 1.5), (-0.5, 0.5), 0.5)
        + "\n[time]\ndt_safety_factor = 0.5\ncoasting = false\nregion_of_influence = false\n";
    let (s, hull, field) = set_up(&text, |_| {});
    assert!(field.floes.len() > 60, "{} floes", field.floes.len());
    let prepared = Prepared::new(&s, &hull, &field).unwrap();
    let mut runner = SpeedRunner::new(&s, &hull, &field, &prepared, SPEED_MPS, None).unwrap();
    let half_width = 0.5 * s.tank.width_m.get();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let book = |runner: &SpeedRunner| {
        let sim = &runner.sim;
        let b = &sim.bodies;
        let mut step = StepBook {
            t_s: sim.time,
            momentum: Vector3::zeros(),
            water_n: Vector3::zeros(),
            on_hull_n: sim.hull_forces.force,
            contacts_n: Vector3::zeros(),
            wall_clearance_m: f64::INFINITY,
        };
        for k in 0..b.len() {
            // With the added mass (the water a floe carries, which the integrator moves
            // with it: `velocity_kick`) along each axis.
            let added = b.added_mass.get(k).copied().unwrap_or_default();
            step.momentum += b.v[k].component_mul(&(Vector3::repeat(b.mass[k]) + added));
            step.water_n += sim.fluid_force(k);
            step.contacts_n += sim.contact_force(k);
            step.wall_clearance_m = step.wall_clearance_m.min(half_width - b.x[k].y.abs());
        }
        step
    };
    let mut steps = vec![book(&runner)];
    while runner.advance(1, &stop).unwrap() != packice::run::speed::Advance::Finished {
        steps.push(book(&runner));
    }
    steps.push(book(&runner));
    let dt = runner.sim.dt;
    let run = runner.finish();
    let r = run.ice_resistance_n.expect("the whole hull was in the ice");

    // The intervals the reported mean averages: the window's, less the first few that the
    // block average leaves out.
    let tau = run.samples[1].t_s - run.samples[0].t_s;
    let in_window: Vec<_> = run
        .samples
        .iter()
        .filter(|x| x.t_s >= run.window_s.0 && x.t_s <= run.window_s.1)
        .collect();
    let blocks = packice::stats::BLOCKS.min(in_window.len() / 2);
    let used = &in_window[in_window.len() % blocks..];
    let (t0, t1) = (used[0].t_s - tau, used[used.len() - 1].t_s);
    let of_samples = -used.iter().map(|x| x.ice_force_n[0]).sum::<f64>() / used.len() as f64;
    assert!(
        (r.mean - of_samples).abs() < 1e-9 * r.mean.abs(),
        "reported {} N, the mean of its intervals {of_samples} N",
        r.mean
    );

    // The same window, step by step: the steps ending in (t0, t1].
    let half = 0.5 * dt;
    let first = steps.iter().position(|x| x.t_s > t0 + half).unwrap();
    let last = steps.iter().rposition(|x| x.t_s < t1 + half).unwrap();
    let window = &steps[first..=last];
    let duration = window.len() as f64 * dt;
    assert!(
        (duration - (t1 - t0)).abs() < half,
        "{duration} s against {} s",
        t1 - t0
    );
    let on_hull = window.iter().map(|x| x.on_hull_n).sum::<Vector3>() / window.len() as f64;
    let water = window.iter().map(|x| x.water_n).sum::<Vector3>() / window.len() as f64;
    let contacts = window.iter().map(|x| x.contacts_n).sum::<Vector3>() / window.len() as f64;
    let momentum_rate = (steps[last].momentum - steps[first - 1].momentum) / duration;
    let clearance = steps
        .iter()
        .map(|x| x.wall_clearance_m)
        .fold(f64::INFINITY, f64::min);
    println!(
        "window {t0:.3}-{t1:.3} s, {} steps: resistance {:.4} N (run {:.4} +- {:.4} N); ice \
         momentum rate {:.4} N, water on the ice {:.4} N (x); floes at least {clearance:.3} m \
         from a wall",
        window.len(),
        -on_hull.x,
        r.mean,
        r.ci95,
        momentum_rate.x,
        water.x,
    );
    assert!(
        clearance > 0.2,
        "a floe came {clearance} m near a wall, whose force the balance leaves out"
    );
    // Newton's third law: the contacts on the floes add up to the hull's (the floes' among
    // themselves cancel; a floe woken in a step feels its contacts from the next).
    for d in 0..3 {
        assert!(
            (contacts[d] + on_hull[d]).abs() < 1e-3 * r.mean,
            "axis {d}: contacts on the ice {} N, on the hull {} N",
            contacts[d],
            on_hull[d]
        );
    }
    // The water is a good share of the balance: leaving it out fails the test.
    assert!(
        water.x < -0.1 * r.mean,
        "water {} N, resistance {} N",
        water.x,
        r.mean
    );
    // Force on the ice = rate of its momentum, in x and y: the hull's (minus the force on
    // the hull) and the water's, the momentum with the added mass's. The tolerance, 0.1 % of
    // the resistance, holds the window's two half steps at its ends (the leapfrog's kicks
    // straddle them) and the floes put to sleep (each loses at most m x 1 mm/s).
    let mass = field.floes.len() as f64 * RHO_ICE * FLOE_M * FLOE_M * THICKNESS_M;
    let tolerance = 1e-3 * r.mean + mass * 1e-3 / duration;
    for d in 0..2 {
        let balance = -on_hull[d] + water[d] - momentum_rate[d];
        assert!(
            balance.abs() < tolerance,
            "axis {d}: hull {} N + water {} N - momentum rate {} N = {balance} N (tolerance \
             {tolerance} N)",
            -on_hull[d],
            water[d],
            momentum_rate[d]
        );
    }
}
