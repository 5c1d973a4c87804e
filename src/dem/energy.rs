//! The energy audit of a floe simulation: running sums, taken as the engine steps, of where the
//! energy the hull puts into the ice goes.
//!
//! Each term is computed on its own, from the code that makes the force it belongs to:
//!
//! - **ship work**: the power of the hull's contact forces at the hull's side, the force on
//!   each floe dotted with the hull's velocity at the contact point ([`super::hull_contact`]);
//! - **contact dissipation**: the contact law's own split of each contact's power into
//!   damping, Coulomb friction and the tangential spring's stiffening
//!   ([`super::contact_law::ContactEnergy`]), and the elastic energy stored in the open
//!   contacts after each force stage;
//! - **gravity and buoyancy**, **water drag and damping**: the power of those forces on the
//!   floes, integrated with the integrator's own velocities (see [`kick_power`]);
//! - **kinetic energy**: of the floes' translation and rotation, from their state;
//! - **sleeping**: the kinetic energy a floe had when it was put to sleep (its velocities are
//!   zeroed).
//!
//! Time integration of the rates: a force evaluated at step n acts over two half kicks (the
//! end of step n and the start of step n + 1), so its rate is counted dt/2 at each; a window
//! that starts and ends at step ends counts exactly the forces that moved the floes in it.
//!
//! Why kick powers are exact: a half kick v1 = v0 + F dt/(2m) changes 1/2 m v^2 by exactly
//! F . (v0 + v1)/2 dt/2, and a torque kick of the angular momentum at a fixed orientation
//! changes 1/2 L . I^-1 L by exactly T . I^-1 (L0 + L1)/2 dt/2. The drift leaves translation's
//! kinetic energy alone; the rotation splitting changes a tumbling floe's by O(dt^2) without
//! drift.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::bodies::{BodySet, translational_energy, velocity_kick};
use super::contact_law::ContactEnergy;
use crate::math::{Real, Vector3};

/// Bodies per task of the kick sums.
const KICK_CHUNK: usize = 256;

/// The external (fluid) force and torque on a floe split into buoyancy and the rest (drag and
/// damping), as [`super::floes::ExternalForces::add_parts`] gives them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ExternalParts {
    /// Buoyancy force, N.
    pub buoyancy_force: Vector3,
    /// Its torque about the centre of mass, N m.
    pub buoyancy_torque: Vector3,
    /// Drag and damping force, N.
    pub drag_force: Vector3,
    /// Its torque about the centre of mass, N m.
    pub drag_torque: Vector3,
    /// The pressure-gradient (Froude-Krylov) force, N.
    #[serde(default)]
    pub pressure_force: Vector3,
    /// Its torque about the centre of mass, N m.
    #[serde(default)]
    pub pressure_torque: Vector3,
}

/// The contact rates of one force stage.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageRates {
    /// Power the hull delivers to the floes, W.
    pub ship_w: Real,
    /// Contact damping, W.
    pub damping_w: Real,
    /// Contact friction, W.
    pub friction_w: Real,
    /// Tangential stiffening (a source), W.
    pub stiffening_w: Real,
}

impl StageRates {
    /// The rates of the contacts `contacts` and the hull's power `ship_w`.
    pub fn of(contacts: &ContactEnergy, ship_w: Real) -> Self {
        StageRates {
            ship_w,
            damping_w: contacts.damping_w,
            friction_w: contacts.friction_w,
            stiffening_w: contacts.stiffening_w,
        }
    }
}

/// Running sums since the simulation started, J.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyTally {
    /// Work of the hull on the floes.
    pub ship_work_j: Real,
    /// Taken by the contacts' dashpots.
    pub damping_j: Real,
    /// Taken by Coulomb sliding.
    pub friction_j: Real,
    /// Put into tangential springs by their stiffening.
    pub stiffening_j: Real,
    /// Work of gravity and buoyancy on the floes.
    pub gravity_buoyancy_work_j: Real,
    /// Work of the water's drag and damping on the floes.
    pub water_work_j: Real,
    /// Work of the water's pressure gradient on the floes.
    #[serde(default)]
    pub pressure_work_j: Real,
    /// Work of every force on the floes (all kicks; a diagnostic).
    pub kick_work_j: Real,
    /// Kinetic energy removed by putting floes to sleep.
    pub slept_j: Real,
    /// The rates of the last force stage.
    pub rates: StageRates,
    /// Elastic energy of the contacts at the last force stage, J.
    pub stored_j: Real,
}

impl EnergyTally {
    /// Counts the last force stage's contact rates over `duration_s` (half a step).
    pub fn add_rates(&mut self, duration_s: Real) {
        let r = self.rates;
        self.ship_work_j += r.ship_w * duration_s;
        self.damping_j += r.damping_w * duration_s;
        self.friction_j += r.friction_w * duration_s;
        self.stiffening_j += r.stiffening_w * duration_s;
    }

    /// Makes the half kick `dt_half` of the bodies `only` (all if `None`; v += f/m dt_half
    /// with the added mass, [`velocity_kick`], and L += t dt_half) and counts its work from
    /// their forces (with `gravity`) and their external parts, in one pass over them. The
    /// kick's mean velocities are v + dv/2 and L + dL/2, the same to the bit as a kick of
    /// dt_half/2 (halving is exact), so the sums are those of counting first and kicking
    /// after. Summed in fixed chunks, in order: the same sums on any number of threads.
    pub fn kick(
        &mut self,
        b: &mut BodySet,
        dt_half: Real,
        only: Option<&[u32]>,
        gravity: Vector3,
        parts: &[ExternalParts],
    ) {
        let BodySet {
            v,
            l,
            f,
            t,
            q,
            mass,
            inertia,
            added_mass,
            ..
        } = b;
        let fixed = KickInputs {
            f,
            t,
            q,
            mass,
            inertia,
            added_mass,
            dt_half,
            gravity,
            parts,
        };
        let n = only.map_or(v.len(), |list| list.len());
        let chunks = n.div_ceil(KICK_CHUNK);
        // Threads only where there is enough work to share.
        let threaded = chunks >= 4;
        let sums: Vec<[Real; 4]> = match only {
            None => {
                let chunk = |(c, (v, l)): (usize, (&mut [Vector3], &mut [Vector3]))| {
                    let mut sum = [0.0; 4];
                    for (k, (v, l)) in v.iter_mut().zip(l.iter_mut()).enumerate() {
                        let (dv, dl, p) = fixed.at(c * KICK_CHUNK + k, *v, *l);
                        *v += dv;
                        *l += dl;
                        add4(&mut sum, p);
                    }
                    sum
                };
                if threaded {
                    v.par_chunks_mut(KICK_CHUNK)
                        .zip(l.par_chunks_mut(KICK_CHUNK))
                        .enumerate()
                        .map(chunk)
                        .collect()
                } else {
                    v.chunks_mut(KICK_CHUNK)
                        .zip(l.chunks_mut(KICK_CHUNK))
                        .enumerate()
                        .map(chunk)
                        .collect()
                }
            }
            Some(list) if threaded => {
                // The bodies of a list are scattered: their changes are made in parallel and
                // applied after, in order.
                type Chunk = ([Real; 4], Vec<(Vector3, Vector3)>);
                let done: Vec<Chunk> = list
                    .par_chunks(KICK_CHUNK)
                    .map(|chunk| {
                        let mut sum = [0.0; 4];
                        let changes = chunk
                            .iter()
                            .map(|&i| {
                                let i = i as usize;
                                let (dv, dl, p) = fixed.at(i, v[i], l[i]);
                                add4(&mut sum, p);
                                (dv, dl)
                            })
                            .collect();
                        (sum, changes)
                    })
                    .collect();
                let changes = done.iter().flat_map(|(_, c)| c);
                for (&i, (dv, dl)) in list.iter().zip(changes) {
                    v[i as usize] += dv;
                    l[i as usize] += dl;
                }
                done.into_iter().map(|(sum, _)| sum).collect()
            }
            Some(list) => list
                .chunks(KICK_CHUNK)
                .map(|chunk| {
                    let mut sum = [0.0; 4];
                    for &i in chunk {
                        let i = i as usize;
                        let (dv, dl, p) = fixed.at(i, v[i], l[i]);
                        v[i] += dv;
                        l[i] += dl;
                        add4(&mut sum, p);
                    }
                    sum
                })
                .collect(),
        };
        let mut sum = [0.0; 4];
        for c in sums {
            add4(&mut sum, c);
        }
        self.kick_work_j += sum[0] * dt_half;
        self.gravity_buoyancy_work_j += sum[1] * dt_half;
        self.water_work_j += sum[2] * dt_half;
        self.pressure_work_j += sum[3] * dt_half;
    }
}

/// `sum += p`, component by component.
#[inline]
fn add4(sum: &mut [Real; 4], p: [Real; 4]) {
    for (s, p) in sum.iter_mut().zip(p) {
        *s += p;
    }
}

/// What a half kick reads besides the velocities it changes.
struct KickInputs<'a> {
    f: &'a [Vector3],
    t: &'a [Vector3],
    q: &'a [crate::math::Rotation],
    mass: &'a [Real],
    inertia: &'a [Vector3],
    added_mass: &'a [Vector3],
    dt_half: Real,
    gravity: Vector3,
    parts: &'a [ExternalParts],
}

impl KickInputs<'_> {
    /// Body `i`'s velocity and angular momentum changes over the half kick, from `v` and
    /// `l`, and its mean powers over it ([`mean_powers`]).
    #[inline]
    fn at(&self, i: usize, v: Vector3, l: Vector3) -> (Vector3, Vector3, [Real; 4]) {
        let (f, t) = (self.f[i], self.t[i]);
        let dv = velocity_kick(self.mass, self.added_mass, i, f, self.dt_half);
        let dl = t * self.dt_half;
        let p = mean_powers(
            f,
            t,
            v + dv * 0.5,
            l + dl * 0.5,
            &self.q[i],
            &self.inertia[i],
            self.gravity * self.mass[i],
            &self.parts[i],
        );
        (dv, dl, p)
    }
}

/// The mean powers over a half kick `dt_half` long of body `i` (before it is made), W: of its
/// whole force and torque, of gravity and buoyancy, of the water's drag and damping, of its
/// pressure gradient.
#[inline]
pub fn kick_power(
    b: &BodySet,
    i: usize,
    dt_half: Real,
    gravity: Vector3,
    parts: &ExternalParts,
) -> [Real; 4] {
    let (f, t) = (b.f[i], b.t[i]);
    let v_mid = b.v[i] + velocity_kick(&b.mass, &b.added_mass, i, f, 0.5 * dt_half);
    let l_mid = b.l[i] + t * (0.5 * dt_half);
    mean_powers(
        f,
        t,
        v_mid,
        l_mid,
        &b.q[i],
        &b.inertia[i],
        gravity * b.mass[i],
        parts,
    )
}

/// The powers of force `f` and torque `t` at the kick's mean velocity `v_mid` and angular
/// momentum `l_mid` (of a body at orientation `q` with principal moments `inertia`): of them
/// all, of `weight` and buoyancy, of the water's drag and damping, of its pressure gradient.
#[inline]
#[allow(clippy::too_many_arguments)]
fn mean_powers(
    f: Vector3,
    t: Vector3,
    v_mid: Vector3,
    l_mid: Vector3,
    q: &crate::math::Rotation,
    inertia: &Vector3,
    weight: Vector3,
    parts: &ExternalParts,
) -> [Real; 4] {
    let w_mid = q * q.inverse_transform_vector(&l_mid).component_div(inertia);
    [
        f.dot(&v_mid) + t.dot(&w_mid),
        (weight + parts.buoyancy_force).dot(&v_mid) + parts.buoyancy_torque.dot(&w_mid),
        parts.drag_force.dot(&v_mid) + parts.drag_torque.dot(&w_mid),
        parts.pressure_force.dot(&v_mid) + parts.pressure_torque.dot(&w_mid),
    ]
}

/// Kinetic energy of body `i`, translation (with its added mass) and rotation
/// (1/2 L . I^-1 L at its orientation), J.
#[inline]
pub fn body_kinetic_energy(b: &BodySet, i: usize) -> Real {
    let lb = b.q[i].inverse_transform_vector(&b.l[i]);
    translational_energy(b, i) + 0.5 * lb.dot(&lb.component_div(&b.inertia[i]))
}

/// The state of the audit at one moment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergySnapshot {
    /// Time, s.
    pub t_s: Real,
    /// The running sums.
    pub tally: EnergyTally,
    /// Kinetic energy of the floes, J.
    pub kinetic_j: Real,
}

/// The energy balance of the ice between two moments: the hull's work against where it went.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnergyAudit {
    /// Start, s.
    pub from_s: Real,
    /// End, s.
    pub to_s: Real,
    /// Work of the hull on the ice (the hull's side of its contacts), J.
    pub ship_work_j: Real,
    /// Change of the ice's kinetic energy (translation and rotation), J.
    pub kinetic_change_j: Real,
    /// Change of its potential energy: minus the work of gravity and buoyancy (their power
    /// integrated with the integrator's velocities), J.
    pub potential_change_j: Real,
    /// Change of the elastic energy stored in the open contacts, J.
    pub elastic_change_j: Real,
    /// Taken by the contacts' dashpots (normal and tangential), J.
    pub contact_damping_j: Real,
    /// Taken by Coulomb sliding, J.
    pub contact_friction_j: Real,
    /// Put into tangential springs by their stiffness' growth with the overlap (Hertz-Mindlin;
    /// a source, so it counts against the dissipation), J.
    pub contact_stiffening_j: Real,
    /// Taken by the water's drag and damping (minus their work on the floes; the flow around
    /// the hull may also push floes, which makes it smaller), J.
    pub water_j: Real,
    /// Minus the work of the water's pressure gradient on the floes (a source where the
    /// water's slope or acceleration pushes them), J.
    #[serde(default)]
    pub pressure_j: Real,
    /// Kinetic energy removed by putting floes to sleep, J.
    pub sleeping_j: Real,
    /// Ship work minus everything else, J.
    pub residual_j: Real,
    /// `residual_j` / `ship_work_j`.
    pub residual_fraction: Real,
    /// The part of the residual between the contacts' energy (ship work, dissipation,
    /// stiffening, elastic change) and the work the contact forces did on the floes (the
    /// contact law's time discretisation), J; the rest of the residual is the integrator's
    /// (rotation splitting, coasting).
    pub residual_contacts_j: Real,
}

impl EnergyAudit {
    /// The balance between `a` and `b` (later), with the elastic energies stored at each.
    pub fn between(a: &EnergySnapshot, b: &EnergySnapshot) -> Self {
        let (ta, tb) = (&a.tally, &b.tally);
        let ship = tb.ship_work_j - ta.ship_work_j;
        let kinetic = b.kinetic_j - a.kinetic_j;
        let potential = -(tb.gravity_buoyancy_work_j - ta.gravity_buoyancy_work_j);
        let elastic = tb.stored_j - ta.stored_j;
        let damping = tb.damping_j - ta.damping_j;
        let friction = tb.friction_j - ta.friction_j;
        let stiffening = tb.stiffening_j - ta.stiffening_j;
        let water = -(tb.water_work_j - ta.water_work_j);
        let pressure = -(tb.pressure_work_j - ta.pressure_work_j);
        let sleeping = tb.slept_j - ta.slept_j;
        let residual = ship
            - (kinetic + potential + elastic + damping + friction - stiffening
                + water
                + pressure
                + sleeping);
        // The work the contact forces did on the floes: every force's less gravity's,
        // buoyancy's and the water's.
        let contact_work = (tb.kick_work_j - ta.kick_work_j) + potential + water + pressure;
        EnergyAudit {
            from_s: a.t_s,
            to_s: b.t_s,
            ship_work_j: ship,
            kinetic_change_j: kinetic,
            potential_change_j: potential,
            elastic_change_j: elastic,
            contact_damping_j: damping,
            contact_friction_j: friction,
            contact_stiffening_j: stiffening,
            water_j: water,
            pressure_j: pressure,
            sleeping_j: sleeping,
            residual_j: residual,
            residual_fraction: if ship != 0.0 { residual / ship } else { 0.0 },
            residual_contacts_j: ship - damping - friction + stiffening - elastic - contact_work,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rotation;

    /// `n` tumbling bodies with forces, torques, external parts and (if `added`) added masses
    /// that differ from body to body.
    fn bodies(n: usize, added: bool) -> (BodySet, Vec<ExternalParts>) {
        let mut b = BodySet::default();
        let mut parts = Vec::new();
        for i in 0..n {
            let s = i as Real;
            let k = b.push(
                Vector3::new(s, 0.5 * s, -0.01),
                Rotation::from_euler_angles(0.1 * s, -0.07 * s, 0.3 + 0.01 * s),
                Vector3::new(0.3 - 1e-3 * s, 0.1, 0.02 * (s * 0.7).sin()),
                Vector3::new(0.2, -0.4 + 1e-3 * s, 1.1),
                3.0 + 0.01 * s,
                Vector3::new(0.2, 0.3 + 1e-4 * s, 0.45),
            );
            b.f[k] = Vector3::new((s * 1.3).sin(), (s * 0.4).cos(), -29.0 + 1e-2 * s);
            b.t[k] = Vector3::new(0.01 * s.cos(), -0.02, 0.003 * s);
            parts.push(ExternalParts {
                buoyancy_force: Vector3::new(0.0, 0.0, 30.0 + 1e-3 * s),
                drag_force: Vector3::new(-0.1 * s.sin(), 0.05, -0.2),
                drag_torque: Vector3::new(1e-3, -2e-3 * s.cos(), 5e-4),
                pressure_force: Vector3::new(0.3, -0.1 * s.cos(), 0.0),
                ..Default::default()
            });
        }
        if added {
            b.added_mass = (0..n)
                .map(|i| Vector3::new(0.4, 0.4, 1.5 + 1e-3 * i as Real))
                .collect();
        }
        (b, parts)
    }

    /// The half kick counted first from the bodies' state, then made: the two-pass rule
    /// that `EnergyTally::kick` does in one.
    fn count_then_kick(
        b: &mut BodySet,
        dt_half: Real,
        list: &[usize],
        gravity: Vector3,
        parts: &[ExternalParts],
    ) -> [Real; 4] {
        let mut chunk_sums = Vec::new();
        for chunk in list.chunks(KICK_CHUNK) {
            let mut sum = [0.0; 4];
            for &i in chunk {
                add4(&mut sum, kick_power(b, i, dt_half, gravity, &parts[i]));
            }
            chunk_sums.push(sum);
        }
        let mut sum = [0.0; 4];
        for c in chunk_sums {
            add4(&mut sum, c);
        }
        for &i in list {
            b.v[i] += velocity_kick(&b.mass, &b.added_mass, i, b.f[i], dt_half);
            b.l[i] += b.t[i] * dt_half;
        }
        sum
    }

    #[test]
    fn the_one_pass_kick_counts_and_moves_as_counting_then_kicking_to_the_bit() {
        let gravity = Vector3::new(0.0, 0.0, -9.81);
        let dt_half = 1.3e-5;
        // All bodies (serial and in threads), a short list and a long one (threads).
        for (n, only) in [
            (300, None),
            (1100, None),
            (
                1100,
                Some((0..1100).filter(|i| i % 7 != 3).collect::<Vec<u32>>()),
            ),
            (1100, Some((0..1100).step_by(5).collect::<Vec<u32>>())),
        ] {
            for added in [false, true] {
                let (mut b, parts) = bodies(n, added);
                let mut reference = b.clone();
                let mut tally = EnergyTally::default();
                tally.kick(&mut b, dt_half, only.as_deref(), gravity, &parts);
                let list: Vec<usize> = match &only {
                    Some(l) => l.iter().map(|&i| i as usize).collect(),
                    None => (0..n).collect(),
                };
                let sum = count_then_kick(&mut reference, dt_half, &list, gravity, &parts);
                assert_eq!(b.v, reference.v, "n {n}, list {}", only.is_some());
                assert_eq!(b.l, reference.l);
                assert_eq!(tally.kick_work_j, sum[0] * dt_half);
                assert_eq!(tally.gravity_buoyancy_work_j, sum[1] * dt_half);
                assert_eq!(tally.water_work_j, sum[2] * dt_half);
                assert_eq!(tally.pressure_work_j, sum[3] * dt_half);
                assert!(tally.kick_work_j != 0.0 && tally.pressure_work_j != 0.0);
            }
        }
    }
}
