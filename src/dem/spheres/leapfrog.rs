//! The free spheres' leapfrog: the fused kick-drift pass with its checks, and the half kick
//! to full-step velocities.

use rayon::prelude::*;

use super::{CHUNK, SphereSet};
use crate::math::{Real, Vector3};

/// The kick-drift pass of a leapfrog step: v += c dt a, w += c dt alpha (c = 1/2 on a first
/// step from full-step velocities, 1 afterwards: the second half kick of the previous step
/// fused with the first half kick of this one), then x += dt v. Returns whether some sphere is
/// now more than `skin`/2 from where the neighbour list was built (`built_at`; an empty slice
/// means "rebuild"), and the spheres found in a bad state.
pub fn kick_drift(
    s: &mut SphereSet,
    dt: Real,
    kick_fraction: Real,
    built_at: &[Vector3],
    skin: Real,
    speed_limit: Real,
) -> (bool, BadState) {
    let kick = kick_fraction * dt;
    let limit = 0.25 * skin * skin;
    let speed2_limit = speed_limit * speed_limit;
    let have_list = built_at.len() == s.len();
    let (f, t, mass, radius) = (&s.f, &s.t, &s.mass, &s.radius);
    let (moved_far, bad) =
        s.x.par_chunks_mut(CHUNK)
            .zip(s.v.par_chunks_mut(CHUNK))
            .zip(s.w.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, ((x, v), w))| {
                let mut far = false;
                let mut bad = BadState::default();
                for k in 0..x.len() {
                    let i = c * CHUNK + k;
                    let inv_m = 1.0 / mass[i];
                    v[k] += f[i] * (kick * inv_m);
                    w[k] += t[i] * (kick * inv_m / (0.4 * radius[i] * radius[i]));
                    x[k] += v[k] * dt;
                    far |= have_list && (x[k] - built_at[i]).norm_squared() > limit;
                    if bad.position.is_none() && !x[k].sum().is_finite() {
                        bad.position = Some(i);
                    }
                    // NaN fails every comparison: `!(a <= b)` catches it with the overflow.
                    if bad.velocity.is_none()
                        && !(v[k].norm_squared() <= speed2_limit && w[k].sum().is_finite())
                    {
                        bad.velocity = Some(i);
                    }
                }
                (far, bad)
            })
            .reduce(
                || (false, BadState::default()),
                |a, b| (a.0 || b.0, a.1.merge(b.1)),
            );
    (moved_far || !have_list, bad)
}

/// Half a kick, v += dt/2 a and w += dt/2 alpha: turns the leapfrog's half-step velocities
/// into full-step ones (for output).
pub fn half_kick(s: &mut SphereSet, dt: Real) {
    let half = 0.5 * dt;
    let (f, t, mass, radius) = (&s.f, &s.t, &s.mass, &s.radius);
    s.v.par_iter_mut()
        .zip(s.w.par_iter_mut())
        .enumerate()
        .for_each(|(i, (v, w))| {
            let inv_m = 1.0 / mass[i];
            *v += f[i] * (half * inv_m);
            *w += t[i] * (half * inv_m / (0.4 * radius[i] * radius[i]));
        });
}

/// Spheres found in a bad state by [`kick_drift`]: the lowest index with a non-finite
/// position (where a NaN starts: its neighbours' forces turn NaN one stage later), and the
/// lowest index with a non-finite or runaway velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BadState {
    /// Lowest index with a non-finite position.
    pub position: Option<usize>,
    /// Lowest index with a non-finite velocity or angular velocity, or a speed over the limit.
    pub velocity: Option<usize>,
}

impl BadState {
    fn merge(self, other: BadState) -> BadState {
        let min = |a: Option<usize>, b: Option<usize>| match (a, b) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, None) => a,
            (None, b) => b,
        };
        BadState {
            position: min(self.position, other.position),
            velocity: min(self.velocity, other.velocity),
        }
    }

    /// Whether nothing was found.
    pub fn is_ok(&self) -> bool {
        self.position.is_none() && self.velocity.is_none()
    }
}
