//! Which floes a step works on, as rapier's island manager keeps its awake and sleeping sets:
//! a floe is awake (stepped), coasting (awake, but moved in one kick-drift-kick at the end of
//! its coupling interval, see [`crate::dem::coasting`]) or sleeping (frozen, an obstacle in
//! the broad phase). The active floes, awake and not coasting, are the ones each stage loops
//! over.
//!
//! Floes wake when an active floe touches them (the contact models raise the flags, read at
//! the end of the step: the woken floe moves from the next step on, its contact of this step
//! felt by the active side only), when the hull's bounding box comes near, or when the
//! external forcing says so.

use std::borrow::Cow;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{ExternalForces, FloeSim};
use crate::dem::bodies::{BodySet, free_rotation, velocity_kick};
use crate::dem::coasting::{CoastFloe, choose_coasting};
use crate::dem::energy::{body_kinetic_energy, kick_power};
use crate::math::{Real, Vector3};

/// When a floe is put to sleep: it has moved slower than `speed_mps` (its centre, and its
/// corners through its spin) for `duration_s`, and touches no hull. A sleeping floe is left
/// out of integration and force sums; it stays an obstacle in the broad phase, and wakes when
/// an awake floe touches it, when it comes within `hull_margin_m` of the hull's bounding box,
/// or when the external forcing says so.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SleepRule {
    /// Speed threshold, m/s.
    pub speed_mps: Real,
    /// Time below it before sleeping, s.
    pub duration_s: Real,
    /// Distance from the hull's bounding box that wakes a floe, m.
    pub hull_margin_m: Real,
}

impl Default for SleepRule {
    /// 1 mm/s for 0.2 s: a floe that slow moves less than its contact overlap scale in the
    /// time a ship at model speed needs to cover a floe length; 0.3 m of hull margin.
    fn default() -> Self {
        SleepRule {
            speed_mps: 1e-3,
            duration_s: 0.2,
            hull_margin_m: 0.3,
        }
    }
}

/// The activity store: the awake, coasting and active sets and their counters.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Activity {
    /// Sleeping, if enabled.
    #[serde(skip)]
    pub sleep: Option<SleepRule>,
    /// Coasting, if enabled: the margin, m (see [`crate::dem::coasting`]).
    #[serde(skip)]
    pub coast_margin_m: Option<Real>,
    /// The region of influence, if enabled: the margin about the hull's box, m (see
    /// `region.rs`).
    #[serde(skip)]
    pub region_margin_m: Option<Real>,
    /// Per body: awake (all true without sleeping).
    pub(super) awake: Vec<bool>,
    /// Per body: how long it has been calm, s.
    pub(super) calm_time: Vec<Real>,
    /// Per floe: coasting through the current coupling interval.
    pub(super) coasting: Vec<bool>,
    /// Per floe: frozen, out of the hull's reach (a sleeping floe). Derived: set afresh for
    /// every sleeping floe when the external forces are evaluated, before anything reads it,
    /// so a restart (which starts with none) goes on bit for bit.
    #[serde(skip)]
    pub(super) frozen: Vec<bool>,
    /// Per floe: awake and not coasting (what the DEM steps work on).
    #[serde(skip)]
    pub(super) active: Vec<bool>,
    /// The active floes, ascending (the floes each step loops over).
    #[serde(skip)]
    pub(super) active_list: Vec<u32>,
    /// Floes awake, and of those coasting.
    #[serde(skip)]
    pub(super) awake_n: usize,
    #[serde(skip)]
    pub(super) coasting_n: usize,
    /// Per floe: in any contact in the last step.
    pub(super) in_contact: Vec<bool>,
    /// Steps since the coasting set was chosen.
    pub(super) coast_steps: usize,
    /// Coasting floes touched before their interval ended (the choice's bound failed); they
    /// are brought to the current time and stepped on.
    pub coast_violations: usize,
    /// Frozen floes found within the hull's reach at its searches (summed over the
    /// searches; the region's bound failed if it is not 0), since the start (kept in
    /// checkpoints).
    pub frozen_near_hull: usize,
    /// Sum over steps of the awake floes (the work done).
    pub awake_body_steps: u64,
    /// Sum over steps of the coasting floes.
    pub coasting_body_steps: u64,
    /// The floes woken by a touch in this step, ascending (with the region of influence on).
    #[serde(skip)]
    pub(super) struck: Vec<u32>,
    /// Floes moved by a catch-up since the last neighbour-list check, ascending.
    pub(super) moved_since_check: Vec<u32>,
    /// A floe woke since the last neighbour-list build (which built rows for the awake
    /// floes only): the woken floes get their rows at the next step (see [`Self::joined`]).
    pub(super) list_stale: bool,
    /// The floes woken since the last neighbour-list build, in the order they woke. The next
    /// broad phase gives them the rows that build would have given them; when the list is
    /// stale and this is empty (a restart, which does not save it), the list is rebuilt.
    #[serde(skip)]
    pub(super) joined: Vec<u32>,
    /// Rebuild the whole list when a floe wakes instead of giving it its rows (the same
    /// steps, bit for bit: a check of the rows' completeness).
    #[serde(skip)]
    pub(super) rebuild_on_wake: bool,
}

impl Activity {
    /// `nb` floes, all awake and active.
    pub(super) fn new(nb: usize) -> Self {
        Activity {
            sleep: None,
            coast_margin_m: None,
            region_margin_m: None,
            awake: vec![true; nb],
            calm_time: vec![0.0; nb],
            coasting: vec![false; nb],
            frozen: vec![false; nb],
            active: vec![true; nb],
            active_list: (0..nb as u32).collect(),
            awake_n: nb,
            coasting_n: 0,
            in_contact: vec![false; nb],
            coast_steps: 0,
            coast_violations: 0,
            frozen_near_hull: 0,
            awake_body_steps: 0,
            coasting_body_steps: 0,
            struck: Vec::new(),
            moved_since_check: Vec::new(),
            list_stale: false,
            joined: Vec::new(),
            rebuild_on_wake: false,
        }
    }

    /// Whether some floes are left out of the steps (sleeping or coasting is on).
    pub(super) fn partial(&self) -> bool {
        self.sleep.is_some() || self.coast_margin_m.is_some()
    }

    /// The active floes, ascending, if some floes may be left out.
    pub(super) fn only(&self) -> Option<&[u32]> {
        self.partial().then_some(&self.active_list[..])
    }

    /// The active mask, if some floes may be left out.
    pub(super) fn mask(&self) -> Option<&[bool]> {
        self.partial().then_some(&self.active[..])
    }

    /// The floes awake (active or coasting), ascending.
    pub(super) fn awake_list(&self) -> Vec<u32> {
        (0..self.awake.len() as u32)
            .filter(|&k| self.awake[k as usize])
            .collect()
    }

    /// The floes that moved since the last neighbour-list check: the active ones and those
    /// just brought back from coasting.
    pub(super) fn moved(&self) -> Cow<'_, [u32]> {
        if self.moved_since_check.is_empty() {
            return Cow::Borrowed(&self.active_list);
        }
        let mut moved = self.active_list.clone();
        moved.extend_from_slice(&self.moved_since_check);
        moved.sort_unstable();
        moved.dedup();
        Cow::Owned(moved)
    }

    /// Brings the active flags, the active list and the counts up to date after floes woke,
    /// fell asleep or started or stopped coasting; returns the floes whose active flag
    /// changed.
    pub(super) fn refresh(&mut self) -> Vec<usize> {
        let mut changed = Vec::new();
        self.active_list.clear();
        (self.awake_n, self.coasting_n) = (0, 0);
        for k in 0..self.active.len() {
            let active = self.awake[k] && !self.coasting[k];
            self.awake_n += self.awake[k] as usize;
            self.coasting_n += self.coasting[k] as usize;
            if active {
                self.active_list.push(k as u32);
            }
            if active != self.active[k] {
                changed.push(k);
            }
            self.active[k] = active;
        }
        changed
    }

    /// Restores the state of `saved`, keeping the rules (the derived sets are refreshed by
    /// the caller).
    pub(super) fn restore(&mut self, saved: Activity) {
        let (sleep, coast, region) = (self.sleep, self.coast_margin_m, self.region_margin_m);
        let rebuild_on_wake = self.rebuild_on_wake;
        let (active, active_list) = (
            std::mem::take(&mut self.active),
            std::mem::take(&mut self.active_list),
        );
        *self = Activity {
            sleep,
            coast_margin_m: coast,
            region_margin_m: region,
            rebuild_on_wake,
            active,
            active_list,
            ..saved
        };
        self.frozen.resize(self.awake.len(), false);
    }
}

impl FloeSim {
    /// Turns sleeping on with `rule` (off by default: then no sleep bookkeeping is done).
    pub fn enable_sleeping(&mut self, rule: SleepRule) {
        self.activity.sleep = Some(rule);
        self.refresh_activity();
    }

    /// Rebuilds the whole neighbour list whenever a floe wakes, instead of giving the woken
    /// floes their rows (off by default; the steps are the same bit for bit, only slower).
    pub fn rebuild_list_on_wake(&mut self, on: bool) {
        self.activity.rebuild_on_wake = on;
    }

    /// Puts every floe to sleep (sleeping must be on): for a field that starts at rest at its
    /// floating equilibrium, which stays there until something wakes it.
    pub fn sleep_all(&mut self) {
        if self.activity.sleep.is_none() {
            return;
        }
        for k in 0..self.bodies.len() {
            self.fall_asleep(k);
        }
        self.refresh_activity();
    }

    /// Number of floes awake.
    pub fn awake_count(&self) -> usize {
        self.activity.awake_n
    }

    /// Number of floes coasting.
    pub fn coasting_count(&self) -> usize {
        self.activity.coasting_n
    }

    /// Brings the activity's sets and the contact model's masks up to date.
    pub(super) fn refresh_activity(&mut self) {
        let changed = self.activity.refresh();
        self.contacts
            .activity_changed(&self.activity, &self.spheres, &changed);
    }

    /// A bound on how fast floe `k`'s points move over the next `tau_s` under its present
    /// force: its centre's speed, its corners' from its spin, and what the force adds, m/s.
    pub(super) fn speed_bound(&self, k: usize, tau_s: Real) -> Real {
        let b = &self.bodies;
        let spin = b.w[k].norm() * 0.5 * self.size[k].norm();
        b.v[k].norm() + spin + (b.f[k] / b.mass[k]).norm() * tau_s
    }

    /// Whether floe `k` moves slower than the rule's speed (its centre, and its corners
    /// through its spin).
    fn is_calm(&self, k: usize, rule: &SleepRule) -> bool {
        let b = &self.bodies;
        let reach = 0.5 * self.size[k].xy().norm();
        b.v[k].norm() < rule.speed_mps && b.w[k].norm() * reach < rule.speed_mps
    }

    /// Puts floe `k` to sleep: frozen where it is (the sets are refreshed by the caller). Its
    /// spheres are posed where it rests, at rest, at the next pose stage: an obstacle for the
    /// floes still moving.
    pub(super) fn fall_asleep(&mut self, k: usize) {
        self.energy.slept_j += body_kinetic_energy(&self.bodies, k);
        self.activity.awake[k] = false;
        self.activity.calm_time[k] = 0.0;
        self.bodies.v[k] = Vector3::zeros();
        self.bodies.l[k] = Vector3::zeros();
        self.bodies.w[k] = Vector3::zeros();
        self.spheres.mark_pending(k);
    }

    /// Wakes floe `k`; its external force is evaluated afresh at the next step, and it counts
    /// as in contact until its contacts have been computed (it neither coasts nor freezes
    /// before).
    fn wake(&mut self, k: usize) -> bool {
        let a = &mut self.activity;
        if a.awake[k] {
            return false;
        }
        a.awake[k] = true;
        a.frozen[k] = false;
        a.in_contact[k] = true;
        a.list_stale = true;
        a.joined.push(k as u32);
        a.calm_time[k] = 0.0;
        self.held.stale[k] = true;
        true
    }

    /// The end of a step for the activity: touched floes wake; when the external forces are
    /// evaluated the floes out of the hull's reach are frozen (see `region.rs`) and the
    /// others disturbed by the flow or the hull wake; calm floes fall asleep; at the end of a
    /// coupling interval the coasting floes are brought to the current time and the coasting
    /// set is chosen afresh.
    pub(super) fn activity_stage(&mut self, external: &dyn ExternalForces) {
        if self.activity.sleep.is_some() {
            self.update_sleep(external);
        }
        let coasting = self.activity.coast_margin_m.is_some();
        if coasting {
            self.activity.coasting_body_steps += self.activity.coasting_n as u64;
        }
        if coasting && self.at_coupling_step() {
            self.end_coasting_interval();
            self.choose_coasting();
        }
    }

    /// Brings coasting floe `k` to the current time, moving it by the steps of its interval so
    /// far in one kick-drift-kick with its constant force, and makes it active (its spheres
    /// are posed at the next pose stage).
    fn catch_up(&mut self, k: usize) {
        let dt = self.activity.coast_steps as Real * self.dt;
        let b = &mut self.bodies;
        if dt > 0.0 {
            let (gravity, parts) = (self.gravity, self.held.parts[k]);
            let mut tally = |b: &BodySet| {
                let p = kick_power(b, k, 0.5 * dt, gravity, &parts);
                let e = &mut self.energy;
                e.kick_work_j += p[0] * (0.5 * dt);
                e.gravity_buoyancy_work_j += p[1] * (0.5 * dt);
                e.water_work_j += p[2] * (0.5 * dt);
                e.pressure_work_j += p[3] * (0.5 * dt);
            };
            tally(b);
            b.v[k] += velocity_kick(&b.mass, &b.added_mass, k, b.f[k], 0.5 * dt);
            b.l[k] += b.t[k] * (0.5 * dt);
            b.x[k] += b.v[k] * dt;
            let (q, w) = free_rotation(b.q[k], b.l[k], b.inertia[k], dt);
            b.q[k] = q;
            b.w[k] = w;
            tally(b);
            b.v[k] += velocity_kick(&b.mass, &b.added_mass, k, b.f[k], 0.5 * dt);
            b.l[k] += b.t[k] * (0.5 * dt);
        }
        // Active again once the sets are refreshed (the caller's part).
        self.activity.coasting[k] = false;
        self.activity.moved_since_check.push(k as u32);
        self.spheres.mark_pending(k);
        self.contacts.floe_moved(&self.bodies, &self.size, k);
    }

    /// At the end of a coupling interval: brings the coasting floes to the current time (a
    /// calm one may fall asleep).
    fn end_coasting_interval(&mut self) {
        let interval_s = self.activity.coast_steps as Real * self.dt;
        for k in 0..self.bodies.len() {
            if self.activity.coasting[k] {
                self.catch_up(k);
                if let Some(rule) = self.activity.sleep {
                    let calm = self.is_calm(k, &rule);
                    let a = &mut self.activity;
                    a.calm_time[k] = if calm {
                        a.calm_time[k] + interval_s
                    } else {
                        0.0
                    };
                    if a.calm_time[k] >= rule.duration_s {
                        self.fall_asleep(k);
                    }
                }
            }
        }
        self.activity.coast_steps = 0;
    }

    /// Chooses the floes that coast through the next coupling interval (see
    /// [`crate::dem::coasting`]).
    fn choose_coasting(&mut self) {
        let Some(margin) = self.activity.coast_margin_m else {
            return;
        };
        if !self.activity.awake.contains(&true) {
            // Nothing awake: nothing coasts (the approach and open water).
            self.activity.coasting.fill(false);
            self.refresh_activity();
            return;
        }
        let tau = self.external_every.max(1) as Real * self.dt;
        let b = &self.bodies;
        let a = &self.activity;
        let hull = self.hull.as_ref();
        let hull_speed = hull.map_or(0.0, |h| h.max_point_speed());
        let fastest = (0..b.len())
            .filter(|&k| a.awake[k])
            .map(|k| self.speed_bound(k, 0.0))
            .fold(0.0, Real::max);
        let v_cap = 2.0 * (hull_speed + fastest);
        let on_hull = self.floes_on_hull();
        let walls = &self.interactions.walls;
        let floes: Vec<CoastFloe> = (0..b.len())
            .map(|k| {
                let reach = 0.5 * self.size[k].norm();
                let speed = self.speed_bound(k, tau);
                let closing = (speed + v_cap) * tau + margin;
                // A sleeping floe is farther from the hull than the margin that wakes one.
                let may_reach = a.awake[k] || a.sleep.is_none_or(|r| closing >= r.hull_margin_m);
                let near_hull = on_hull.binary_search(&(k as u32)).is_ok()
                    || may_reach && hull.is_some_and(|h| h.within(&b.x[k], reach + closing));
                let eligible = a.awake[k]
                    && !a.in_contact[k]
                    && !near_hull
                    && walls.iter().all(|w| w.distance(&b.x[k]) > reach + closing);
                CoastFloe {
                    x: b.x[k],
                    q: b.q[k],
                    speed_mps: speed,
                    near_hull,
                    size: self.size[k],
                    eligible,
                }
            })
            .collect();
        self.activity.coasting = choose_coasting(&floes, tau, v_cap, margin);
        self.refresh_activity();
    }

    /// Puts calm floes to sleep and wakes the ones touched or disturbed in this step.
    fn update_sleep(&mut self, external: &dyn ExternalForces) {
        let Some(rule) = self.activity.sleep else {
            return;
        };
        let mut changed = false;
        let woken = self.contacts.take_woken(&self.spheres);
        if self.activity.region_margin_m.is_some() {
            // Struck in this step, though their own contact is not counted yet: the region
            // leaves them moving.
            self.activity.struck.clear();
            self.activity.struck.extend(woken.iter().map(|&k| k as u32));
            self.activity.struck.sort_unstable();
        }
        // The floes that start taking part in the steps now.
        let mut joining = Vec::new();
        for k in woken {
            if self.activity.coasting[k] {
                // Touched while coasting: the choice's bound failed. Bring it to now.
                self.catch_up(k);
                self.activity.coast_violations += 1;
                joining.push(k);
            } else if self.wake(k) {
                joining.push(k);
            }
        }
        // The flow and the hull's approach wake floes; both change slowly, so they are looked
        // at when the external forces are evaluated, after the floes out of the hull's reach
        // are frozen (which they do not wake).
        if self.at_coupling_step() {
            let start = std::time::Instant::now();
            self.update_region(external);
            let b = &self.bodies;
            let hull = self.hull.as_ref();
            let (awake, frozen) = (&self.activity.awake, &self.activity.frozen);
            let disturbed: Vec<usize> = (0..b.len())
                .into_par_iter()
                .filter(|&k| {
                    !awake[k]
                        && !frozen[k]
                        && (hull.is_some_and(|h| {
                            h.near_box(&b.x[k], 0.5 * self.size[k].norm() + rule.hull_margin_m)
                        }) || external.wakes(b, k, self.time))
                })
                .collect();
            for k in disturbed {
                if self.wake(k) {
                    joining.push(k);
                }
            }
            self.seconds.parts.wake_tests += start.elapsed().as_secs_f64();
        }
        changed |= !joining.is_empty();
        let on_hull = self.floes_on_hull();
        let touching_hull = |k: usize| on_hull.binary_search(&(k as u32)).is_ok();
        let mut falling_asleep = Vec::new();
        // The active floes and those joining them (coasting ones are looked at when their
        // interval ends).
        let mut looked: Vec<usize> = self
            .activity
            .active_list
            .iter()
            .map(|&k| k as usize)
            .collect();
        if !joining.is_empty() {
            looked.extend(joining);
            looked.sort_unstable();
            looked.dedup();
        }
        for k in looked {
            let calm = self.is_calm(k, &rule) && !touching_hull(k);
            let a = &mut self.activity;
            if calm {
                a.calm_time[k] += self.dt;
            } else {
                a.calm_time[k] = 0.0;
            }
            if a.calm_time[k] >= rule.duration_s {
                falling_asleep.push(k);
            }
        }
        for k in falling_asleep {
            self.fall_asleep(k);
            changed = true;
        }
        if changed {
            self.refresh_activity();
        }
    }
}
