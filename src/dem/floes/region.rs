//! The region of influence in the floe engine (the bound is in [`crate::dem::influence`]):
//! when the external forces are evaluated (after the touched floes woke, before the flow and
//! the hull's approach wake others), the floes that can no longer reach the hull are frozen.
//! A frozen floe is a sleeping one (stopped, its kinetic energy booked with the sleeping
//! floes', out of the integration and the force sums, an obstacle in the broad phase) that
//! neither the flow nor the hull's approach wakes; it wakes when a moving floe
//! touches it, as a sleeping floe does, and thaws back to sleeping when the bound no longer
//! holds (the water around it speeds up, the ship turns or stops). Awake floes in a contact,
//! just struck or touching the hull are left moving, and coasting ones are looked at when
//! their interval has ended.

use rayon::prelude::*;

use super::{ExternalForces, FloeSim};
use crate::dem::influence::ShipPath;
use crate::math::Real;

impl FloeSim {
    /// Turns the region of influence on (sleeping must be on): floes that can no longer come
    /// within `margin_m` of the hull's bounding box are frozen.
    pub fn enable_region(&mut self, margin_m: Real) {
        self.activity.region_margin_m = Some(margin_m);
    }

    /// Number of floes frozen.
    pub fn frozen_count(&self) -> usize {
        self.activity.frozen.iter().filter(|&&f| f).count()
    }

    /// Whether floe `k` is frozen.
    pub fn is_frozen(&self, k: usize) -> bool {
        self.activity.frozen[k]
    }

    /// Freezes the floes that can no longer reach the hull and thaws the frozen ones that
    /// may again (see the module's notes); a part of the sleeping stage.
    pub(super) fn update_region(&mut self, external: &dyn ExternalForces) {
        let (Some(margin), Some(hull)) = (self.activity.region_margin_m, self.hull.as_ref()) else {
            return;
        };
        let path = ShipPath::of(hull);
        let tau = self.external_every.max(1) as Real * self.dt;
        let reach_max = self
            .size
            .iter()
            .map(|s| 0.5 * s.norm())
            .fold(0.0, Real::max);
        let on_hull = self.floes_on_hull();
        let (b, a, size, t) = (&self.bodies, &self.activity, &self.size, self.time);
        let changes: Vec<(usize, bool)> = (0..b.len())
            .into_par_iter()
            .with_min_len(256)
            .filter_map(|k| {
                let awake = a.awake[k];
                let listed = |list: &[u32]| list.binary_search(&(k as u32)).is_ok();
                if a.coasting[k]
                    || awake && (a.in_contact[k] || listed(&on_hull) || listed(&a.struck))
                {
                    return None;
                }
                let own = if awake { self.speed_bound(k, tau) } else { 0.0 };
                // Doubled for the floes it may strike, whose extent is added to its reach.
                let bound = 2.0 * (own + external.drift_speed(b, k, t));
                let reach = 0.5 * size[k].norm() + 2.0 * reach_max;
                let out = path.is_some_and(|p| p.out_of_reach(&b.x[k], reach, bound, margin));
                (out != a.frozen[k]).then_some((k, out))
            })
            .collect();
        let mut stopped = false;
        for (k, freeze) in changes {
            if freeze && self.activity.awake[k] {
                self.fall_asleep(k);
                stopped = true;
            }
            self.activity.frozen[k] = freeze;
        }
        if stopped {
            // Out of the steps from now on (the calm floes' pass that follows included).
            self.refresh_activity();
        }
    }
}
