//! The ship's region of influence: which floes can no longer reach the hull.
//!
//! Seen from the ship, sailing at `U` along a horizontal direction `d`, a floe whose points
//! move at most `u < U` drifts aft at `U - u` or faster. Every point of the hull's bounding
//! box is ahead of its stern plane (the least coordinate along `d` of the box's corners), and
//! the box moves on at `U` or faster; so a floe wholly aft of that plane (its bounding
//! circle, radius `rho` about its centre, widened by a margin) and slower than the ship can
//! never touch the hull:
//!
//! ```text
//! u < U   and   d . c + rho + margin <= stern
//! ```
//!
//! The region of influence is the rest. `u` is the floe's speed bound: the fastest its
//! points move (centre and spin), plus what its held force adds over the interval and the
//! speed of the water around it, doubled for the floes it may strike (an impact with
//! restitution `e <= 1` gives the struck floe at most `(1 + e)` times the striker's speed:
//! the bound `coasting.rs` uses), with the struck floe's extent added to `rho`.
//!
//! A floe beside the hull, however slow, stays in the region until the stern has passed it:
//! the floes the hull pushes aside meet it there, and stopping it would pack them against
//! the hull (measured: a rule that also froze the floes too far aside to close in before the
//! stern passed made `quick` slower, with more contacts and rebuilds, for fewer floe-steps).

use super::hull_contact::MeshCollider;
use crate::math::{Point3, Real, Vector2, Vector3};

/// The hull's horizontal bounding box and its motion, for [`Self::out_of_reach`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShipPath {
    /// Unit horizontal direction of the hull's motion.
    along: Vector2,
    /// The slowest speed of any point of the hull's bounding box along `along`, m/s.
    speed_mps: Real,
    /// The stern plane: the least `along` coordinate of the box, m.
    stern_m: Real,
}

impl ShipPath {
    /// The path of `hull` as it moves now, or `None` if it is not moving forward (then
    /// every floe may reach it).
    pub fn of(hull: &MeshCollider) -> Option<Self> {
        let v = hull.velocity.xy();
        let speed = v.norm();
        if speed.is_nan() || speed <= 1e-9 {
            return None;
        }
        let along = v / speed;
        let (lo, hi) = hull.local_bounds();
        let (mut stern, mut reach) = (Real::INFINITY, 0.0 as Real);
        for corner in 0..8 {
            let pick = |k: usize, axis: usize| {
                if k >> axis & 1 == 0 {
                    lo[axis]
                } else {
                    hi[axis]
                }
            };
            let local = Vector3::new(pick(corner, 0), pick(corner, 1), pick(corner, 2));
            reach = reach.max(local.norm());
            let p = (hull.pose * Point3::from(local)).coords.xy();
            stern = stern.min(along.dot(&p));
        }
        // The box's points move with the frame's origin and turn with the hull.
        let slowest = along.dot(&v) - hull.angular_velocity.norm() * reach;
        (slowest > 1e-9).then_some(ShipPath {
            along,
            speed_mps: slowest,
            stern_m: stern,
        })
    }

    /// Whether a floe with centre `centre` and bounding radius `reach_m` (m), whose points
    /// move at most `speed_mps`, can never come within `margin_m` of the hull's box: it is
    /// slower than the ship and wholly aft of the stern plane (see the module's notes).
    pub fn out_of_reach(
        &self,
        centre: &Vector3,
        reach_m: Real,
        speed_mps: Real,
        margin_m: Real,
    ) -> bool {
        // (A NaN speed is never out of reach.)
        speed_mps < self.speed_mps
            && self.along.dot(&centre.xy()) + reach_m + margin_m <= self.stern_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path along +x at `u`, stern at x = 0.
    fn path(u: Real) -> ShipPath {
        ShipPath {
            along: Vector2::x(),
            speed_mps: u,
            stern_m: 0.0,
        }
    }

    #[test]
    fn floes_aft_and_slower_are_out_of_reach() {
        let p = path(1.0);
        let behind = Vector3::new(-0.5, 0.0, 0.0);
        assert!(p.out_of_reach(&behind, 0.1, 0.9, 0.1));
        // Faster than the ship: it may catch up.
        assert!(!p.out_of_reach(&behind, 0.1, 1.0, 0.1));
        assert!(!p.out_of_reach(&behind, 0.1, Real::NAN, 0.1));
        // Its front within the margin of the stern plane: reachable.
        assert!(!p.out_of_reach(&Vector3::new(-0.15, 0.0, 0.0), 0.1, 0.0, 0.1));
        // Ahead of the stern, in the band or far aside: the region.
        assert!(!p.out_of_reach(&Vector3::new(3.0, 0.5, 0.0), 0.1, 0.0, 0.1));
        assert!(!p.out_of_reach(&Vector3::new(3.0, 5.0, 0.0), 0.1, 0.0, 0.1));
    }

    /// Against the trajectories: a floe judged out of reach, moving in any direction at its
    /// bound, never comes within its reach of the box widened by the margin (in either
    /// horizontal coordinate) while the box sails on.
    #[test]
    fn the_bound_matches_straight_trajectories() {
        let (ship_u, margin, reach) = (1.0, 0.05, 0.1);
        let p = path(ship_u);
        let hull_len = 4.0;
        // The box at time t: x in [U t, U t + L], |y| <= 1, widened by the margin.
        let touches = |c: Vector2, v: Vector2| {
            (0..4000).any(|k| {
                let t = k as Real * 0.005;
                let q = c + v * t;
                let (x0, x1) = (ship_u * t - margin, ship_u * t + hull_len + margin);
                let dx = (x0 - q.x).max(q.x - x1).max(0.0);
                let dy = (q.y.abs() - 1.0 - margin).max(0.0);
                dx <= reach && dy <= reach
            })
        };
        let mut both = [0, 0];
        for &(x, y) in &[
            (-0.3, 0.0),
            (-0.16, 0.5),
            (-2.0, 1.3),
            (0.5, -2.0),
            (3.5, 1.25),
        ] {
            for &u in &[0.0, 0.2, 0.5, 0.8, 0.99] {
                let c = Vector2::new(x, y);
                let out = p.out_of_reach(&Vector3::new(x, y, 0.0), reach, u, margin);
                let any = (0..64).any(|k| {
                    let a = k as Real / 64.0 * std::f64::consts::TAU;
                    touches(c, Vector2::new(a.cos(), a.sin()) * u)
                });
                if out {
                    assert!(!any, "({x}, {y}) at {u} m/s was judged out of reach");
                }
                both[out as usize] += 1;
            }
        }
        assert!(
            both[0] > 0 && both[1] > 0,
            "both verdicts were met: {both:?}"
        );
    }
}
