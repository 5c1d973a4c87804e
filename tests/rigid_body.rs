//! Torque-free spin of a thin plate (the floe shape, 0.15 x 0.075 x 0.02 m, principal moments
//! in the ratio 1 : 3.3 : 4.0) started about a tilted axis, which tumbles: the symplectic
//! splitting must keep the world angular momentum (exactly, up to rounding) and the kinetic
//! energy (no drift: within 1e-4 after 100 000 steps of a tenth of the fastest period).

use packice::dem::bodies::{BodySet, box_inertia, drift};
use packice::math::{Real, Rotation, Vector3};

#[test]
fn torque_free_plate_keeps_angular_momentum_and_energy() {
    let (a, b, h) = (0.15, 0.075, 0.02);
    let mass = 917.0 * a * b * h;
    let inertia = box_inertia(mass, a, b, h);
    let mut bodies = BodySet::default();
    // Spin mostly about the intermediate axis (unstable: the plate tumbles), plus the others.
    let w0 = Vector3::new(0.3, 20.0, 0.5);
    bodies.push(
        Vector3::zeros(),
        Rotation::from_euler_angles(0.2, -0.4, 1.0),
        Vector3::new(0.1, 0.0, 0.0),
        w0,
        mass,
        inertia,
    );
    let l0 = bodies.l[0];
    let e0 = bodies.rotational_energy();
    let dt = 0.1 / w0.norm();
    let mut min_e: Real = e0;
    let mut max_e: Real = e0;
    let mut turned = false;
    let axis0 = bodies.q[0] * Vector3::y();
    for _ in 0..100_000 {
        drift(&mut bodies, dt, None);
        let e = bodies.rotational_energy();
        min_e = min_e.min(e);
        max_e = max_e.max(e);
        turned |= (bodies.q[0] * Vector3::y()).dot(&axis0) < -0.9;
    }
    assert!(
        turned,
        "spin about the intermediate axis should flip the plate over"
    );
    assert!((bodies.l[0] - l0).norm() < 1e-12 * l0.norm());
    assert!(
        (max_e - min_e) / e0 < 1e-4,
        "energy varied by {}",
        (max_e - min_e) / e0
    );
    // The angular velocity is consistent with L = R I R^T w.
    let q = bodies.q[0];
    let wb = q.inverse_transform_vector(&bodies.w[0]);
    let l = q.transform_vector(&wb.component_mul(&inertia));
    assert!((l - l0).norm() < 1e-9 * l0.norm());
    // Translation is free flight.
    assert!((bodies.x[0].x - 0.1 * dt * 100_000.0).abs() < 1e-9);
}
