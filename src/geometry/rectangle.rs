//! Oriented rectangles in the horizontal plane: the top view of an ice floe.
//!
//! The overlap test is the exact separating-axis theorem (SAT) for two convex polygons: two
//! rectangles are disjoint if and only if their projections are disjoint on one of the four
//! edge normals (two per rectangle). The smallest projected overlap over those axes is the
//! minimum translation that separates them, which the generator uses to push floes apart.

use crate::math::{Point2, Real, Vector2};

/// An axis-aligned box in the horizontal plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb2 {
    /// Lower corner (min x, min y), m.
    pub min: Point2,
    /// Upper corner (max x, max y), m.
    pub max: Point2,
}

impl Aabb2 {
    /// The box from its two corners.
    pub fn new(min: Point2, max: Point2) -> Self {
        Aabb2 { min, max }
    }

    /// Whether `other` lies inside this box (boundary included).
    pub fn contains(&self, other: &Aabb2) -> bool {
        other.min.x >= self.min.x
            && other.min.y >= self.min.y
            && other.max.x <= self.max.x
            && other.max.y <= self.max.y
    }

    /// Whether the two boxes overlap with positive area.
    pub fn intersects(&self, other: &Aabb2) -> bool {
        self.min.x < other.max.x
            && other.min.x < self.max.x
            && self.min.y < other.max.y
            && other.min.y < self.max.y
    }

    /// Area, m^2.
    pub fn area(&self) -> Real {
        (self.max.x - self.min.x) * (self.max.y - self.min.y)
    }
}

/// A rectangle of half extents `half_extents` (along its own x and y axes) centred at
/// `centre` and turned by `yaw` (radians, counter-clockwise about +z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedRect {
    /// Centre, m.
    pub centre: Point2,
    /// Half length (local x) and half width (local y), m.
    pub half_extents: Vector2,
    /// Rotation about +z, rad.
    pub yaw: Real,
}

/// How deeply two rectangles overlap: the minimum translation that separates them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penetration {
    /// Overlap depth along `normal`, m (> 0).
    pub depth: Real,
    /// Unit vector pointing from the first rectangle towards the second.
    pub normal: Vector2,
}

impl OrientedRect {
    /// A rectangle of full `length` x `width` (m) at `centre`, turned by `yaw` (rad).
    pub fn new(centre: Point2, length: Real, width: Real, yaw: Real) -> Self {
        OrientedRect {
            centre,
            half_extents: Vector2::new(0.5 * length, 0.5 * width),
            yaw,
        }
    }

    /// The rectangle's local x and y axes in the plane.
    pub fn axes(&self) -> [Vector2; 2] {
        let (s, c) = self.yaw.sin_cos();
        [Vector2::new(c, s), Vector2::new(-s, c)]
    }

    /// The four corners, counter-clockwise.
    pub fn corners(&self) -> [Point2; 4] {
        let [u, v] = self.axes();
        let (hu, hv) = (u * self.half_extents.x, v * self.half_extents.y);
        let c = self.centre;
        [c - hu - hv, c + hu - hv, c + hu + hv, c - hu + hv]
    }

    /// Area, m^2.
    pub fn area(&self) -> Real {
        4.0 * self.half_extents.x * self.half_extents.y
    }

    /// Half extents of the axis-aligned bounding box, m.
    pub fn aabb_half_extents(&self) -> Vector2 {
        let (s, c) = self.yaw.sin_cos();
        let (hx, hy) = (self.half_extents.x, self.half_extents.y);
        Vector2::new(c.abs() * hx + s.abs() * hy, s.abs() * hx + c.abs() * hy)
    }

    /// The axis-aligned bounding box.
    pub fn aabb(&self) -> Aabb2 {
        let h = self.aabb_half_extents();
        Aabb2::new(self.centre - h, self.centre + h)
    }

    /// Half length of the projection on the unit vector `axis` of a rectangle with half
    /// extents `half` and axes `[u, v]`.
    fn projection_radius(half: &Vector2, [u, v]: &[Vector2; 2], axis: &Vector2) -> Real {
        half.x * axis.dot(u).abs() + half.y * axis.dot(v).abs()
    }

    /// Whether the point lies inside the rectangle (boundary included).
    pub fn contains_point(&self, p: &Point2) -> bool {
        let d = p - self.centre;
        let [u, v] = self.axes();
        d.dot(&u).abs() <= self.half_extents.x && d.dot(&v).abs() <= self.half_extents.y
    }

    /// Separating-axis test with a required clearance `gap` (m, >= 0).
    ///
    /// Returns `None` when the rectangles are at least `gap` apart along one of the four edge
    /// normals (for `gap = 0`: disjoint or touching), otherwise the smallest translation of
    /// `other` that restores that clearance. A clearance along an axis bounds the Euclidean
    /// distance from below, so `None` guarantees a distance of at least `gap`.
    pub fn penetration(&self, other: &OrientedRect, gap: Real) -> Option<Penetration> {
        let d = other.centre - self.centre;
        let axes_a = self.axes();
        let axes_b = other.axes();
        let mut best = Penetration {
            depth: Real::INFINITY,
            normal: axes_a[0],
        };
        for axis in [axes_a[0], axes_a[1], axes_b[0], axes_b[1]] {
            let dist = d.dot(&axis);
            let depth = Self::projection_radius(&self.half_extents, &axes_a, &axis)
                + Self::projection_radius(&other.half_extents, &axes_b, &axis)
                + gap
                - dist.abs();
            if depth <= 0.0 {
                return None;
            }
            if depth < best.depth {
                best = Penetration {
                    depth,
                    normal: if dist >= 0.0 { axis } else { -axis },
                };
            }
        }
        Some(best)
    }

    /// Whether the interiors overlap (touching is not overlapping).
    pub fn overlaps(&self, other: &OrientedRect) -> bool {
        self.penetration(other, 0.0).is_some()
    }
}

#[cfg(test)]
mod tests {
    //! Hand-worked overlap cases for the separating-axis test.
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    fn rect(x: Real, y: Real, l: Real, w: Real, yaw: Real) -> OrientedRect {
        OrientedRect::new(Point2::new(x, y), l, w, yaw)
    }

    #[test]
    fn axis_aligned_squares_overlap_by_the_hand_computed_depth() {
        // Two unit squares 0.8 apart in x overlap by 0.2 along x.
        let a = rect(0.0, 0.0, 1.0, 1.0, 0.0);
        let b = rect(0.8, 0.1, 1.0, 1.0, 0.0);
        let p = a.penetration(&b, 0.0).unwrap();
        assert!((p.depth - 0.2).abs() < 1e-12);
        assert!((p.normal - Vector2::new(1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn touching_squares_do_not_overlap() {
        let a = rect(0.0, 0.0, 1.0, 1.0, 0.0);
        let b = rect(1.0, 0.0, 1.0, 1.0, 0.0);
        assert!(!a.overlaps(&b));
        // ... but they violate any positive clearance, by exactly that clearance.
        let p = a.penetration(&b, 0.01).unwrap();
        assert!((p.depth - 0.01).abs() < 1e-12);
    }

    #[test]
    fn diamond_near_square_corner_is_separated_only_by_its_own_axis() {
        // A unit square at the origin and a unit square turned 45 deg whose centre is at
        // (1.2, 1.2): the corners' distance along the diagonal is 1.2*sqrt(2) = 1.697 while the
        // half diagonals sum to sqrt(2)/2 + 1/2 = 1.207, so they are disjoint. The square's own
        // axes do not separate them (x-overlap 0.5 + 0.707 - 1.2 = 0.007 > 0), the diamond's do.
        let a = rect(0.0, 0.0, 1.0, 1.0, 0.0);
        let b = rect(1.2, 1.2, 1.0, 1.0, FRAC_PI_4);
        assert!(a.aabb().intersects(&b.aabb()));
        assert!(!a.overlaps(&b));
        assert!(!b.overlaps(&a));
        // Moved in to (1.0, 1.0) along the diagonal: overlap = 1.207 - 1.414 < 0, still
        // disjoint; at (0.8, 0.8): 1.207 - 1.131 = 0.0757 along the diagonal.
        let c = rect(0.8, 0.8, 1.0, 1.0, FRAC_PI_4);
        let p = a.penetration(&c, 0.0).unwrap();
        let expected = (0.5 + 0.5 * 2f64.sqrt()) - 0.8 * 2f64.sqrt();
        assert!((p.depth - expected).abs() < 1e-12, "{}", p.depth);
    }

    #[test]
    fn crossed_thin_plates_overlap_though_no_corner_is_inside_the_other() {
        // A plus sign: neither rectangle has a corner inside the other, but they overlap.
        let a = rect(0.0, 0.0, 1.0, 0.1, 0.0);
        let b = rect(0.0, 0.0, 1.0, 0.1, std::f64::consts::FRAC_PI_2);
        assert!(a.corners().iter().all(|c| !b.contains_point(c)));
        assert!(b.corners().iter().all(|c| !a.contains_point(c)));
        let p = a.penetration(&b, 0.0).unwrap();
        // Separating the cross takes moving one plate out past the other's end: along either
        // axis the projections overlap by 0.5 + 0.05 = 0.55.
        assert!((p.depth - 0.55).abs() < 1e-12);
    }

    #[test]
    fn overlap_is_symmetric_with_opposite_normals() {
        let a = rect(0.0, 0.0, 0.15, 0.125, 0.3);
        let b = rect(0.1, 0.05, 0.1, 0.075, 1.1);
        let pab = a.penetration(&b, 0.0).unwrap();
        let pba = b.penetration(&a, 0.0).unwrap();
        assert!((pab.depth - pba.depth).abs() < 1e-12);
        assert!((pab.normal + pba.normal).norm() < 1e-12);
    }

    #[test]
    fn aabb_of_turned_rectangle() {
        let r = rect(1.0, 2.0, 2.0, 1.0, FRAC_PI_4);
        let h = r.aabb_half_extents();
        let e = 1.5 / 2f64.sqrt();
        assert!((h.x - e).abs() < 1e-12 && (h.y - e).abs() < 1e-12);
    }
}
