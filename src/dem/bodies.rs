//! Rigid bodies (the floes and, later, the ship): state, plate inertia and a symplectic
//! integrator for anisotropic inertia.
//!
//! Translation is velocity Verlet. Rotation is the splitting of Dullweber, Leimkuhler and
//! McLachlan (1997, "Symplectic splitting methods for rigid body molecular dynamics", J. Chem.
//! Phys. 107): the torque kicks the world-frame angular momentum L by half steps, and the free
//! rotation in between is composed of exact rotations about the principal axes in the order
//! x(dt/2) y(dt/2) z(dt) y(dt/2) x(dt/2). Each partial rotation is the exact flow of one term
//! of the kinetic energy, so the scheme is symplectic and time-reversible, conserves |L|
//! exactly and the energy of a torque-free body to O(dt^2) without drift. A thin plate's
//! principal moments differ by up to (a^2 + b^2)/(b^2 + h^2), which makes the explicit Euler
//! equations (angular velocity Verlet) drift in energy; the splitting does not.

use rayon::prelude::*;

use crate::math::{Real, Rotation, Vector3};

/// Bodies handled per parallel task.
const CHUNK: usize = 256;

/// Rigid bodies as a struct of arrays.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct BodySet {
    /// Centre of mass, m.
    pub x: Vec<Vector3>,
    /// Orientation (body to world).
    pub q: Vec<Rotation>,
    /// Velocity of the centre of mass, m/s.
    pub v: Vec<Vector3>,
    /// Angular momentum in the world frame, kg m^2/s.
    pub l: Vec<Vector3>,
    /// Angular velocity in the world frame (derived from L and the pose), rad/s.
    pub w: Vec<Vector3>,
    /// Mass, kg.
    #[serde(skip)]
    pub mass: Vec<Real>,
    /// Principal moments of inertia about the body axes, kg m^2.
    #[serde(skip)]
    pub inertia: Vec<Vector3>,
    /// The water's added mass along the tank's x, y and z, kg (empty: none): a body's
    /// translation responds to a force with its mass plus this (see [`velocity_kick`]).
    #[serde(skip)]
    pub added_mass: Vec<Vector3>,
    /// Force of the last force stage, N.
    pub f: Vec<Vector3>,
    /// Torque about the centre of mass of the last force stage, N m.
    pub t: Vec<Vector3>,
}

/// Principal moments of a box a x b x h (along body x, y, z) of mass m, kg m^2.
pub fn box_inertia(mass: Real, a: Real, b: Real, h: Real) -> Vector3 {
    Vector3::new(
        mass * (b * b + h * h) / 12.0,
        mass * (a * a + h * h) / 12.0,
        mass * (a * a + b * b) / 12.0,
    )
}

impl BodySet {
    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds a body and returns its index.
    pub fn push(
        &mut self,
        x: Vector3,
        q: Rotation,
        v: Vector3,
        w: Vector3,
        mass: Real,
        inertia: Vector3,
    ) -> usize {
        let w_body = q.inverse_transform_vector(&w);
        let l = q.transform_vector(&w_body.component_mul(&inertia));
        self.x.push(x);
        self.q.push(q);
        self.v.push(v);
        self.l.push(l);
        self.w.push(w);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.f.push(Vector3::zeros());
        self.t.push(Vector3::zeros());
        self.len() - 1
    }

    /// Translational kinetic energy, the added mass's included, J.
    pub fn translational_energy(&self) -> Real {
        (0..self.len()).map(|i| translational_energy(self, i)).sum()
    }

    /// Rotational kinetic energy, J.
    pub fn rotational_energy(&self) -> Real {
        (0..self.len())
            .map(|i| 0.5 * self.w[i].dot(&self.l[i]))
            .sum()
    }
}

/// The velocity change of body `i` under force `f` over `dt`: f dt / m, with the added mass
/// along each tank axis where the body has one ((m + m_a,x), (m + m_a,y), (m + m_a,z)).
#[inline]
pub fn velocity_kick(
    mass: &[Real],
    added_mass: &[Vector3],
    i: usize,
    f: Vector3,
    dt: Real,
) -> Vector3 {
    match added_mass.get(i) {
        None => f * (dt / mass[i]),
        Some(a) => {
            let m = mass[i];
            Vector3::new(
                f.x * (dt / (m + a.x)),
                f.y * (dt / (m + a.y)),
                f.z * (dt / (m + a.z)),
            )
        }
    }
}

/// Translational kinetic energy of body `i`: 1/2 m |v|^2 and its added mass's 1/2 m_a v^2
/// along each axis, J.
#[inline]
pub fn translational_energy(b: &BodySet, i: usize) -> Real {
    let v = b.v[i];
    let e = 0.5 * b.mass[i] * v.norm_squared();
    match b.added_mass.get(i) {
        None => e,
        Some(a) => e + 0.5 * a.dot(&v.component_mul(&v)),
    }
}

/// The free flight of a step: translation at constant velocity and torque-free rotation by
/// the symmetric principal-axis splitting; updates the world angular velocity (only the
/// bodies `only`, ascending, if given).
pub fn drift(b: &mut BodySet, dt: Real, only: Option<&[u32]>) {
    let (v, l, inertia) = (&b.v, &b.l, &b.inertia);
    match only {
        None => {
            b.x.par_chunks_mut(CHUNK)
                .zip(b.q.par_chunks_mut(CHUNK))
                .zip(b.w.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(c, ((x, q), w))| {
                    for k in 0..x.len() {
                        let i = c * CHUNK + k;
                        x[k] += v[i] * dt;
                        let (q_new, w_new) = free_rotation(q[k], l[i], inertia[i], dt);
                        q[k] = q_new;
                        w[k] = w_new;
                    }
                })
        }
        Some(list) => {
            let turned: Vec<(Rotation, Vector3)> = list
                .par_iter()
                .with_min_len(64)
                .map(|&i| free_rotation(b.q[i as usize], l[i as usize], inertia[i as usize], dt))
                .collect();
            for (&i, (q, w)) in list.iter().zip(turned) {
                let i = i as usize;
                b.x[i] += v[i] * dt;
                b.q[i] = q;
                b.w[i] = w;
            }
        }
    }
}

/// Torque-free rotation of a body with world angular momentum `l` and principal moments
/// `inertia` over `dt`: the new orientation and world angular velocity.
pub fn free_rotation(q: Rotation, l: Vector3, inertia: Vector3, dt: Real) -> (Rotation, Vector3) {
    let mut lb = q.inverse_transform_vector(&l);
    let mut q = q.into_inner();
    // The reciprocal moments once: the five sub-rotations and the angular velocity multiply
    // by them (a division costs several multiplications' time, in the turns' serial chain).
    let inverse = Vector3::new(1.0 / inertia.x, 1.0 / inertia.y, 1.0 / inertia.z);
    // One sub-rotation per axis (a constant, so that the code for each is straight-line).
    fn turn<const AXIS: usize>(
        q: &mut nalgebra::Quaternion<Real>,
        lb: &mut Vector3,
        inverse: &Vector3,
        tau_dt: Real,
    ) {
        let phi = tau_dt * lb[AXIS] * inverse[AXIS];
        if phi != 0.0 {
            rotate_about_body_axis::<AXIS>(q, lb, phi);
        }
    }
    turn::<0>(&mut q, &mut lb, &inverse, 0.5 * dt);
    turn::<1>(&mut q, &mut lb, &inverse, 0.5 * dt);
    turn::<2>(&mut q, &mut lb, &inverse, dt);
    turn::<1>(&mut q, &mut lb, &inverse, 0.5 * dt);
    turn::<0>(&mut q, &mut lb, &inverse, 0.5 * dt);
    let q = Rotation::new_normalize(q);
    let w = q.transform_vector(&lb.component_mul(&inverse));
    (q, w)
}

/// sin and cos of `x`: by their Taylor series below 1e-3 rad, where the first omitted terms
/// (x^7 / 5040, x^8 / 40320) are far below the last bit (a step turns a floe by ~1e-5 rad, and
/// libm's general path costs several times more); by libm above. The series' factors are
/// multiplications by rounded reciprocals (a division by 6 is not one the compiler may
/// replace by a multiplication); their rounding is 1e-17 of a term that is itself below 1e-7
/// of the result, and the sine and cosine are those of the divisions to the bit on `quick`.
fn small_angle_sin_cos(x: Real) -> (Real, Real) {
    const SIXTH: Real = 1.0 / 6.0;
    const TWENTIETH: Real = 1.0 / 20.0;
    const TWELFTH: Real = 1.0 / 12.0;
    const THIRTIETH: Real = 1.0 / 30.0;
    if x.abs() < 1e-3 {
        let x2 = x * x;
        (
            x * (1.0 - x2 * SIXTH * (1.0 - x2 * TWENTIETH)),
            1.0 - x2 * 0.5 * (1.0 - x2 * TWELFTH * (1.0 - x2 * THIRTIETH)),
        )
    } else {
        x.sin_cos()
    }
}

/// Turns orientation `q` (body to world) by `phi` about its body axis `AXIS` (0, 1, 2 for x, y,
/// z), and expresses the body-frame vector `lb` in the turned frame: q <- q r and lb <- r^-1 lb,
/// r the rotation by `phi` about that axis. Written out per axis (r has one imaginary part):
/// one sine and cosine of phi/2, no general quaternion products.
fn rotate_about_body_axis<const AXIS: usize>(
    q: &mut nalgebra::Quaternion<Real>,
    lb: &mut Vector3,
    phi: Real,
) {
    let axis = AXIS;
    let (s, c) = small_angle_sin_cos(0.5 * phi);
    // Of the whole angle, for the vector.
    let (sin, cos) = (2.0 * s * c, 1.0 - 2.0 * s * s);
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    // The two other axes, in right-handed order (axis, j, k).
    let (j, k) = ((axis + 1) % 3, (axis + 2) % 3);
    // q r: the scalar, the turned axis' part, and the two others mixed.
    let v = [x, y, z];
    let mut turned = [0.0; 3];
    turned[axis] = w * s + c * v[axis];
    turned[j] = c * v[j] + s * v[k];
    turned[k] = c * v[k] - s * v[j];
    *q = nalgebra::Quaternion::new(w * c - v[axis] * s, turned[0], turned[1], turned[2]);
    // r^-1 lb: rotation by -phi in the (j, k) plane.
    let (lj, lk) = (lb[j], lb[k]);
    lb[j] = cos * lj + sin * lk;
    lb[k] = cos * lk - sin * lj;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_angle_sin_cos_is_libm_to_the_last_bits() {
        for x in [0.0, 1e-12, -3e-7, 2.5e-5, -4e-4, 9.99e-4, 1e-3, 0.5] {
            let ((s, c), (s_ref, c_ref)) = (small_angle_sin_cos(x), (x as Real).sin_cos());
            assert!(
                (s - s_ref).abs() <= 2.0 * Real::EPSILON * s_ref.abs(),
                "sin {x}"
            );
            assert!((c - c_ref).abs() <= 2.0 * Real::EPSILON, "cos {x}");
        }
    }

    /// The written-out axis rotation against nalgebra's general quaternion algebra.
    #[test]
    fn axis_rotation_matches_the_general_quaternion_product() {
        let q0 = Rotation::from_euler_angles(0.3, -1.1, 2.4).into_inner();
        let lb0 = Vector3::new(0.7, -0.2, 1.3);
        let units = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
        for (axis, unit) in units.iter().enumerate() {
            for phi in [1e-6, 0.37, -2.9] {
                let (mut q, mut lb) = (q0, lb0);
                match axis {
                    0 => rotate_about_body_axis::<0>(&mut q, &mut lb, phi),
                    1 => rotate_about_body_axis::<1>(&mut q, &mut lb, phi),
                    _ => rotate_about_body_axis::<2>(&mut q, &mut lb, phi),
                }
                let r = Rotation::from_axis_angle(unit, phi);
                let q_ref = q0 * r.into_inner();
                let lb_ref = r.inverse_transform_vector(&lb0);
                assert!((q - q_ref).norm() < 1e-15, "axis {axis}, phi {phi}");
                assert!((lb - lb_ref).norm() < 1e-14, "axis {axis}, phi {phi}");
            }
        }
    }
}
