//! Floes seen from above: a lower bound on the gap between two floes from their footprints,
//! and a uniform grid on floe centres to find the floes near one. The coasting choice and
//! the composite broad phase both ask "can these two floes touch?" this way.

use crate::geometry::rectangle::OrientedRect;
use crate::math::{Point2, Real, Rotation, Vector2, Vector3};

/// Floes tilted more than this (|n_z| below it) are taken as their bounding sphere; a level
/// floe's footprint may stick out of its plan rectangle by h/2 sin(tilt), at most
/// [`TILT_ALLOWANCE`] h (the rectangle is lengthened for the skew of a tilted floe's width:
/// see [`Footprint::of`]).
pub const LEVEL_NZ: Real = 0.995;

/// See [`LEVEL_NZ`]: 1/2 sin(acos 0.995).
pub const TILT_ALLOWANCE: Real = 0.05;

/// A floe's footprint: its plan rectangle at its centre and yaw, or its bounding sphere
/// when it is tilted.
#[derive(Clone, Copy, Debug)]
pub struct Footprint {
    rect: OrientedRect,
    /// The rectangle's axes (along its length and its width).
    axes: [Vector2; 2],
    centre: Vector3,
    /// Bounding radius about the centre, m.
    pub reach: Real,
    thickness: Real,
    /// Whether the floe is level (|n_z| at least [`LEVEL_NZ`]).
    pub level: bool,
}

impl Footprint {
    /// The footprint of an a x b x h floe (`size`) at `x`, oriented by `q`.
    ///
    /// The rectangle lies along the plan projection u of the floe's length axis e1. A point
    /// s e1 + t e2 + w e3 of the floe (|s| <= a/2, |t| <= b/2, |w| <= h/2) lies along u at
    /// most a/2 + b/2 |e1z e2z| / |P e1| + h/2 sin(tilt) from the centre (P e2 . u = -e1z e2z
    /// / |P e1|, as e2 is normal to e1), and across it at most b/2 + h/2 sin(tilt): so the
    /// rectangle is lengthened by b |e1z e2z| / |P e1|, and the h/2 sin(tilt) is the tilt
    /// allowance. Level, a 1 m floe's width skews its corners by up to 2.5 mm, which the
    /// allowance of a thin floe does not cover.
    pub fn of(x: &Vector3, q: &Rotation, size: &Vector3) -> Self {
        let (axis, width_axis) = (q * Vector3::x(), q * Vector3::y());
        let plan = axis.xy().norm();
        let skew = if plan > 0.0 {
            (axis.z * width_axis.z).abs() / plan
        } else {
            0.0
        };
        let rect = OrientedRect::new(
            Point2::new(x.x, x.y),
            size.x + size.y * skew,
            size.y,
            axis.y.atan2(axis.x),
        );
        Footprint {
            axes: rect.axes(),
            rect,
            centre: *x,
            reach: 0.5 * size.norm(),
            thickness: size.z,
            level: (q * Vector3::z()).z.abs() >= LEVEL_NZ,
        }
    }

    /// A lower bound on the distance between the floe's material and a ball at `centre` of
    /// `radius`, m (negative when they may overlap): the distance from the centre to the
    /// level footprint's rectangle in plan, less the radius and the tilt allowance;
    /// otherwise the gap between the ball and the bounding sphere.
    pub fn gap_to_ball(&self, centre: &Vector3, radius: Real) -> Real {
        if self.level {
            let d = centre.xy() - self.rect.centre.coords;
            let [ax, ay] = self.axes;
            let h = self.rect.half_extents;
            let outside = |along: Real, half: Real| (along.abs() - half).max(0.0);
            let (u, v) = (outside(d.dot(&ax), h.x), outside(d.dot(&ay), h.y));
            (u * u + v * v).sqrt() - radius - TILT_ALLOWANCE * self.thickness
        } else {
            (centre - self.centre).norm() - self.reach - radius
        }
    }

    /// A lower bound on the distance between the two floes' material, m (negative when their
    /// footprints overlap): the separating-axis gap of two level footprints, less the tilt
    /// allowance; otherwise the gap between bounding spheres.
    pub fn gap(&self, other: &Footprint) -> Real {
        if self.level && other.level {
            separation(&self.rect, &self.axes, &other.rect, &other.axes)
                - TILT_ALLOWANCE * (self.thickness + other.thickness)
        } else {
            (self.centre - other.centre).norm() - self.reach - other.reach
        }
    }
}

/// A lower bound on the distance between two rectangles: the largest gap between their
/// projections on the four edge normals (negative when they overlap), from their axes `aa`
/// and `ba` (as [`OrientedRect::axes`] gives them, made once per footprint).
fn separation(a: &OrientedRect, aa: &[Vector2; 2], b: &OrientedRect, ba: &[Vector2; 2]) -> Real {
    let d = b.centre - a.centre;
    let half = |r: &OrientedRect, axes: &[Vector2; 2], n: &Vector2| {
        r.half_extents.x * axes[0].dot(n).abs() + r.half_extents.y * axes[1].dot(n).abs()
    };
    aa.iter()
        .chain(ba.iter())
        .map(|n| d.dot(n).abs() - half(a, aa, n) - half(b, ba, n))
        .fold(Real::NEG_INFINITY, Real::max)
}

/// Floe centres sorted by square cell, for finding the floes within a cell of a point.
pub struct FloeGrid {
    cell: Real,
    keys: Vec<(i64, i64)>,
    order: Vec<u32>,
}

impl FloeGrid {
    /// A grid with cells `cell` (m) wide on the floes `which` with centres `centre(k)`.
    pub fn new(
        which: impl IntoIterator<Item = u32>,
        centre: impl Fn(u32) -> Vector3,
        cell: Real,
    ) -> Self {
        let cell = cell.max(1e-9);
        let key = |p: Vector3| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
        let mut keyed: Vec<((i64, i64), u32)> =
            which.into_iter().map(|k| (key(centre(k)), k)).collect();
        keyed.sort_unstable();
        FloeGrid {
            cell,
            keys: keyed.iter().map(|e| e.0).collect(),
            order: keyed.iter().map(|e| e.1).collect(),
        }
    }

    /// Calls `visit(k)` for every floe of the grid in the 3 x 3 cells around `p` (so every one
    /// whose centre is within a cell width of `p`, and some farther).
    pub fn for_each_near(&self, p: &Vector3, mut visit: impl FnMut(u32)) {
        let (cx, cy) = (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        );
        for dx in -1..=1 {
            let start = self.keys.partition_point(|k| *k < (cx + dx, cy - 1));
            for b in start..self.keys.len() {
                let k = self.keys[b];
                if k.0 != cx + dx || k.1 > cy + 1 {
                    break;
                }
                visit(self.order[b]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separation_of_rectangles() {
        let separation =
            |a: &OrientedRect, b: &OrientedRect| super::separation(a, &a.axes(), b, &b.axes());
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
    fn grid_finds_every_floe_within_a_cell() {
        let centres: Vec<Vector3> = (0..200)
            .map(|k| {
                let t = k as Real * 0.37;
                Vector3::new(3.0 * t.sin(), 2.0 * (1.7 * t).cos(), 0.0)
            })
            .collect();
        let cell = 0.3;
        let grid = FloeGrid::new(0..200, |k| centres[k as usize], cell);
        for p in &centres {
            let mut found = Vec::new();
            grid.for_each_near(p, |k| found.push(k));
            for (k, q) in centres.iter().enumerate() {
                if (p - q).xy().norm() < cell {
                    assert!(found.contains(&(k as u32)));
                }
            }
        }
    }

    #[test]
    fn the_gap_to_a_ball_is_its_distance_to_the_rectangle_less_radius_and_tilt() {
        let size = Vector3::new(0.2, 0.1, 0.02);
        let (yaw, centre) = (0.4, Vector3::new(1.0, -0.5, 0.01));
        let print = Footprint::of(
            &centre,
            &Rotation::from_axis_angle(&Vector3::z_axis(), yaw),
            &size,
        );
        let tilt = TILT_ALLOWANCE * size.z;
        let (along, across) = (
            Vector3::new(yaw.cos(), yaw.sin(), 0.0),
            Vector3::new(-yaw.sin(), yaw.cos(), 0.0),
        );
        let r = 0.01;
        // Off the end, off the side, off a corner, inside, and above the floe (plan only).
        let cases = [
            (centre + along * 0.13, 0.03),
            (centre - across * 0.09, 0.04),
            (centre + along * 0.13 + across * 0.09, 0.05),
            (centre + along * 0.02, 0.0),
            (centre + Vector3::new(0.0, 0.0, 0.3), 0.0),
        ];
        for (p, plan_distance) in cases {
            let expected = plan_distance - r - tilt;
            let gap = print.gap_to_ball(&p, r);
            assert!(
                (gap - expected).abs() < 1e-12,
                "{p}: {gap} against {expected}"
            );
        }
        // A tilted floe: the gap to its bounding sphere.
        let tilted = Footprint::of(
            &centre,
            &Rotation::from_axis_angle(&Vector3::y_axis(), 0.5),
            &size,
        );
        let p = centre + Vector3::new(0.5, 0.0, 0.0);
        let expected = 0.5 - 0.5 * size.norm() - r;
        assert!((tilted.gap_to_ball(&p, r) - expected).abs() < 1e-12);
    }

    #[test]
    fn every_point_of_a_level_floe_is_within_the_tilt_allowance_of_its_footprint() {
        // Large thin floes (a 1 m plate 5 mm thick, as in docs/stiff-cases.md) tilted up to
        // the level limit about axes that skew the width most: every corner of the floe's
        // box (and so every sphere of it) lies within the allowance of the rectangle.
        for size in [
            Vector3::new(1.0, 1.0, 0.005),
            Vector3::new(0.4, 1.2, 0.01),
            Vector3::new(0.15, 0.15, 0.02),
        ] {
            for k in 0..24 {
                let yaw = 0.26 * k as Real;
                let tilt_axis = Vector3::new((0.7 * k as Real).cos(), (0.7 * k as Real).sin(), 0.0);
                let tilt = LEVEL_NZ.acos() * (0.5 + 0.5 * ((k % 3) as Real / 2.0));
                let q = Rotation::from_axis_angle(&nalgebra::Unit::new_normalize(tilt_axis), tilt)
                    * Rotation::from_axis_angle(&Vector3::z_axis(), yaw);
                let print = Footprint::of(&Vector3::zeros(), &q, &size);
                assert!(print.level);
                for c in 0..8 {
                    let sign = |bit: usize| if c & bit == 0 { -0.5 } else { 0.5 };
                    let corner =
                        q * Vector3::new(sign(1) * size.x, sign(2) * size.y, sign(4) * size.z);
                    let gap = print.gap_to_ball(&corner, 0.0);
                    assert!(
                        gap <= 1e-15,
                        "{size:?}, k {k}: corner {c} {gap:e} m outside"
                    );
                }
            }
        }
    }

    #[test]
    fn a_tilted_floe_is_its_bounding_sphere() {
        let size = Vector3::new(0.1, 0.1, 0.02);
        let level = Footprint::of(&Vector3::zeros(), &Rotation::identity(), &size);
        let tilted = Footprint::of(
            &Vector3::new(0.2, 0.0, 0.0),
            &Rotation::from_axis_angle(&Vector3::y_axis(), 0.5),
            &size,
        );
        assert!(!tilted.level);
        let expected = 0.2 - 2.0 * 0.5 * size.norm();
        assert!((level.gap(&tilted) - expected).abs() < 1e-12);
    }
}
