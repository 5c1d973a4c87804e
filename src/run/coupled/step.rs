//! One CFD step answered (steps 1 to 4 of the `coupled` module doc): the request checked
//! (its time, its arrays, the hull where packice's motion put it), the samples as the flow of
//! the interval, the DEM over it, the ship's pose and velocities with the added-mass estimate,
//! and the reply with the next motion and points.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::report::{CfdSample, ProbeSample};
use super::{Answer, CoupledSpeed, stop};
use crate::Result;
use crate::coupling::protocol::{Body, Message, Step, Symmetry};
use crate::fluid::WAKE_FRACTION_OF_SHIP_SPEED;
use crate::fluid::sampled::ShipFrameFlow;
use crate::math::{GRAVITY_MPS2, Real, Vector2, Vector3};
use crate::ship::Inertia;

/// The added-mass estimate of the explicit coupling (see the `coupled` module doc).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AddedMassEstimate {
    /// Heave, kg.
    pub heave_kg: Real,
    /// Pitch about G, kg m^2.
    pub pitch_kg_m2: Real,
}

impl AddedMassEstimate {
    /// rho pi B^2 / 8 Lpp, and its moment m_e Lpp^2 / 12.
    pub fn strip_theory(water_density_kg_m3: Real, beam_m: Real, lpp_m: Real) -> Self {
        let heave = water_density_kg_m3 * std::f64::consts::PI * beam_m * beam_m / 8.0 * lpp_m;
        AddedMassEstimate {
            heave_kg: heave,
            pitch_kg_m2: heave * lpp_m * lpp_m / 12.0,
        }
    }
}

/// The hull patches' centroid the CFD reports may be this far from where packice's pose
/// puts it, m: the mesh moves as a rigid body by the motion packice sent, so only
/// round-off separates them.
pub const HULL_POSE_TOLERANCE_M: Real = 1e-4;

impl CoupledSpeed {
    pub(super) fn step(
        &mut self,
        step: &Step,
        request: &Message,
        wait_s: Real,
        started: Instant,
    ) -> Result<Answer> {
        let fail = |why: String| Ok(Answer::Last(stop(false, &why), why));
        let Some(sent) = self.sent_origin else {
            return fail("a step before the hello".to_owned());
        };
        let interval = step.time - self.t_ref_cfd;
        if interval.is_nan() || interval <= 0.0 {
            return fail(format!(
                "step {}: the solver's time went from {} to {} s",
                step.index, self.t_ref_cfd, step.time
            ));
        }
        // The solver's time and its step agree to round-off (not after a restart, a lost
        // step, or with a function object that does not run every step: the DEM would then
        // sub-cycle in one go over steps whose flow it never saw).
        let gap = (step.dt - interval).abs();
        if gap.is_nan() || gap > 1e-9 * (1.0 + step.time.abs()) {
            return fail(format!(
                "step {}: dt = {} s, but the solver's time advanced by {interval} s (from {} \
                 to {} s): the function object must run every step (executeInterval 1)",
                step.index, step.dt, self.t_ref_cfd, step.time
            ));
        }
        let n_grid = self.layout.len();
        let n_points = n_grid + self.probes.len();
        let arrays = (
            request.array("velocity"),
            request.array("surface_z"),
            request.array("alpha"),
        );
        let (velocity, surface, alpha) = match arrays {
            (Some(v), Some(z), Some(a))
                if v.shape == [n_points, 3] && z.shape == [n_points] && a.shape == [n_points] =>
            {
                (v, z, a)
            }
            _ => {
                return fail(format!(
                    "step {}: the samples are not `velocity` [{n_points}, 3], `surface_z` \
                     [{n_points}] and `alpha` [{n_points}]",
                    step.index
                ));
            }
        };
        if let Err(why) = self.check_hull_pose(step) {
            return fail(why);
        }
        let t_new = step.time - self.t0_cfd;
        let mirrored = self.symmetry == Symmetry::Y0;

        // 1. The samples as the flow of the interval, in the frame of the ship at t_new.
        let v_ship = self.runner.progress.ship.v;
        let origin_now = self.ship_origin() + Vector2::new(v_ship.x, v_ship.y) * interval;
        let origin_now_cfd = Vector2::new(origin_now.x - self.frame.ap_x0_m, origin_now.y);
        let min_fraction = self.cfg.min_sampled_fraction.get();
        let (field, samples) = match self.layout.read(
            velocity,
            surface,
            alpha,
            sent - origin_now_cfd,
            min_fraction,
        ) {
            Ok(read) => read,
            Err(why) => return fail(format!("step {}: {why}", step.index)),
        };
        let mut water = field.clone();
        if let Some(section) = &self.gaps {
            water.fill_water_gaps(|x, y| section.contains(x, y));
        }
        self.runner.set_flow(Box::new(ShipFrameFlow {
            field: water,
            origin: origin_now,
            t0: t_new,
            velocity: Vector2::new(v_ship.x, v_ship.y),
            wake_speed_mps: WAKE_FRACTION_OF_SHIP_SPEED * self.speed_mps,
        }));
        self.probe_log.push(ProbeSample {
            t_s: t_new,
            values: (n_grid..n_points)
                .map(|i| {
                    let v = [0, 1, 2].map(|d| velocity.data[3 * i + d]);
                    let z = surface.data[i];
                    (v.iter().all(|x| x.is_finite()) && z.is_finite()).then_some((v, z))
                })
                .collect(),
        });
        if t_new >= self.cfg.record_after_s.get() {
            // Only what this step sampled: a node's held sample may predate the window.
            self.recorder.add(&self.layout.fresh_part(&field), t_new);
        }

        // 2. The ice over the interval, the hull moving as the mesh did.
        let dem_started = Instant::now();
        let steps_before = self.runner.progress.step;
        let (f_ice, m_ice) = self.runner.ice_interval(interval)?;
        let dem_s = dem_started.elapsed().as_secs_f64();
        let dem_steps = self.runner.progress.step - steps_before;

        // 3. The pose at t_new by the same motion, then the velocities.
        let state = &mut self.runner.progress.ship;
        crate::ship::ShipBody::drift(state, interval);
        let (pressure, viscous, moment_o) = whole_hull(step, mirrored);
        let f_fluid = pressure + viscous;
        let g_cfd = Vector3::from(self.frame.to_cfd(&state.g));
        let m_fluid = moment_o - g_cfd.cross(&f_fluid);
        let body = self.runner.body().clone();
        let weight = Vector3::new(0.0, 0.0, -body.mass_kg * GRAVITY_MPS2);
        let mut f = f_fluid + f_ice + weight;
        let mut m = m_fluid + m_ice;
        let inertia = Inertia {
            mass_kg: Vector3::new(
                body.mass_kg,
                body.mass_kg,
                body.mass_kg + self.added.heave_kg,
            ),
            moment_kg_m2: body.inertia + Vector3::new(0.0, self.added.pitch_kg_m2, 0.0),
        };
        f.z += self.added.heave_kg * self.last_accel.0.z;
        m.y += self.added.pitch_kg_m2 * self.last_accel.1.y;
        let surge = self.surge_at(t_new + 0.5 * interval);
        let state = &mut self.runner.progress.ship;
        let (v0, w0) = (state.v, state.w);
        body.kick(state, f, m, interval, surge, &inertia);
        if t_new < self.cfg.ramp_s.get() {
            // Held until the ramp is over.
            state.v.z = 0.0;
            state.w.y = 0.0;
        }
        self.last_accel = ((state.v - v0) / interval, (state.w - w0) / interval);
        self.runner.end_coupled_interval(f_ice, m_ice);

        // 4. The reply.
        self.t_ref_cfd = step.time;
        self.index = step.index;
        let motion = self
            .frame
            .motion(&body, &self.runner.progress.ship, step.time);
        let points = self.next_points(interval);
        self.last_motion = Some(motion);
        self.cfd_log.push(CfdSample {
            t_s: t_new,
            dt_s: interval,
            pressure_n: pressure.into(),
            viscous_n: viscous.into(),
            moment_g_nm: m_fluid.into(),
            surge_mps: surge,
            hull_centroid_m: step.hull_centroid,
            wait_s,
            dem_s,
            dem_steps,
            answer_s: started.elapsed().as_secs_f64() - dem_s,
            samples,
        });
        let end = if self.runner.reached_end() {
            Some("the scene's end time is reached".to_owned())
        } else {
            self.zone_room_x.and_then(|room| {
                let c0 = Vector3::from(motion.centre0);
                let ahead = motion.centre_at(step.time + 2.0 * interval) - c0;
                (ahead.x >= room).then(|| {
                    format!(
                        "the hull zone would leave the CFD mesh (it has {room:.2} m of room \
                         ahead along x)"
                    )
                })
            })
        };
        Ok(match end {
            Some(why) => {
                self.ended = Some(why.clone());
                Answer::Last(stop(true, &why), why)
            }
            None => Answer::Continue(
                Message::new(Body::Motion {
                    index: step.index,
                    motion,
                })
                .with(points),
            ),
        })
    }

    /// Whether the hull patches' centroid the step reports is where the motion packice sent
    /// puts it (the first centroid fixes its rest position).
    fn check_hull_pose(&mut self, step: &Step) -> std::result::Result<(), String> {
        let (Some(c), Some(motion)) = (step.hull_centroid, self.last_motion) else {
            return Ok(());
        };
        let c = Vector3::from(c);
        let Some(rest) = self.centroid_rest else {
            let r = motion.rotation_at(step.time);
            self.centroid_rest = Some(
                Vector3::from(motion.centre0) + r.inverse() * (c - motion.centre_at(step.time)),
            );
            return Ok(());
        };
        let expected = motion.point_at(&rest, step.time);
        let off = (c - expected).norm();
        if off > HULL_POSE_TOLERANCE_M {
            return Err(format!(
                "step {}: the CFD's hull is {:.3} mm from where packice's motion puts it (its \
                 patches' centroid at {c:?}, expected {expected:?}): is the hull zone moved by \
                 `packiceMotion`?",
                step.index,
                1e3 * off
            ));
        }
        Ok(())
    }
}

/// The force on the whole hull: on a half mesh, twice the half's x and z and no y; the
/// moment about the CFD origin likewise (pitch only).
fn whole_hull(step: &Step, mirrored: bool) -> (Vector3, Vector3, Vector3) {
    let (p, v) = (
        Vector3::from(step.force_pressure),
        Vector3::from(step.force_viscous),
    );
    let m = Vector3::from(step.moment_pressure) + Vector3::from(step.moment_viscous);
    if mirrored {
        let mirror = |f: Vector3| Vector3::new(2.0 * f.x, 0.0, 2.0 * f.z);
        (mirror(p), mirror(v), Vector3::new(0.0, 2.0 * m.y, 0.0))
    } else {
        (p, v, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_added_mass_estimate_is_the_half_cylinders() {
        let a = AddedMassEstimate::strip_theory(1000.0, 0.72, 4.82);
        // 1000 pi 0.72^2 / 8 * 4.82 = 981.2 kg: about the displacement (826 kg for Cb 0.85).
        assert!((a.heave_kg - 981.23).abs() < 0.01, "{}", a.heave_kg);
        assert!((a.pitch_kg_m2 - a.heave_kg * 4.82 * 4.82 / 12.0).abs() < 1e-9);
    }

    #[test]
    fn a_half_mesh_gives_the_whole_hull_by_its_mirror() {
        let step = Step {
            index: 1,
            time: 0.1,
            dt: 0.1,
            written: false,
            force_pressure: [-5.0, 300.0, 2000.0],
            force_viscous: [-1.0, 2.0, 0.0],
            moment_pressure: [700.0, 40.0, -3.0],
            moment_viscous: [1.0, 2.0, 3.0],
            hull_centroid: None,
        };
        let (p, v, m) = whole_hull(&step, true);
        assert_eq!(p, Vector3::new(-10.0, 0.0, 4000.0));
        assert_eq!(v, Vector3::new(-2.0, 0.0, 0.0));
        assert_eq!(m, Vector3::new(0.0, 84.0, 0.0));
        let (p, _, m) = whole_hull(&step, false);
        assert_eq!(p, Vector3::from(step.force_pressure));
        assert_eq!(m, Vector3::new(701.0, 42.0, 0.0));
    }
}
