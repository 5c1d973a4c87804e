//! Fluid forces on floes (one-way, paper §1.3):
//! - a floe at rest at its floating equilibrium in still water stays there (drift below
//!   1e-4 m over 10 s), composite and rounded plate;
//! - a floe dropped from above the water settles, level, to the centre height
//!   h/2 - (rho_ice / rho_water) h;
//! - the drag on a floe held in a uniform current is the formula's
//!   1/2 rho (C_d A_edge + C_f A_bottom) U^2 with the submerged fraction rho_ice / rho_water;
//! - a free floe in the current is carried at the current's speed;
//! - the pressure-gradient force: a floe at rest under a uniformly sloped surface of still
//!   water is pushed down the slope by rho_w g V_s |slope| (V_s its submerged volume), and a
//!   floating floe in a uniformly accelerating current keeps up with it (rho_w V_s = m: the
//!   water's push gives it the water's acceleration), where drag alone leaves it behind;
//! - the heave period with the added mass: 2 pi sqrt((m + m_a) / k), k = rho_w g a b.

use packice::dem::contact_law::{DampingRule, Elastic, MaterialPair, StiffnessModel};
use packice::dem::floes::{ExternalForces, FloeModel, FloeSim, FloeSimBuilder};
use packice::dem::spheres::SphereInteractions;
use packice::fluid::floe_forces::{FloeFluidForces, HydroCoefficients};
use packice::fluid::sampled::{SampledField, ShipFrameFlow};
use packice::fluid::ship_grid::ShipGrid;
use packice::fluid::{AcceleratingCurrent, FlowField, StillWater, UniformCurrent};
use packice::math::{GRAVITY_MPS2, Real, Rotation, Vector2, Vector3};

const RHO_W: Real = 999.1;
const RHO_I: Real = 917.0;
const H: Real = 0.02;

fn floe(model: FloeModel, x: Vector3, q: Rotation) -> FloeSim {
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
    let mut b = FloeSimBuilder::new().model(model);
    b.floe(
        x,
        q,
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(0.125, 0.1, H),
        RHO_I,
    );
    let inter = SphereInteractions {
        sphere_sphere: p,
        sphere_wall: p,
        walls: vec![],
        gravity: Vector3::zeros(),
    };
    b.build(
        inter,
        Vector3::new(0.0, 0.0, -GRAVITY_MPS2),
        None,
        0.002,
        2e-4,
    )
}

fn floating_z() -> Real {
    0.5 * H - RHO_I / RHO_W * H
}

#[test]
fn floe_at_floating_equilibrium_stays_at_rest_in_still_water() {
    for model in [FloeModel::Composite, FloeModel::RoundedPlate] {
        let x0 = Vector3::new(1.0, 0.5, floating_z());
        let mut sim = floe(
            model,
            x0,
            Rotation::from_axis_angle(&Vector3::z_axis(), 0.7),
        );
        let water = FloeFluidForces::new(&sim, StillWater, RHO_W, HydroCoefficients::default());
        for _ in 0..(10.0 / sim.dt) as usize {
            sim.step_with(&water).unwrap();
        }
        let drift = (sim.bodies.x[0] - x0).norm();
        assert!(drift < 1e-4, "{model:?}: drifted {drift} m in 10 s");
    }
}

#[test]
fn dropped_floe_settles_level_at_the_floating_draft() {
    for model in [FloeModel::Composite, FloeModel::RoundedPlate] {
        let tilt = Rotation::from_axis_angle(&Vector3::x_axis(), 0.05);
        let mut sim = floe(model, Vector3::new(0.0, 0.0, 0.05), tilt);
        let water = FloeFluidForces::new(&sim, StillWater, RHO_W, HydroCoefficients::default());
        for _ in 0..(5.0 / sim.dt) as usize {
            sim.step_with(&water).unwrap();
        }
        let z = sim.bodies.x[0].z;
        assert!(
            (z - floating_z()).abs() < 1e-4,
            "{model:?}: settled at {z}, draft formula {}",
            floating_z()
        );
        let normal = sim.bodies.q[0] * Vector3::z();
        assert!(
            normal.z > 1.0 - 1e-6,
            "{model:?}: not level, normal {normal:?}"
        );
        assert!(
            sim.bodies.v[0].z.abs() < 1e-4,
            "{model:?}: still heaving at {:?}",
            sim.bodies.v[0]
        );
    }
}

#[test]
fn drag_in_a_uniform_current_is_the_formula() {
    let (a, b) = (0.125, 0.1);
    let u = 0.2;
    let c = HydroCoefficients::default();
    for model in [FloeModel::Composite, FloeModel::RoundedPlate] {
        let sim = floe(
            model,
            Vector3::new(0.0, 0.0, floating_z()),
            Rotation::identity(),
        );
        let current = UniformCurrent {
            velocity: Vector3::new(u, 0.0, 0.0),
        };
        let water = FloeFluidForces::new(&sim, current, RHO_W, c);
        let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
        water.add(&sim.bodies, 0, 0.0, &mut f, &mut t);
        let fraction = RHO_I / RHO_W;
        let expected_x = 0.5
            * RHO_W
            * (c.form_drag * fraction * H * b + c.skin_friction * a * b * fraction)
            * u
            * u;
        let weight = RHO_I * a * b * H * GRAVITY_MPS2;
        assert!(
            ((f.x - expected_x) / expected_x).abs() < 1e-9,
            "{model:?}: drag {} N, formula {expected_x} N",
            f.x
        );
        assert!(
            ((f.z - weight) / weight).abs() < 1e-12,
            "{model:?}: buoyancy {} N, weight {weight} N",
            f.z
        );
        // No side force; the bottom friction, below the centre of mass, pitches the floe only.
        assert!(
            f.y.abs() < 1e-12 && t.x.abs() < 1e-12 && t.z.abs() < 1e-12,
            "{f:?} {t:?}"
        );
        assert!(
            t.y < 0.0,
            "a current along +x pitches the bow (+x) down: {t:?}"
        );
    }
}

#[test]
fn a_free_floe_is_carried_towards_the_current_speed_as_quadratic_drag_says() {
    // Floe at rest in a current U along its length: m du/dt = k (U - u)^2 with
    // k = 1/2 rho (C_d f h b + C_f f a b), f = rho_i/rho_w, so the lag is U / (1 + k U t / m).
    let (a, b) = (0.125, 0.1);
    let u = 0.2;
    let c = HydroCoefficients::default();
    let mut sim = floe(
        FloeModel::RoundedPlate,
        Vector3::new(0.0, 0.0, floating_z()),
        Rotation::identity(),
    );
    let current = UniformCurrent {
        velocity: Vector3::new(u, 0.0, 0.0),
    };
    let water = FloeFluidForces::new(&sim, current, RHO_W, c);
    let t = 5.0;
    for _ in 0..(t / sim.dt) as usize {
        sim.step_with(&water).unwrap();
    }
    let f = RHO_I / RHO_W;
    let k = 0.5 * RHO_W * (c.form_drag * f * H * b + c.skin_friction * f * a * b);
    let m = RHO_I * a * b * H;
    let expected = u / (1.0 + k * u * t / m);
    let lag = u - sim.bodies.v[0].x;
    assert!(
        ((lag - expected) / expected).abs() < 0.02,
        "lag {lag} m/s, quadratic drag says {expected} m/s"
    );
}

/// Still water whose surface rises by `slope` (d eta/dx, d eta/dy) through the origin, as a
/// recorded flow (the free-surface flows' route to the pressure gradient: the sampled heights'
/// slope).
fn sloped_still_water(slope: Vector2) -> ShipFrameFlow {
    let grid = ShipGrid::symmetric(-2.0, 2.0, 2.0, 0.1);
    let n = grid.len();
    let surface_z = (0..n)
        .map(|k| {
            let (x, y) = grid.node(k);
            Some(slope.x * x + slope.y * y)
        })
        .collect();
    ShipFrameFlow {
        field: SampledField {
            grid,
            velocity: vec![Some(Vector3::zeros()); n],
            surface_z,
            mirrored: false,
        },
        origin: Vector2::zeros(),
        t0: 0.0,
        velocity: Vector2::zeros(),
        wake_speed_mps: 0.0,
    }
}

#[test]
fn a_floe_at_rest_under_a_sloped_surface_is_pushed_down_the_slope() {
    let slope = Vector2::new(0.01, -0.004);
    let flow = sloped_still_water(slope);
    // The flow's own acceleration: -g grad eta (exact for a planar surface).
    let a = flow.water_acceleration(&Vector3::new(0.3, 0.2, 0.0), 0.0);
    assert!((a.x + GRAVITY_MPS2 * slope.x).abs() < 1e-12, "{a:?}");
    assert!((a.y + GRAVITY_MPS2 * slope.y).abs() < 1e-12, "{a:?}");
    for model in [FloeModel::Composite, FloeModel::RoundedPlate] {
        for on in [true, false] {
            let sim = floe(
                model,
                Vector3::new(0.0, 0.0, floating_z()),
                Rotation::identity(),
            );
            let c = HydroCoefficients {
                pressure_gradient: on,
                ..HydroCoefficients::default()
            };
            let water = FloeFluidForces::new(&sim, sloped_still_water(slope), RHO_W, c);
            let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
            water.add(&sim.bodies, 0, 0.0, &mut f, &mut t);
            // Level at the centre's height, the surface at the centre at 0: the submerged
            // volume is the floating one, (rho_i / rho_w) a b h, to first order exactly (the
            // surface is planar).
            let v_s = RHO_I / RHO_W * 0.125 * 0.1 * H;
            let expected = if on {
                -RHO_W * GRAVITY_MPS2 * v_s * slope
            } else {
                Vector2::zeros()
            };
            let got = Vector2::new(f.x, f.y);
            assert!(
                (got - expected).norm() < 1e-9 * (1.0 + expected.norm()),
                "{model:?}, pressure gradient {on}: {got:?} against {expected:?}"
            );
        }
    }
}

/// A level rounded plate released 1 mm below its floating height in still water, with or
/// without its added mass, and the water's forces on it.
fn released_1mm_below_floating(added_mass: bool) -> (FloeSim, FloeFluidForces<StillWater>) {
    let mut sim = floe(
        FloeModel::RoundedPlate,
        Vector3::new(0.0, 0.0, floating_z() - 1e-3),
        Rotation::identity(),
    );
    let c = HydroCoefficients {
        added_mass,
        ..HydroCoefficients::default()
    };
    let water = FloeFluidForces::new(&sim, StillWater, RHO_W, c);
    water.apply_added_mass(&mut sim);
    (sim, water)
}

/// Heave periods of a floe released 1 mm below its floating height: the mean time between
/// the first five upward crossings of that height.
fn heave_period(added_mass: bool) -> Real {
    let (mut sim, water) = released_1mm_below_floating(added_mass);
    let mut ups = Vec::new();
    while ups.len() < 5 && sim.time < 5.0 {
        let z0 = sim.bodies.x[0].z - floating_z();
        sim.step_with(&water).unwrap();
        let z1 = sim.bodies.x[0].z - floating_z();
        if z0 < 0.0 && z1 >= 0.0 {
            // Linear between the two steps.
            ups.push(sim.time - sim.dt * z1 / (z1 - z0));
        }
    }
    assert_eq!(ups.len(), 5, "added mass {added_mass}: {ups:?}");
    (ups[4] - ups[0]) / 4.0
}

#[test]
fn the_heave_period_is_that_of_the_floe_and_its_added_mass_on_the_waterplane_stiffness() {
    let (a, b) = (0.125, 0.1);
    let m = RHO_I * a * b * H;
    let k = RHO_W * GRAVITY_MPS2 * a * b;
    // b/a = 1.25: C_A = 0.642 (DNV-RP-C205 Table A-2); half of it below a free surface.
    let m_a = 0.5 * RHO_W * 0.642 * std::f64::consts::FRAC_PI_4 * b * b * a;
    let added = packice::fluid::floe_forces::added_mass(RHO_W, a, b, RHO_I / RHO_W * H);
    assert!((added.z - m_a).abs() < 1e-12 * m_a, "{added:?}");
    // The linear damping is 0.1 of critical for the floe with its added mass: the damped
    // periods.
    let period = |mass: Real| {
        let zeta: Real = 0.1;
        2.0 * std::f64::consts::PI * (mass / k).sqrt() / (1.0 - zeta * zeta).sqrt()
    };
    let (with, without) = (heave_period(true), heave_period(false));
    println!(
        "heave period {with:.4} s with the added mass ({:.4} s expected), {without:.4} s \
         without ({:.4} s)",
        period(m + m_a),
        period(m)
    );
    assert!((with / period(m + m_a) - 1.0).abs() < 0.01, "{with} s");
    assert!((without / period(m) - 1.0).abs() < 0.01, "{without} s");
}

/// The ratio of the depths below the floating height of the first two troughs of a floe
/// released 1 mm below it.
fn heave_trough_ratio(added_mass: bool) -> Real {
    let (mut sim, water) = released_1mm_below_floating(added_mass);
    let (mut troughs, mut deepest, mut rising) = (vec![1e-3], 0.0 as Real, false);
    while troughs.len() < 2 && sim.time < 5.0 {
        sim.step_with(&water).unwrap();
        let z = sim.bodies.x[0].z - floating_z();
        if z > 0.0 {
            rising = true;
        } else if rising {
            deepest = deepest.max(-z);
            if sim.bodies.v[0].z > 0.0 {
                troughs.push(deepest);
            }
        }
    }
    troughs[1] / troughs[0]
}

#[test]
fn the_linear_heave_damping_is_its_fraction_of_critical_with_or_without_the_added_mass() {
    // Free decay at zeta = 0.1: a trough a period after the last is exp(-2 pi zeta /
    // sqrt(1 - zeta^2)) = 0.532 as deep, whatever the mass (the vertical drag's quadratic
    // term damps a little more at 1 mm, the water forces held over a few steps a little
    // less). Before the damping counted the added mass, its zeta was 0.1 sqrt(m / (m + m_a))
    // = 0.068 with it: 0.65.
    let zeta: Real = 0.1;
    let expected = (-2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    for added_mass in [true, false] {
        let ratio = heave_trough_ratio(added_mass);
        println!("added mass {added_mass}: trough ratio {ratio:.4} (linear alone {expected:.4})");
        assert!(
            (ratio - expected).abs() < 0.03,
            "added mass {added_mass}: {ratio}"
        );
    }
}

#[test]
fn a_floating_floe_keeps_up_with_a_uniformly_accelerating_current() {
    let current = AcceleratingCurrent {
        velocity: Vector3::new(0.05, 0.0, 0.0),
        acceleration: Vector3::new(0.2, 0.1, 0.0),
    };
    let t_end = 1.0;
    let mut lag = Vec::new();
    // (pressure gradient, added mass)
    for (on, added_mass) in [(true, true), (true, false), (false, false), (false, true)] {
        let mut sim = floe(
            FloeModel::RoundedPlate,
            Vector3::new(0.0, 0.0, floating_z()),
            Rotation::identity(),
        );
        sim.bodies.v[0] = current.velocity;
        let c = HydroCoefficients {
            pressure_gradient: on,
            added_mass,
            ..HydroCoefficients::default()
        };
        let water = FloeFluidForces::new(&sim, current, RHO_W, c);
        water.apply_added_mass(&mut sim);
        for _ in 0..(t_end / sim.dt).round() as usize {
            sim.step_with(&water).unwrap();
        }
        let u = current.velocity + current.acceleration * sim.time;
        lag.push((u - sim.bodies.v[0]).xy().norm());
    }
    // With the push: no lag but the integrator's (1.3e-6 m/s measured with the added mass,
    // whose share of the push is held over a step while the water speeds up), with or without
    // the added mass ((m + m_a) dv/dt = rho V a + m_a a = (m + m_a) a).
    assert!(
        lag[0] < 1e-5,
        "lag {} m/s with the pressure gradient",
        lag[0]
    );
    assert!(
        lag[1] < 1e-5,
        "lag {} m/s with the pressure gradient",
        lag[1]
    );
    // Drag alone: the floe is dragged along behind the water (0.22 m/s gained in 1 s); the
    // added mass's share of the push alone takes it some of the way.
    assert!(lag[2] > 0.05, "lag {} m/s with drag alone", lag[2]);
    assert!(
        lag[3] < 0.9 * lag[2],
        "lag {} m/s with the added mass",
        lag[3]
    );
}
