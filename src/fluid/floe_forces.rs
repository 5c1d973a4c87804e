//! Fluid forces on floes, from any [`FlowField`]. A floe is split into columns, one per
//! composite sphere position (for rounded plates too): each column is a slab of the plate of
//! area A_c = a b / n and the plate's thickness. Per column, with u_rel the column's velocity
//! relative to the fluid at its centre:
//!
//! - **buoyancy**: rho_w g A_c h f, f the column's submerged fraction below the local free
//!   surface (its vertical extent taken as the plate's projected on z: exact for a level
//!   floe, so a floe floats at the draft rho_i/rho_w h), applied at the submerged part's centre:
//!   tilting a floe gives the restoring moments;
//! - **skin friction** on the bottom face: 1/2 rho_w C_f A_c |u_t| u_t, u_t the part of u_rel
//!   in the plate's plane (it also damps yaw; acting below the centre of mass, it pitches a floe
//!   in a current);
//! - **vertical drag** (heave, roll and pitch damping): 1/2 rho_w C_z A_c |u_n| u_n, u_n the
//!   part of u_rel normal to the plate, plus a linear term 2 zeta sqrt(k (m + m_a,z)) u_n / n
//!   with k = rho_w g a b the heave stiffness and m_a,z the heave added mass (0 when it is
//!   off): zeta of critical damping, so that small motions are damped too;
//!
//! and on the whole floe, **form drag** on the submerged edges: 1/2 rho_w C_d A_e |u_h| u_h,
//! u_h the horizontal relative velocity of the centre, A_e = (submerged depth) x (the floe's
//! width across u_h); and the **pressure-gradient (Froude-Krylov) force** rho_w V_s a_w, V_s
//! the submerged volume and a_w the water's horizontal acceleration at the centre
//! ([`FlowField::water_acceleration`]: -grad_h p / rho_w, the surface slope's -g grad eta
//! under a free surface), at the submerged part's centre: the push the water gives the
//! water the floe displaces (a floe on the slope of the bow wave slides down it; a floating
//! floe in a uniformly accelerating current keeps up with it). All forces scale with the
//! submerged fraction. Gravity acts on the bodies separately.
//!
//! **Added mass** ([`added_mass`]): the water a floe moves with it, as extra inertia along the
//! tank's axes, implicit in the integrator ([`crate::dem::bodies::velocity_kick`]), and the
//! force m_a a_w of the water's acceleration on it (the floe's share of the water's push):
//! (m + m_a) dv/dt = F + m_a a_w.

use super::FlowField;
use crate::dem::bodies::BodySet;
use crate::dem::energy::ExternalParts;
use crate::dem::floes::{ExternalForces, FloeSim};
use crate::math::{GRAVITY_MPS2, Real, Vector3};

/// The drag and damping coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HydroCoefficients {
    /// Form drag coefficient of the submerged edges, C_d.
    pub form_drag: Real,
    /// Skin friction coefficient of the bottom, C_f.
    pub skin_friction: Real,
    /// Drag coefficient of the plate moving normal to itself, C_z.
    pub vertical_drag: Real,
    /// Linear heave damping as a fraction of critical, zeta.
    pub heave_damping_ratio: Real,
    /// Whether the pressure-gradient (Froude-Krylov) force acts.
    pub pressure_gradient: bool,
    /// Whether the floes carry the added mass of a floating plate.
    pub added_mass: bool,
}

impl Default for HydroCoefficients {
    /// C_d = 1.0: a flat plate's edge meeting the flow broadside; Hoerner (1965, Fluid-Dynamic
    /// Drag, ch. 3) gives 1.0-1.2 for blunt two-dimensional bodies. C_f = 0.004: the ITTC-1957
    /// line at the Reynolds numbers of model floes (1e4-1e5) gives 0.008-0.004 for a smooth
    /// surface. C_z = 1.2: a plate normal to the flow (Hoerner). zeta = 0.1: wave radiation of
    /// a heaving thin plate is weak; this bounds the otherwise undamped small oscillations.
    /// The pressure-gradient force and the added mass are on: CFD-DEM codes give both to a
    /// particle as light as the fluid (OpenFOAM's `PressureGradientForce` and
    /// `VirtualMassForce`); without the first a floe on a sloped surface feels no horizontal
    /// force at all, without the second a floe heaves with its own mass only, less than half
    /// of what moves.
    fn default() -> Self {
        HydroCoefficients {
            form_drag: 1.0,
            skin_friction: 0.004,
            vertical_drag: 1.2,
            heave_damping_ratio: 0.1,
            pressure_gradient: true,
            added_mass: true,
        }
    }
}

/// Added-mass coefficient C_A of a rectangular flat plate moving normal to itself in an
/// unbounded fluid, m_a = rho C_A (pi / 4) a^2 b (a <= b), against b / a: DNV-RP-C205 (2010),
/// Table A-2 (after Blevins 1979, Formulas for natural frequency and mode shape, table 14-2).
const PLATE_ADDED_MASS: [(Real, Real); 13] = [
    (1.00, 0.579),
    (1.25, 0.642),
    (1.50, 0.690),
    (1.59, 0.704),
    (2.00, 0.757),
    (2.50, 0.801),
    (3.00, 0.830),
    (4.00, 0.871),
    (5.00, 0.897),
    (6.25, 0.913),
    (8.00, 0.934),
    (10.0, 0.947),
    (Real::INFINITY, 1.0),
];

/// The added mass of a floe of plan a x b and draft d floating level, kg, along the tank's
/// (x, y, z):
///
/// - heave: half that of the plate in an unbounded fluid, (1/2) rho C_A(b/a) (pi/4) a^2 b
///   (the free surface, in the limit of a rigid lid at the floes' quick motions, mirrors the
///   plate: the water below holds half the unbounded flow's energy);
/// - horizontal: the strip value of a surface-piercing plate of draft d moving normal to
///   itself, rho (pi/2) d^2 per metre of width (half the rho pi d^2 of a plate of height 2d,
///   its image included), over the mean width (a + b)/2 (the same whatever the floe's yaw, so
///   the added kinetic energy is a function of the velocity alone).
pub fn added_mass(water_density_kg_m3: Real, a: Real, b: Real, draft_m: Real) -> Vector3 {
    let (short, long) = if a <= b { (a, b) } else { (b, a) };
    let ratio = long / short;
    let k = PLATE_ADDED_MASS.partition_point(|&(r, _)| r <= ratio);
    let c_a = if k == 0 {
        PLATE_ADDED_MASS[0].1
    } else if k >= PLATE_ADDED_MASS.len() - 1 {
        // Beyond the last finite ratio: the table's last value (1 at infinity).
        PLATE_ADDED_MASS[PLATE_ADDED_MASS.len() - 2].1
    } else {
        let (r0, c0) = PLATE_ADDED_MASS[k - 1];
        let (r1, c1) = PLATE_ADDED_MASS[k];
        c0 + (c1 - c0) * (ratio - r0) / (r1 - r0)
    };
    let rho = water_density_kg_m3;
    let heave = 0.5 * rho * c_a * std::f64::consts::FRAC_PI_4 * short * short * long;
    let horizontal = rho * std::f64::consts::FRAC_PI_2 * draft_m * draft_m * 0.5 * (a + b);
    Vector3::new(horizontal, horizontal, heave)
}

/// The fluid force model for a floe field in a flow.
pub struct FloeFluidForces<F: FlowField> {
    /// The flow.
    pub flow: F,
    /// Water density, kg/m^3.
    pub water_density_kg_m3: Real,
    /// Coefficients.
    pub coefficients: HydroCoefficients,
    /// Floe sizes (a, b, h), m.
    pub sizes: Vec<Vector3>,
    /// Column centres of each floe in its body frame (the composite sphere offsets).
    pub columns: Vec<Vec<Vector3>>,
}

impl<F: FlowField> FloeFluidForces<F> {
    /// The model for the floes of `sim` in `flow` (it copies their sizes and columns, so the
    /// simulation stays free to step).
    pub fn new(
        sim: &FloeSim,
        flow: F,
        water_density_kg_m3: Real,
        coefficients: HydroCoefficients,
    ) -> Self {
        FloeFluidForces {
            flow,
            water_density_kg_m3,
            coefficients,
            sizes: sim.size.clone(),
            columns: (0..sim.bodies.len())
                .map(|k| sim.spheres.sphere_offset[sim.spheres.of(k)].to_vec())
                .collect(),
        }
    }
}

impl<F: FlowField> FloeFluidForces<F> {
    /// Gives the floes of `sim` their added masses ([`added_mass`], at each floe's floating
    /// draft), or takes them away when the coefficients leave the added mass out; `sim` must
    /// be the simulation this model was made for.
    pub fn apply_added_mass(&self, sim: &mut FloeSim) {
        let b = &sim.bodies;
        let rho_ice: Vec<Real> = (0..b.len())
            .map(|k| {
                let s = self.sizes[k];
                b.mass[k] / (s.x * s.y * s.z)
            })
            .collect();
        let added = if self.coefficients.added_mass {
            let rho = self.water_density_kg_m3;
            self.sizes
                .iter()
                .zip(&rho_ice)
                .map(|(s, &ri)| added_mass(rho, s.x, s.y, ri / rho * s.z))
                .collect()
        } else {
            Vec::new()
        };
        sim.bodies.added_mass = added;
    }
}

impl<F: FlowField> ExternalForces for FloeFluidForces<F> {
    fn add(&self, b: &BodySet, i: usize, t: Real, force: &mut Vector3, torque: &mut Vector3) {
        self.add_parts(b, i, t, force, torque, &mut ExternalParts::default());
    }

    fn add_parts(
        &self,
        b: &BodySet,
        i: usize,
        t: Real,
        force: &mut Vector3,
        torque: &mut Vector3,
        parts: &mut ExternalParts,
    ) {
        let rho = self.water_density_kg_m3;
        let c = &self.coefficients;
        let size = self.sizes[i];
        let (a, w, h) = (size.x, size.y, size.z);
        let q = b.q[i];
        let (u, v, n) = (q * Vector3::x(), q * Vector3::y(), q * Vector3::z());
        let columns = &self.columns[i];
        let count = columns.len() as Real;
        let area = a * w / count;
        // Vertical half extent of a column: the plate's thickness and the column's own extent
        // projected on z.
        let (ca, cb) = (a / count.sqrt(), w / count.sqrt());
        let half_z = 0.5 * (h * n.z.abs() + ca * u.z.abs() + cb * v.z.abs());
        let heave_k = rho * GRAVITY_MPS2 * a * w;
        // Critical for the floe and the water it moves with it in heave.
        let heave_mass = b.mass[i] + b.added_mass.get(i).map_or(0.0, |m| m.z);
        let linear = 2.0 * c.heave_damping_ratio * (heave_k * heave_mass).sqrt() / count;
        let mut submerged_total = 0.0;
        // The submerged part's centre (the buoyancy centres weighted by their fractions).
        let mut wet_centre = Vector3::zeros();
        for o in columns {
            let arm = q * o;
            let p = b.x[i] + arm;
            let water = self.flow.sample(&p, t);
            let bottom = p.z - half_z;
            let fraction = ((water.surface_z - bottom) / (2.0 * half_z)).clamp(0.0, 1.0);
            if fraction == 0.0 {
                continue;
            }
            submerged_total += fraction;
            let wet_top = (p.z + half_z).min(water.surface_z);
            // Buoyancy at the submerged part's centre, skin friction on the bottom face,
            // vertical drag at the column's centre.
            let centre = Vector3::new(p.x, p.y, 0.5 * (bottom + wet_top));
            wet_centre += centre * fraction;
            let buoyancy = Vector3::new(0.0, 0.0, rho * GRAVITY_MPS2 * area * h * fraction);
            let u_rel = b.v[i] + b.w[i].cross(&arm) - water.velocity;
            let u_n = n * u_rel.dot(&n);
            let u_t = u_rel - u_n;
            let friction = -0.5 * rho * c.skin_friction * area * fraction * u_t.norm() * u_t;
            let vertical =
                -(0.5 * rho * c.vertical_drag * area * u_n.norm() + linear) * fraction * u_n;
            *force += buoyancy + friction + vertical;
            // Summed in the order they always were (the parts are for the energy audit).
            let buoyancy_torque = (centre - b.x[i]).cross(&buoyancy);
            let friction_torque = (p - n * (0.5 * h) - b.x[i]).cross(&friction);
            let vertical_torque = arm.cross(&vertical);
            *torque += buoyancy_torque + friction_torque + vertical_torque;
            parts.buoyancy_force += buoyancy;
            parts.buoyancy_torque += buoyancy_torque;
            parts.drag_force += friction + vertical;
            parts.drag_torque += friction_torque + vertical_torque;
        }
        if submerged_total > 0.0 {
            // Form drag on the submerged edges, at the centre.
            let fraction = submerged_total / count;
            let water = self.flow.sample(&b.x[i], t);
            let mut u_h = b.v[i] - water.velocity;
            u_h.z = 0.0;
            let speed = u_h.norm();
            if speed > 0.0 {
                let dir = u_h / speed;
                let across = a * u.cross(&dir).z.abs() + w * v.cross(&dir).z.abs();
                let edge = fraction * h * across;
                let form = 0.5 * rho * c.form_drag * edge * speed * u_h;
                *force -= form;
                parts.drag_force -= form;
            }
            let added = b.added_mass.get(i).copied().unwrap_or_else(Vector3::zeros);
            if c.pressure_gradient || added != Vector3::zeros() {
                let a_w = self.flow.water_acceleration(&b.x[i], t);
                if a_w != Vector3::zeros() {
                    let volume = area * h * submerged_total;
                    let mut push = a_w.component_mul(&added);
                    if c.pressure_gradient {
                        push += a_w * (rho * volume);
                    }
                    let arm = wet_centre / submerged_total - b.x[i];
                    let push_torque = arm.cross(&push);
                    *force += push;
                    *torque += push_torque;
                    parts.pressure_force += push;
                    parts.pressure_torque += push_torque;
                }
            }
        }
    }

    fn wakes(&self, b: &BodySet, i: usize, t: Real) -> bool {
        self.flow.moving_at(&b.x[i], t)
    }

    fn drift_speed(&self, b: &BodySet, i: usize, t: Real) -> Real {
        self.flow.sample(&b.x[i], t).velocity.norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plate_added_mass_meets_the_disc_and_the_strip() {
        let rho = 1000.0;
        // A square against the disc of the same area, (8/3) rho R^3 unbounded (half below the
        // surface): within 6 % (0.455 against 0.479 rho a^3).
        let a = 0.1;
        let disc = 0.5 * 8.0 / 3.0 * rho * (a / std::f64::consts::PI.sqrt()).powi(3);
        let square = added_mass(rho, a, a, 0.01).z;
        assert!(
            (square / disc - 1.0).abs() < 0.06,
            "{square} against {disc}"
        );
        // A long strip: the 2-D plate's rho pi a^2 / 4 per metre, halved.
        let strip = added_mass(rho, a, 100.0 * a, 0.01).z / (100.0 * a);
        let two_d = 0.5 * rho * std::f64::consts::PI * a * a / 4.0;
        assert!(
            (strip / two_d - 1.0).abs() < 0.06,
            "{strip} against {two_d}"
        );
        // Either way round; horizontal: rho pi/2 d^2 over the mean width.
        assert_eq!(
            added_mass(rho, 0.1, 0.15, 0.01),
            added_mass(rho, 0.15, 0.1, 0.01)
        );
        let h = added_mass(rho, 0.1, 0.15, 0.02);
        assert!((h.x - rho * std::f64::consts::FRAC_PI_2 * 4e-4 * 0.125).abs() < 1e-12);
        assert_eq!(h.x, h.y);
    }
}
