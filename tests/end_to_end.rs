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

mod common;

use packice::fluid::floe_forces::HydroCoefficients;
use packice::geometry::OrientedRect;
use packice::hull::stl;
use packice::ice_field::{self, FieldSpec, GeneratedFloe};
use packice::math::{Point2, Vector2};
use packice::run::prepared::Prepared;
use packice::run::speed::{SpeedRun, run_speed};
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

[contact.ice_ice]
friction = 0.10
normal_restitution = 0.5
tangential_restitution = 0.5

[contact.ship_ice]
friction = 0.40
normal_restitution = 0.5
tangential_restitution = 0.5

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

/// Runs the scene `text` on `field` (generated from the scene, then changed by `edit`).
fn sail(text: &str, edit: impl FnOnce(&mut ice_field::IceField)) -> SpeedRun {
    let loaded = scene::parse(text, scene::SceneOrigin::Builtin("box-ship")).unwrap();
    let s = &loaded.scene;
    let hull = world::ship_hull(&loaded).unwrap().unwrap();
    let mut field = ice_field::generate(&FieldSpec::from_scene(s), s.seed).unwrap();
    edit(&mut field);
    let prepared = Prepared::new(s, &hull, &field).unwrap();
    run_speed(s, &hull, &field, &prepared, SPEED_MPS, None).unwrap()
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
