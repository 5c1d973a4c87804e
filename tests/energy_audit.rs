//! The energy audit of a run closes: on a short run of the built-in `quick` scene (its ship at
//! 1.304 m/s for 1.5 s: the bow meets the ice at 0.77 s), the hull's work on the ice equals
//! the change of the ice's kinetic and potential energy plus the contact law's damping,
//! friction and stiffening, the change of the contacts' stored energy, the water's share (drag
//! and the pressure gradient apart) and the kinetic energy put to sleep, each term computed on
//! its own (see
//! `packice::dem::energy`).
//!
//! The tolerance. The kick-drift-kick makes each half kick change the kinetic energy by
//! exactly the force times the mean velocity of the kick, and the work of the elastic forces
//! is a centred (second-order) sum. The one first-order term: the contact law's dashpots and
//! Coulomb slider act on the velocities after the first half kick, half a step before the
//! time of the force they make, so what the law says they take differs from the work their
//! forces do on the floes by a fraction of order dt / t_c of the energy passing through the
//! contacts (t_c the contact duration, the step being a safety factor f times t_c / 10:
//! dt / t_c = f / 10). The test asks for that bound with a coefficient of one,
//! |residual| <= (f / 10) (damping + friction + stiffening), and for the residual to shrink
//! as a first-order error does when the step is halved (measured: -0.46, -0.26, -0.13 % of
//! the ship's work at f = 0.8, 0.4, 0.2 over 2 s; about 0.15 of the bound). A dry impact of
//! two floes shows where that error comes from: with damping and friction its residual halves
//! with the step; elastic and frictionless, it is of higher order and hundreds of times
//! smaller.

mod common;

use packice::dem::contact_law::{DampingRule, MaterialPair, StiffnessModel};
use packice::dem::energy::EnergyAudit;
use packice::dem::floes::{FloeModel, FloeSimBuilder};
use packice::dem::spheres::SphereInteractions;
use packice::ice_field::{self, FieldSpec};
use packice::math::{Rotation, Vector3};
use packice::run::prepared::Prepared;
use packice::run::speed::run_speed;
use packice::run::speed_record::SpeedRun;
use packice::run::world;
use packice::scene::{self, OpenFraction};

/// The `quick` scene's ship at 1.304 m/s for `duration_s`, with step safety factor `factor`
/// (the scene's if `None`): the run and the factor.
fn quick(factor: Option<f64>, duration_s: f64) -> (SpeedRun, f64) {
    let mut loaded = scene::load("quick").unwrap();
    if let Some(f) = factor {
        loaded.scene.time.dt_safety_factor = OpenFraction::new(f).unwrap();
    }
    let s = &loaded.scene;
    let hull = world::ship_hull(&loaded).unwrap().unwrap();
    let field = ice_field::generate(&FieldSpec::from_scene(s), s.seed).unwrap();
    let prepared = Prepared::new(s, &hull, &field).unwrap();
    let run = run_speed(s, &hull, &field, &prepared, 1.304, Some(duration_s)).unwrap();
    (run, s.time.dt_safety_factor.get())
}

#[test]
fn the_energy_audit_of_a_short_quick_run_closes_to_its_first_order_error() {
    let mut fractions = Vec::new();
    for factor in [None, Some(0.2)] {
        let (run, f) = quick(factor, 1.5);
        let e = run.energy.expect("an energy audit");
        println!(
            "f = {f}: {} steps of {:.3e} s in {:.1} s\n{e:#?}",
            run.steps, run.dt_s, run.wall_s
        );
        assert!((e.to_s - 1.5).abs() < 2.0 * run.dt_s && e.from_s == 0.0);
        // The hull does work on the ice, and most of it is not stored.
        assert!(e.ship_work_j > 1.0, "ship work {} J", e.ship_work_j);
        // The pressure-gradient force of the flow around the hull works on the floes, and
        // the audit books it on its own (a closing audit that left it out would not close).
        assert!(e.pressure_j.abs() > 1e-4, "pressure {} J", e.pressure_j);
        let contacts = e.contact_damping_j + e.contact_friction_j + e.contact_stiffening_j;
        let bound = f / 10.0 * contacts;
        assert!(
            e.residual_j.abs() <= bound,
            "residual {:.3e} J over the bound {bound:.3e} J",
            e.residual_j
        );
        // What the integrator does besides the contacts (rotation splitting, coasting,
        // sleeping) is far smaller.
        let rest = e.residual_j - e.residual_contacts_j;
        assert!(rest.abs() <= 1e-3 * bound, "integration part {rest:.3e} J");
        fractions.push(e.residual_fraction);
    }
    // Half the step, about half the residual (a first-order error: 2; second order: 4). The
    // two runs follow different paths through the field, so the ratio is not exactly 2
    // (measured 1.67 here, 1.77 and 2.0 over 2 s).
    let ratio = fractions[0] / fractions[1];
    println!("residual fractions {fractions:?}, ratio {ratio:.2}");
    assert!((1.3..=3.0).contains(&ratio), "ratio {ratio}");
}

/// Two floes meeting off-centre and obliquely (one spinning, one turned), with friction 0.3,
/// restitution 0.5, no gravity, water or hull, stepped with `dt` for 0.1 s (the contact is
/// over by then): the audit from the start to the end, and dt over the shortest contact
/// duration of the pair (the one the stable step is made from).
fn oblique_impact(
    model: FloeModel,
    dt: f64,
    restitution: f64,
    friction: f64,
) -> (EnergyAudit, f64) {
    let mut b = FloeSimBuilder::new().model(model);
    b.floe(
        Vector3::new(-0.07, 0.02, 0.0),
        Rotation::identity(),
        Vector3::new(0.25, 0.1, 0.0),
        Vector3::new(0.0, 0.0, 2.0),
        Vector3::new(0.1, 0.1, 0.02),
        917.0,
    );
    b.floe(
        Vector3::new(0.07, -0.02, 0.0),
        Rotation::from_axis_angle(&Vector3::z_axis(), 0.3),
        Vector3::new(-0.25, 0.0, 0.0),
        Vector3::zeros(),
        Vector3::new(0.1, 0.1, 0.02),
        917.0,
    );
    let pair = MaterialPair::new(
        StiffnessModel::HertzMindlin,
        common::ICE,
        common::ICE,
        friction,
        restitution,
        restitution,
        DampingRule::Calibrated,
    );
    let inter = SphereInteractions {
        sphere_sphere: pair,
        sphere_wall: pair,
        walls: vec![],
        gravity: Vector3::zeros(),
    };
    let mut sim = b.build(inter, Vector3::zeros(), None, 0.002, dt);
    let t_c = sim.step_limits(2e8, 0.3, 0.5).contact_s;
    let start = sim.energy_snapshot();
    sim.run((0.1 / dt).round() as usize).unwrap();
    (
        EnergyAudit::between(&start, &sim.energy_snapshot()),
        dt / t_c,
    )
}

/// Where the first-order error comes from: with damping and friction the residual halves with
/// the step and stays within (dt / t_c) of the dissipated energy; without them (e = 1, no
/// friction) it is of higher order and hundreds of times smaller.
#[test]
fn a_dry_impact_closes_to_first_order_in_the_step_from_its_dissipation() {
    let steps = [8e-6, 4e-6, 2e-6];
    for model in [FloeModel::Composite, FloeModel::RoundedPlate] {
        let mut damped = Vec::new();
        for dt in steps {
            let (e, dt_over_tc) = oblique_impact(model, dt, 0.5, 0.3);
            println!("{model:?}, dt {dt:e} = {dt_over_tc:.3} t_c: {e:#?}");
            // Nothing else takes energy here.
            assert!(e.ship_work_j == 0.0 && e.water_j == 0.0 && e.potential_change_j == 0.0);
            assert!(e.kinetic_change_j < 0.0 && e.contact_damping_j > 0.0);
            assert!(e.contact_friction_j > 0.0, "the floes slide");
            let dissipated = e.contact_damping_j + e.contact_friction_j + e.contact_stiffening_j;
            assert!(
                e.residual_j.abs() <= dt_over_tc * dissipated,
                "{model:?}, dt {dt:e}: residual {:.3e} J, dissipated {dissipated:.3e} J",
                e.residual_j
            );
            damped.push(e.residual_j);
        }
        let elastic: Vec<f64> = steps
            .iter()
            .map(|&dt| oblique_impact(model, dt, 1.0, 0.0).0.residual_j)
            .collect();
        println!("{model:?}: residuals {damped:?}; elastic, frictionless {elastic:?}");
        for k in 0..2 {
            let ratio = damped[k] / damped[k + 1];
            assert!((1.8..=2.2).contains(&ratio), "{model:?}: ratio {ratio}");
        }
        for (d, e) in damped.iter().zip(&elastic) {
            assert!(
                e.abs() < 0.01 * d.abs(),
                "{model:?}: elastic {e:e}, damped {d:e}"
            );
        }
        assert!(
            elastic[2].abs() < elastic[0].abs() / 4.0,
            "{model:?}: {elastic:?}"
        );
    }
}
