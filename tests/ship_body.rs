//! The ship's rigid body in open water: held at its floating equilibrium (heave and pitch
//! free, the rest fixed, no speed) it stays there; displaced in heave (undamped) it oscillates
//! with the period 2 pi sqrt(m / (rho g A_wp)) of its hydrostatic stiffness (no added mass is
//! modelled), and in pitch with 2 pi sqrt(I_yy / (rho g V GM_L)), both within 2 %.

mod common;
use common::*;

use packice::hull::BulkerHull;
use packice::hydrostatics::Particulars;
use packice::math::{Real, Vector3};
use packice::scene::{DofMode, DofModes};
use packice::ship::ShipBody;

const RHO: Real = 999.1;

fn ship(damping: Real) -> (packice::hull::HullMesh, ShipBody) {
    let spec = paper_hull(60);
    let mesh = BulkerHull::build(&spec).unwrap().mesh;
    let modes = DofModes {
        surge: DofMode::Fixed,
        ..DofModes::default()
    };
    let body = ShipBody::floating_at_design(
        &mesh,
        Particulars {
            lpp_m: 4.82,
            beam_m: 0.72,
        },
        0.28,
        0.2475,
        RHO,
        modes,
        0.0,
        damping,
    );
    (mesh, body)
}

#[test]
fn ship_at_equilibrium_stays_there() {
    let (mesh, body) = ship(0.1);
    let mut s = body.at_rest(10.0);
    let s0 = s;
    for _ in 0..2000 {
        body.step(
            &mesh,
            &mut s,
            RHO,
            (Vector3::zeros(), Vector3::zeros()),
            1e-3,
        );
    }
    assert!((s.g - s0.g).norm() < 1e-6, "G moved {:?}", s.g - s0.g);
    assert!(s.angles.norm() < 1e-6, "turned {:?}", s.angles);
}

/// Period of the oscillation of `signal` (mean-crossing interval), s.
fn period(signal: &[(Real, Real)]) -> Real {
    let mean = signal.iter().map(|p| p.1).sum::<Real>() / signal.len() as Real;
    let ups: Vec<Real> = signal
        .windows(2)
        .filter(|w| w[0].1 < mean && w[1].1 >= mean)
        .map(|w| w[0].0)
        .collect();
    (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as Real
}

#[test]
fn heave_and_pitch_periods_follow_the_hydrostatic_stiffness() {
    let (mesh, body) = ship(0.0);
    let dt = 1e-3;
    let mut s = body.at_rest(10.0);
    s.g.z += 0.005;
    let mut heave = Vec::new();
    for k in 0..4000 {
        body.step(&mesh, &mut s, RHO, (Vector3::zeros(), Vector3::zeros()), dt);
        heave.push((k as Real * dt, s.g.z));
    }
    let expected = 2.0 * std::f64::consts::PI * (body.mass_kg / body.stiffness.x).sqrt();
    let got = period(&heave);
    assert!(
        ((got - expected) / expected).abs() < 0.02,
        "heave period {got} s, expected {expected} s"
    );

    let mut s = body.at_rest(10.0);
    s.angles.y = 0.005;
    let mut pitch = Vec::new();
    for k in 0..4000 {
        body.step(&mesh, &mut s, RHO, (Vector3::zeros(), Vector3::zeros()), dt);
        pitch.push((k as Real * dt, s.angles.y));
    }
    let expected = 2.0 * std::f64::consts::PI * (body.inertia.y / body.stiffness.z).sqrt();
    let got = period(&pitch);
    assert!(
        ((got - expected) / expected).abs() < 0.02,
        "pitch period {got} s, expected {expected} s"
    );
}
