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

use super::footprints::{FloeGrid, Footprint};
use crate::math::{Real, Rotation, Vector3};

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

/// The floes that coast over an interval `tau_s` long, given `v_cap_mps` (a bound on the
/// speed of any floe that does not coast) and `margin_m`.
pub fn choose_coasting(
    floes: &[CoastFloe],
    tau_s: Real,
    v_cap_mps: Real,
    margin_m: Real,
) -> Vec<bool> {
    let n = floes.len();
    let prints: Vec<Footprint> = floes
        .iter()
        .map(|f| Footprint::of(&f.x, &f.q, &f.size))
        .collect();
    // Tilted floes never coast.
    let mut coast: Vec<bool> = floes
        .iter()
        .zip(&prints)
        .map(|(f, p)| f.eligible && p.level)
        .collect();
    if !coast.iter().any(|&c| c) {
        return coast;
    }
    // Pairs that could matter: centres closer than both reaches plus the largest closing
    // distance.
    let reach_max = prints.iter().map(|p| p.reach).fold(0.0, Real::max);
    let closing_max = 2.0 * v_cap_mps * tau_s + margin_m;
    let grid = FloeGrid::new(
        0..n as u32,
        |k| floes[k as usize].x,
        2.0 * reach_max + closing_max,
    );
    let near = |i: usize, visit: &mut dyn FnMut(usize)| {
        grid.for_each_near(&floes[i].x, |j| {
            let j = j as usize;
            let d = (floes[i].x - floes[j].x).norm();
            if j != i && d < prints[i].reach + prints[j].reach + closing_max {
                visit(j);
            }
        });
    };
    // The pairs with a floe that may coast (the others cannot change the choice), each once.
    let mut pairs = Vec::new();
    for i in (0..n).filter(|&i| coast[i]) {
        near(i, &mut |j| {
            if !(coast[j] && j < i) {
                pairs.push((i, j, prints[i].gap(&prints[j])));
            }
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
        near(k, &mut |j| fastest = fastest.max(floes[j].speed_mps));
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
