//! Coasting: awake floes that cannot touch anything during the next coupling interval skip
//! its DEM steps and are moved once at its end (their force, gravity plus the held fluid
//! force, is constant over the interval, so one kick-drift-kick of the whole interval moves
//! them as its steps would, up to the rotation's splitting error).
//!
//! A floe may coast over an interval of length tau when it is in no contact and, for every
//! neighbour, the horizontal gap between their footprints (the a x b rectangles at their
//! centres and yaws; a lower bound from the separating axes) exceeds the distance the two can
//! close in tau plus a margin: (u_i + u_j) tau + margin, with u the floe's speed plus its
//! corners' speed from its spin plus its acceleration over tau for a coasting floe. A floe
//! that does not coast (in contact or asleep) may be struck and sped up during the interval:
//! its bound is twice the fastest speed around it (its own and its neighbours'; an impact
//! with restitution e <= 1 gives the struck floe at most (1 + e) times the striker's speed),
//! and `v_cap` (twice the fastest speed in the field, the hull's included) for a floe near
//! the hull. Removing a floe from the coasting set tightens its neighbours' gaps, so the
//! choice is repeated until it stops changing. Tilted floes never coast. A coasting floe
//! that is touched all the same is brought to the current time and counted, so the bound's
//! failures are reported rather than hidden.

use crate::geometry::rectangle::OrientedRect;
use crate::math::{Point2, Real, Rotation, Vector3};

/// A floe as the coasting choice sees it.
#[derive(Clone, Copy, Debug)]
pub struct CoastFloe {
    /// Centre, m.
    pub x: Vector3,
    /// Orientation.
    pub q: Rotation,
    /// Speed bound over the interval if it coasts (centre, spin and acceleration), m/s.
    pub speed_mps: Real,
    /// Within reach of the hull (its speed bound is `v_cap`).
    pub near_hull: bool,
    /// Length, width and thickness, m.
    pub size: Vector3,
    /// Whether it may coast at all (awake, in no contact, clear of hull and walls).
    pub eligible: bool,
}

/// Floes tilted more than this (|n_z| below it) never coast, and their footprint is taken as
/// their bounding sphere's; a level floe's footprint may stick out of its a x b rectangle by
/// h/2 sin(tilt), at most [`TILT_ALLOWANCE`] h.
pub const LEVEL_NZ: Real = 0.995;

/// See [`LEVEL_NZ`]: 1/2 sin(acos 0.995).
pub const TILT_ALLOWANCE: Real = 0.05;

/// The floes that coast over an interval `tau_s` long, given `v_cap_mps` (a bound on the
/// speed of any floe that does not coast) and `margin_m`.
pub fn choose_coasting(
    floes: &[CoastFloe],
    tau_s: Real,
    v_cap_mps: Real,
    margin_m: Real,
) -> Vec<bool> {
    let n = floes.len();
    let level: Vec<bool> = floes
        .iter()
        .map(|f| (f.q * Vector3::z()).z.abs() >= LEVEL_NZ)
        .collect();
    let mut coast: Vec<bool> = floes
        .iter()
        .zip(&level)
        .map(|(f, &l)| f.eligible && l)
        .collect();
    if !coast.iter().any(|&c| c) {
        return coast;
    }
    let rects: Vec<OrientedRect> = floes
        .iter()
        .map(|f| {
            let axis = f.q * Vector3::x();
            OrientedRect::new(
                Point2::new(f.x.x, f.x.y),
                f.size.x,
                f.size.y,
                axis.y.atan2(axis.x),
            )
        })
        .collect();
    // Bounding spheres.
    let reach: Vec<Real> = floes.iter().map(|f| 0.5 * f.size.norm()).collect();
    // Pairs that could matter: centres closer than both reaches plus the largest closing
    // distance (a uniform grid on the centres).
    let reach_max = reach.iter().cloned().fold(0.0, Real::max);
    let closing_max = 2.0 * v_cap_mps * tau_s + margin_m;
    let cell = (2.0 * reach_max + closing_max).max(1e-9);
    let key = |f: &CoastFloe| ((f.x.x / cell).floor() as i64, (f.x.y / cell).floor() as i64);
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_by_key(|&i| key(&floes[i as usize]));
    let keys: Vec<(i64, i64)> = order.iter().map(|&i| key(&floes[i as usize])).collect();
    // Calls `visit(j, d)` for every floe j near floe i (centres d apart, closer than both
    // reaches and the largest closing distance).
    let near = |i: usize, visit: &mut dyn FnMut(usize, Real)| {
        let (cx, cy) = key(&floes[i]);
        for dx in -1..=1 {
            let target = (cx + dx, cy - 1);
            let start = keys.partition_point(|k| *k < target);
            for b in start..keys.len() {
                let k = keys[b];
                if k.0 != cx + dx || k.1 > cy + 1 {
                    break;
                }
                let j = order[b] as usize;
                if j == i {
                    continue;
                }
                let d = (floes[i].x - floes[j].x).norm();
                if d < reach[i] + reach[j] + closing_max {
                    visit(j, d);
                }
            }
        }
    };
    // The pairs with a floe that may coast (the others cannot change the choice), each once.
    let mut pairs = Vec::new();
    for i in (0..n).filter(|&i| coast[i]) {
        near(i, &mut |j, d| {
            if coast[j] && j < i {
                return;
            }
            let (fi, fj) = (&floes[i], &floes[j]);
            let gap = if level[i] && level[j] {
                separation(&rects[i], &rects[j]) - TILT_ALLOWANCE * (fi.size.z + fj.size.z)
            } else {
                d - reach[i] - reach[j]
            };
            pairs.push((i, j, gap));
        });
    }
    // The fastest speed around each floe that matters: those that may coast (all their
    // neighbours are in `pairs`) and their neighbours that may not (looked at afresh).
    let mut around: Vec<Real> = floes.iter().map(|f| f.speed_mps).collect();
    let mut ring = Vec::new();
    for &(i, j, _) in &pairs {
        around[i] = around[i].max(floes[j].speed_mps);
        if coast[j] {
            around[j] = around[j].max(floes[i].speed_mps);
        } else {
            ring.push(j);
        }
    }
    ring.sort_unstable();
    ring.dedup();
    for k in ring {
        let mut fastest = floes[k].speed_mps;
        near(k, &mut |j, _| fastest = fastest.max(floes[j].speed_mps));
        around[k] = fastest;
    }
    let speed = |k: usize, coast: &[bool]| {
        if coast[k] {
            floes[k].speed_mps
        } else if floes[k].near_hull {
            v_cap_mps
        } else {
            (2.0 * around[k]).min(v_cap_mps)
        }
    };
    loop {
        let mut changed = false;
        for &(i, j, gap) in &pairs {
            if !(coast[i] || coast[j]) {
                continue;
            }
            if gap <= (speed(i, &coast) + speed(j, &coast)) * tau_s + margin_m {
                coast[i] = false;
                coast[j] = false;
                changed = true;
            }
        }
        if !changed {
            return coast;
        }
    }
}

/// A lower bound on the distance between two rectangles: the largest gap between their
/// projections on the four edge normals (negative when they overlap).
pub fn separation(a: &OrientedRect, b: &OrientedRect) -> Real {
    let d = b.centre - a.centre;
    let (aa, ba) = (a.axes(), b.axes());
    let half = |r: &OrientedRect, axes: &[crate::math::Vector2; 2], n: &crate::math::Vector2| {
        r.half_extents.x * axes[0].dot(n).abs() + r.half_extents.y * axes[1].dot(n).abs()
    };
    aa.iter()
        .chain(ba.iter())
        .map(|n| d.dot(n).abs() - half(a, &aa, n) - half(b, &ba, n))
        .fold(Real::NEG_INFINITY, Real::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floe(x: Real, y: Real, speed: Real, eligible: bool) -> CoastFloe {
        CoastFloe {
            x: Vector3::new(x, y, 0.0),
            q: Rotation::identity(),
            speed_mps: speed,
            near_hull: !eligible,
            size: Vector3::new(0.1, 0.1, 0.0),
            eligible,
        }
    }

    #[test]
    fn separation_of_rectangles() {
        let a = OrientedRect::new(Point2::new(0.0, 0.0), 0.1, 0.1, 0.0);
        let b = OrientedRect::new(Point2::new(0.15, 0.0), 0.1, 0.1, 0.0);
        assert!((separation(&a, &b) - 0.05).abs() < 1e-12);
        let c = OrientedRect::new(Point2::new(0.05, 0.0), 0.1, 0.1, 0.3);
        assert!(separation(&a, &c) < 0.0);
        // Offset diagonally: the axis gap (0.1) is below the corners' distance (0.1 sqrt 2).
        let d = OrientedRect::new(Point2::new(0.2, 0.2), 0.1, 0.1, 0.0);
        let s = separation(&a, &d);
        assert!(s > 0.0 && s <= (0.1f64 * 0.1 + 0.1 * 0.1).sqrt() + 1e-12);
    }

    #[test]
    fn only_floes_with_room_coast() {
        let tau = 1e-3;
        // Two slow floes 5 cm apart coast; a slow floe 1 mm from a floe that does not coast
        // (in contact) cannot, since that one may close 2 mm in the interval at 2 m/s.
        let floes = [
            floe(0.0, 0.0, 0.01, true),
            floe(0.15, 0.0, 0.01, true),
            floe(1.0, 0.0, 0.01, true),
            floe(1.101, 0.0, 0.0, false),
        ];
        let coast = choose_coasting(&floes, tau, 2.0, 1e-4);
        assert_eq!(coast, vec![true, true, false, false]);
        // With the fast neighbour 5 mm away the slow one coasts.
        let floes = [floe(1.0, 0.0, 0.01, true), floe(1.105, 0.0, 0.0, false)];
        assert_eq!(choose_coasting(&floes, tau, 2.0, 1e-4), vec![true, false]);
    }
}
