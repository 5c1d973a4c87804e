//! The contact law (paper Eq. 5-7) on impacts with known answers:
//! - normal restitution of a sphere-sphere and a sphere-wall impact is the e asked for
//!   (0.5) within 2 %, for Hertz-Mindlin (Tsuji damping) and linear spring-dashpot;
//! - an elastic (e = 1) Hertz impact lasts 2.868 (m*^2 / (R* Y*^2 v))^(1/5) within 5 %;
//! - many elastic, frictionless collisions in a closed box keep the kinetic energy to 1 %;
//! - the normal force is never attractive;
//! - free spheres colliding with friction and damping keep their momentum and angular
//!   momentum to rounding (each pair is evaluated once, its reaction added to the other);
//! - a contact that breaks leaves no tangential spring behind.

use packice::dem::contact_law::{
    ContactGeometry, DampingRule, Elastic, MaterialPair, StiffnessModel, contact_force,
};
use packice::dem::sphere_sim::SphereSim;
use packice::dem::spheres::{SphereInteractions, SphereSet};
use packice::dem::timestep::{StepLimits, hertz_contact_time, linear_contact_time, rayleigh_time};
use packice::dem::walls::Wall;
use packice::math::{Point3, Real, Vector3};

const R: Real = 0.01;
const RHO: Real = 917.0;
const ICE: Elastic = Elastic {
    youngs_modulus_pa: 2e8,
    poisson_ratio: 0.3,
};

fn pair(model: StiffnessModel, e: Real, mu: Real) -> MaterialPair {
    MaterialPair::new(model, ICE, ICE, mu, e, e, DampingRule::Calibrated)
}

fn linear() -> StiffnessModel {
    StiffnessModel::Linear {
        normal_n_per_m: 2.0e4,
        tangential_n_per_m: 2.0e4 * 2.0 / 7.0,
    }
}

fn sim(spheres: SphereSet, pair: MaterialPair, walls: Vec<Wall>, dt: Real) -> SphereSim {
    let inter = SphereInteractions {
        sphere_sphere: pair,
        sphere_wall: pair,
        walls,
        gravity: Vector3::zeros(),
    };
    SphereSim::new(spheres, inter, 0.002, dt)
}

/// A reproducible stream of numbers in [-0.5, 0.5) from `seed` (a 64-bit LCG).
fn uniform(mut seed: u64) -> impl FnMut() -> Real {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as Real / (1u64 << 53) as Real - 0.5
    }
}

/// Two spheres approaching head-on at +-v/2: returns (restitution, contact duration).
fn head_on(pair: MaterialPair, v: Real, dt: Real) -> (Real, Real) {
    let mut s = SphereSet::default();
    s.push(
        Vector3::new(-R - 1e-4, 0.0, 0.0),
        Vector3::new(0.5 * v, 0.0, 0.0),
        Vector3::zeros(),
        R,
        RHO,
    );
    s.push(
        Vector3::new(R + 1e-4, 0.0, 0.0),
        Vector3::new(-0.5 * v, 0.0, 0.0),
        Vector3::zeros(),
        R,
        RHO,
    );
    let mut sim = sim(s, pair, vec![], dt);
    let mut in_contact = 0usize;
    for _ in 0..200_000 {
        sim.step().unwrap();
        let gap = (sim.spheres.x[1] - sim.spheres.x[0]).norm() - 2.0 * R;
        if gap < 0.0 {
            in_contact += 1;
        } else if in_contact > 0 {
            break;
        }
    }
    let v_after = sim.spheres.v[1].x - sim.spheres.v[0].x;
    (v_after / v, in_contact as Real * dt)
}

/// A sphere hitting the floor at speed v: restitution.
fn on_floor(pair: MaterialPair, v: Real, dt: Real) -> Real {
    let mut s = SphereSet::default();
    s.push(
        Vector3::new(0.0, 0.0, R + 1e-4),
        Vector3::new(0.0, 0.0, -v),
        Vector3::zeros(),
        R,
        RHO,
    );
    let floor = Wall {
        point: Point3::origin(),
        normal: Vector3::z(),
    };
    let mut sim = sim(s, pair, vec![floor], dt);
    let mut touched = false;
    for _ in 0..200_000 {
        sim.step().unwrap();
        let gap = sim.spheres.x[0].z - R;
        touched |= gap < 0.0;
        if touched && gap > 0.0 {
            break;
        }
    }
    sim.spheres.v[0].z / v
}

#[test]
fn restitution_of_sphere_sphere_and_sphere_wall_impacts_is_within_2_percent() {
    let dt = 0.02 * rayleigh_time(R, RHO, ICE.youngs_modulus_pa, ICE.poisson_ratio);
    for model in [StiffnessModel::HertzMindlin, linear()] {
        for v in [0.1, 1.0, 3.0] {
            let p = pair(model, 0.5, 0.0);
            let (e, _) = head_on(p, v, dt);
            assert!(
                (e - 0.5).abs() <= 0.01,
                "{model:?}, v = {v}: sphere-sphere e = {e}"
            );
            let e_wall = on_floor(p, v, dt);
            assert!(
                (e_wall - 0.5).abs() <= 0.01,
                "{model:?}, v = {v}: sphere-wall e = {e_wall}"
            );
        }
    }
}

#[test]
fn textbook_tsuji_damping_rebounds_livelier_than_asked() {
    // The LIGGGHTS-compatible rule: e = 0.5 asked, about 0.55 obtained with Hertz springs.
    let dt = 0.02 * rayleigh_time(R, RHO, ICE.youngs_modulus_pa, ICE.poisson_ratio);
    let p = MaterialPair::new(
        StiffnessModel::HertzMindlin,
        ICE,
        ICE,
        0.0,
        0.5,
        0.5,
        DampingRule::Tsuji,
    );
    let (e, _) = head_on(p, 1.0, dt);
    assert!(e > 0.53 && e < 0.57, "e = {e}");
    assert!((p.normal_restitution() - e).abs() < 0.005);
}

#[test]
fn restitution_holds_at_the_automatic_step() {
    // When the contact duration binds, the automatic step takes a contact in 50 steps: the
    // rebound must be the one asked for within 1 % (measured: Hertz 0.4970, linear 0.5012;
    // at 20 steps 0.4923 and 0.5100, at 10 steps 0.4790 and 0.5318).
    let m = RHO * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    for (model, v) in [(StiffnessModel::HertzMindlin, 2.0), (linear(), 1.0)] {
        let p = pair(model, 0.5, 0.0);
        let contact = p.contact_time(0.5 * m, 0.5 * R, v);
        let dt = StepLimits::new(Real::INFINITY, contact).automatic(0.2);
        assert!((dt - contact / 50.0).abs() < 1e-18);
        let (e, _) = head_on(p, v, dt);
        assert!((e - 0.5).abs() < 0.005, "{model:?}: e = {e}");
    }
}

#[test]
fn elastic_hertz_impact_lasts_as_long_as_theory_says() {
    let dt = 0.01 * rayleigh_time(R, RHO, ICE.youngs_modulus_pa, ICE.poisson_ratio);
    let p = pair(StiffnessModel::HertzMindlin, 1.0, 0.0);
    let m = RHO * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    for v in [0.2, 2.0] {
        let (e, duration) = head_on(p, v, dt);
        assert!((e - 1.0).abs() < 1e-3, "elastic impact e = {e}");
        let theory = hertz_contact_time(0.5 * m, 0.5 * R, p.y_star(), v);
        assert!(
            ((duration - theory) / theory).abs() < 0.05,
            "v = {v}: contact lasted {duration:e} s, theory {theory:e} s"
        );
    }
    // And the linear contact lasts pi sqrt(m*/k).
    let (_, duration) = head_on(pair(linear(), 1.0, 0.0), 1.0, dt);
    let theory = linear_contact_time(0.5 * m, 2.0e4);
    assert!(
        ((duration - theory) / theory).abs() < 0.05,
        "{duration:e} vs {theory:e}"
    );
}

#[test]
fn elastic_frictionless_collisions_in_a_box_keep_the_kinetic_energy() {
    // 6 x 6 x 6 spheres with random velocities in a closed box, e = 1, mu = 0: hundreds of
    // sphere-sphere and wall collisions; kinetic energy must stay within 1 %.
    let mut s = SphereSet::default();
    let mut rnd = uniform(12345);
    let spacing = 3.0 * R;
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                let x = Vector3::new(i as Real, j as Real, k as Real) * spacing
                    + Vector3::repeat(2.0 * R);
                let v = Vector3::new(rnd(), rnd(), rnd());
                s.push(x, v, Vector3::zeros(), R, RHO);
            }
        }
    }
    let side = 6.0 * spacing + 2.0 * R;
    let mut walls = Wall::open_box(Point3::origin(), Point3::new(side, side, side));
    walls.push(Wall {
        point: Point3::new(side, side, side),
        normal: -Vector3::z(),
    });
    let p = pair(StiffnessModel::HertzMindlin, 1.0, 0.0);
    let dt = 0.05 * rayleigh_time(R, RHO, ICE.youngs_modulus_pa, ICE.poisson_ratio);
    let mut sim = sim(s, p, walls, dt);
    let e0 = sim.spheres.translational_energy() + sim.spheres.rotational_energy();
    let mut collisions = 0;
    for _ in 0..20_000 {
        sim.step().unwrap();
        collisions += sim.stats.sphere_contacts;
    }
    sim.synchronize();
    let e1 = sim.spheres.translational_energy() + sim.spheres.rotational_energy();
    assert!(collisions > 1000, "only {collisions} contact-steps");
    assert!(((e1 - e0) / e0).abs() < 0.01, "kinetic energy {e0} -> {e1}");
}

#[test]
fn colliding_spheres_keep_momentum_and_angular_momentum() {
    // A spinning, converging cloud of 5 x 5 x 5 spheres, no walls and no gravity, with
    // friction and damping: only pair contacts act, so the total momentum and the angular
    // momentum about the origin (orbital and spin) are constants of the motion, and the
    // leapfrog keeps them to rounding.
    let mut s = SphereSet::default();
    let mut rnd = uniform(777);
    let spacing = 2.3 * R;
    for i in 0..5 {
        for j in 0..5 {
            for k in 0..5 {
                let x = (Vector3::new(i as Real, j as Real, k as Real) - Vector3::repeat(2.0))
                    * spacing;
                let v = -x * 20.0
                    + Vector3::new(-x.y, x.x, 0.0) * 30.0
                    + Vector3::new(rnd(), rnd(), rnd()) * 0.2;
                let w = Vector3::new(rnd(), rnd(), rnd()) * 50.0;
                s.push(x, v, w, R, RHO);
            }
        }
    }
    let momentum = |s: &SphereSet| -> Vector3 { (0..s.len()).map(|i| s.v[i] * s.mass[i]).sum() };
    let angular = |s: &SphereSet| -> Vector3 {
        (0..s.len())
            .map(|i| s.x[i].cross(&(s.v[i] * s.mass[i])) + s.w[i] * s.inertia(i))
            .sum()
    };
    // Scales of the sums, for the relative rounding.
    let scale = |s: &SphereSet| -> (Real, Real) {
        (0..s.len()).fold((0.0, 0.0), |(p, l), i| {
            let mv = s.mass[i] * s.v[i].norm();
            (
                p + mv,
                l + mv * s.x[i].norm() + s.inertia(i) * s.w[i].norm(),
            )
        })
    };
    let (p_scale, l_scale) = scale(&s);
    let (p0, l0) = (momentum(&s), angular(&s));
    let p = pair(StiffnessModel::HertzMindlin, 0.5, 0.4);
    let dt = 0.05 * rayleigh_time(R, RHO, ICE.youngs_modulus_pa, ICE.poisson_ratio);
    let mut sim = sim(s, p, vec![], dt);
    let mut contact_steps = 0;
    for _ in 0..4000 {
        sim.step().unwrap();
        contact_steps += sim.stats.sphere_contacts;
    }
    sim.synchronize();
    let (p1, l1) = (momentum(&sim.spheres), angular(&sim.spheres));
    assert!(contact_steps > 10_000, "only {contact_steps} contact-steps");
    assert!(
        (p1 - p0).norm() < 1e-12 * p_scale,
        "momentum {p0:?} -> {p1:?} (scale {p_scale:e})"
    );
    assert!(
        (l1 - l0).norm() < 1e-12 * l_scale,
        "angular momentum {l0:?} -> {l1:?} (scale {l_scale:e})"
    );
}

#[test]
fn a_contact_that_breaks_leaves_no_tangential_history() {
    // Two spheres touching, sliding past each other as they separate: the spring stretches
    // while they touch and is cleared in the step they part (a pair's one slot, in the
    // lower sphere's row). Elastic (e = 1), so that the normal force, and with it the
    // Coulomb cap on the spring, lasts until they part.
    let mut s = SphereSet::default();
    s.push(Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), R, RHO);
    s.push(
        Vector3::new(2.0 * R - 1e-5, 0.0, 0.0),
        Vector3::new(0.05, 0.2, 0.0),
        Vector3::zeros(),
        R,
        RHO,
    );
    let p = pair(StiffnessModel::HertzMindlin, 1.0, 0.3);
    let dt = 0.05 * rayleigh_time(R, RHO, ICE.youngs_modulus_pa, ICE.poisson_ratio);
    let mut sim = sim(s, p, vec![], dt);
    let (mut stretched, mut parted) = (false, false);
    for _ in 0..100_000 {
        sim.step().unwrap();
        let slot = sim.list.offsets[0];
        assert_eq!(
            sim.list.index[slot], 1,
            "the pair is listed in sphere 0's row"
        );
        let history = sim.list.history[slot];
        if (sim.spheres.x[1] - sim.spheres.x[0]).norm() < 2.0 * R {
            stretched |= history != Vector3::zeros();
        } else {
            assert_eq!(history, Vector3::zeros(), "the spring outlived the contact");
            parted = true;
            break;
        }
    }
    assert!(
        stretched && parted,
        "stretched {stretched}, parted {parted}"
    );
}

#[test]
fn normal_force_is_never_attractive() {
    // Separating fast at a tiny overlap: the damping term would pull, the law gives zero.
    let p = pair(StiffnessModel::HertzMindlin, 0.1, 0.5);
    let g = ContactGeometry {
        normal: Vector3::x(),
        overlap: 1e-9,
        r_star: 0.5 * R,
        m_star: 1e-3,
    };
    let mut history = Vector3::zeros();
    let c = contact_force(&p, &g, Vector3::new(5.0, 0.0, 0.0), &mut history, 1e-6);
    assert_eq!(c.normal_n, 0.0);
    assert!(c.force.x >= 0.0);
}

#[test]
fn tangential_force_is_capped_by_coulomb_friction() {
    let p = pair(StiffnessModel::HertzMindlin, 0.5, 0.4);
    let g = ContactGeometry {
        normal: Vector3::z(),
        overlap: 1e-5,
        r_star: 0.5 * R,
        m_star: 1e-3,
    };
    let mut history = Vector3::zeros();
    let mut last = None;
    for _ in 0..1000 {
        last = Some(contact_force(
            &p,
            &g,
            Vector3::new(1.0, 0.0, 0.0),
            &mut history,
            1e-5,
        ));
    }
    let c = last.unwrap();
    let tangential = (c.force - Vector3::z() * c.force.z).norm();
    assert!(c.sliding);
    assert!((tangential - 0.4 * c.normal_n).abs() < 1e-9 * c.normal_n);
    assert!(c.force.x < 0.0, "friction opposes the sliding");
}
